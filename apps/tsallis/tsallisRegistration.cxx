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
#include "tsallisRegistration.h"

#include "tsallisCommon.h"

#include "itkCorrelationImageToImageMetricv4.h"
#include "itkLinearInterpolateImageFunction.h"
#include "itkMultiResolutionHillClimbingRegistration.h"
#include "itkRegularStepGradientDescentOptimizerv4.h"
#include "itkResampleImageFilter.h"
#include "itkTsallisMetricFactory.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace tsallis
{
namespace
{
template <unsigned int VDimension>
using InternalImage = itk::Image<float, VDimension>;

// The measure of the options: --metric ("mit:0.9") with --q when given, parsed and checked in one place.
template <unsigned int VDimension>
typename itk::TsallisMetricFactory<InternalImage<VDimension>>::Specification
MeasureSpecification(const RegistrationOptions & options)
{
  using Factory = itk::TsallisMetricFactory<InternalImage<VDimension>>;
  return options.qGiven ? Factory::Parse(options.metric, options.q) : Factory::Parse(options.metric);
}
} // namespace

namespace
{
using ScheduleRegistration = itk::MultiResolutionHillClimbingRegistration<InternalImage<3>, InternalImage<3>>;

/** The schedule of options for a registration of RegistrationType's dimension: levels taken from the preset (the
 * 3D preset's) become the preset's levels for this dimension; levels given explicitly are kept. */
template <typename RegistrationType>
typename RegistrationType::Schedule
ScheduleFor(const RegistrationOptions & options)
{
  typename RegistrationType::Schedule schedule{ options.preset,
                                                options.levels,
                                                options.finalStepDivisor,
                                                options.voxelSize,
                                                options.matchedBorderExclusion,
                                                options.finalRefinementDivisor,
                                                options.quadratureResolution,
                                                options.blurToMatch,
                                                options.finestLevelParzenWindow };
  const auto &                        names = RegistrationType::GetPresetScheduleNames();
  if (options.levelsFromPreset && std::find(names.begin(), names.end(), options.preset) != names.end())
  {
    schedule.samplingResolutions = RegistrationType::GetPresetSchedule(options.preset).samplingResolutions;
  }
  return schedule;
}
} // namespace

void
AddScheduleOptions(ArgumentParser & parser, const std::string & levelsOption, const std::string & defaultPreset)
{
  std::string presets;
  for (const auto & name : ScheduleRegistration::GetPresetScheduleNames())
  {
    const auto  schedule = ScheduleRegistration::GetPresetSchedule(name);
    std::string levels = Json::FormatNumbers(schedule.samplingResolutions);
    const auto  schedule2D = itk::MultiResolutionHillClimbingRegistration<InternalImage<2>>::GetPresetSchedule(name);
    if (schedule2D.samplingResolutions != schedule.samplingResolutions)
    {
      levels += " (2D: " + Json::FormatNumbers(schedule2D.samplingResolutions) + ")";
    }
    presets += (presets.empty() ? "" : "; ") + name + ": levels " + levels + " mm, final step finest/" +
               Json::FormatNumber(schedule.finalStepDivisor) + " mm";
    if (schedule.finalRefinementDivisor > 0.0)
    {
      presets += ", parabolic refinement over finest/" + Json::FormatNumber(schedule.finalRefinementDivisor) + " mm";
    }
    if (schedule.quadratureResolution)
    {
      presets += ", voxel size and FWHM in quadrature";
    }
    if (schedule.matchedBorderExclusion > 0.0)
    {
      presets += ", " + Json::FormatNumber(schedule.matchedBorderExclusion) + "-sigma border of the " +
                 (schedule.blurToMatch ? "blurred image" : "sharper image") + " left out";
    }
    if (!schedule.blurToMatch)
    {
      presets += ", no matching blur";
    }
    if (schedule.finestLevelParzenWindow)
    {
      presets += ", Parzen-window histogram at the finest level";
    }
  }
  parser.AddOption(
    "preset", "NAME", "registration schedule (" + presets + "); the options below replace its values", defaultPreset);
  parser.AddOption(levelsOption, "LIST", "sampling resolutions in mm, coarse to fine (default: the preset's)");
  parser.AddOption("final-step-divisor", "D", "last level ends at step finest/D mm (default: the preset's)");
  parser.AddOption("border-exclusion",
                   "SIGMAS",
                   "after resolution matching, leave out the border of the sharper (blurred) image, SIGMAS of the "
                   "matching blur wide, along axes that keep half their voxels; 0: off (default: the preset's)");
  parser.AddOption("quadrature",
                   "on|off",
                   "effective resolution of an image: on sqrt(FWHM^2 + spacing^2), off max(FWHM, spacing) (default: "
                   "the preset's)");
  parser.AddOption("match-blur",
                   "on|off",
                   "with both FWHMs given: on, blur the sharper image to the other's resolution (the paper's); off, "
                   "keep both resolutions and only leave out the sharper image's border (--border-exclusion) "
                   "(default: the preset's)");
  parser.AddOption(
    "refinement-divisor", "D", "end with a parabolic refinement over finest/D mm; 0: off (default: the preset's)");
  parser.AddOption("finest-histogram",
                   "nearest|parzen",
                   "joint histogram of the finest level of mi, nmi, mit, nmit and ecc: nearest, one bin per sample "
                   "(the paper's; the other levels always); parzen, cubic B-spline windows, a value continuous in "
                   "the transform (default: the preset's)");
}

void
ReadScheduleOptions(const ArgumentParser & parser, const std::string & levelsOption, RegistrationOptions & options)
{
  const auto names = ScheduleRegistration::GetPresetScheduleNames();
  options.preset = parser.GetChoice("preset", names);
  const auto schedule = ScheduleRegistration::GetPresetSchedule(options.preset);
  options.levels =
    parser.IsSet(levelsOption) ? parser.GetDoubleList(levelsOption, 0, 0.0, true) : schedule.samplingResolutions;
  options.finalStepDivisor =
    parser.IsSet("final-step-divisor") ? parser.GetDouble("final-step-divisor", 1.0, 1e9) : schedule.finalStepDivisor;
  options.levelsFromPreset = !parser.IsSet(levelsOption);
  options.voxelSize = schedule.voxelSize;
  options.matchedBorderExclusion =
    parser.IsSet("border-exclusion") ? parser.GetDouble("border-exclusion", 0.0, 1e3) : schedule.matchedBorderExclusion;
  options.finalRefinementDivisor = parser.IsSet("refinement-divisor") ? parser.GetDouble("refinement-divisor", 0.0, 1e9)
                                                                      : schedule.finalRefinementDivisor;
  options.quadratureResolution = parser.IsSet("quadrature") ? parser.GetChoice("quadrature", { "off", "on" }) == "on"
                                                            : schedule.quadratureResolution;
  options.blurToMatch =
    parser.IsSet("match-blur") ? parser.GetChoice("match-blur", { "off", "on" }) == "on" : schedule.blurToMatch;
  options.finestLevelParzenWindow = parser.IsSet("finest-histogram")
                                      ? parser.GetChoice("finest-histogram", { "nearest", "parzen" }) == "parzen"
                                      : schedule.finestLevelParzenWindow;
}

std::string
ScheduleName(const RegistrationOptions & options)
{
  return ScheduleRegistration::GetPresetScheduleName(ScheduleFor<ScheduleRegistration>(options));
}

void
AddRegistrationRecord(Json & record, const RegistrationOptions & options)
{
  record.Set("preset", ScheduleName(options))
    .Set("pyramid", Json::FormatNumbers(options.levels))
    .Set("final_step_divisor", Json::FormatNumber(options.finalStepDivisor))
    .Set("bins", options.bins)
    .Set("cubic_voxels", options.resampleToCubicVoxels)
    .Set("voxel_size", Json::FormatNumber(options.voxelSize))
    .Set("fixed_fwhm", Json::FormatNumber(options.fixedFWHM))
    .Set("moving_fwhm", Json::FormatNumber(options.movingFWHM))
    .Set("transform", options.transform);
  if (options.matchedBorderExclusion > 0.0)
  {
    record.Set("matched_border_exclusion_sigmas", Json::FormatNumber(options.matchedBorderExclusion));
  }
  if (options.finalRefinementDivisor > 0.0)
  {
    record.Set("final_refinement_divisor", Json::FormatNumber(options.finalRefinementDivisor));
  }
  if (options.quadratureResolution)
  {
    record.Set("quadrature_resolution", true);
  }
  if (!options.blurToMatch)
  {
    record.Set("blur_to_match", false);
  }
  if (options.finestLevelParzenWindow)
  {
    record.Set("finest_histogram", "parzen");
  }
}

void
VerifyTransformName(const std::string & name)
{
  if (name != "euler" && name != "versor" && name != "similarity" && name != "affine")
  {
    throw std::invalid_argument("unknown transform '" + name + "' (known: euler, versor, similarity, affine)");
  }
}

void
VerifyRegistrationOptions(const RegistrationOptions & options)
{
  try
  {
    MeasureSpecification<2>(options);
  }
  catch (const itk::ExceptionObject & e)
  {
    throw std::invalid_argument(ExceptionText(e));
  }
  if (options.bins < 2)
  {
    throw std::invalid_argument("--bins must be at least 2");
  }
  VerifyTransformName(options.transform);
  if (options.levels.empty())
  {
    throw std::invalid_argument("--levels needs at least one resolution");
  }
  for (std::size_t l = 0; l < options.levels.size(); ++l)
  {
    if (!(options.levels[l] > 0.0) || !std::isfinite(options.levels[l]) ||
        (l > 0 && options.levels[l] > options.levels[l - 1]))
    {
      throw std::invalid_argument("--levels must be positive resolutions in mm from coarse to fine, e.g. 6,3,1.5");
    }
  }
  if (!(options.finalStepDivisor >= 1.0) || !std::isfinite(options.finalStepDivisor))
  {
    throw std::invalid_argument("the final step divisor must be at least 1");
  }
  if (options.optimizer != "hill-climbing" && options.optimizer != "regular-step")
  {
    throw std::invalid_argument("unknown optimizer '" + options.optimizer + "' (known: hill-climbing, regular-step)");
  }
  if (options.optimizer == "regular-step" && options.maximumIterationsPerLevel < 1)
  {
    throw std::invalid_argument("the regular-step optimizer needs at least 1 iteration per level");
  }
}

template <unsigned int VDimension>
RegistrationResult
RegisterImages(const itk::Image<float, VDimension> * fixed, const itk::Image<float, VDimension> * moving,
               const RegistrationOptions &                            options,
               const itk::Transform<double, VDimension, VDimension> * initialTransform)
{
  VerifyRegistrationOptions(options);
  using ImageType = InternalImage<VDimension>;
  using RegistrationType = itk::MultiResolutionHillClimbingRegistration<ImageType, ImageType>;
  using Factory = itk::TsallisMetricFactory<ImageType>;
  using JointHistogramMetric = itk::TsallisJointHistogramImageToImageMetricv4<ImageType, ImageType, ImageType>;

  const auto spec = MeasureSpecification<VDimension>(options);
  auto       metric = Factory::Create(spec, options.bins);

  auto registration = RegistrationType::New();
  registration->SetFixedImage(fixed);
  registration->SetMovingImage(moving);
  registration->SetMetric(metric);
  using Kind = typename RegistrationType::TransformKind;
  registration->SetTransformKind(options.transform == "versor"       ? Kind::VersorRigid
                                 : options.transform == "similarity" ? Kind::Similarity
                                 : options.transform == "affine"     ? Kind::Affine
                                                                     : Kind::Rigid);
  registration->SetInitialTransform(initialTransform);
  registration->SetSchedule(ScheduleFor<RegistrationType>(options));
  registration->SetResampleToCubicVoxels(options.resampleToCubicVoxels);
  registration->SetFixedImageFWHM(options.fixedFWHM);
  registration->SetMovingImageFWHM(options.movingFWHM);
  if (options.optimizer == "regular-step")
  {
    // A gradient optimiser needs a differentiable measure: ncc becomes ITK's correlation metric (the same value,
    // with a derivative) and the histogram measures switch to Parzen windows.
    if (spec.name == "ncc")
    {
      metric = itk::CorrelationImageToImageMetricv4<ImageType, ImageType>::New().GetPointer();
    }
    else if (auto * histogramMetric = dynamic_cast<JointHistogramMetric *>(metric.GetPointer()))
    {
      histogramMetric->SetHistogramEstimation(itk::TsallisMetricv4Enums::HistogramEstimation::ParzenWindow);
    }
    // The registration sets LearningRate (initial step, mm) and MinimumStepLength per level, as for hill climbing.
    auto optimizer = itk::RegularStepGradientDescentOptimizerv4<double>::New();
    optimizer->SetNumberOfIterations(options.maximumIterationsPerLevel);
    optimizer->SetRelaxationFactor(0.5);
    optimizer->SetGradientMagnitudeTolerance(1e-12);
    optimizer->SetReturnBestParametersAndValue(true);
    registration->SetOptimizer(optimizer);
  }

  auto toSummary = [](const typename RegistrationType::LevelReport & r) {
    RegistrationLevelSummary s;
    s.level = r.level;
    s.samplingResolution = r.samplingResolution;
    s.smoothingSigma = r.smoothingSigma;
    s.initialStepLength = r.initialStepLength;
    s.minimumStepLength = r.minimumStepLength;
    s.value = r.finalValue;
    s.metricEvaluations = r.metricEvaluations;
    s.reusedMetricValues = r.reusedMetricValues;
    s.iterations = r.iterations;
    s.seconds = r.seconds;
    s.stopCondition = r.stopCondition;
    s.parameters.assign(r.parameters.begin(), r.parameters.end());
    return s;
  };
  if (options.progress)
  {
    registration->AddObserver(itk::IterationEvent(), [&](const itk::EventObject &) {
      options.progress(toSummary(registration->GetLevelReports().back()));
    });
  }
  auto * optimizer = registration->GetOptimizer();
  if (options.iterationProgress && optimizer != nullptr)
  {
    optimizer->AddObserver(itk::IterationEvent(), [&](const itk::EventObject &) {
      // The level's report is appended before the level's first iteration.
      const auto & reports = registration->GetLevelReports();
      options.iterationProgress(reports.empty() ? 0u : reports.back().level,
                                optimizer->GetCurrentIteration(),
                                optimizer->GetCurrentMetricValue());
    });
  }
  const auto start = std::chrono::steady_clock::now();
  registration->Update();

  RegistrationResult result;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.dimension = VDimension;
  result.metric = spec.name;
  result.hasEntropicIndex = Factory::TakesEntropicIndex(spec.name);
  result.q = result.hasEntropicIndex ? spec.q : 1.0;
  result.finalValue = registration->GetFinalMetricValue();
  const auto * histogramMetric = dynamic_cast<const JointHistogramMetric *>(metric.GetPointer());
  if (histogramMetric && histogramMetric->ComputesEntropies())
  {
    result.hasEntropies = true;
    result.fixedEntropy = histogramMetric->GetFixedEntropy();
    result.movingEntropy = histogramMetric->GetMovingEntropy();
    result.jointEntropy = histogramMetric->GetJointEntropy();
  }
  const auto * transform = registration->GetOutputTransform();
  result.transformClass = transform->GetNameOfClass();
  result.parameters.assign(transform->GetParameters().begin(), transform->GetParameters().end());
  result.fixedParameters.assign(transform->GetFixedParameters().begin(), transform->GetFixedParameters().end());
  result.homogeneousMatrix.assign(VDimension + 1, std::vector<double>(VDimension + 1, 0.0));
  for (unsigned int i = 0; i < VDimension; ++i)
  {
    for (unsigned int j = 0; j < VDimension; ++j)
    {
      result.homogeneousMatrix[i][j] = transform->GetMatrix()[i][j];
    }
    result.homogeneousMatrix[i][VDimension] = transform->GetOffset()[i];
  }
  result.homogeneousMatrix[VDimension][VDimension] = 1.0;
  result.schedule = registration->GetSchedule().name;
  result.metricEvaluations = registration->GetNumberOfMetricEvaluations();
  result.reusedMetricValues = registration->GetNumberOfReusedMetricValues();
  for (const auto & r : registration->GetLevelReports())
  {
    result.levels.push_back(toSummary(r));
  }
  result.transform = registration->GetModifiableTransform();
  result.preprocessedFixed = registration->GetModifiablePreprocessedFixedImage();
  result.preprocessedMoving = registration->GetModifiablePreprocessedMovingImage();
  return result;
}

template <unsigned int VDimension>
typename itk::Image<float, VDimension>::Pointer
ResampleMovingImage(const itk::Image<float, VDimension> * fixed, const itk::Image<float, VDimension> * moving,
                    const itk::TransformBase * transform)
{
  using ImageType = InternalImage<VDimension>;
  using TransformType = itk::Transform<double, VDimension, VDimension>;
  const auto * t = dynamic_cast<const TransformType *>(transform);
  if (t == nullptr)
  {
    throw std::invalid_argument("the transform does not have the images' dimension");
  }
  auto resample = itk::ResampleImageFilter<ImageType, ImageType, double>::New();
  resample->SetInput(moving);
  resample->SetTransform(t);
  resample->SetInterpolator(itk::LinearInterpolateImageFunction<ImageType, double>::New());
  resample->SetOutputParametersFromImage(fixed);
  resample->SetDefaultPixelValue(0.0f);
  resample->Update();
  typename ImageType::Pointer output = resample->GetOutput();
  output->DisconnectPipeline();
  return output;
}

template RegistrationResult
RegisterImages<2>(const itk::Image<float, 2> *, const itk::Image<float, 2> *, const RegistrationOptions &,
                  const itk::Transform<double, 2, 2> *);
template RegistrationResult
RegisterImages<3>(const itk::Image<float, 3> *, const itk::Image<float, 3> *, const RegistrationOptions &,
                  const itk::Transform<double, 3, 3> *);
template itk::Image<float, 2>::Pointer
ResampleMovingImage<2>(const itk::Image<float, 2> *, const itk::Image<float, 2> *, const itk::TransformBase *);
template itk::Image<float, 3>::Pointer
ResampleMovingImage<3>(const itk::Image<float, 3> *, const itk::Image<float, 3> *, const itk::TransformBase *);
} // namespace tsallis
