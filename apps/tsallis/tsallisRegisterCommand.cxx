/*=========================================================================
 *
 *  Copyright NumFOCUS
 *
 *  Licensed under the Apache License, Version 2.0 (the "License");
 *  you may not use this file except in compliance with the License.
 *  You may obtain a copy of the License at
 *
 *         http://www.apache.org/licenses/LICENSE-2.0.txt
 *
 *  Unless required by applicable law or agreed to in writing, software
 *  distributed under the License is distributed on an "AS IS" BASIS,
 *  WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
 *  See the License for the specific language governing permissions and
 *  limitations under the License.
 *
 *=========================================================================*/
// tsallis register: the paper's registration of a moving image (CT, PET) to a fixed image (MR).
#include "tsallisCommands.h"
#include "tsallisCommon.h"
#include "tsallisQualityCheck.h"
#include "tsallisRegistration.h"
#include "tsallisRire.h"

#include "itkMultiThreaderBase.h"

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

namespace
{
const char * const commandName = "tsallis register";

// A resolution (FWHM, mm) given as a number or as a modality name.
double
ParseFWHM(const tsallis::ArgumentParser & parser, const std::string & option)
{
  const std::string text = parser.GetString(option);
  if (text == "mr" || text == "mri")
  {
    return 1.0;
  }
  if (text == "ct")
  {
    return 1.0;
  }
  if (text == "pet")
  {
    return 8.5;
  }
  return parser.GetDouble(option, 0.0, 1e6);
}

tsallis::Json
ToJson(const tsallis::RegistrationResult & r, const std::string & fixedPath, const std::string & movingPath)
{
  auto json = tsallis::Json::Object();
  json.Set("fixed", fixedPath).Set("moving", movingPath).Set("dimension", r.dimension);
  json.Set("metric", r.metric);
  json.Set("q", r.hasEntropicIndex ? tsallis::Json(r.q) : tsallis::Json(1.0));
  json.Set("final_value", r.finalValue);
  json.Set("similarity", -r.finalValue);
  if (r.hasEntropies)
  {
    json.Set(
      "entropies",
      tsallis::Json::Object().Set("fixed", r.fixedEntropy).Set("moving", r.movingEntropy).Set("joint", r.jointEntropy));
  }
  json.Set("transform", r.transformClass);
  json.Set("parameters", r.parameters).Set("fixed_parameters", r.fixedParameters);
  auto matrix = tsallis::Json::Array();
  for (const auto & row : r.homogeneousMatrix)
  {
    matrix.Push(tsallis::Json(row));
  }
  json.Set("matrix_fixed_to_moving", matrix);
  json.Set("preset", r.schedule);
  json.Set("metric_evaluations", static_cast<unsigned long long>(r.metricEvaluations));
  json.Set("metric_values_reused", static_cast<unsigned long long>(r.reusedMetricValues));
  json.Set("seconds", r.seconds);
  auto levels = tsallis::Json::Array();
  for (const auto & l : r.levels)
  {
    levels.Push(tsallis::Json::Object()
                  .Set("level", l.level)
                  .Set("sampling_resolution_mm", l.samplingResolution)
                  .Set("smoothing_sigma_mm", l.smoothingSigma)
                  .Set("initial_step_mm", l.initialStepLength)
                  .Set("minimum_step_mm", l.minimumStepLength)
                  .Set("value", l.value)
                  .Set("metric_evaluations", static_cast<unsigned long long>(l.metricEvaluations))
                  .Set("metric_values_reused", static_cast<unsigned long long>(l.reusedMetricValues))
                  .Set("iterations", static_cast<unsigned long long>(l.iterations))
                  .Set("seconds", l.seconds)
                  .Set("stop_condition", l.stopCondition)
                  .Set("parameters", l.parameters));
  }
  json.Set("levels", levels);
  json.Set("stop_condition", r.levels.empty() ? std::string() : r.levels.back().stopCondition);
  return json;
}

std::vector<double>
ToVector(const itk::OptimizerParameters<double> & p)
{
  return std::vector<double>(p.begin(), p.end());
}

/** Distances between the images of the moving volume's corner voxel centres under the inverses of two
 * fixed->moving transforms (the 8 corners in 3D, as RIRE evaluates; the 4 corners in 2D). */
template <unsigned int VDimension>
std::vector<double>
CornerErrors(const itk::Transform<double, VDimension, VDimension> * truth,
             const itk::Transform<double, VDimension, VDimension> * found, const itk::Image<float, VDimension> * moving)
{
  if constexpr (VDimension == 3)
  {
    const auto errors = tsallis::CornerErrorsBetweenTransforms(truth, found, moving);
    return std::vector<double>(errors.perCorner.begin(), errors.perCorner.end());
  }
  else
  {
    const auto inverseTruth = truth->GetInverseTransform();
    const auto inverseFound = found->GetInverseTransform();
    if (inverseTruth.IsNull() || inverseFound.IsNull())
    {
      throw tsallis::InputError("the truth or the result has no inverse");
    }
    const auto &        size = moving->GetLargestPossibleRegion().GetSize();
    std::vector<double> errors;
    for (unsigned int c = 0; c < (1u << VDimension); ++c)
    {
      typename itk::Image<float, VDimension>::IndexType index;
      for (unsigned int d = 0; d < VDimension; ++d)
      {
        index[d] = moving->GetLargestPossibleRegion().GetIndex()[d] + (((c >> d) & 1u) ? size[d] - 1 : 0);
      }
      typename itk::Image<float, VDimension>::PointType corner;
      moving->TransformIndexToPhysicalPoint(index, corner);
      errors.push_back(inverseTruth->TransformPoint(corner).EuclideanDistanceTo(inverseFound->TransformPoint(corner)));
    }
    return errors;
  }
}

template <unsigned int VDimension>
int
Register(const tsallis::ArgumentParser & parser, tsallis::RegistrationOptions options,
         const tsallis::QualityCheckOptions & quality)
{
  using TransformType = itk::Transform<double, VDimension, VDimension>;
  const std::string                    fixedPath = parser.GetString("fixed");
  const std::string                    movingPath = parser.GetString("moving");
  typename TransformType::ConstPointer initial;
  if (parser.IsSet("initial-transform"))
  {
    const auto read = tsallis::ReadTransform(parser.GetString("initial-transform"));
    initial = dynamic_cast<const TransformType *>(read.GetPointer());
    if (initial.IsNull())
    {
      throw tsallis::InputError("the initial transform '" + parser.GetString("initial-transform") + "' is not a " +
                                std::to_string(VDimension) + "D transform");
    }
  }
  auto fixed = tsallis::ReadImage<VDimension>(fixedPath);
  auto moving = tsallis::ReadImage<VDimension>(movingPath);
  if (!parser.GetFlag("quiet"))
  {
    std::cout << commandName << ": " << VDimension << "D, metric " << options.metric;
    if (options.qGiven)
    {
      std::cout << " q=" << options.q;
    }
    std::cout << ", " << options.transform << " transform, schedule " << tsallis::ScheduleName(options) << "\n";
    options.progress = [](const tsallis::RegistrationLevelSummary & l) {
      char line[256];
      std::snprintf(line,
                    sizeof(line),
                    "  level %u: %.4g mm sampling, step %.4g -> %.4g mm, value %.9g, %zu evaluations, %.2f s\n",
                    l.level,
                    l.samplingResolution,
                    l.initialStepLength,
                    l.minimumStepLength,
                    l.value,
                    l.metricEvaluations,
                    l.seconds);
      std::cout << line << std::flush;
    };
  }
  tsallis::RegistrationResult result;
  try
  {
    result = tsallis::RegisterImages<VDimension>(fixed, moving, options, initial);
  }
  catch (const itk::ExceptionObject & e)
  {
    // A metric that finds too few points in the overlap is bad input, not a crash.
    throw tsallis::InputError("registration failed: " + tsallis::ExceptionText(e));
  }

  tsallis::WriteTransform(result.transform, parser.GetString("output-transform"));
  // The QA verdict without ground truth (after the transform is written: a long check loses nothing).
  tsallis::QualityCheckResult qa;
  if (quality.enabled)
  {
    if (!parser.GetFlag("quiet"))
    {
      std::cout << "  QA: " << quality.restarts + 1 << " short restarts (" << quality.translationMm << " mm, "
                << quality.rotationDegrees << " degrees)" << std::endl;
    }
    try
    {
      qa = tsallis::CheckRegistration<VDimension>(fixed, options, result, quality);
    }
    catch (const itk::ExceptionObject & e)
    {
      throw tsallis::InputError("the QA check failed: " + tsallis::ExceptionText(e));
    }
  }
  if (parser.IsSet("output-image"))
  {
    auto resampled = tsallis::ResampleMovingImage<VDimension>(fixed, moving, result.transform);
    tsallis::WriteImage<VDimension>(resampled, parser.GetString("output-image"));
  }
  // With a known ground truth, compare the result at the corners of the moving volume (RIRE's error measure).
  tsallis::Json truthJson;
  bool          hasTruth = false;
  if (parser.IsSet("truth"))
  {
    const auto   truthBase = tsallis::ReadTransform(parser.GetString("truth"));
    const auto * truth = dynamic_cast<const TransformType *>(truthBase.GetPointer());
    const auto * found = dynamic_cast<const TransformType *>(result.transform.GetPointer());
    if (truth == nullptr || found == nullptr)
    {
      throw tsallis::InputError("the truth transform '" + parser.GetString("truth") + "' is not a " +
                                std::to_string(VDimension) + "D transform");
    }
    const std::vector<double> errors = CornerErrors<VDimension>(truth, found, moving);
    double                    mean = 0.0;
    double                    maximum = 0.0;
    for (double e : errors)
    {
      mean += e / errors.size();
      maximum = std::max(maximum, e);
    }
    hasTruth = true;
    truthJson = tsallis::Json::Object()
                  .Set("truth_file", parser.GetString("truth"))
                  .Set("truth_parameters", ToVector(truth->GetParameters()))
                  .Set("corner_errors_mm", errors)
                  .Set("mean_corner_error_mm", mean)
                  .Set("max_corner_error_mm", maximum);
    std::ostringstream os;
    os << "  recovered " << found->GetNameOfClass() << " parameters:";
    for (double p : result.parameters)
    {
      os << ' ' << p;
    }
    os << "\n  true      " << truth->GetNameOfClass() << " parameters:";
    for (unsigned int i = 0; i < truth->GetNumberOfParameters(); ++i)
    {
      os << ' ' << truth->GetParameters()[i];
    }
    os << "\n  error at the " << errors.size() << " corners of the moving image: mean " << mean << " mm, max "
       << maximum << " mm\n";
    std::cout << os.str();
  }
  if (parser.IsSet("output-json"))
  {
    auto json = ToJson(result, fixedPath, movingPath);
    if (hasTruth)
    {
      json.Set("truth", truthJson);
    }
    if (quality.enabled)
    {
      json.Set("qa", tsallis::QualityCheckJson(qa, quality, result.seconds));
    }
    tsallis::WriteTextFile(parser.GetString("output-json"), json.Dump() + "\n");
  }
  if (!parser.GetFlag("quiet"))
  {
    std::ostringstream os;
    os << "  final value " << result.finalValue << ", parameters";
    for (double p : result.parameters)
    {
      os << ' ' << p;
    }
    os << ", " << result.metricEvaluations << " evaluations, " << result.seconds << " s\n";
    if (quality.enabled)
    {
      os << "  QA verdict: " << qa.verdict << (qa.reason.empty() ? "" : " (" + qa.reason + ")") << "; restart spread "
         << qa.spreadMm << " mm, similarity gap " << qa.similarityGap << ", check " << qa.seconds << " s ("
         << (result.seconds > 0.0 ? qa.seconds / result.seconds : 0.0) << "x the registration)\n";
    }
    std::cout << os.str();
  }
  else if (quality.enabled)
  {
    // A pipeline that asks for the verdict sees it even with --quiet.
    std::cout << "QA verdict: " << qa.verdict << "\n";
  }
  if (quality.enabled && qa.Suspect() && parser.GetFlag("fail-on-suspect"))
  {
    std::cerr << commandName << ": the QA verdict is suspect: " << qa.reason << "\n";
    return 3;
  }
  return 0;
}
} // namespace

int
tsallis::RunRegisterCommand(int argc, char * argv[])
{
  return tsallis::RunCommand(commandName, [&]() -> int {
    ArgumentParser parser(commandName,
                          "Register a moving image (CT, PET) to a fixed image (MR) with the pipeline of Amaral-Silva "
                          "et al.: cubic resampling, optional resolution matching, a Gaussian pyramid and "
                          "multi-resolution hill climbing. Writes the fixed->moving transform.");
    parser.AddOption("fixed", "FILE", "fixed (reference) image: any ITK format or a DICOM directory", "", true);
    parser.AddOption("moving", "FILE", "moving image", "", true);
    parser.AddOption("metric", "NAME", "mi | nmi | ecc | mit | nmit | ncc | mattes (also 'mit:0.9')", "nmi");
    parser.AddOption("q", "Q", "entropic index of mit and nmit (> 0; q = 1 is Shannon)", "1");
    parser.AddOption("output-transform", "FILE", "output ITK transform file (fixed -> moving)", "", true);
    parser.AddOption("output-image", "FILE", "also write the moving image resampled onto the fixed grid");
    parser.AddOption("output-json", "FILE", "also write a JSON summary");
    parser.AddOption("transform", "NAME", "euler | versor | similarity | affine", "euler");
    parser.AddOption("bins", "N", "histogram bins per image (>= 2)", "64");
    AddScheduleOptions(parser, "levels", "accurate");
    parser.AddOption("fixed-fwhm",
                     "MM",
                     "fixed image resolution (FWHM mm, or mr|ct|pet); with --moving-fwhm "
                     "the sharper image is blurred to the other's resolution");
    parser.AddOption("moving-fwhm", "MM", "moving image resolution (FWHM mm, or mr|ct|pet: 1, 1, 8.5 mm)");
    parser.AddOption("optimizer",
                     "NAME",
                     "hill-climbing (the paper's) | regular-step (ITK's RegularStepGradientDescentOptimizerv4 with "
                     "the same per-level steps, at most 200 iterations per level; needs a differentiable measure: "
                     "mattes, ncc, or a histogram measure, which then uses Parzen windows)",
                     "hill-climbing");
    parser.AddOption("initial-transform", "FILE", "starting estimate (fixed -> moving); default: centres aligned");
    parser.AddOption("truth",
                     "FILE",
                     "known fixed -> moving transform: print it next to the result and the error at the moving "
                     "image's corners (also in the JSON)");
    parser.AddOption("threads", "N", "number of threads (default: all)");
    parser.AddOption("max-memory",
                     "SIZE",
                     "most memory the images may take (MiB, or with a unit: 512M, 2G); refused before anything is "
                     "read when the images as read, their pre-processed copies, a pyramid level's or the output "
                     "image would need more (default: half of the physical memory)");
    AddQualityCheckOptions(parser, true);
    parser.AddFlag("quiet", "no progress output");
    if (!parser.Parse(argc, argv))
    {
      return 0;
    }
    RegistrationOptions options;
    options.metric = parser.GetString("metric");
    options.qGiven = parser.IsSet("q");
    options.q = parser.GetDouble("q", 0.0, 1e6, true);
    options.bins = static_cast<unsigned int>(parser.GetInt("bins", 2, 4096));
    options.transform = parser.GetString("transform");
    ReadScheduleOptions(parser, "levels", options);
    options.optimizer = parser.GetString("optimizer");
    if (parser.IsSet("fixed-fwhm") != parser.IsSet("moving-fwhm"))
    {
      parser.Fail("--fixed-fwhm and --moving-fwhm go together");
    }
    if (parser.IsSet("fixed-fwhm"))
    {
      options.fixedFWHM = ParseFWHM(parser, "fixed-fwhm");
      options.movingFWHM = ParseFWHM(parser, "moving-fwhm");
    }
    try
    {
      VerifyRegistrationOptions(options);
    }
    catch (const std::invalid_argument & e)
    {
      parser.Fail(e.what());
    }
    const QualityCheckOptions quality = ReadQualityCheckOptions(parser, true);
    if (parser.IsSet("threads"))
    {
      itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(parser.GetInt("threads", 1, 1024));
    }
    const std::vector<std::string> inputs{ parser.GetString("fixed"),
                                           parser.GetString("moving"),
                                           parser.IsSet("initial-transform") ? parser.GetString("initial-transform")
                                                                             : std::string(),
                                           parser.IsSet("truth") ? parser.GetString("truth") : std::string() };
    // Every output is checked before any work: its directory writable, not an input, not another output.
    std::vector<std::pair<std::string, std::filesystem::path>> outputs;
    for (const char * output : { "output-transform", "output-image", "output-json" })
    {
      if (parser.IsSet(output))
      {
        CheckOutputFile(commandName, output, parser.GetString(output), inputs);
        std::error_code ec;
        const auto path = std::filesystem::weakly_canonical(std::filesystem::absolute(parser.GetString(output)), ec);
        for (const auto & [other, otherPath] : outputs)
        {
          if (path == otherPath)
          {
            parser.Fail("--" + std::string(output) + " '" + parser.GetString(output) + "' and --" + other +
                        " name the same file");
          }
        }
        outputs.emplace_back(output, path);
      }
    }
    const MemoryLimit      limit = parser.IsSet("max-memory")
                                     ? ParseMemoryLimit("max-memory", parser.GetString("max-memory"))
                                     : DefaultMemoryLimit();
    const ImageInformation fixedInformation = ReadImageInformation(parser.GetString("fixed"));
    const ImageInformation movingInformation = ReadImageInformation(parser.GetString("moving"));
    for (const ImageInformation * information : { &fixedInformation, &movingInformation })
    {
      const auto & left = information->notDicomFiles;
      if (!left.empty() && !parser.GetFlag("quiet"))
      {
        std::cerr << commandName << ": the DICOM series directory '" << information->path << "' also holds "
                  << left.size() << (left.size() == 1 ? " file" : " files") << " that "
                  << (left.size() == 1 ? "is" : "are") << " not DICOM, left out of the series: '" << left.front() << "'"
                  << (left.size() > 1 ? ", ..." : "") << "\n";
      }
      if (information->numberOfComponents > 1 && !parser.GetFlag("quiet"))
      {
        std::cerr << commandName << ": the image '" << information->path << "' has " << information->numberOfComponents
                  << " components per voxel (a colour image?); it is registered as the one grey value per voxel "
                     "that ITK's reader makes of them (for RGB, the luminance)\n";
      }
    }
    const unsigned int dimension = GetCommonImageDimension(fixedInformation, movingInformation);
    const bool         outputImage = parser.IsSet("output-image");
    if (dimension == 2)
    {
      CheckRegistrationMemory<2>(fixedInformation, movingInformation, options, outputImage, 1, limit);
      return Register<2>(parser, options, quality);
    }
    CheckRegistrationMemory<3>(fixedInformation, movingInformation, options, outputImage, 1, limit);
    return Register<3>(parser, options, quality);
  });
}
