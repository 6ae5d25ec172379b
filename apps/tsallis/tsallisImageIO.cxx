/*=========================================================================
 *  Images of the tsallis tool. See tsallisImageIO.h.
 *=========================================================================*/
#include "tsallisImageIO.h"
#include "tsallisDicomChecks.h"
#include "tsallisFiles.h"
#include "tsallisPictureChecks.h"
#include "tsallisRegistration.h"

#include "gdcmDirectory.h"
#include "gdcmReader.h"
#include "gdcmScanner.h"
#include "gdcmTrace.h"
#include "itkGDCMImageIO.h"
#include "itkGDCMSeriesFileNames.h"
#include "itkImageFileReader.h"
#include "itkImageFileWriter.h"
#include "itkImageIOFactory.h"
#include "itkImageSeriesReader.h"
#include "itkMultiResolutionHillClimbingRegistration.h"
#include "itkOutputWindow.h"
#include "itkResampleToCubicVoxelsImageFilter.h"
#include "itkTsallisRegistrationMacro.h"

#include <algorithm>
#include <cctype>
#include <cinttypes>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <iomanip>
#include <iostream>
#include <limits>
#include <map>
#include <mutex>
#include <regex>
#include <set>
#include <sstream>
#include <unistd.h>
#include <zlib.h>

namespace fs = std::filesystem;

namespace tsallis
{

namespace
{
std::vector<std::string>
DicomSeriesFiles(const std::string & directory, const std::string & scanDirectory)
{
  auto names = itk::GDCMSeriesFileNames::New();
  names->SetUseSeriesDetails(true);
  names->SetDirectory(scanDirectory);
  const auto & uids = names->GetSeriesUIDs();
  if (uids.empty())
  {
    throw InputError("cannot read image '" + directory + "': the directory holds no DICOM series");
  }
  return names->GetFileNames(uids.front());
}

bool
EndsWith(const std::string & text, const std::string & ending)
{
  return text.size() >= ending.size() && text.compare(text.size() - ending.size(), ending.size(), ending) == 0;
}

std::string
LowerCase(std::string text)
{
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return std::tolower(c); });
  return text;
}

std::string
SizeText(const std::vector<std::size_t> & size)
{
  std::string text;
  for (const auto n : size)
  {
    text += (text.empty() ? "" : "x") + std::to_string(n);
  }
  return text;
}

/** ITK's NIfTI reader does not notice a gzip stream that ends early (it fills the rest of the image), so read
 * every .gz input through zlib once and require the end of the stream and a matching CRC. Returns the number of
 * uncompressed bytes (0 for a file that does not end in .gz). */
std::uintmax_t
CheckGzipComplete(const std::string & path)
{
  if (!EndsWith(LowerCase(path), ".gz"))
  {
    return 0;
  }
  gzFile file = gzopen(path.c_str(), "rb");
  if (file == nullptr)
  {
    throw InputError("cannot read image '" + path + "': cannot open the file");
  }
  std::vector<char> buffer(1 << 20);
  int               read = 0;
  std::uintmax_t    total = 0;
  while ((read = gzread(file, buffer.data(), static_cast<unsigned int>(buffer.size()))) > 0)
  {
    total += static_cast<std::uintmax_t>(read);
  }
  int               code = Z_OK;
  const std::string message = gzerror(file, &code);
  gzclose(file);
  if (read < 0 || (code != Z_OK && code != Z_STREAM_END))
  {
    throw InputError("cannot read image '" + path + "': the compressed file is truncated or corrupt (" + message + ")");
  }
  return total;
}

/** ITK's NIfTI reader does not notice a single-file NIfTI (.nii, or .nii.gz once uncompressed) whose pixel data end
 * before its header says: it fills the rest of the image. The pixel data start at byte 352 or later. */
void
CheckNiftiDataSize(const std::string & path, const ImageInformation & info, std::uintmax_t uncompressedBytes)
{
  const std::string lower = LowerCase(path);
  const bool        compressed = EndsWith(lower, ".nii.gz");
  if (!compressed && !EndsWith(lower, ".nii"))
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
  const auto           actual = compressed ? uncompressedBytes : fs::file_size(path, ec);
  if (!ec && actual < expected)
  {
    throw InputError("cannot read image '" + path + "': the file is truncated (" + std::to_string(actual) + " bytes" +
                     (compressed ? " once uncompressed" : "") + ", at least " + std::to_string(expected) +
                     " expected)");
  }
}

// ---------------------------------------------------------------------------------------------------------
// Header checks done before ITK reads a header: what ITK's readers accept silently (a NaN spacing taken as 1) or
// refuse with a misleading message (MetaIO's "No such file or directory" for a header it cannot parse).

/** The first bytes of a file (uncompressed through zlib when it ends in .gz). */
std::string
FileStart(const std::string & path, std::size_t count)
{
  std::string bytes(count, '\0');
  int         read = 0;
  if (EndsWith(LowerCase(path), ".gz"))
  {
    gzFile file = gzopen(path.c_str(), "rb");
    if (file == nullptr)
    {
      return {};
    }
    read = gzread(file, bytes.data(), static_cast<unsigned int>(count));
    gzclose(file);
  }
  else
  {
    std::ifstream in(path, std::ios::binary);
    in.read(bytes.data(), static_cast<std::streamsize>(count));
    read = static_cast<int>(in.gcount());
  }
  bytes.resize(read > 0 ? static_cast<std::size_t>(read) : 0);
  return bytes;
}

[[noreturn]] void
ThrowBadSpacing(const std::string & path, unsigned int axis, const std::string & value)
{
  throw InputError("cannot read image '" + path + "': its spacing along axis " + std::to_string(axis) + " is " + value +
                   "; spacings must be finite numbers greater than 0");
}

bool
IsFiniteNumber(const std::string & text)
{
  if (text.empty())
  {
    return false;
  }
  char *       end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size() && std::isfinite(value);
}

/** A number written as a whole number in [minimum, maximum] ("3", not "3.5", "1e308" or "-1"). */
bool
IsWholeNumber(const std::string & text, double minimum, double maximum)
{
  if (!IsFiniteNumber(text))
  {
    return false;
  }
  const double value = std::strtod(text.c_str(), nullptr);
  return value >= minimum && value <= maximum && value == std::floor(value);
}

std::vector<std::string>
Words(const std::string & text)
{
  std::istringstream       in(text);
  std::vector<std::string> words;
  for (std::string word; in >> word;)
  {
    words.push_back(word);
  }
  return words;
}

/** The text header of a MetaImage (.mha, .mhd), checked as MetaIO (ITK 5.2) will parse it: every line up to
 * ElementDataFile is a field "Key = value" (or "Key: value") of one word, given once, on a line of fewer than 255
 * characters without control characters; every numeric field holds as many finite numbers as MetaIO reads for it
 * (one; NDims for a per-axis field, NDims^2 for a matrix, 4 for Color), after NDims; ElementDataFile names LOCAL or
 * one data file that exists (not a list or a pattern of files). MetaIO copies an unknown key into a 255-character
 * buffer with strcpy: a longer one (a line of binary bytes, or the data of a header whose ElementDataFile it did not
 * recognise) overflowed it and the process was aborted; it reads the missing numbers of an array from the next lines
 * and then reads on from a failed stream; and it reads the files of a list or pattern without checks (found by the
 * image-mha fuzz harness). */
void
CheckMetaImageHeader(const std::string & path)
{
  // The numeric fields of MetaObject and MetaImage (their M_SetupReadFields) and the count of numbers MetaIO reads.
  enum class Count
  {
    One,
    PerAxis,
    Matrix,
    Four
  };
  static const std::map<std::string, Count> numericFields = {
    { "NDims", Count::One },
    { "DimSize", Count::PerAxis },
    { "ElementSpacing", Count::PerAxis },
    { "ElementSize", Count::PerAxis },
    { "Offset", Count::PerAxis },
    { "Position", Count::PerAxis },
    { "Origin", Count::PerAxis },
    { "CenterOfRotation", Count::PerAxis },
    { "ImagePosition", Count::PerAxis },
    { "SequenceID", Count::PerAxis },
    { "TransformMatrix", Count::Matrix },
    { "Rotation", Count::Matrix },
    { "Orientation", Count::Matrix },
    { "Color", Count::Four },
    { "ElementNumberOfChannels", Count::One },
    { "HeaderSize", Count::One },
    { "CompressedDataSize", Count::One },
    { "ElementMin", Count::One },
    { "ElementMax", Count::One },
    { "ElementNBits", Count::One },
    { "ElementToIntensityFunctionOffset", Count::One },
    { "ElementToIntensityFunctionSlope", Count::One },
    { "ID", Count::One },
    { "ParentID", Count::One },
  };
  std::ifstream            in(path, std::ios::binary);
  std::string              line;
  constexpr int            maximumHeaderLines = 200;
  std::error_code          ec;
  const std::uintmax_t     fileBytes = fs::file_size(path, ec);
  std::string              compressedDataSize;
  std::string              headerSize;
  bool                     compressed = false;
  bool                     binary = true; // MetaImage's default, without a BinaryData field
  std::vector<std::string> dimSize;
  std::size_t              dimensions = 0;
  std::set<std::string>    seen;
  const auto               refuse = [&path](int lineNumber, const std::string & problem) {
    throw InputError("cannot read image '" + path + "': its header line " + std::to_string(lineNumber) + " " + problem);
  };
  // MetaIO copies string values into buffers of 255 characters (a longer ObjectType overflowed one: found by the
  // image-mha fuzz harness).
  const auto nextLine = [&in](std::string & text) {
    if (!std::getline(in, text))
    {
      return false;
    }
    if (!text.empty() && text.back() == '\r')
    {
      text.pop_back(); // CR LF
    }
    return true;
  };
  for (int lines = 0; lines < maximumHeaderLines && nextLine(line); ++lines)
  {
    const int number = lines + 1;
    if (line.find('\r') != std::string::npos)
    {
      // MetaIO ends a field's name at a carriage return but its value only at a newline.
      refuse(number, "holds a carriage return");
    }
    const auto control =
      std::find_if(line.begin(), line.end(), [](unsigned char c) { return (c < 0x20 && c != '\t') || c == 0x7f; });
    if (control != line.end())
    {
      // A NUL ends a name for MetaIO's strcmp, not for this check: either could take a field for another.
      refuse(number, "holds a control character (byte " + std::to_string(static_cast<unsigned char>(*control)) + ")");
    }
    if (line.size() >= 255)
    {
      refuse(number, "has " + std::to_string(line.size()) + " characters; MetaImage reads at most 254");
    }
    const auto equals = line.find_first_of("=:");
    if (equals == std::string::npos)
    {
      if (!Words(line).empty())
      {
        refuse(number, "is not a field 'Key = value'");
      }
      continue;
    }
    const auto        words = Words(line.substr(0, equals));
    const std::string key = words.empty() ? std::string() : words.front();
    const std::string value = line.substr(equals + 1);
    const auto        values = Words(value);
    if (key.empty())
    {
      refuse(number, "has no field name");
    }
    if (words.size() > 1)
    {
      // MetaIO takes the whole "ElementDataFile x" as an unknown field's name, and reads the data as header lines.
      refuse(number,
             "has a field name of more than one word ('" + words.front() + " " + words[1] +
               (words.size() > 2 ? " ..." : "") + "')");
    }
    if (!seen.insert(key).second)
    {
      refuse(number, "gives the field " + key + " a second time");
    }
    if (key == "ElementDataFile")
    {
      std::string name = value;
      name.erase(0, std::min(name.size(), name.find_first_not_of(" \t")));
      name.erase(name.find_last_not_of(" \t") + 1);
      const bool local = name == "LOCAL" || name == "Local" || name == "local";
      if (name.empty())
      {
        refuse(number, "gives ElementDataFile no value");
      }
      if (name.rfind("LIST", 0) == 0 || name.find('%') != std::string::npos)
      {
        // MetaIO formats a pattern with the user's format string (%s crashed it) and divides by its step (0).
        throw InputError("cannot read image '" + path + "': its header field ElementDataFile = " + name +
                         " names a list or a numbered pattern of data files, which the tool does not read; put the "
                         "data in one file");
      }
      const fs::path dataFile = fs::path(path).parent_path() / name;
      if (!local && !fs::is_regular_file(dataFile, ec))
      {
        throw InputError("cannot read image '" + path + "': its data file '" + name +
                         "' (ElementDataFile) does not exist");
      }
      const std::uintmax_t dataBytes = local ? fileBytes : fs::file_size(dataFile, ec);
      // MetaIO allocates CompressedDataSize bytes before it reads the compressed data: at most the data file's size.
      // Without it (or with 0) it takes the size from the file's position, which is 2^64 - 1 once a seek failed (found
      // by the fuzz harness).
      if (compressed && local && compressedDataSize.empty())
      {
        throw InputError("cannot read image '" + path +
                         "': its header says CompressedData = True but gives no CompressedDataSize");
      }
      if (!compressedDataSize.empty() &&
          !IsWholeNumber(Words(compressedDataSize).front(), 1.0, static_cast<double>(dataBytes)))
      {
        throw InputError("cannot read image '" + path +
                         "': its header field CompressedDataSize =" + compressedDataSize +
                         " is not a whole number of bytes from 1 up to its data file's " + std::to_string(dataBytes));
      }
      // HeaderSize: where the data start in the data file; -1, at its end (MetaIO seeks back by the uncompressed size,
      // which fails for compressed data).
      if (!headerSize.empty())
      {
        const std::string bytes = Words(headerSize).front();
        if (!IsWholeNumber(bytes, -1.0, static_cast<double>(dataBytes)) || (compressed && bytes == "-1"))
        {
          throw InputError("cannot read image '" + path + "': its header field HeaderSize =" + headerSize +
                           " is not -1 (uncompressed data at the end of the file) or a whole number of bytes up to "
                           "its data file's " +
                           std::to_string(dataBytes));
        }
      }
      // Text pixel data of an image with a single slice along its last axes: the tool reads the image in fewer
      // dimensions than the file's, MetaIO then reads a region of it, and its region reader stores the text numbers
      // as elements of a byte count (4 to 8 times the buffer: a heap overflow that ended the process in fclose,
      // found by the image-mha fuzz harness).
      if (!binary && dimSize.size() > 1 && std::strtod(dimSize.back().c_str(), nullptr) == 1.0)
      {
        throw InputError("cannot read image '" + path +
                         "': its pixel data are text (BinaryData is not True) and its last axis has one slice "
                         "(DimSize), which ITK's MetaImage reader cannot read; write it with BinaryData = True or "
                         "without that axis");
      }
      return; // the data follow
    }
    if (key == "DimSize")
    {
      dimSize = Words(value);
    }
    if (key == "CompressedDataSize")
    {
      compressedDataSize = value;
    }
    if (key == "HeaderSize")
    {
      headerSize = value;
    }
    if (key == "CompressedData" || key == "BinaryData")
    {
      // MetaIO takes a value that starts with T, t or 1 as true.
      if (values.size() != 1)
      {
        throw InputError("cannot read image '" + path + "': its header field " + key + " =" + value +
                         " is not True or False");
      }
      const bool isTrue = values[0][0] == 'T' || values[0][0] == 't' || values[0][0] == '1';
      (key == "CompressedData" ? compressed : binary) = isTrue;
    }
    if (key == "ElementType")
    {
      // An unknown type has no size, by which MetaIO divides (SIGFPE, found by the image-mha fuzz harness).
      static const std::set<std::string> types = { "MET_CHAR",      "MET_UCHAR",      "MET_SHORT", "MET_USHORT",
                                                   "MET_INT",       "MET_UINT",       "MET_LONG",  "MET_ULONG",
                                                   "MET_LONG_LONG", "MET_ULONG_LONG", "MET_FLOAT", "MET_DOUBLE" };
      if (values.size() != 1 || types.count(values[0]) == 0)
      {
        throw InputError("cannot read image '" + path + "': its header field ElementType =" + value +
                         " is not a MetaImage element type");
      }
    }
    const auto field = numericFields.find(key);
    if (field == numericFields.end())
    {
      continue;
    }
    if (values.empty())
    {
      // MetaIO would read the numbers from the next lines, and the fields after them as values.
      throw InputError("cannot read image '" + path + "': its header field " + key + " has no value");
    }
    for (std::size_t i = 0; i < values.size(); ++i)
    {
      if (!IsFiniteNumber(values[i]))
      {
        if (key == "ElementSpacing" || key == "ElementSize")
        {
          ThrowBadSpacing(path, static_cast<unsigned int>(i), values[i]);
        }
        throw InputError("cannot read image '" + path + "': its header field " + key + " =" + value + " holds '" +
                         values[i] + "', not a finite number");
      }
    }
    // MetaIO reads NDims numbers for every per-axis field and holds at most 10 axes (NDims = 1e308 made it read
    // numbers for ever), and it keeps DimSize in an int.
    if (key == "NDims")
    {
      if (!IsWholeNumber(values.size() == 1 ? values[0] : std::string(), 1.0, 10.0))
      {
        throw InputError("cannot read image '" + path + "': its header field NDims =" + value +
                         " is not a whole number of dimensions from 1 to 10");
      }
      dimensions = static_cast<std::size_t>(std::strtod(values[0].c_str(), nullptr));
    }
    if (field->second != Count::One && field->second != Count::Four && dimensions == 0)
    {
      refuse(number, "gives " + key + " before NDims");
    }
    const std::size_t expected = field->second == Count::One       ? 1
                                 : field->second == Count::Four    ? 4
                                 : field->second == Count::PerAxis ? dimensions
                                                                   : dimensions * dimensions;
    // MetaIO reads the missing numbers from the next lines, and then the rest of the header from a failed stream.
    if (values.size() != expected)
    {
      throw InputError("cannot read image '" + path + "': its header field " + key + " =" + value + " has " +
                       std::to_string(values.size()) + " numbers, not the " + std::to_string(expected) +
                       (field->second == Count::PerAxis  ? " of NDims"
                        : field->second == Count::Matrix ? " of NDims x NDims"
                                                         : "") +
                       " MetaImage reads");
    }
    for (std::size_t i = 0; key == "DimSize" && i < values.size(); ++i)
    {
      if (!IsWholeNumber(values[i], 1.0, 2147483647.0))
      {
        throw InputError("cannot read image '" + path + "': its header field DimSize =" + value + " holds '" +
                         values[i] + "', not a whole number of voxels from 1 to 2147483647");
      }
    }
    // MetaIO keeps these in an int.
    if ((key == "ElementNumberOfChannels" || key == "ID" || key == "ParentID" || key == "ElementNBits" ||
         key == "HeaderSize") &&
        !IsWholeNumber(values[0], key == "ElementNumberOfChannels" ? 1.0 : -2147483648.0, 2147483647.0))
    {
      throw InputError("cannot read image '" + path + "': its header field " + key + " =" + value +
                       " is not a whole number" + (key == "ElementNumberOfChannels" ? " from 1" : "") +
                       " in the range of an int");
    }
  }
  throw InputError("cannot read image '" + path + "': its header has no ElementDataFile field in its first " +
                   std::to_string(maximumHeaderLines) + " lines");
}

/** The text header of a NRRD (.nrrd, .nhdr): NRRD allows a spacing of "nan" (unknown), which ITK reads as 1. */
void
CheckNrrdHeader(const std::string & path)
{
  std::ifstream in(path, std::ios::binary);
  std::string   line;
  for (int lines = 0; lines < 200 && std::getline(in, line) && !line.empty() && line != "\r"; ++lines)
  {
    const std::string field = "spacings:";
    if (line.compare(0, field.size(), field) != 0)
    {
      continue;
    }
    const auto values = Words(line.substr(field.size()));
    for (std::size_t i = 0; i < values.size(); ++i)
    {
      if (!IsFiniteNumber(values[i]))
      {
        ThrowBadSpacing(path, static_cast<unsigned int>(i), values[i]);
      }
    }
  }
}

/** The binary header of a NIfTI-1 (.nii, .nii.gz, .hdr): the NIfTI library replaces a non-finite pixdim by 1; every
 * pixdim, scaling and orientation field it uses must be finite. A NIfTI-2 header is refused. */
void
CheckNiftiHeader(const std::string & path)
{
  const std::string header = FileStart(path, 348);
  // NIfTI-2 (a 540-byte header with the magic "n+2" or "ni2" at byte 4): ITK's NIfTI reader reads only NIfTI-1 (its
  // NIfTI library has no NIfTI-2 code) and would say only that no reader recognises the file.
  if (header.size() >= 8 &&
      (header.compare(4, 4, std::string("n+2\0", 4)) == 0 || header.compare(4, 4, std::string("ni2\0", 4)) == 0))
  {
    throw InputError("cannot read image '" + path +
                     "': it is a NIfTI-2 file, which ITK's NIfTI reader cannot read (it reads NIfTI-1 only); save it "
                     "as NIfTI-1, MetaImage or NRRD (for example with nibabel's Nifti1Image.from_image)");
  }
  if (header.size() < 348)
  {
    return; // not a NIfTI-1 header; ITK's reader says what is wrong
  }
  const auto read32 = [&header](std::size_t offset, bool swap) {
    std::uint32_t value = 0;
    std::memcpy(&value, header.data() + offset, 4);
    return swap ? ((value >> 24) | ((value >> 8) & 0xff00u) | ((value << 8) & 0xff0000u) | (value << 24)) : value;
  };
  const auto read16 = [&header](std::size_t offset, bool swap) {
    std::uint16_t value = 0;
    std::memcpy(&value, header.data() + offset, 2);
    return static_cast<std::int16_t>(swap ? static_cast<std::uint16_t>((value >> 8) | (value << 8)) : value);
  };
  // The byte order as the NIfTI library decides it: by dim[0] (1 to 7 in the file's order) when it is not 0, by
  // sizeof_hdr (348) otherwise; a file whose sizeof_hdr is not 348 in either order is still read when dim[0] is
  // valid (found by the image-nii fuzz harness: such a file skipped these checks and aborted the process in vnl).
  bool       swap = false;
  const auto dim0 = read16(40, false);
  const auto dim0Swapped = read16(40, true);
  if (dim0 != 0)
  {
    if (dim0 < 1 || dim0 > 7)
    {
      if (dim0Swapped < 1 || dim0Swapped > 7)
      {
        return; // not NIfTI to the NIfTI library
      }
      swap = true;
    }
  }
  else if (read32(0, false) != 348)
  {
    if (read32(0, true) != 348)
    {
      return; // not NIfTI
    }
    swap = true;
  }
  const auto readFloat = [&read32, swap](std::size_t offset) {
    const std::uint32_t bits = read32(offset, swap);
    float               value = 0.0f;
    std::memcpy(&value, &bits, 4);
    return value;
  };
  const auto text = [](float value) {
    std::ostringstream out;
    out << value;
    return out.str();
  };
  // pixdim[1..3] enter the qform matrix also of a 2D image.
  const int dimensions = read16(40, swap);
  for (int d = 1; d <= std::max(3, std::min(dimensions, 7)); ++d)
  {
    const float pixdim = readFloat(76 + 4 * static_cast<std::size_t>(d));
    if (!std::isfinite(pixdim))
    {
      ThrowBadSpacing(path, static_cast<unsigned int>(d - 1), text(pixdim));
    }
  }
  // The orientation: the NIfTI library replaces a non-finite pixdim[0] (qfac), quatern or qoffset by 0 (an
  // orientation the file does not give), and passes a non-finite srow on to ITK, whose direction cosines' SVD then
  // aborts the process in vnl (found by the image-nii fuzz harness). The scaling of the values too: a non-finite
  // scl_slope or scl_inter would make every voxel NaN or be dropped.
  struct Field
  {
    const char * name;
    std::size_t  offset;
    bool         used;
  };
  const bool  qform = read16(252, swap) > 0;
  const bool  sform = read16(254, swap) > 0;
  const Field fields[] = { { "pixdim[0] (qfac)", 76, true }, { "scl_slope", 112, true },  { "scl_inter", 116, true },
                           { "quatern_b", 256, qform },      { "quatern_c", 260, qform }, { "quatern_d", 264, qform },
                           { "qoffset_x", 268, qform },      { "qoffset_y", 272, qform }, { "qoffset_z", 276, qform } };
  for (const auto & field : fields)
  {
    const float value = readFloat(field.offset);
    if (field.used && !std::isfinite(value))
    {
      throw InputError("cannot read image '" + path + "': its NIfTI header field " + field.name + " is " + text(value) +
                       "; the orientation and scaling fields must be finite numbers");
    }
  }
  for (std::size_t i = 0; sform && i < 12; ++i)
  {
    const float value = readFloat(280 + 4 * i);
    if (!std::isfinite(value))
    {
      throw InputError("cannot read image '" + path + "': its NIfTI header field srow_" + "xyz"[i / 4] + "[" +
                       std::to_string(i % 4) + "] is " + text(value) +
                       "; the orientation and scaling fields must be finite numbers");
    }
  }
  // ITK's NIfTI reader takes the direction cosines from an SVD (vnl, in float) of the 3 x 3 part of the orientation
  // matrices: one with subnormal or huge entries made that SVD run for ever (found by the image-nii fuzz harness:
  // a pixdim of 3e-45, an srow entry of 3e38). Each entry, as the NIfTI library computes it, must be 0 or between
  // the smallest normal float and 1e9 mm.
  const auto plausible = [](double v) {
    return v == 0.0 || (std::abs(v) >= std::numeric_limits<float>::min() && std::abs(v) <= 1e9);
  };
  const auto refuseMatrix = [&](const char * which, int row, int column, double v) {
    throw InputError("cannot read image '" + path + "': its NIfTI " + which + " matrix has the entry " +
                     text(float(v)) + " in row " + std::to_string(row + 1) + ", column " + std::to_string(column + 1) +
                     "; each must be 0 or between " + text(std::numeric_limits<float>::min()) + " and 1e9 mm");
  };
  if (qform)
  {
    // nifti_quatern_to_mat44: a unit quaternion from (b, c, d), the spacings (a non-positive one taken as 1), qfac.
    double b = readFloat(256), c = readFloat(260), d = readFloat(264);
    double a = 1.0 - (b * b + c * c + d * d);
    if (a < 1e-7)
    {
      a = 1.0 / std::sqrt(b * b + c * c + d * d);
      b *= a;
      c *= a;
      d *= a;
      a = 0.0;
    }
    else
    {
      a = std::sqrt(a);
    }
    const auto spacing = [&](int k) {
      const double v = readFloat(76 + 4 * static_cast<std::size_t>(k));
      return v > 0.0 ? v : 1.0;
    };
    const double qfac = readFloat(76) < 0.0 ? -1.0 : 1.0;
    const double dx = spacing(1), dy = spacing(2), dz = spacing(3) * qfac;
    const double m[3][3] = {
      { (a * a + b * b - c * c - d * d) * dx, 2 * (b * c - a * d) * dy, 2 * (b * d + a * c) * dz },
      { 2 * (b * c + a * d) * dx, (a * a + c * c - b * b - d * d) * dy, 2 * (c * d - a * b) * dz },
      { 2 * (b * d - a * c) * dx, 2 * (c * d + a * b) * dy, (a * a + d * d - c * c - b * b) * dz }
    };
    for (int i = 0; i < 3; ++i)
    {
      for (int j = 0; j < 3; ++j)
      {
        if (!plausible(static_cast<float>(m[i][j])))
        {
          refuseMatrix("qform", i, j, m[i][j]);
        }
      }
    }
  }
  for (int i = 0; sform && i < 3; ++i)
  {
    for (int j = 0; j < 3; ++j)
    {
      const float v = readFloat(280 + 16 * static_cast<std::size_t>(i) + 4 * static_cast<std::size_t>(j));
      if (!plausible(v))
      {
        refuseMatrix("sform", i, j, v);
      }
    }
  }
}

/** What ITK's readers would accept silently, refuse with a misleading message, or crash on; an empty file. */
void
CheckFileBeforeReading(const std::string & path)
{
  std::error_code ec;
  if (fs::is_regular_file(path, ec) && fs::file_size(path, ec) == 0 && !ec)
  {
    throw InputError("cannot read image '" + path + "': the file is empty (0 bytes)");
  }
  // ITK's factory asks GDCM (GDCMImageIO::CanReadFile) about every file that looks like DICOM, whatever its name,
  // before any reader is chosen.
  if (LooksLikeDicom(path))
  {
    try
    {
      CheckDicomStructure(path);
    }
    catch (const DicomStructureError & e)
    {
      throw InputError("cannot read image '" + path +
                       "': " + (e.PixelDataTruncated() ? "the file is truncated: " : "its DICOM data are corrupt: ") +
                       e.what());
    }
  }
  const std::string lower = LowerCase(path);
  if (EndsWith(lower, ".mha") || EndsWith(lower, ".mhd"))
  {
    CheckMetaImageHeader(path);
  }
  else if (EndsWith(lower, ".nrrd") || EndsWith(lower, ".nhdr"))
  {
    CheckNrrdHeader(path);
  }
  else if (EndsWith(lower, ".nii") || EndsWith(lower, ".nii.gz") || EndsWith(lower, ".hdr"))
  {
    CheckNiftiHeader(path);
  }
  else
  {
    CheckPictureFile(path); // PNG, JPEG, TIFF, BMP
  }
}

/** The checks of CheckFileBeforeReading for the reader ITK picked, when the file's name does not name that reader's
 * format: ITK picks a reader by a file's content, and the readers' crashes do not depend on the name (a PNG named
 * .nii.gz made libpng abort the process; found by the image-nii.gz fuzz harness). */
void
CheckFileForReader(const std::string & path, const itk::ImageIOBase & io)
{
  const std::string lower = LowerCase(path);
  const auto        named = [&lower](std::initializer_list<const char *> extensions) {
    return std::any_of(
      extensions.begin(), extensions.end(), [&lower](const char * extension) { return EndsWith(lower, extension); });
  };
  const std::string reader = io.GetNameOfClass();
  if (reader == "MetaImageIO" && !named({ ".mha", ".mhd" }))
  {
    CheckMetaImageHeader(path);
  }
  else if (reader == "NrrdImageIO" && !named({ ".nrrd", ".nhdr" }))
  {
    CheckNrrdHeader(path);
  }
  else if (reader == "NiftiImageIO" && !named({ ".nii", ".nii.gz", ".hdr" }))
  {
    CheckNiftiHeader(path);
  }
  else if (reader == "PNGImageIO" && !named({ ".png" }))
  {
    CheckPictureFile(path, PictureFormat::PNG);
  }
  else if (reader == "JPEGImageIO" && !named({ ".jpg", ".jpeg" }))
  {
    CheckPictureFile(path, PictureFormat::JPEG);
  }
  else if (reader == "TIFFImageIO" && !named({ ".tif", ".tiff" }))
  {
    CheckPictureFile(path, PictureFormat::TIFF);
  }
  else if (reader == "BMPImageIO" && !named({ ".bmp" }))
  {
    CheckPictureFile(path, PictureFormat::BMP);
  }
}

/** An ITK reader's exception as one line: without ITK's "itk::ERROR: Class(0x...): " inside it, and of Teem's
 * chain of "[nrrd] function: trouble" lines only the last, which says what is wrong, without its function name
 * ("_nrrdEncodingRaw_read" before ITK 6, "encodingRaw_read" since NrrdIO's update in ITK 9f0a5d3888). */
std::string
ReaderErrorText(const itk::ExceptionObject & e)
{
  std::string text =
    std::regex_replace(ExceptionText(e), std::regex(R"(itk::ERROR: [A-Za-z0-9_:]*\(0x[0-9A-Fa-f]+\): )"), "");
  const auto last = text.rfind("[nrrd] ");
  if (last != std::string::npos)
  {
    const std::string reason = text.substr(last + 7);
    const auto        colon = reason.find(": ");
    text = "NRRD: " +
           (std::regex_search(reason, std::regex("^[A-Za-z_][A-Za-z0-9_]*: ")) ? reason.substr(colon + 2) : reason);
  }
  return text;
}

/** MetaIO's way of saying that the data stop before the end the header gives: only a message it printed. */
void
ThrowIfDataIncomplete(const std::string & path, const std::string & printed)
{
  if (printed.find("not read completely") != std::string::npos)
  {
    throw InputError("cannot read image '" + path + "': its data stop before the end its header gives (" + printed +
                     ")");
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

// What ITK's readers print while they read one file: ITK's warnings go to its OutputWindow, MetaIO's and GDCM's to
// std::cerr. A ReaderDiagnostics holds both for its lifetime (one at a time: std::cerr is process-wide), so that they
// are not printed above the tool's own one-line message; Text() gives them on one line, to fold into that message.
class CollectingOutputWindow : public itk::OutputWindow
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(CollectingOutputWindow);
  using Self = CollectingOutputWindow;
  using Superclass = itk::OutputWindow;
  using Pointer = itk::SmartPointer<Self>;
  itkNewMacro(Self);
  itkOverrideGetNameOfClassMacro(CollectingOutputWindow);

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
    return Clean(m_Window->m_Text + ' ' + m_Cerr.str());
  }

private:
  static std::string
  Clean(std::string text)
  {
    // ITK: "WARNING: In file, line N"; GDCM: "Warning: In file, line N, function signature".
    text =
      std::regex_replace(text, std::regex("(WARNING|Warning): In [^\\n]*, line [0-9]+(, function [^\\n]*)?\\s*"), "");
    text = std::regex_replace(text, std::regex("[A-Za-z0-9]+ \\(0x[0-9a-f]+\\): "), "");
    text = std::regex_replace(text, std::regex("\\s+"), " ");
    const auto first = text.find_first_not_of(' ');
    const auto last = text.find_last_not_of(' ');
    return first == std::string::npos ? std::string() : text.substr(first, last - first + 1);
  }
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

/** A field of view of kilometres is a corrupt header, not an image: refused before the cubic resampling builds a grid
 * that long. Only the axes the image will have (see EffectiveDimension) and finite positive spacings are looked at;
 * CheckGeometry() refuses the others. */
void
CheckPlausibleExtent(const ImageInformation & info)
{
  const unsigned int n = std::min<unsigned int>(info.dimension, static_cast<unsigned int>(info.spacing.size()));
  for (unsigned int d = 0; d < n && d < info.size.size(); ++d)
  {
    const double extent = static_cast<double>(info.size[d]) * info.spacing[d];
    if (std::isfinite(info.spacing[d]) && info.spacing[d] > 0.0 && extent > maximumImageExtentMm)
    {
      std::ostringstream text;
      text << "cannot read image '" << info.path << "': its field of view along axis " << d << " is " << extent
           << " mm (" << info.size[d] << " voxels of " << info.spacing[d] << " mm), more than the "
           << maximumImageExtentMm << " mm that any image the tool reads may span (is the spacing in its header "
           << "wrong?)";
      throw InputError(text.str());
    }
  }
}

/** A 4D image (several volumes) or more is refused before any dimension is compared or any pixel read. */
void
CheckAtMost3D(const ImageInformation & info)
{
  if (info.dimension <= 3)
  {
    return;
  }
  std::size_t volumes = 1;
  for (std::size_t d = 3; d < info.size.size(); ++d)
  {
    volumes *= info.size[d];
  }
  throw InputError("cannot read image '" + info.path + "': it is " + std::to_string(info.dimension) + "D (" +
                   SizeText(info.size) + ", " + std::to_string(volumes) +
                   " volumes); only a single 2D or 3D image is supported");
}

/** GDCM's warnings (which ITK turns off) into a string while it exists; the previous stream and flag are restored on
 * every exit. */
class GdcmWarnings
{
public:
  GdcmWarnings()
    : m_PreviousStream(gdcm::Trace::GetWarningStream())
    , m_PreviousFlag(gdcm::Trace::GetWarningFlag())
  {
    gdcm::Trace::SetWarningStream(m_Text);
    gdcm::Trace::WarningOn();
  }
  ~GdcmWarnings()
  {
    gdcm::Trace::SetWarning(m_PreviousFlag);
    gdcm::Trace::SetWarningStream(m_PreviousStream);
  }
  ITK_DISALLOW_COPY_AND_MOVE(GdcmWarnings);

  std::string
  Text() const
  {
    return m_Text.str();
  }
  void
  Clear()
  {
    m_Text.str("");
  }
  /** GDCM reads a slice whose pixel data stop early, fills the rest and says so only by this warning. */
  bool
  SawIncompletePixelData() const
  {
    return m_Text.str().find("Incomplete Pixel Data") != std::string::npos;
  }

private:
  std::ostringstream m_Text;
  std::ostream &     m_PreviousStream;
  const bool         m_PreviousFlag;
};

/** The DICOM files of a series directory, and what GDCM is to scan for the series. GDCM reads every file of the
 * directory it is given (gdcm::Directory, GDCMSeriesFileNames, gdcm::Scanner), whatever it holds, so each file that
 * looks like DICOM must be one whose data elements CheckDicomStructure walks without finding a problem (a slice
 * whose pixel data end early gets the message CheckDicomSlices gives it), and the other files (a README, an
 * index.html, macOS's ._ files) are kept from GDCM: when there are any, GDCM scans a temporary directory of symbolic
 * links to the DICOM files, removed with this object. An empty file is left to GDCM, which skips it. */
class DicomSeriesDirectory
{
public:
  explicit DicomSeriesDirectory(const std::string & path)
    : m_Path(path)
    , m_ScanDirectory(path)
  {
    std::error_code          ec;
    std::vector<std::string> linked;
    for (const auto & entry : fs::directory_iterator(path, ec))
    {
      const std::string file = entry.path().string();
      if (!entry.is_regular_file(ec) || fs::file_size(entry.path(), ec) == 0)
      {
        continue;
      }
      if (!LooksLikeDicom(file))
      {
        m_NotDicom.push_back(file);
        continue;
      }
      try
      {
        CheckDicomStructure(file);
      }
      catch (const DicomStructureError & e)
      {
        throw InputError("cannot read image '" + path + "': its slice '" + file + "' is truncated or corrupt (" +
                         (e.PixelDataTruncated() ? std::string("its pixel data stop before the end its header gives")
                                                 : std::string(e.what())) +
                         ")");
      }
      linked.push_back(file);
    }
    std::sort(m_NotDicom.begin(), m_NotDicom.end());
    if (linked.empty())
    {
      std::string detail;
      if (m_NotDicom.size() == 1)
      {
        detail = " (its one file, '" + m_NotDicom.front() + "', is not a DICOM file)";
      }
      else if (m_NotDicom.size() > 1)
      {
        detail = " (none of its " + std::to_string(m_NotDicom.size()) + " files is a DICOM file)";
      }
      throw InputError("cannot read image '" + path + "': the directory holds no DICOM series" + detail);
    }
    if (m_NotDicom.empty())
    {
      return; // only DICOM files: GDCM scans the directory itself
    }
    std::string temporary = (fs::temp_directory_path(ec) / "tsallis-dicom-XXXXXX").string();
    if (ec || mkdtemp(temporary.data()) == nullptr)
    {
      throw InputError("cannot read image '" + path + "': it holds files that are not DICOM files ('" +
                       m_NotDicom.front() + "'), and no temporary directory could be made to leave them out");
    }
    m_ScanDirectory = temporary;
    m_Temporary = true;
    while (!m_Path.empty() && m_Path.back() == '/' && m_Path.size() > 1)
    {
      m_Path.pop_back();
    }
    for (const auto & file : linked)
    {
      fs::create_symlink(fs::absolute(file, ec), fs::path(m_ScanDirectory) / fs::path(file).filename(), ec);
      if (ec)
      {
        std::error_code ignored;
        fs::remove_all(m_ScanDirectory, ignored); // the destructor of an object not made does not run
        throw InputError("cannot read image '" + path +
                         "': it holds files that are not DICOM files, and the link to '" + file +
                         "' in a temporary directory could not be made (" + ec.message() + ")");
      }
    }
  }

  ~DicomSeriesDirectory()
  {
    if (m_Temporary)
    {
      std::error_code ec;
      fs::remove_all(m_ScanDirectory, ec);
    }
  }

  DicomSeriesDirectory(const DicomSeriesDirectory &) = delete;
  DicomSeriesDirectory &
  operator=(const DicomSeriesDirectory &) = delete;

  /** The directory GDCM is to scan: the series directory itself, or the temporary one. */
  const std::string &
  ScanDirectory() const
  {
    return m_ScanDirectory;
  }

  /** A file name GDCM gave for the scanned directory, as the file of the series directory it is. */
  std::string
  Original(const std::string & scanned) const
  {
    return m_Temporary && scanned.compare(0, m_ScanDirectory.size(), m_ScanDirectory) == 0
             ? m_Path + scanned.substr(m_ScanDirectory.size())
             : scanned;
  }

  /** The name in the scanned directory of a file of the series directory. */
  std::string
  Scanned(const std::string & original) const
  {
    return m_Temporary && original.compare(0, m_Path.size(), m_Path) == 0
             ? m_ScanDirectory + original.substr(m_Path.size())
             : original;
  }

  /** The files left out of the series (not DICOM files), sorted. */
  const std::vector<std::string> &
  NotDicom() const
  {
    return m_NotDicom;
  }

private:
  std::string              m_Path;
  std::string              m_ScanDirectory;
  bool                     m_Temporary{ false };
  std::vector<std::string> m_NotDicom;
};

/** Names the slice of a series that GDCM cannot read, or whose pixel data stop early: each slice is read again with
 * GDCM's warnings on. Only called once reading the series failed or warned, so a good series is read once. */
void
CheckDicomSlices(const std::string & path, const std::vector<std::string> & files)
{
  std::string problem;
  std::string slice;
  {
    GdcmWarnings warnings;
    for (const auto & file : files)
    {
      warnings.Clear();
      gdcm::Reader reader;
      reader.SetFileName(file.c_str());
      if (!reader.Read())
      {
        problem = "GDCM cannot read it";
      }
      else if (warnings.SawIncompletePixelData())
      {
        problem = "its pixel data stop before the end its header gives";
      }
      if (!problem.empty())
      {
        slice = file;
        break;
      }
    }
  }
  if (!problem.empty())
  {
    throw InputError("cannot read image '" + path + "': its slice '" + slice + "' is truncated or corrupt (" + problem +
                     ")");
  }
}

std::string
Millimetres(double value)
{
  std::ostringstream text;
  text << std::setprecision(4) << value << " mm";
  return text.str();
}

/** The slices of a series must all have the size of the first one and lie evenly spaced along the normal of their
 * orientation. ITK's series reader only warns about uneven spacing (a slice missing from the middle), without naming
 * the slices, and places the slices on an even grid anyway; and GDCMSeriesFileNames splits a series whose slices
 * differ in size into several, of which the tool would read the first. Only the slices' headers are read (up to the
 * pixel data). */
void
CheckDicomSeriesGeometry(const std::string & path, const DicomSeriesDirectory & series,
                         const std::vector<std::string> & files)
{
  const gdcm::Tag seriesUid(0x0020, 0x000e), position(0x0020, 0x0032), orientation(0x0020, 0x0037),
    rows(0x0028, 0x0010), columns(0x0028, 0x0011);
  gdcm::Directory directory;
  directory.Load(series.ScanDirectory(), false);
  gdcm::Scanner scanner;
  for (const auto & tag : { seriesUid, position, orientation, rows, columns })
  {
    scanner.AddTag(tag);
  }
  if (!scanner.Scan(directory.GetFilenames()))
  {
    return; // ITK's reader says what is wrong
  }
  // Values are looked up by the scanned names; files holds the series directory's names, as the messages give them.
  const auto value = [&](const std::string & file, const gdcm::Tag & tag) {
    const char * text = scanner.GetValue(series.Scanned(file).c_str(), tag);
    return text == nullptr ? std::string() : std::string(text);
  };
  const auto sizeOf = [&](const std::string & file) { return value(file, columns) + "x" + value(file, rows); };

  // 1. One size: every file of the directory with the series' UID (GDCMSeriesFileNames groups them by size too).
  const std::string uid = value(files.front(), seriesUid);
  const std::string size = sizeOf(files.front());
  std::size_t       sameSize = 0;
  std::string       other;
  for (const auto & scanned : directory.GetFilenames())
  {
    const std::string file = series.Original(scanned);
    if (!scanner.IsKey(scanned.c_str()) || value(file, seriesUid) != uid)
    {
      continue;
    }
    if (sizeOf(file) == size)
    {
      ++sameSize;
    }
    else if (other.empty())
    {
      other = file;
    }
  }
  if (!other.empty())
  {
    throw InputError("cannot read image '" + path + "': its slices differ in size: '" + other + "' is " +
                     sizeOf(other) + " pixels, the other " + std::to_string(sameSize) + " (like '" + files.front() +
                     "') " + size);
  }

  // 2. Even spacing along the slices' normal, within 1% of the median distance between neighbours.
  if (files.size() < 3)
  {
    return;
  }
  const auto numbers = [](std::string text) { // a DICOM multi-valued decimal string: "x\\y\\z"
    std::replace(text.begin(), text.end(), '\\', ' ');
    std::vector<double> parsed;
    std::istringstream  in(text);
    for (double x; in >> x;)
    {
      parsed.push_back(x);
    }
    return parsed;
  };
  const auto cosines = numbers(value(files.front(), orientation));
  if (cosines.size() != 6)
  {
    return; // no orientation: ITK stacks the slices with a spacing of 1
  }
  const double        normal[3] = { cosines[1] * cosines[5] - cosines[2] * cosines[4],
                                    cosines[2] * cosines[3] - cosines[0] * cosines[5],
                                    cosines[0] * cosines[4] - cosines[1] * cosines[3] };
  std::vector<double> heights;
  for (const auto & file : files)
  {
    const auto p = numbers(value(file, position));
    if (p.size() != 3)
    {
      return; // no position: ITK stacks the slices with a spacing of 1
    }
    heights.push_back(p[0] * normal[0] + p[1] * normal[1] + p[2] * normal[2]);
  }
  std::vector<double> distances;
  for (std::size_t i = 1; i < heights.size(); ++i)
  {
    distances.push_back(std::abs(heights[i] - heights[i - 1]));
  }
  std::vector<double> sorted = distances;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double median = sorted[sorted.size() / 2];
  std::size_t  worst = 0;
  for (std::size_t i = 1; i < distances.size(); ++i)
  {
    if (std::abs(distances[i] - median) > std::abs(distances[worst] - median))
    {
      worst = i;
    }
  }
  if (std::abs(distances[worst] - median) > 0.01 * median)
  {
    throw InputError("cannot read image '" + path + "': its " + std::to_string(files.size()) +
                     " slices are not evenly spaced: '" + files[worst] + "' and '" + files[worst + 1] + "' are " +
                     Millimetres(distances[worst]) + " apart, the other neighbouring slices " + Millimetres(median) +
                     (distances[worst] > 1.5 * median ? " (a slice missing between them?)" : ""));
  }
}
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
      const DicomSeriesDirectory series(path);
      for (const auto & scanned : DicomSeriesFiles(path, series.ScanDirectory()))
      {
        info.dicomFiles.push_back(series.Original(scanned));
      }
      info.notDicomFiles = series.NotDicom();
      CheckDicomSeriesGeometry(path, series, info.dicomFiles);
      info.isDicomSeries = true;
      numberOfSlices = info.dicomFiles.size();
      file = info.dicomFiles.front();
      io = itk::GDCMImageIO::New();
    }
    else
    {
      CheckFileBeforeReading(path);
      io = itk::ImageIOFactory::CreateImageIO(path.c_str(), itk::IOFileModeEnum::ReadMode);
      if (!io)
      {
        throw InputError("cannot read image '" + path +
                         "': no ITK image reader recognises this file (not an image, or truncated?)");
      }
      CheckFileForReader(path, *io);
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
    throw InputError("cannot read image '" + path + "': " + ReaderErrorText(e) +
                     (printed.empty() ? "" : " (" + printed + ")"));
  }
  CheckPlausibleExtent(info);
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
  return GetCommonImageDimension(ReadImageInformation(fixedPath), ReadImageInformation(movingPath));
}

unsigned int
GetCommonImageDimension(const ImageInformation & fixedInformation, const ImageInformation & movingInformation)
{
  const std::string & fixedPath = fixedInformation.path;
  const std::string & movingPath = movingInformation.path;
  CheckAtMost3D(fixedInformation);
  CheckAtMost3D(movingInformation);
  const unsigned int fixedDimension = fixedInformation.dimension;
  const unsigned int movingDimension = movingInformation.dimension;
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
  CheckAtMost3D(info);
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
    CheckNiftiDataSize(path, info, CheckGzipComplete(path));
  }
  const ReaderDiagnostics diagnostics;
  try
  {
    typename ImageType::Pointer image;
    if (info.isDicomSeries)
    {
      // Each slice is read once, with GDCM's warnings on; a slice that fails or warns is then named.
      auto reader = itk::ImageSeriesReader<ImageType>::New();
      reader->SetImageIO(itk::GDCMImageIO::New());
      reader->SetFileNames(info.dicomFiles);
      bool incomplete = false;
      try
      {
        const GdcmWarnings warnings;
        reader->Update();
        incomplete = warnings.SawIncompletePixelData();
      }
      catch (const itk::ExceptionObject &)
      {
        CheckDicomSlices(path, info.dicomFiles);
        throw;
      }
      if (incomplete)
      {
        CheckDicomSlices(path, info.dicomFiles);
        throw InputError("cannot read image '" + path + "': the pixel data of one of its slices stop early");
      }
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
    // MetaIO reports data that stop before the end the header gives by printing; before ITK 5.4 (MetaIO 2023-07-16,
    // ITK c42090c681) it then returns the image, since then MetaImageIO throws "File cannot be read ... Reason: No
    // such file or directory" as well: both are named the same way, from what MetaIO printed.
    ThrowIfDataIncomplete(path, diagnostics.Text());
    return image;
  }
  catch (const itk::ExceptionObject & e)
  {
    const std::string printed = diagnostics.Text();
    ThrowIfDataIncomplete(path, printed);
    throw InputError("cannot read image '" + path + "': it is truncated or corrupt (" + ReaderErrorText(e) +
                     (printed.empty() ? "" : "; " + printed) + ")");
  }
}

template itk::Image<float, 2>::Pointer
ReadImage<2>(const std::string &);
template itk::Image<float, 3>::Pointer
ReadImage<3>(const std::string &);

template <unsigned int VDimension>
void
WriteImage(const itk::Image<float, VDimension> * image, const std::string & path, bool compress)
{
  const auto write = [image, compress, &path](const std::string & temporary) {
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
  };
  // A header with detached data names its data file by the header's own name: both are written under their final
  // names (a temporary name would end up in the header).
  const std::string lower = LowerCase(path);
  if (EndsWith(lower, ".mhd") || EndsWith(lower, ".nhdr") || EndsWith(lower, ".hdr"))
  {
    WriteAtomicallyWithDataFiles(path, write);
  }
  else
  {
    WriteAtomically(path, write);
  }
}

template void
WriteImage<2>(const itk::Image<float, 2> *, const std::string &, bool);
template void
WriteImage<3>(const itk::Image<float, 3> *, const std::string &, bool);

// ---------------------------------------------------------------------------------------------------------
// Memory

std::string
FormatBytes(double bytes)
{
  static const char * units[] = { "B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB" };
  std::size_t         unit = 0;
  while (bytes >= 1024.0 && unit + 1 < sizeof(units) / sizeof(units[0]))
  {
    bytes /= 1024.0;
    ++unit;
  }
  std::ostringstream text;
  text << std::setprecision(3) << bytes << ' ' << units[unit];
  return text.str();
}

namespace
{
/** A byte count from a text file of the control-group file system, or 0 (no such file, "max", no limit). */
std::uintmax_t
ControlGroupLimit(const char * path)
{
  std::ifstream in(path);
  std::string   text;
  if (!(in >> text) || text.empty() || !std::isdigit(static_cast<unsigned char>(text[0])))
  {
    return 0;
  }
  return std::strtoumax(text.c_str(), nullptr, 10);
}
} // namespace

MemoryLimit
DefaultMemoryLimit()
{
  const long     pages = ::sysconf(_SC_PHYS_PAGES);
  const long     pageSize = ::sysconf(_SC_PAGE_SIZE);
  std::uintmax_t memory = pages > 0 && pageSize > 0 ? static_cast<std::uintmax_t>(pages) * pageSize : 0;
  std::string    origin = "the machine's";
  for (const char * path : { "/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes" })
  {
    const std::uintmax_t group = ControlGroupLimit(path);
    if (group > 0 && (memory == 0 || group < memory))
    {
      memory = group;
      origin = "the control group's";
    }
  }
  if (memory == 0)
  {
    memory = std::uintmax_t{ 4 } << 30; // neither known: 4 GiB, a limit of 2 GiB
    origin = "an assumed";
  }
  return { memory / 2,
           "the default, half of " + origin + " " + FormatBytes(static_cast<double>(memory)) +
             " of memory; --max-memory sets it" };
}

MemoryLimit
ParseMemoryLimit(const std::string & optionName, const std::string & text)
{
  const auto fail = [&]() -> MemoryLimit {
    throw UsageError("--" + optionName +
                     " must be a memory size of at least 1 MiB such as 512 (MiB), 512M or 2G, not '" + text + "'");
  };
  char *       end = nullptr;
  const double number = std::strtod(text.c_str(), &end);
  if (text.empty() || end == text.c_str() || !std::isfinite(number) || !(number > 0.0))
  {
    return fail();
  }
  std::string unit = LowerCase(std::string(end));
  if (unit.size() > 1 && unit.back() == 'b')
  {
    unit.pop_back(); // "MB", "MiB"
  }
  if (unit.size() == 2 && unit[1] == 'i')
  {
    unit.pop_back(); // "Mi"
  }
  static const std::string units = "kmgt";
  double                   scale = 1024.0 * 1024.0; // no unit: MiB
  if (!unit.empty())
  {
    const auto position = units.find(unit);
    if (unit.size() != 1 || position == std::string::npos)
    {
      return fail();
    }
    scale = std::pow(1024.0, static_cast<double>(position + 1));
  }
  const double bytes = number * scale;
  if (bytes < 1024.0 * 1024.0 || bytes > 0.5 * static_cast<double>(std::numeric_limits<std::uintmax_t>::max()))
  {
    return fail();
  }
  return { static_cast<std::uintmax_t>(bytes), "--" + optionName + " " + text };
}

namespace
{
double
NumberOfVoxels(const std::vector<std::size_t> & size)
{
  double voxels = 1.0;
  for (const auto n : size)
  {
    voxels *= static_cast<double>(n);
  }
  return voxels;
}

/** The images a command holds, added in the order it makes them, against a limit. */
class MemoryTally
{
public:
  MemoryTally(const MemoryLimit & limit, unsigned int parallel)
    : m_Limit(limit)
    , m_Parallel(std::max(1u, parallel))
  {}

  /** An image of bytes from now on, and transientBytes more while it is made. */
  void
  Add(const std::string & what, const std::vector<std::size_t> & size, double bytes, double transientBytes = 0.0)
  {
    const double total = m_Held + m_Parallel * (bytes + transientBytes);
    if (total > static_cast<double>(m_Limit.bytes))
    {
      throw InputError(what + " (" + SizeText(size) + " voxels, " + FormatBytes(bytes) +
                       ") would bring the memory that the images take to " + FormatBytes(total) +
                       (m_Parallel > 1 ? " with " + std::to_string(m_Parallel) + " registrations at once" : "") +
                       ", above the limit of " + FormatBytes(static_cast<double>(m_Limit.bytes)) + " (" +
                       m_Limit.source + ")");
    }
    m_Held += m_Parallel * bytes;
  }

  void
  Remove(double bytes)
  {
    m_Held -= m_Parallel * bytes;
  }

private:
  MemoryLimit m_Limit;
  double      m_Parallel;
  double      m_Held{ 0.0 };
};

template <unsigned int VDimension>
std::vector<std::size_t>
CubicSize(const ImageInformation & info, double voxelSize)
{
  using Filter = itk::ResampleToCubicVoxelsImageFilter<itk::Image<float, VDimension>>;
  typename itk::Image<float, VDimension>::SizeType    size;
  typename itk::Image<float, VDimension>::SpacingType spacing;
  for (unsigned int d = 0; d < VDimension; ++d)
  {
    size[d] = d < info.size.size() ? info.size[d] : 1;
    spacing[d] = d < info.spacing.size() ? info.spacing[d] : 1.0;
  }
  try
  {
    const auto cubic = Filter::ComputeOutputSize(size, spacing, voxelSize);
    return std::vector<std::size_t>(cubic.begin(), cubic.end());
  }
  catch (const itk::ExceptionObject & e)
  {
    throw InputError("the image '" + info.path + "' resampled to " + Millimetres(voxelSize) +
                     " cubic voxels: " + ExceptionText(e));
  }
}
} // namespace

template <unsigned int VDimension>
void
CheckRegistrationMemory(const ImageInformation & fixed, const ImageInformation & moving,
                        const RegistrationOptions & options, bool outputImage, unsigned int parallel,
                        const MemoryLimit & limit)
{
  using ImageType = itk::Image<float, VDimension>;
  using RegistrationType = itk::MultiResolutionHillClimbingRegistration<ImageType, ImageType>;
  constexpr double floatBytes = sizeof(float);
  // The levels and voxel size RegisterImages() runs: a preset's own levels in 2D when they were not given.
  std::vector<double> levels = options.levels;
  const auto          presets = RegistrationType::GetPresetScheduleNames();
  if (options.levelsFromPreset && std::find(presets.begin(), presets.end(), options.preset) != presets.end())
  {
    levels = RegistrationType::GetPresetSchedule(options.preset).samplingResolutions;
  }
  if (levels.empty())
  {
    return; // VerifyRegistrationOptions() refuses it
  }
  const double voxelSize = options.voxelSize > 0.0 ? options.voxelSize : levels.back();
  const bool   matching = options.fixedFWHM > 0.0 && options.movingFWHM > 0.0;

  MemoryTally tally(limit, parallel);
  // 1. The images as read: float pixels, and the file's own while they are read (ITK's reader converts another pixel
  // type from a buffer of the file's pixels; its NIfTI reader copies even float pixels from the NIfTI library's).
  const ImageInformation * images[2] = { &fixed, &moving };
  const char *             names[2] = { "fixed", "moving" };
  for (int i = 0; i < 2; ++i)
  {
    const auto & info = *images[i];
    const double voxels = NumberOfVoxels(info.size);
    tally.Add(std::string("the ") + names[i] + " image '" + info.path + "' as read",
              info.size,
              voxels * floatBytes,
              voxels * info.numberOfComponents * static_cast<double>(info.componentBytes));
  }
  // 2. Pre-processing, the fixed image first: a blurred copy (resolution matching, and one more inside the blur),
  // held until the cubic-voxel copy is made from it, with that filter's two blur slabs of up to 16 MiB.
  std::vector<std::size_t> preprocessed[2];
  double                   preprocessedBytes[2] = { 0.0, 0.0 };
  std::vector<double>      preprocessedSpacing = fixed.spacing;
  for (int i = 0; i < 2; ++i)
  {
    const auto & info = *images[i];
    const double bytes = NumberOfVoxels(info.size) * floatBytes;
    preprocessed[i] = info.size;
    if (matching)
    {
      tally.Add(std::string("the ") + names[i] + " image '" + info.path + "' blurred to the " + names[1 - i] +
                  " image's resolution",
                info.size,
                bytes,
                bytes);
      preprocessedBytes[i] = bytes;
    }
    if (options.resampleToCubicVoxels)
    {
      preprocessed[i] = CubicSize<VDimension>(info, voxelSize);
      const double cubicBytes = NumberOfVoxels(preprocessed[i]) * floatBytes;
      tally.Add(std::string("the ") + names[i] + " image '" + info.path + "' resampled to " + Millimetres(voxelSize) +
                  " cubic voxels",
                preprocessed[i],
                cubicBytes,
                2.0 * std::min(bytes, 16.0 * 1024.0 * 1024.0));
      tally.Remove(preprocessedBytes[i]);
      preprocessedBytes[i] = cubicBytes;
    }
  }
  if (options.resampleToCubicVoxels)
  {
    preprocessedSpacing.assign(VDimension, voxelSize);
  }
  // 3. The pyramid (ITK 5.2's ImageRegistrationMethodv4): per level, the smoothed full-size copies of both images
  // (one more while each is smoothed) and the level's sampling grid, a shrunk copy of the fixed image with the
  // metric's fixed bins (2 bytes a voxel).
  typename ImageType::SpacingType spacing;
  for (unsigned int d = 0; d < VDimension; ++d)
  {
    spacing[d] = d < preprocessedSpacing.size() ? preprocessedSpacing[d] : 1.0;
  }
  const double finestSpacing = *std::min_element(spacing.Begin(), spacing.End());
  for (std::size_t l = 0; l < levels.size(); ++l)
  {
    const std::string level = "level " + std::to_string(l + 1) + " (" + Millimetres(levels[l]) + ") of the pyramid";
    double            levelBytes = 0.0;
    if (RegistrationType::ComputeSmoothingSigma(levels[l], finestSpacing) > 0.0)
    {
      for (int i = 0; i < 2; ++i)
      {
        const double bytes = NumberOfVoxels(preprocessed[i]) * floatBytes;
        tally.Add(std::string("the ") + names[i] + " image smoothed for " + level, preprocessed[i], bytes, bytes);
        levelBytes += bytes;
      }
    }
    const auto               factors = RegistrationType::ComputeShrinkFactors(spacing, levels[l]);
    std::vector<std::size_t> grid(preprocessed[0].size());
    for (std::size_t d = 0; d < grid.size(); ++d)
    {
      grid[d] = std::max<std::size_t>(1, preprocessed[0][d] / (d < factors.size() ? factors[d] : 1u));
    }
    const double gridBytes = NumberOfVoxels(grid) * (floatBytes + 2.0);
    tally.Add("the sampling grid of " + level, grid, gridBytes);
    tally.Remove(levelBytes + gridBytes);
  }
  // 4. After the registration: the moving image resampled onto the fixed grid.
  tally.Remove(preprocessedBytes[0] + preprocessedBytes[1]);
  if (outputImage)
  {
    tally.Add("the output image (the moving image resampled onto the fixed image's grid)",
              fixed.size,
              NumberOfVoxels(fixed.size) * floatBytes);
  }
}

template void
CheckRegistrationMemory<2>(const ImageInformation &, const ImageInformation &, const RegistrationOptions &, bool,
                           unsigned int, const MemoryLimit &);
template void
CheckRegistrationMemory<3>(const ImageInformation &, const ImageInformation &, const RegistrationOptions &, bool,
                           unsigned int, const MemoryLimit &);

} // namespace tsallis
