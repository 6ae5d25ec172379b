/*=========================================================================
 *  Code shared by the subcommands of the tsallis command-line tool.
 *  See tsallisCommon.h.
 *=========================================================================*/
#include "tsallisCommon.h"

#include "itkGDCMImageIO.h"
#include "itkGDCMSeriesFileNames.h"
#include "itkImageFileReader.h"
#include "itkImageFileWriter.h"
#include "itkImageIOFactory.h"
#include "itkImageSeriesReader.h"
#include "itkOutputWindow.h"
#include "itkTransformFactoryBase.h"
#include "itkTransformFileReader.h"
#include "itkTransformFileWriter.h"

#include <atomic>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <regex>
#include <sstream>
#include <unistd.h>
#include <zlib.h>

namespace fs = std::filesystem;

namespace tsallis
{

// ---------------------------------------------------------------------------------------------------------
// Errors

std::string
OneLine(const std::string & text)
{
  std::string out;
  bool        space = false;
  for (const char c : text)
  {
    if (c == '\n' || c == '\r' || c == '\t' || c == ' ')
    {
      space = !out.empty();
      continue;
    }
    if (space)
    {
      out += ' ';
      space = false;
    }
    out += c;
  }
  return out;
}

std::string
ExceptionText(const itk::ExceptionObject & e)
{
  const std::string text = OneLine(e.GetDescription());
  // itkExceptionMacro: "ITK ERROR: " + GetNameOfClass() + "(" + this + "): " + message; itkGenericExceptionMacro:
  // "ITK ERROR: " + message.
  static const std::regex prefix(R"(^ITK ERROR: ([A-Za-z0-9_:]*\((0x)?[0-9A-Fa-f]+\): )?)");
  return std::regex_replace(text, prefix, "", std::regex_constants::format_first_only);
}

int
RunCommand(const std::string & commandName, const std::function<int()> & body)
{
  const auto prefixed = [&commandName](const std::string & message) {
    // UsageError messages from ArgumentParser already carry the command name.
    if (message.compare(0, commandName.size() + 1, commandName + ":") == 0)
    {
      return OneLine(message);
    }
    return commandName + ": " + OneLine(message);
  };
  try
  {
    return body();
  }
  catch (const UsageError & e)
  {
    std::cerr << prefixed(e.what()) << '\n';
    return 2;
  }
  catch (const InputError & e)
  {
    std::cerr << prefixed(e.what()) << '\n';
    return 2;
  }
  catch (const itk::ExceptionObject & e)
  {
    std::cerr << prefixed(ExceptionText(e)) << '\n';
    return 1;
  }
  catch (const std::exception & e)
  {
    std::cerr << prefixed(e.what()) << '\n';
    return 1;
  }
}

// ---------------------------------------------------------------------------------------------------------
// ArgumentParser

namespace
{
std::string
ShortNumber(double value)
{
  std::ostringstream os;
  os << value;
  return os.str();
}

bool
ParseDouble(const std::string & text, double & value)
{
  if (text.empty() || std::isspace(static_cast<unsigned char>(text.front())))
  {
    return false;
  }
  const char * begin = text.c_str();
  char *       end = nullptr;
  errno = 0;
  value = std::strtod(begin, &end);
  return end == begin + text.size() && errno == 0 && std::isfinite(value);
}
} // namespace

ArgumentParser::ArgumentParser(std::string commandName, std::string description)
  : m_CommandName(std::move(commandName))
  , m_Description(std::move(description))
{}

void
ArgumentParser::AddOption(const std::string & name, const std::string & valueName, const std::string & help,
                          const std::string & defaultValue, bool required)
{
  Option option;
  option.name = name;
  option.valueName = valueName;
  option.help = help;
  option.defaultValue = defaultValue;
  option.required = required;
  if (m_Options.count(name) == 0)
  {
    m_Order.push_back(name);
  }
  m_Options[name] = option;
}

void
ArgumentParser::AddFlag(const std::string & name, const std::string & help)
{
  Option option;
  option.name = name;
  option.help = help;
  option.isFlag = true;
  if (m_Options.count(name) == 0)
  {
    m_Order.push_back(name);
  }
  m_Options[name] = option;
}

void
ArgumentParser::Fail(const std::string & message) const
{
  throw UsageError(m_CommandName + ": " + message);
}

bool
ArgumentParser::Parse(int argc, char * argv[], std::ostream * helpStream)
{
  std::vector<std::string> arguments;
  for (int i = 0; i < argc; ++i)
  {
    arguments.emplace_back(argv[i]);
  }
  return Parse(arguments, helpStream);
}

bool
ArgumentParser::Parse(const std::vector<std::string> & arguments, std::ostream * helpStream)
{
  for (std::size_t i = 0; i < arguments.size(); ++i)
  {
    const std::string & argument = arguments[i];
    if (argument == "--help" || argument == "-h")
    {
      (helpStream ? *helpStream : std::cout) << HelpText();
      return false;
    }
    if (argument.size() < 3 || argument.compare(0, 2, "--") != 0)
    {
      Fail("unexpected argument '" + argument + "' (options are written --name value; see --help)");
    }
    std::string       name = argument.substr(2);
    std::string       inlineValue;
    bool              hasInlineValue = false;
    const std::size_t equals = name.find('=');
    if (equals != std::string::npos)
    {
      inlineValue = name.substr(equals + 1);
      name = name.substr(0, equals);
      hasInlineValue = true;
    }
    const auto it = m_Options.find(name);
    if (it == m_Options.end())
    {
      Fail("unknown option '--" + name + "' (run '" + m_CommandName + " --help' for the options)");
    }
    Option & option = it->second;
    if (option.given)
    {
      Fail("--" + name + " is given more than once");
    }
    option.given = true;
    if (option.isFlag)
    {
      if (hasInlineValue)
      {
        Fail("--" + name + " is a flag and takes no value, got '" + inlineValue + "'");
      }
      continue;
    }
    if (hasInlineValue)
    {
      option.value = inlineValue;
    }
    else
    {
      if (i + 1 >= arguments.size() || arguments[i + 1].compare(0, 2, "--") == 0)
      {
        Fail("--" + name + " needs a value (" + option.valueName + ")");
      }
      option.value = arguments[++i];
    }
  }
  for (const auto & name : m_Order)
  {
    const Option & option = m_Options.at(name);
    if (option.required && !option.given)
    {
      Fail("--" + name + " is required (run '" + m_CommandName + " --help' for the options)");
    }
  }
  return true;
}

std::string
ArgumentParser::HelpText() const
{
  std::ostringstream os;
  os << "Usage: " << m_CommandName;
  for (const auto & name : m_Order)
  {
    const Option &    o = m_Options.at(name);
    const std::string text = "--" + name + (o.isFlag ? "" : " " + o.valueName);
    os << ' ' << (o.required ? text : "[" + text + "]");
  }
  os << " [--help]\n\n" << m_Description << "\n\nOptions:\n";
  for (const auto & name : m_Order)
  {
    const Option & o = m_Options.at(name);
    std::string    left = "  --" + name + (o.isFlag ? "" : " " + o.valueName);
    if (left.size() < 28)
    {
      left += std::string(28 - left.size(), ' ');
    }
    else
    {
      left += "\n" + std::string(28, ' ');
    }
    os << left << o.help;
    if (o.required)
    {
      os << " (required)";
    }
    else if (!o.isFlag && !o.defaultValue.empty())
    {
      os << " (default: " << o.defaultValue << ")";
    }
    os << '\n';
  }
  os << "  --help                    print this help and exit\n";
  return os.str();
}

const ArgumentParser::Option &
ArgumentParser::Find(const std::string & name) const
{
  const auto it = m_Options.find(name);
  if (it == m_Options.end())
  {
    // A programming error in a command, not a user error; still one clear line.
    throw std::logic_error(m_CommandName + ": internal error: option --" + name + " was never declared");
  }
  return it->second;
}

bool
ArgumentParser::IsSet(const std::string & name) const
{
  return Find(name).given;
}

bool
ArgumentParser::HasValue(const std::string & name) const
{
  const Option & o = Find(name);
  return !o.isFlag && (o.given || !o.defaultValue.empty());
}

bool
ArgumentParser::GetFlag(const std::string & name) const
{
  return Find(name).given;
}

std::string
ArgumentParser::GetString(const std::string & name) const
{
  const Option & o = Find(name);
  if (o.given)
  {
    return o.value;
  }
  if (o.defaultValue.empty())
  {
    Fail("--" + name + " is required here");
  }
  return o.defaultValue;
}

double
ArgumentParser::GetDouble(const std::string & name, double minimum, double maximum, bool exclusiveMinimum) const
{
  const std::string text = GetString(name);
  double            value = 0.0;
  const bool        hasMin = minimum > -1e307;
  const bool        hasMax = maximum < 1e307;
  std::string       range;
  if (hasMin && hasMax)
  {
    range = std::string(" ") +
            (exclusiveMinimum ? "greater than " + ShortNumber(minimum) + " and at most "
                              : "between " + ShortNumber(minimum) + " and ") +
            ShortNumber(maximum);
  }
  else if (hasMin)
  {
    range = exclusiveMinimum ? " greater than " + ShortNumber(minimum) : " of at least " + ShortNumber(minimum);
  }
  else if (hasMax)
  {
    range = " of at most " + ShortNumber(maximum);
  }
  const bool ok =
    ParseDouble(text, value) && (exclusiveMinimum ? value > minimum : value >= minimum) && value <= maximum;
  if (!ok)
  {
    Fail("--" + name + " must be a number" + range + ", got '" + text + "'");
  }
  return value;
}

double
ArgumentParser::GetPositiveDouble(const std::string & name) const
{
  return GetDouble(name, 0.0, 1e308, true);
}

int
ArgumentParser::GetInt(const std::string & name, int minimum, int maximum) const
{
  const std::string text = GetString(name);
  long long         value = 0;
  const char *      begin = text.c_str();
  const char *      end = begin + text.size();
  if (!text.empty() && text.front() == '+')
  {
    ++begin;
  }
  const auto result = std::from_chars(begin, end, value);
  const bool ok =
    !text.empty() && result.ec == std::errc() && result.ptr == end && value >= minimum && value <= maximum;
  if (!ok)
  {
    std::string range;
    if (minimum > -2147483647 && maximum < 2147483647)
    {
      range = " between " + std::to_string(minimum) + " and " + std::to_string(maximum);
    }
    else if (minimum > -2147483647)
    {
      range = " of at least " + std::to_string(minimum);
    }
    else if (maximum < 2147483647)
    {
      range = " of at most " + std::to_string(maximum);
    }
    Fail("--" + name + " must be an integer" + range + ", got '" + text + "'");
  }
  return static_cast<int>(value);
}

std::vector<double>
ArgumentParser::GetDoubleList(const std::string & name, std::size_t expectedCount, double minimum,
                              bool exclusiveMinimum) const
{
  const std::string   text = GetString(name);
  std::vector<double> values;
  std::size_t         start = 0;
  bool                ok = !text.empty();
  while (ok)
  {
    const std::size_t comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    double            value = 0.0;
    ok = ParseDouble(item, value) && (exclusiveMinimum ? value > minimum : value >= minimum);
    values.push_back(value);
    if (comma == std::string::npos)
    {
      break;
    }
    start = comma + 1;
  }
  if (ok && expectedCount > 0 && values.size() != expectedCount)
  {
    ok = false;
  }
  if (!ok)
  {
    std::string what = "a comma-separated list of ";
    what += expectedCount > 0 ? std::to_string(expectedCount) + " numbers" : "numbers";
    if (minimum > -1e307)
    {
      what += exclusiveMinimum ? " greater than " + ShortNumber(minimum) : " of at least " + ShortNumber(minimum);
    }
    Fail("--" + name + " must be " + what + ", got '" + text + "'");
  }
  return values;
}

std::string
ArgumentParser::GetChoice(const std::string & name, const std::vector<std::string> & choices) const
{
  const std::string text = GetString(name);
  std::string       list;
  for (const auto & c : choices)
  {
    if (c == text)
    {
      return text;
    }
    list += (list.empty() ? "" : ", ") + c;
  }
  Fail("--" + name + " must be one of " + list + ", got '" + text + "'");
}

// ---------------------------------------------------------------------------------------------------------
// Images

namespace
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

std::vector<std::string>
DicomSeriesFiles(const std::string & directory)
{
  auto names = itk::GDCMSeriesFileNames::New();
  names->SetUseSeriesDetails(true);
  names->SetDirectory(directory);
  const auto & uids = names->GetSeriesUIDs();
  if (uids.empty())
  {
    throw InputError("cannot read image '" + directory + "': the directory holds no DICOM series");
  }
  return names->GetFileNames(uids.front());
}

/** ITK's NIfTI reader does not notice a gzip stream that ends early (it fills the rest of the image), so read
 * every .gz input through zlib once and require the end of the stream and a matching CRC. */
void
CheckGzipComplete(const std::string & path)
{
  const std::string extension = ".gz";
  if (path.size() < extension.size() || path.compare(path.size() - extension.size(), extension.size(), extension) != 0)
  {
    return;
  }
  gzFile file = gzopen(path.c_str(), "rb");
  if (file == nullptr)
  {
    throw InputError("cannot read image '" + path + "': cannot open the file");
  }
  std::vector<char> buffer(1 << 20);
  int               read = 0;
  while ((read = gzread(file, buffer.data(), static_cast<unsigned int>(buffer.size()))) > 0)
  {}
  int               code = Z_OK;
  const std::string message = gzerror(file, &code);
  gzclose(file);
  if (read < 0 || (code != Z_OK && code != Z_STREAM_END))
  {
    throw InputError("cannot read image '" + path + "': the compressed file is truncated or corrupt (" + message + ")");
  }
}

/** ITK's NIfTI reader does not notice a short uncompressed .nii either: its pixel data start at byte 352 or later. */
void
CheckUncompressedNiftiSize(const std::string & path, const ImageInformation & info)
{
  const std::string extension = ".nii";
  if (path.size() < extension.size() || path.compare(path.size() - extension.size(), extension.size(), extension) != 0)
  {
    return;
  }
  std::uintmax_t pixels = 1;
  for (const auto n : info.size)
  {
    pixels *= n;
  }
  const std::uintmax_t expected = 352 + pixels * info.numberOfComponents * info.componentBytes;
  std::error_code      ec;
  const auto           actual = fs::file_size(path, ec);
  if (!ec && actual < expected)
  {
    throw InputError("cannot read image '" + path + "': the file is truncated (" + std::to_string(actual) +
                     " bytes, at least " + std::to_string(expected) + " expected)");
  }
}

unsigned int
EffectiveDimension(const std::vector<std::size_t> & size)
{
  auto dimension = static_cast<unsigned int>(size.size());
  while (dimension > 2 && size[dimension - 1] <= 1)
  {
    --dimension;
  }
  return dimension;
}
// What ITK's readers print while they read one file: ITK's warnings go to its OutputWindow, MetaIO's and GDCM's to
// std::cerr. A Capture holds both for its lifetime (one at a time: std::cerr is process-wide), so that they are
// not printed above the tool's own one-line message; Text() gives them on one line, to fold into that message.
// Spacing and direction of the axes the image will have: positive finite spacing, an invertible direction.
void
CheckGeometry(const std::string & path, const ImageInformation & info)
{
  const unsigned int n = std::min<unsigned int>(info.dimension, static_cast<unsigned int>(info.spacing.size()));
  for (unsigned int d = 0; d < n; ++d)
  {
    if (!std::isfinite(info.spacing[d]) || !(info.spacing[d] > 0.0))
    {
      std::ostringstream text;
      text << "cannot read image '" << path << "': its spacing along axis " << d << " is " << info.spacing[d]
           << "; spacings must be finite numbers greater than 0";
      throw InputError(text.str());
    }
  }
  if (info.isDicomSeries || n < 2 || info.direction.size() < n)
  {
    return; // a DICOM series' direction comes from its slices' orientation, which ITK checks itself
  }
  const auto & m = info.direction;
  const auto   at = [&m](unsigned int axis, unsigned int component) {
    return component < m[axis].size() ? m[axis][component] : (axis == component ? 1.0 : 0.0);
  };
  double determinant = 0.0;
  if (n == 2)
  {
    determinant = at(0, 0) * at(1, 1) - at(0, 1) * at(1, 0);
  }
  else
  {
    determinant = at(0, 0) * (at(1, 1) * at(2, 2) - at(1, 2) * at(2, 1)) -
                  at(1, 0) * (at(0, 1) * at(2, 2) - at(0, 2) * at(2, 1)) +
                  at(2, 0) * (at(0, 1) * at(1, 2) - at(0, 2) * at(1, 1));
  }
  if (!std::isfinite(determinant) || std::abs(determinant) < 1e-6)
  {
    std::ostringstream text;
    text << "cannot read image '" << path << "': its direction cosines are not invertible (determinant " << determinant
         << ")";
    throw InputError(text.str());
  }
}

class CollectingOutputWindow : public itk::OutputWindow
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(CollectingOutputWindow);
  using Self = CollectingOutputWindow;
  using Superclass = itk::OutputWindow;
  using Pointer = itk::SmartPointer<Self>;
  itkNewMacro(Self);
  itkTypeMacro(CollectingOutputWindow, OutputWindow);

  // OutputWindow's error, warning, generic-output and debug texts all come here.
  void
  DisplayText(const char * text) override
  {
    m_Text += text;
    m_Text += ' ';
  }
  std::string m_Text;

protected:
  CollectingOutputWindow() = default;
  ~CollectingOutputWindow() override = default;
};

class ReaderDiagnostics
{
public:
  ReaderDiagnostics()
    : m_Lock(Mutex())
    , m_Previous(itk::OutputWindow::GetInstance())
    , m_Window(CollectingOutputWindow::New())
    , m_SavedCerr(std::cerr.rdbuf(m_Cerr.rdbuf()))
  {
    itk::OutputWindow::SetInstance(m_Window);
  }
  ~ReaderDiagnostics()
  {
    std::cerr.rdbuf(m_SavedCerr);
    itk::OutputWindow::SetInstance(m_Previous);
  }
  ITK_DISALLOW_COPY_AND_MOVE(ReaderDiagnostics);

  /** Everything printed so far, on one line (an ITK warning's "WARNING: In file, line N" framing dropped). */
  std::string
  Text() const
  {
    std::string text = m_Window->m_Text + ' ' + m_Cerr.str();
    text = std::regex_replace(text, std::regex("WARNING: In [^\\n]*, line [0-9]+\\s*"), "");
    text = std::regex_replace(text, std::regex("[A-Za-z0-9]+ \\(0x[0-9a-f]+\\): "), "");
    text = std::regex_replace(text, std::regex("\\s+"), " ");
    const auto first = text.find_first_not_of(' ');
    const auto last = text.find_last_not_of(' ');
    return first == std::string::npos ? std::string() : text.substr(first, last - first + 1);
  }

private:
  static std::mutex &
  Mutex()
  {
    static std::mutex mutex;
    return mutex;
  }
  std::lock_guard<std::mutex>     m_Lock;
  itk::OutputWindow::Pointer      m_Previous;
  CollectingOutputWindow::Pointer m_Window;
  std::ostringstream              m_Cerr;
  std::streambuf *                m_SavedCerr;
};
} // namespace

ImageInformation
ReadImageInformation(const std::string & path)
{
  const ReaderDiagnostics diagnostics; // ITK's messages about the header are folded into the error, if any
  RequireExists(path, "image");
  ImageInformation info;
  info.path = path;
  std::error_code ec;
  try
  {
    itk::ImageIOBase::Pointer io;
    std::size_t               numberOfSlices = 1;
    std::string               file = path;
    if (fs::is_directory(path, ec))
    {
      const auto files = DicomSeriesFiles(path);
      info.isDicomSeries = true;
      numberOfSlices = files.size();
      file = files.front();
      io = itk::GDCMImageIO::New();
    }
    else
    {
      io = itk::ImageIOFactory::CreateImageIO(path.c_str(), itk::ImageIOFactory::ReadMode);
      if (!io)
      {
        throw InputError("cannot read image '" + path + "': no ITK image reader recognises this file");
      }
    }
    io->SetFileName(file);
    io->ReadImageInformation();
    info.fileDimension = io->GetNumberOfDimensions();
    for (unsigned int d = 0; d < info.fileDimension; ++d)
    {
      info.size.push_back(io->GetDimensions(d));
      info.spacing.push_back(io->GetSpacing(d));
      info.direction.push_back(io->GetDirection(d));
    }
    if (info.isDicomSeries && numberOfSlices > 1)
    {
      info.size.resize(2);
      info.spacing.resize(2);
      info.size.push_back(numberOfSlices);
      info.spacing.push_back(info.fileDimension > 2 ? io->GetSpacing(2) : 1.0);
      info.fileDimension = 3;
    }
    info.dimension = EffectiveDimension(info.size);
    info.numberOfComponents = io->GetNumberOfComponents();
    info.componentType = itk::ImageIOBase::GetComponentTypeAsString(io->GetComponentType());
    info.componentBytes = io->GetComponentSize();
  }
  catch (const itk::ExceptionObject & e)
  {
    const std::string printed = diagnostics.Text();
    throw InputError("cannot read image '" + path + "': " + ExceptionText(e) +
                     (printed.empty() ? "" : " (" + printed + ")"));
  }
  return info;
}

unsigned int
GetImageDimension(const std::string & path)
{
  return ReadImageInformation(path).dimension;
}

unsigned int
GetCommonImageDimension(const std::string & fixedPath, const std::string & movingPath)
{
  const unsigned int fixedDimension = GetImageDimension(fixedPath);
  const unsigned int movingDimension = GetImageDimension(movingPath);
  if (fixedDimension != movingDimension)
  {
    throw InputError("the fixed image '" + fixedPath + "' is " + std::to_string(fixedDimension) +
                     "D but the moving image '" + movingPath + "' is " + std::to_string(movingDimension) +
                     "D; both must have the same dimension");
  }
  if (fixedDimension != 2 && fixedDimension != 3)
  {
    throw InputError("the images '" + fixedPath + "' and '" + movingPath + "' are " + std::to_string(fixedDimension) +
                     "D; only 2D and 3D images are supported");
  }
  return fixedDimension;
}

template <unsigned int VDimension>
typename itk::Image<float, VDimension>::Pointer
ReadImage(const std::string & path)
{
  using ImageType = itk::Image<float, VDimension>;
  const ImageInformation info = ReadImageInformation(path);
  if (info.dimension > VDimension)
  {
    throw InputError("cannot read image '" + path + "' as " + std::to_string(VDimension) + "D: it is " +
                     std::to_string(info.dimension) + "D");
  }
  if (info.numberOfComponents > 4)
  {
    // ITK converts grey+alpha, RGB and RGBA pixels to their luminance; other vectors have no scalar meaning.
    throw InputError("cannot read image '" + path + "': it has " + std::to_string(info.numberOfComponents) +
                     " components per pixel; a scalar (or RGB) image is needed");
  }
  CheckGeometry(path, info);
  if (!info.isDicomSeries)
  {
    CheckGzipComplete(path);
    CheckUncompressedNiftiSize(path, info);
  }
  const ReaderDiagnostics diagnostics;
  try
  {
    typename ImageType::Pointer image;
    if (info.isDicomSeries)
    {
      auto reader = itk::ImageSeriesReader<ImageType>::New();
      reader->SetImageIO(itk::GDCMImageIO::New());
      reader->SetFileNames(DicomSeriesFiles(path));
      reader->Update();
      image = reader->GetOutput();
    }
    else
    {
      auto reader = itk::ImageFileReader<ImageType>::New();
      reader->SetFileName(path);
      reader->Update();
      image = reader->GetOutput();
    }
    image->DisconnectPipeline();
    // MetaIO reports data that stop before the end the header gives only by printing, and returns the image.
    const std::string printed = diagnostics.Text();
    if (printed.find("not read completely") != std::string::npos)
    {
      throw InputError("cannot read image '" + path + "': its data stop before the end its header gives (" + printed +
                       ")");
    }
    return image;
  }
  catch (const itk::ExceptionObject & e)
  {
    const std::string printed = diagnostics.Text();
    throw InputError("cannot read image '" + path + "' (truncated or corrupt?): " + ExceptionText(e) +
                     (printed.empty() ? "" : " (" + printed + ")"));
  }
}

template itk::Image<float, 2>::Pointer
ReadImage<2>(const std::string &);
template itk::Image<float, 3>::Pointer
ReadImage<3>(const std::string &);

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

void
CreateDirectories(const std::string & directory)
{
  std::error_code ec;
  if (directory.empty() || fs::is_directory(directory, ec))
  {
    return;
  }
  fs::create_directories(directory, ec);
  if (ec || !fs::is_directory(directory))
  {
    throw std::runtime_error("cannot create the directory '" + directory + "': " + ec.message());
  }
}

void
WriteAtomically(const std::string & outputPath, const std::function<void(const std::string &)> & writeTo)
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
  // Same directory (rename is atomic there), same ending (ITK chooses the format by extension). The host name
  // keeps processes of different machines apart on a shared file system (job array tasks can share a pid).
  char host[256] = "host";
  if (::gethostname(host, sizeof(host)) != 0)
  {
    std::strcpy(host, "host");
  }
  host[sizeof(host) - 1] = '\0';
  const std::string temporaryName = ".tsallis-tmp-" + std::string(host) + "-" + std::to_string(::getpid()) + "-" +
                                    std::to_string(counter++) + "-" + output.filename().string();
  const fs::path temporary = directory / temporaryName;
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

template <unsigned int VDimension>
void
WriteImage(const itk::Image<float, VDimension> * image, const std::string & path, bool compress)
{
  WriteAtomically(path, [image, compress, &path](const std::string & temporary) {
    try
    {
      auto writer = itk::ImageFileWriter<itk::Image<float, VDimension>>::New();
      writer->SetInput(image);
      writer->SetFileName(temporary);
      writer->SetUseCompression(compress);
      writer->Update();
    }
    catch (const itk::ExceptionObject & e)
    {
      throw std::runtime_error("cannot write image '" + path + "': " + ExceptionText(e));
    }
  });
}

template void
WriteImage<2>(const itk::Image<float, 2> *, const std::string &, bool);
template void
WriteImage<3>(const itk::Image<float, 3> *, const std::string &, bool);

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

TransformBaseType::Pointer
ReadTransform(const std::string & path)
{
  RequireExists(path, "transform");
  itk::TransformFactoryBase::RegisterDefaultTransforms();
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
}

// ---------------------------------------------------------------------------------------------------------
// Json

Json::Json(bool value)
  : m_Type(Type::Bool)
  , m_Bool(value)
{}
Json::Json(double value)
  : m_Type(Type::Number)
  , m_Number(value)
{}
Json::Json(float value)
  : m_Type(Type::Number)
  , m_Number(value)
{}
Json::Json(int value)
  : m_Type(Type::Integer)
  , m_Integer(value)
{}
Json::Json(long value)
  : m_Type(Type::Integer)
  , m_Integer(value)
{}
Json::Json(long long value)
  : m_Type(Type::Integer)
  , m_Integer(value)
{}
Json::Json(unsigned int value)
  : m_Type(Type::Integer)
  , m_Integer(value)
{}
Json::Json(unsigned long value)
  : m_Type(Type::Integer)
  , m_Integer(static_cast<long long>(value))
{}
Json::Json(unsigned long long value)
  : m_Type(Type::Integer)
  , m_Integer(static_cast<long long>(value))
{}
Json::Json(const char * value)
  : m_Type(Type::String)
  , m_String(value ? value : "")
{}
Json::Json(std::string value)
  : m_Type(Type::String)
  , m_String(std::move(value))
{}
Json::Json(const std::vector<double> & values)
  : m_Type(Type::Array)
{
  for (const double v : values)
  {
    m_Elements.emplace_back(v);
  }
}

Json
Json::Array()
{
  Json j;
  j.m_Type = Type::Array;
  return j;
}

Json
Json::Object()
{
  Json j;
  j.m_Type = Type::Object;
  return j;
}

Json &
Json::Set(const std::string & key, Json value)
{
  if (m_Type == Type::Null)
  {
    m_Type = Type::Object;
  }
  if (m_Type != Type::Object)
  {
    throw std::logic_error("Json::Set on a value that is not an object");
  }
  for (auto & member : m_Members)
  {
    if (member.first == key)
    {
      member.second = std::move(value);
      return *this;
    }
  }
  m_Members.emplace_back(key, std::move(value));
  return *this;
}

Json &
Json::Push(Json value)
{
  if (m_Type == Type::Null)
  {
    m_Type = Type::Array;
  }
  if (m_Type != Type::Array)
  {
    throw std::logic_error("Json::Push on a value that is not an array");
  }
  m_Elements.push_back(std::move(value));
  return *this;
}

std::string
Json::Quote(const std::string & text)
{
  std::string out = "\"";
  for (const char c : text)
  {
    switch (c)
    {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\b':
        out += "\\b";
        break;
      case '\f':
        out += "\\f";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20)
        {
          char buffer[8];
          std::snprintf(buffer, sizeof(buffer), "\\u%04x", static_cast<unsigned int>(static_cast<unsigned char>(c)));
          out += buffer;
        }
        else
        {
          out += c; // UTF-8 bytes pass through unchanged
        }
    }
  }
  out += '"';
  return out;
}

std::string
Json::FormatNumber(double value)
{
  if (!std::isfinite(value))
  {
    return "null";
  }
  char       buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value); // shortest round-trip text
  return std::string(buffer, result.ptr);
}

void
Json::DumpTo(std::string & out, int indent, int level) const
{
  const auto newline = [&out, indent](int l) {
    if (indent > 0)
    {
      out += '\n';
      out += std::string(static_cast<std::size_t>(indent * l), ' ');
    }
  };
  switch (m_Type)
  {
    case Type::Null:
      out += "null";
      break;
    case Type::Bool:
      out += m_Bool ? "true" : "false";
      break;
    case Type::Number:
      out += FormatNumber(m_Number);
      break;
    case Type::Integer:
      out += std::to_string(m_Integer);
      break;
    case Type::String:
      out += Quote(m_String);
      break;
    case Type::Array:
      if (m_Elements.empty())
      {
        out += "[]";
        break;
      }
      out += '[';
      for (std::size_t i = 0; i < m_Elements.size(); ++i)
      {
        out += i ? "," : "";
        newline(level + 1);
        m_Elements[i].DumpTo(out, indent, level + 1);
      }
      newline(level);
      out += ']';
      break;
    case Type::Object:
      if (m_Members.empty())
      {
        out += "{}";
        break;
      }
      out += '{';
      for (std::size_t i = 0; i < m_Members.size(); ++i)
      {
        out += i ? "," : "";
        newline(level + 1);
        out += Quote(m_Members[i].first);
        out += indent > 0 ? ": " : ":";
        m_Members[i].second.DumpTo(out, indent, level + 1);
      }
      newline(level);
      out += '}';
      break;
  }
}

std::string
Json::Dump(int indent) const
{
  std::string out;
  DumpTo(out, indent, 0);
  if (indent > 0)
  {
    out += '\n';
  }
  return out;
}

} // namespace tsallis
