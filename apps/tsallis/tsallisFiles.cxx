/*=========================================================================
 *  Files of the tsallis tool. See tsallisFiles.h.
 *=========================================================================*/
#include "tsallisFiles.h"

#include "itkTransformFactoryBase.h"
#include "itkTransformFileReader.h"
#include "itkTransformFileWriter.h"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

namespace fs = std::filesystem;

namespace tsallis
{

void
RequireExists(const std::string & path, const char * what)
{
  std::error_code ec;
  if (path.empty())
  {
    throw InputError(std::string("no ") + what + " path given");
  }
  if (!fs::exists(path, ec))
  {
    throw InputError(std::string("cannot read ") + what + " '" + path + "': no such file or directory");
  }
}


// ---------------------------------------------------------------------------------------------------------
// Safe output

void
CheckNotAnInput(const std::string & commandName, const std::string & outputPath,
                const std::vector<std::string> & inputs)
{
  std::error_code ec;
  // The output may not exist yet: canonicalise its directory and append the file name.
  fs::path output = fs::absolute(outputPath, ec);
  if (fs::exists(output, ec))
  {
    output = fs::canonical(output, ec);
  }
  else
  {
    const fs::path parent = fs::weakly_canonical(output.parent_path(), ec);
    output = parent / output.filename();
  }
  for (const auto & input : inputs)
  {
    std::error_code inputError;
    if (input.empty() || !fs::exists(input, inputError))
    {
      continue;
    }
    const fs::path canonicalInput = fs::canonical(input, inputError);
    bool           same = !inputError && canonicalInput == output;
    if (!same && fs::exists(output, ec))
    {
      same = fs::equivalent(output, canonicalInput, ec);
    }
    if (same)
    {
      throw UsageError(commandName + ": refusing to write '" + outputPath + "' over the input '" + input + "'");
    }
  }
}

namespace
{
/** Why the process may not create files in an existing directory, or an empty string. */
std::string
NotWritable(const fs::path & directory)
{
  if (::access(directory.c_str(), W_OK | X_OK) != 0)
  {
    return std::strerror(errno);
  }
  return {};
}

/** The nearest ancestor of path (itself included) that exists. */
fs::path
NearestExisting(const fs::path & path)
{
  std::error_code ec;
  fs::path        existing = fs::absolute(path, ec);
  while (!existing.empty() && !fs::exists(existing, ec) && existing != existing.parent_path())
  {
    existing = existing.parent_path();
  }
  return existing;
}

/** Why the process cannot (create and) write into a directory, or an empty string: "'<directory>' exists and is not
 * a directory", "'<directory>' cannot be created: '<ancestor>' is not a directory", "cannot write into '<dir>'
 * (Permission denied)". */
std::string
DirectoryProblem(const std::string & directory)
{
  std::error_code ec;
  if (fs::exists(directory, ec))
  {
    if (!fs::is_directory(directory, ec))
    {
      return "'" + directory + "' exists and is not a directory";
    }
    const std::string reason = NotWritable(directory);
    return reason.empty() ? std::string() : "cannot write into '" + directory + "' (" + reason + ")";
  }
  const fs::path existing = NearestExisting(directory);
  if (!fs::is_directory(existing, ec))
  {
    return "'" + directory + "' cannot be created: '" + existing.string() + "' is not a directory";
  }
  const std::string reason = NotWritable(existing);
  return reason.empty()
           ? std::string()
           : "'" + directory + "' cannot be created: cannot write into '" + existing.string() + "' (" + reason + ")";
}
} // namespace

void
CheckOutputFile(const std::string & commandName, const std::string & optionName, const std::string & outputPath,
                const std::vector<std::string> & inputs)
{
  const auto fail = [&](const std::string & problem) {
    throw UsageError(commandName + ": cannot write '" + outputPath + "' (--" + optionName + "): " + problem);
  };
  if (outputPath.empty())
  {
    fail("no file name given");
  }
  std::error_code ec;
  if (fs::is_directory(outputPath, ec))
  {
    fail("it is a directory");
  }
  const fs::path directory = fs::path(outputPath).parent_path();
  const fs::path where = directory.empty() ? fs::path(".") : directory;
  if (!fs::exists(where, ec))
  {
    fail("the directory '" + where.string() + "' does not exist");
  }
  if (!fs::is_directory(where, ec))
  {
    fail("'" + where.string() + "' is not a directory");
  }
  const std::string reason = NotWritable(where);
  if (!reason.empty())
  {
    fail("cannot write into the directory '" + where.string() + "' (" + reason + ")");
  }
  CheckNotAnInput(commandName, outputPath, inputs);
}

void
CheckOutputDirectory(const std::string & commandName, const std::string & optionName, const std::string & directory)
{
  if (directory.empty())
  {
    throw UsageError(commandName + ": --" + optionName + " needs a directory");
  }
  const std::string problem = DirectoryProblem(directory);
  if (!problem.empty())
  {
    throw UsageError(commandName + ": --" + optionName + " " + problem);
  }
}

void
ForEachVisibleEntry(const std::filesystem::path &                                         root,
                    const std::function<void(const std::filesystem::directory_entry &)> & visit)
{
  namespace fs = std::filesystem;
  for (auto it = fs::recursive_directory_iterator(root); it != fs::recursive_directory_iterator(); ++it)
  {
    const std::string name = it->path().filename().string();
    if (!name.empty() && name[0] == '.')
    {
      if (it->is_directory())
      {
        it.disable_recursion_pending();
      }
      continue;
    }
    visit(*it);
  }
}

void
CreateDirectories(const std::string & directory)
{
  std::error_code ec;
  if (directory.empty())
  {
    return;
  }
  if (!fs::is_directory(directory, ec))
  {
    const std::string problem = DirectoryProblem(directory);
    if (!problem.empty())
    {
      throw UsageError("the output directory " + problem);
    }
    fs::create_directories(directory, ec);
    if (ec || !fs::is_directory(directory, ec))
    {
      throw UsageError("cannot create the directory '" + directory + "': " + ec.message());
    }
  }
  const std::string reason = NotWritable(directory);
  if (!reason.empty())
  {
    throw UsageError("cannot write into the output directory '" + directory + "' (" + reason + ")");
  }
}

namespace
{
/** The checks of an output path before it is written, and a name for a temporary file or directory beside it that no
 * other thread, process or machine uses: the host name keeps processes of different machines apart on a shared
 * file system (job array tasks can share a pid). */
std::string
TemporaryNameFor(const std::string & outputPath)
{
  static std::atomic<unsigned long> counter{ 0 };
  const fs::path                    output(outputPath);
  const fs::path                    directory = output.parent_path();
  std::error_code                   ec;
  if (!directory.empty() && !fs::is_directory(directory, ec))
  {
    throw std::runtime_error("cannot write '" + outputPath + "': the directory '" + directory.string() +
                             "' does not exist");
  }
  if (fs::is_directory(output, ec))
  {
    throw std::runtime_error("cannot write '" + outputPath + "': it is a directory");
  }
  char host[256] = "host";
  if (::gethostname(host, sizeof(host)) != 0)
  {
    std::strcpy(host, "host");
  }
  host[sizeof(host) - 1] = '\0';
  return ".tsallis-tmp-" + std::string(host) + "-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) +
         "-" + output.filename().string();
}
} // namespace

void
WriteAtomicallyWithDataFiles(const std::string & outputPath, const std::function<void(const std::string &)> & writeTo)
{
  const fs::path  output(outputPath);
  const fs::path  directory = output.parent_path();
  const fs::path  temporary = directory / (TemporaryNameFor(outputPath) + ".d");
  std::error_code ec;
  try
  {
    fs::create_directory(temporary);
    writeTo((temporary / output.filename()).string());
    if (!fs::exists(temporary / output.filename(), ec))
    {
      throw std::runtime_error("cannot write '" + outputPath + "': the writer produced no file");
    }
    for (const auto & entry : fs::directory_iterator(temporary))
    {
      if (entry.path().filename() != output.filename())
      {
        fs::rename(entry.path(), directory / entry.path().filename()); // the data files first
      }
    }
    fs::rename(temporary / output.filename(), output);
  }
  catch (const fs::filesystem_error & e)
  {
    fs::remove_all(temporary, ec);
    throw std::runtime_error("cannot write '" + outputPath + "': " + e.code().message());
  }
  catch (...)
  {
    fs::remove_all(temporary, ec);
    throw;
  }
  fs::remove_all(temporary, ec);
}

void
WriteAtomically(const std::string & outputPath, const std::function<void(const std::string &)> & writeTo)
{
  const fs::path output(outputPath);
  // Same directory (rename is atomic there), same ending (ITK chooses the format by extension).
  const fs::path  temporary = output.parent_path() / TemporaryNameFor(outputPath);
  std::error_code ec;
  try
  {
    writeTo(temporary.string());
    if (!fs::exists(temporary, ec))
    {
      throw std::runtime_error("cannot write '" + outputPath + "': the writer produced no file");
    }
    fs::rename(temporary, output, ec);
    if (ec)
    {
      throw std::runtime_error("cannot write '" + outputPath + "': " + ec.message());
    }
  }
  catch (...)
  {
    fs::remove(temporary, ec);
    throw;
  }
}

void
WriteTextFile(const std::string & path, const std::string & text)
{
  WriteAtomically(path, [&text, &path](const std::string & temporary) {
    std::ofstream out(temporary, std::ios::binary);
    out << text;
    out.close();
    if (!out)
    {
      throw std::runtime_error("cannot write '" + path + "'");
    }
  });
}

std::string
ReadTextFile(const std::string & path)
{
  RequireExists(path, "file");
  std::ifstream in(path, std::ios::binary);
  if (!in)
  {
    throw InputError("cannot read file '" + path + "'");
  }
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

// ---------------------------------------------------------------------------------------------------------
// Transforms

void
WriteTransform(const TransformBaseType * transform, const std::string & path)
{
  WriteAtomically(path, [transform, &path](const std::string & temporary) {
    try
    {
      auto writer = itk::TransformFileWriterTemplate<double>::New();
      writer->SetInput(transform);
      writer->SetFileName(temporary);
      writer->Update();
    }
    catch (const itk::ExceptionObject & e)
    {
      throw std::runtime_error("cannot write transform '" + path + "': " + ExceptionText(e));
    }
  });
}

namespace
{
std::string
TrimmedText(const std::string & text)
{
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos)
  {
    return {};
  }
  return text.substr(first, text.find_last_not_of(" \t\r\n") - first + 1);
}

/** The number of values of a Parameters or FixedParameters line; throws InputError unless each is a finite number. */
std::size_t
CountTransformValues(const std::string & path, std::size_t lineNumber, const std::string & values)
{
  std::istringstream in(values);
  std::size_t        count = 0;
  for (std::string word; in >> word; ++count)
  {
    char *       end = nullptr;
    const double value = std::strtod(word.c_str(), &end);
    if (end == word.c_str() || *end != '\0' || !std::isfinite(value))
    {
      throw InputError("cannot read transform '" + path + "': line " + std::to_string(lineNumber) + " holds '" + word +
                       "', not a finite number");
    }
  }
  return count;
}

/** A text transform file (ITK's .tfm / .txt), checked before ITK reads it: ITK 5.2's reader (TxtTransformIO) gives a
 * transform the parameters a file lists without comparing their number with the transform's (fewer than a
 * Euler3DTransform's 6 were read past the end of their array: AddressSanitizer heap-buffer-overflow), and throws
 * std::out_of_range on a "Transform:" line it cannot split (both found by the transform fuzz harness). Every transform
 * must be a linear one that ITK's factory creates (or a composite of them), each Parameters and FixedParameters line
 * must hold exactly that transform's number of finite numbers. */
void
CheckTextTransformFile(const std::string & path)
{
  std::string lower = path;
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
  const auto endsWith = [&lower](const std::string & ending) {
    return lower.size() >= ending.size() && lower.compare(lower.size() - ending.size(), ending.size(), ending) == 0;
  };
  const std::string text = ReadTextFile(path);
  if (!endsWith(".tfm") && !endsWith(".txt") && text.rfind("#Insight Transform File", 0) != 0)
  {
    return; // HDF5, Matlab: ITK's other transform readers
  }
  // ITK's text reader parses a line's numbers with a stream that stops at a control character: a NUL inside a
  // Parameters line left it fewer numbers than the line shows (AddressSanitizer heap-buffer-overflow in
  // Euler3DTransform::SetParameters, found by the transform fuzz harness). A text transform is printable text.
  for (std::size_t i = 0; i < text.size(); ++i)
  {
    const auto c = static_cast<unsigned char>(text[i]);
    if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == 0x7f)
    {
      const auto line = 1 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(i), '\n');
      throw InputError("cannot read transform '" + path + "': line " + std::to_string(line) +
                       " holds the control character " + std::to_string(static_cast<int>(c)) +
                       "; a text transform file must be printable text");
    }
  }
  std::istringstream         in(text);
  std::string                line;
  TransformBaseType::Pointer current;
  std::string                currentName;
  std::size_t                transforms = 0;
  unsigned int               compositeDimension = 0; // of a CompositeTransform first in the file
  for (std::size_t lineNumber = 1; std::getline(in, line); ++lineNumber)
  {
    line = TrimmedText(line);
    if (line.empty() || line[0] == '#')
    {
      continue;
    }
    const auto colon = line.find(':');
    const auto key = TrimmedText(line.substr(0, colon));
    const auto value = colon == std::string::npos ? std::string() : line.substr(colon + 1);
    const auto where = "cannot read transform '" + path + "': line " + std::to_string(lineNumber);
    if (colon == std::string::npos || (key != "Transform" && key != "Parameters" && key != "FixedParameters"))
    {
      throw InputError(where + " is not 'Transform:', 'Parameters:' or 'FixedParameters:'");
    }
    if (key == "Transform")
    {
      currentName = TrimmedText(value);
      std::string name = currentName; // ITK reads a float transform as its double version
      for (auto at = name.find("_float_"); at != std::string::npos; at = name.find("_float_"))
      {
        name.replace(at, 7, "_double_");
      }
      const auto created = itk::ObjectFactoryBase::CreateInstance(name.c_str());
      current = dynamic_cast<TransformBaseType *>(created.GetPointer());
      if (current.IsNull())
      {
        throw InputError(where + ": '" + currentName + "' is not a transform ITK knows");
      }
      if (current->GetTransformCategory() != TransformBaseType::TransformCategoryEnum::Linear &&
          name.rfind("CompositeTransform_", 0) != 0)
      {
        throw InputError(where + ": '" + currentName +
                         "' is not a linear transform (the tool reads linear transforms and composites of them)");
      }
      // ITK's reader adds the transforms after a CompositeTransform to it without checking their dimension: one of
      // another dimension was called as the composite's type (UndefinedBehaviorSanitizer in
      // CompositeTransform::AddTransform, found by the transform fuzz harness).
      const bool composite = name.rfind("CompositeTransform_", 0) == 0;
      if (composite && transforms > 0)
      {
        throw InputError(where + ": a CompositeTransform may only be the first transform of the file");
      }
      if (composite)
      {
        compositeDimension = current->GetInputSpaceDimension();
      }
      else if (compositeDimension > 0 && (current->GetInputSpaceDimension() != compositeDimension ||
                                          current->GetOutputSpaceDimension() != compositeDimension))
      {
        throw InputError(where + ": '" + currentName + "' is not a transform of the composite's dimension " +
                         std::to_string(compositeDimension));
      }
      ++transforms;
      continue;
    }
    if (current.IsNull())
    {
      throw InputError(where + ": " + key + " before any 'Transform:' line");
    }
    const std::size_t count = CountTransformValues(path, lineNumber, value);
    const std::size_t expected =
      key == "Parameters" ? current->GetNumberOfParameters() : current->GetFixedParameters().Size();
    if (count != expected)
    {
      throw InputError(where + ": " + currentName + " has " + std::to_string(expected) + " " + key + ", not " +
                       std::to_string(count));
    }
  }
  if (transforms == 0)
  {
    throw InputError("cannot read transform '" + path + "': the file holds no transform");
  }
}
} // namespace

TransformBaseType::Pointer
ReadTransform(const std::string & path)
{
  RequireExists(path, "transform");
  itk::TransformFactoryBase::RegisterDefaultTransforms();
  CheckTextTransformFile(path);
  try
  {
    auto reader = itk::TransformFileReaderTemplate<double>::New();
    reader->SetFileName(path);
    reader->Update();
    const auto * list = reader->GetTransformList();
    if (list->empty())
    {
      throw InputError("cannot read transform '" + path + "': the file holds no transform");
    }
    return list->front();
  }
  catch (const itk::ExceptionObject & e)
  {
    throw InputError("cannot read transform '" + path + "': " + ExceptionText(e));
  }
  catch (const std::logic_error & e)
  {
    // ITK's text reader's own errors in parsing a line (std::out_of_range from std::string).
    throw InputError("cannot read transform '" + path + "': a line of it is malformed (" + e.what() + ")");
  }
}

} // namespace tsallis
