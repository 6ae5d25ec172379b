/*=========================================================================
 *  Entry functions of the libFuzzer harnesses (tsallisFuzzer.cxx) and of
 *  their regression test (test/tsallisFuzzRegressionsGTest.cxx): each feeds
 *  bytes through the code path the tool runs on a file or a command line,
 *  with the tool's error policy (tsallisErrors.h).
 *=========================================================================*/
#ifndef tsallisFuzzEntries_h
#define tsallisFuzzEntries_h

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace tsallis
{
namespace fuzz
{

/** What the tool would do with the input: exit code 0 (accepted), 2 (refused with one line: UsageError or
 * InputError) or 1 (any other exception: a runtime failure, which bad input must not cause). */
struct FuzzResult
{
  int         exitCode{ 0 };
  std::string message;
};

/** The harnesses, by name: image-mha, image-nii, image-nii.gz, image-nrrd, image-png, image-jpg, image-tif,
 * image-bmp, image-dcm, transform, study, arguments. */
std::vector<std::string>
HarnessNames();

/** Run the harness called name on the bytes (see the functions below). Throws std::invalid_argument for an unknown
 * name. */
FuzzResult
RunHarness(const std::string & name, const std::uint8_t * data, std::size_t size);

/** The bytes written to a temporary file with this extension (mha, nii, nii.gz, nrrd, png, jpg, tif, bmp, dcm), then
 * read as `tsallis register` reads its fixed or moving image: ReadImageInformation(), the dimension check of
 * GetCommonImageDimension(), CheckRegistrationMemory() with the default options against a 256 MiB limit, then
 * ReadImage<D>(). A .dcm file is read as a file and as the DICOM series of its directory. */
FuzzResult
FuzzImage(const std::string & extension, const std::uint8_t * data, std::size_t size);

/** The bytes as a .tfm file read by ReadTransform() as register reads --initial-transform and --truth (a 2D or 3D
 * transform, its inverse and the corner errors against itself on a small image), and as a RIRE corner file
 * (ParseRireTransformation(), compared with itself). */
FuzzResult
FuzzTransform(const std::uint8_t * data, std::size_t size);

/** The first byte picks a study reader, the rest is its text: 0 a clinical manifest (ParseClinicalManifest), 1
 * clinical.csv (ParseClinicalCsv), 2 a capture-range CSV in a directory (ReadCaptureRangeRows), 3 the StudyRunner's
 * resumed CSV (LoadCsv, as clinical resumes it), 4 a study's settings record (CheckStudyRecord), 5 the capture-range
 * figures' CSV and capture_options.json, separated by a NUL byte (MakeCaptureRangeFigures), 6 a clinical tracking
 * file of a three-level study read back for its chart (ReadTrackingCsv, MakeTrackingChart). */
FuzzResult
FuzzStudyRecords(const std::uint8_t * data, std::size_t size);

/** The bytes split at NUL bytes into arguments: parsed by `tsallis capture-range`'s parser
 * (ParseCaptureRangeArguments) and by an ArgumentParser declared like register's, whose values are then read with
 * every getter the commands use (GetDouble, GetInt, GetDoubleList, GetChoice, ParseMemoryLimit, ParseMeasureList,
 * ParseCaptureFieldsOfView). */
FuzzResult
FuzzArguments(const std::uint8_t * data, std::size_t size);

} // namespace fuzz
} // namespace tsallis

#endif
