/*=========================================================================
 *  Entry functions of the fuzz harnesses: see tsallisFuzzEntries.h.
 *=========================================================================*/
#include "tsallisFuzzEntries.h"

#include "tsallisArguments.h"
#include "tsallisCaptureRange.h"
#include "tsallisClinical.h"
#include "tsallisErrors.h"
#include "tsallisFigureLayouts.h"
#include "tsallisFiles.h"
#include "tsallisImageIO.h"
#include "tsallisRegistration.h"
#include "tsallisRire.h"
#include "tsallisStudyRunner.h"

#include "itkImage.h"
#include "itkTransform.h"

#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <stdexcept>

#include <unistd.h>

namespace tsallis
{
namespace fuzz
{
namespace
{
namespace fs = std::filesystem;

/** A directory of this process for the temporary inputs (removed at exit). */
const fs::path &
WorkDirectory()
{
  struct Directory
  {
    fs::path path;
    Directory()
    {
      path = fs::temp_directory_path() / ("tsallis-fuzz-" + std::to_string(::getpid()));
      fs::create_directories(path);
    }
    ~Directory()
    {
      std::error_code ec;
      fs::remove_all(path, ec);
    }
  };
  static const Directory directory;
  return directory.path;
}

/** A subdirectory of WorkDirectory(), created when missing; emptied first when fresh. The image and transform
 * harnesses write one file name in theirs, overwritten by each input. */
fs::path
Subdirectory(const std::string & name, bool fresh)
{
  const fs::path  dir = WorkDirectory() / name;
  std::error_code ec;
  if (fresh)
  {
    fs::remove_all(dir, ec);
  }
  fs::create_directories(dir);
  return dir;
}

void
WriteBytes(const fs::path & path, const std::uint8_t * data, std::size_t size)
{
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char *>(data), static_cast<std::streamsize>(size));
  if (!out)
  {
    throw std::runtime_error("fuzz harness: cannot write " + path.string());
  }
}

/** The tool's error policy (RunCommand in tsallisErrors.h), without printing. */
FuzzResult
WithErrorPolicy(const std::function<void()> & body)
{
  FuzzResult result;
  try
  {
    body();
  }
  catch (const UsageError & e)
  {
    result = { 2, e.what() };
  }
  catch (const InputError & e)
  {
    result = { 2, e.what() };
  }
  catch (const itk::ExceptionObject & e)
  {
    result = { 1, ExceptionText(e) };
  }
  catch (const std::exception & e)
  {
    result = { 1, e.what() };
  }
  return result;
}

template <unsigned int VDimension>
void
ReadAsRegisterDoes(const std::string & path, const ImageInformation & info)
{
  // register's checks before any pixel is read (RegisterCommand in tsallisRegisterCommand.cxx), then its reading.
  RegistrationOptions options;
  MemoryLimit         limit;
  limit.bytes = 256u << 20;
  limit.source = "the fuzz harness's 256 MiB";
  CheckRegistrationMemory<VDimension>(info, info, options, false, 1, limit);
  ReadImage<VDimension>(path);
}

void
ReadImageAsRegisterDoes(const std::string & path)
{
  const ImageInformation info = ReadImageInformation(path);
  if (GetCommonImageDimension(info, info) == 2)
  {
    ReadAsRegisterDoes<2>(path, info);
  }
  else
  {
    ReadAsRegisterDoes<3>(path, info);
  }
}

template <unsigned int VDimension>
void
UseTransform(const itk::Transform<double, VDimension, VDimension> * transform)
{
  // As register uses --initial-transform (a starting estimate) and --truth (its inverse at the corners).
  typename itk::Transform<double, VDimension, VDimension>::InputPointType point;
  point.Fill(1.0);
  transform->TransformPoint(point);
  if constexpr (VDimension == 3)
  {
    auto image = itk::Image<float, 3>::New();
    auto size = itk::Size<3>::Filled(4);
    image->SetRegions(size);
    CornerErrorsBetweenTransforms(transform, transform, image);
  }
  else
  {
    const auto inverse = transform->GetInverseTransform();
    if (inverse.IsNull())
    {
      throw InputError("the transform has no inverse");
    }
    inverse->TransformPoint(point);
  }
}

std::string
Text(const std::uint8_t * data, std::size_t size)
{
  return std::string(reinterpret_cast<const char *>(data), size);
}
} // namespace

std::vector<std::string>
HarnessNames()
{
  return { "image-mha", "image-nii", "image-nii.gz", "image-nrrd", "image-png", "image-jpg",
           "image-tif", "image-bmp", "image-dcm",    "transform",  "study",     "arguments" };
}

FuzzResult
RunHarness(const std::string & name, const std::uint8_t * data, std::size_t size)
{
  if (name.rfind("image-", 0) == 0)
  {
    return FuzzImage(name.substr(6), data, size);
  }
  if (name == "transform")
  {
    return FuzzTransform(data, size);
  }
  if (name == "study")
  {
    return FuzzStudyRecords(data, size);
  }
  if (name == "arguments")
  {
    return FuzzArguments(data, size);
  }
  throw std::invalid_argument("unknown fuzz harness '" + name + "'");
}

FuzzResult
FuzzImage(const std::string & extension, const std::uint8_t * data, std::size_t size)
{
  if (extension == "dcm")
  {
    const fs::path dir = Subdirectory("series", false);
    const fs::path file = dir / "slice.dcm";
    WriteBytes(file, data, size);
    const FuzzResult asFile = WithErrorPolicy([&] { ReadImageAsRegisterDoes(file.string()); });
    if (asFile.exitCode == 1)
    {
      return asFile;
    }
    return WithErrorPolicy([&] { ReadImageAsRegisterDoes(dir.string()); });
  }
  const fs::path file = Subdirectory("image", false) / ("input." + extension);
  WriteBytes(file, data, size);
  return WithErrorPolicy([&] { ReadImageAsRegisterDoes(file.string()); });
}

FuzzResult
FuzzTransform(const std::uint8_t * data, std::size_t size)
{
  const fs::path file = Subdirectory("transform", false) / "input.tfm";
  WriteBytes(file, data, size);
  const FuzzResult itkFile = WithErrorPolicy([&] {
    const auto read = ReadTransform(file.string());
    if (const auto * t3 = dynamic_cast<const itk::Transform<double, 3, 3> *>(read.GetPointer()))
    {
      UseTransform<3>(t3);
    }
    else if (const auto * t2 = dynamic_cast<const itk::Transform<double, 2, 2> *>(read.GetPointer()))
    {
      UseTransform<2>(t2);
    }
    else
    {
      throw InputError("the transform is neither 2D nor 3D");
    }
  });
  if (itkFile.exitCode == 1)
  {
    return itkFile;
  }
  return WithErrorPolicy([&] {
    const RireTransformation rire = ParseRireTransformation(Text(data, size), "RIRE file");
    CompareRireTransformations(rire, rire);
  });
}

FuzzResult
FuzzStudyRecords(const std::uint8_t * data, std::size_t size)
{
  if (size == 0)
  {
    return {};
  }
  const unsigned int reader = data[0] % 7;
  const std::string  text = Text(data + 1, size - 1);
  const fs::path     dir = Subdirectory("study", true);
  return WithErrorPolicy([&] {
    switch (reader)
    {
      case 0:
        ParseClinicalManifest(text, "manifest", dir.string());
        break;
      case 1:
        ParseClinicalCsv(text, "clinical.csv");
        break;
      case 2:
        WriteBytes(dir / "capture.csv", data + 1, size - 1);
        ReadCaptureRangeRows(dir.string());
        break;
      case 3: {
        // As RunClinicalStudy resumes clinical.csv.
        WriteBytes(dir / "clinical.csv", data + 1, size - 1);
        StudyRunnerSettings settings;
        settings.csvPath = (dir / "clinical.csv").string();
        settings.csvHeader = ClinicalCsvHeader();
        StudyRunner runner(settings);
        runner.LoadCsv([&](const std::string & complete) {
          std::vector<std::string> lines;
          for (const auto & r : ParseClinicalCsv(complete, settings.csvPath))
          {
            lines.push_back(FormatClinicalCsvRow(r));
          }
          return lines;
        });
        break;
      }
      case 4:
        WriteBytes(dir / "options.json", data + 1, size - 1);
        CheckStudyRecord("tsallis fuzz",
                         dir.string(),
                         (dir / "options.json").string(),
                         "{\n  \"experiment\": \"capture-range\",\n  \"starts\": 50\n}\n");
        break;
      default: {
        const std::size_t nul = text.find('\0');
        const std::string csv = text.substr(0, nul);
        const std::string json = nul == std::string::npos ? std::string() : text.substr(nul + 1);
        WriteTextFile((dir / "capture.csv").string(), csv);
        WriteTextFile((dir / "capture_options.json").string(), json);
        MakeCaptureRangeFigures(dir.string(), "ct", 5.0);
        break;
      }
      case 6: {
        // As the clinical study draws a pair's tracking chart.
        WriteBytes(dir / "tracking.csv", data + 1, size - 1);
        MeasureTrack track;
        track.measure = "nmi";
        for (const auto & p : ReadTrackingCsv((dir / "tracking.csv").string(), 3))
        {
          track.levels.push_back(p.level);
          track.iterations.push_back(p.iteration);
          track.values.push_back(p.value);
        }
        MakeTrackingChart("tracking", { track }, { 6.0, 3.0, 1.5 });
        break;
      }
    }
  });
}

FuzzResult
FuzzArguments(const std::uint8_t * data, std::size_t size)
{
  std::vector<std::string> arguments;
  std::string              current;
  for (std::size_t i = 0; i < size; ++i)
  {
    if (data[i] == 0)
    {
      arguments.push_back(current);
      current.clear();
    }
    else
    {
      current.push_back(static_cast<char>(data[i]));
    }
  }
  if (!current.empty())
  {
    arguments.push_back(current);
  }
  const FuzzResult captureRange = WithErrorPolicy([&] {
    CaptureRangeOptions options;
    std::ostringstream  help;
    ParseCaptureRangeArguments(arguments, options, &help);
  });
  if (captureRange.exitCode == 1)
  {
    return captureRange;
  }
  return WithErrorPolicy([&] {
    ArgumentParser parser("tsallis fuzz", "Options declared like register's.");
    parser.AddOption("fixed", "IMAGE", "fixed image", "", true);
    parser.AddOption("moving", "IMAGE", "moving image");
    parser.AddOption("metric", "NAME", "measures", "nmi");
    parser.AddOption("q", "Q", "entropic index", "1");
    parser.AddOption("bins", "N", "bins", "64");
    parser.AddOption("transform", "NAME", "transform", "euler");
    AddScheduleOptions(parser, "levels", "accurate");
    parser.AddOption("fov", "LIST", "fields of view", "auto");
    parser.AddOption("max-memory", "SIZE", "memory limit");
    parser.AddOption("offset", "X,Y,Z", "a list of three numbers");
    parser.AddFlag("quiet", "no progress output");
    std::ostringstream help;
    if (!parser.Parse(arguments, &help))
    {
      return;
    }
    parser.GetDouble("q", 0.0, 1e6, true);
    parser.GetInt("bins", 2, 4096);
    parser.GetChoice("transform", { "euler", "versor", "similarity", "affine" });
    parser.GetFlag("quiet");
    RegistrationOptions options;
    ReadScheduleOptions(parser, "levels", options);
    if (parser.IsSet("max-memory"))
    {
      ParseMemoryLimit("max-memory", parser.GetString("max-memory"));
    }
    if (parser.IsSet("offset"))
    {
      parser.GetDoubleList("offset", 3);
    }
    // Both document std::invalid_argument for a bad list; the commands turn it into a UsageError.
    try
    {
      ParseMeasureList(parser.GetString("metric"));
      ParseCaptureFieldsOfView(parser.GetString("fov"));
    }
    catch (const std::invalid_argument & e)
    {
      throw UsageError(e.what());
    }
  });
}

} // namespace fuzz
} // namespace tsallis
