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
#include "tsallisQualityCheck.h"

#include "tsallisArguments.h"
#include "tsallisErrors.h"

#include "itkImageRegion.h"
#include "itkRegistrationQualityCheck.h"
#include "itkResampleToCubicVoxelsImageFilter.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace tsallis
{
void
AddQualityCheckOptions(ArgumentParser & parser, bool withFailOnSuspect)
{
  parser.AddFlag("qa",
                 "check the result without ground truth: short restarts from the result and from perturbed starts "
                 "around it; the verdict (pass or suspect) and its evidence go to the summary and the JSON");
  if (withFailOnSuspect)
  {
    parser.AddFlag("fail-on-suspect", "with --qa (implied): exit with status 3 when the verdict is suspect");
  }
  parser.AddOption("qa-restarts", "K", "perturbed restarts of the check", "4");
  parser.AddOption("qa-perturbation", "MM", "the perturbation: MM mm of translation and MM degrees of rotation", "15");
  AddQualityRuleOptions(parser);
}

void
AddQualityRuleOptions(ArgumentParser & parser)
{
  parser.AddOption("qa-distance",
                   "MM",
                   "a restart that ends farther than MM mm (mean at the fixed image's corners) "
                   "from the result disagrees",
                   "15");
  parser.AddOption("qa-gap",
                   "G",
                   "a disagreeing restart whose value is better by more than G (relative) makes the "
                   "result suspect",
                   "0.001");
  parser.AddOption(
    "qa-disagreements", "N", "N disagreeing restarts make the result suspect by themselves; 0: off", "2");
}

QualityCheckOptions
ReadQualityCheckOptions(const ArgumentParser & parser, bool withFailOnSuspect)
{
  QualityCheckOptions o;
  o.enabled = parser.GetFlag("qa") || (withFailOnSuspect && parser.GetFlag("fail-on-suspect"));
  o.restarts = static_cast<unsigned int>(parser.GetInt("qa-restarts", 1, 64));
  o.translationMm = parser.GetDouble("qa-perturbation", 0.0, 1e4, true);
  o.rotationDegrees = o.translationMm;
  o.distanceMm = parser.GetDouble("qa-distance", 0.0, 1e6, true);
  o.gapThreshold = parser.GetDouble("qa-gap", 0.0, 1e6);
  o.maximumDisagreements = static_cast<unsigned int>(parser.GetInt("qa-disagreements", 0, 64));
  if (o.rotationDegrees > 90.0)
  {
    parser.Fail("--qa-perturbation must be at most 90 (degrees of rotation)");
  }
  return o;
}

void
VerifyQualityCheckOptions(const QualityCheckOptions & o)
{
  if (o.restarts < 1 || o.restarts > 64)
  {
    throw std::invalid_argument("the QA check needs 1 to 64 restarts");
  }
  if (!(o.translationMm > 0.0) || !std::isfinite(o.translationMm) || !(o.rotationDegrees >= 0.0) ||
      !(o.rotationDegrees <= 90.0))
  {
    throw std::invalid_argument("the QA perturbation must be > 0 mm and 0 to 90 degrees");
  }
  if (!(o.distanceMm > 0.0) || !std::isfinite(o.distanceMm) || !(o.gapThreshold >= 0.0) ||
      !std::isfinite(o.gapThreshold))
  {
    throw std::invalid_argument("the QA distance must be > 0 mm and its gap >= 0");
  }
}

namespace
{
Json
SettingsJson(const QualityCheckOptions & o)
{
  return Json::Object()
    .Set("restarts", o.restarts)
    .Set("translation_mm", o.translationMm)
    .Set("rotation_degrees", o.rotationDegrees)
    .Set("distance_mm", o.distanceMm)
    .Set("gap", o.gapThreshold)
    .Set("disagreements", o.maximumDisagreements);
}
} // namespace

void
AddQualityCheckRecord(Json & record, const QualityCheckOptions & o)
{
  if (o.enabled)
  {
    record.Set("qa", SettingsJson(o));
  }
}

RegistrationOptions
QualityCheckRestartOptions(const RegistrationOptions & options, const RegistrationResult & result)
{
  RegistrationOptions r = options;
  // The registration's first level, at most 4 mm: restarts from 15 mm and 15 degrees at the paper preset's 6 mm
  // level often stop in other optima even from the truth (the colin-rire phantom, seed 1: 2 and 3 of 4 restarts
  // more than 10 mm away for CT and PET), at 4 mm (the fast preset's first level) they come back.
  const double first = result.levels.empty() ? options.levels.front() : result.levels.front().samplingResolution;
  r.levels = { std::min(first, QualityCheckMaximumLevel) };
  r.levelsFromPreset = false;
  r.finalStepDivisor = 2.0;
  r.finalRefinementDivisor = 0.0;
  r.finestLevelParzenWindow = false;
  r.progress = nullptr;
  r.iterationProgress = nullptr;
  // The restarts climb on the registration's own pre-processed images: nothing to match, exclude or resample again.
  r.resampleToCubicVoxels = false;
  r.fixedFWHM = 0.0;
  r.movingFWHM = 0.0;
  r.matchedBorderExclusion = 0.0;
  return r;
}

template <unsigned int VDimension>
QualityCheckResult
CheckRegistration(const itk::Image<float, VDimension> * fixed, const RegistrationOptions & options,
                  const RegistrationResult & result, const QualityCheckOptions & check)
{
  VerifyQualityCheckOptions(check);
  using CheckType = itk::RegistrationQualityCheck<VDimension>;
  using TransformType = typename CheckType::TransformType;
  const auto * found = dynamic_cast<const TransformType *>(result.transform.GetPointer());
  if (found == nullptr)
  {
    throw std::invalid_argument("the QA check needs a linear (matrix and offset) result transform");
  }
  // The corner voxel centres of the fixed image and their centre.
  const auto &                               region = fixed->GetLargestPossibleRegion();
  std::vector<typename CheckType::PointType> corners;
  typename CheckType::PointType              centre;
  centre.Fill(0.0);
  for (unsigned int c = 0; c < (1u << VDimension); ++c)
  {
    itk::ContinuousIndex<double, VDimension> index;
    for (unsigned int d = 0; d < VDimension; ++d)
    {
      index[d] = region.GetIndex(d) + (((c >> d) & 1u) ? region.GetSize(d) - 1.0 : 0.0);
    }
    typename CheckType::PointType p;
    fixed->TransformContinuousIndexToPhysicalPoint(index, p);
    corners.push_back(p);
    for (unsigned int d = 0; d < VDimension; ++d)
    {
      centre[d] += p[d] / (1u << VDimension);
    }
  }
  using ImageType = itk::Image<float, VDimension>;
  const auto * preprocessedFixed = dynamic_cast<const ImageType *>(result.preprocessedFixed.GetPointer());
  const auto * preprocessedMoving = dynamic_cast<const ImageType *>(result.preprocessedMoving.GetPointer());
  if (preprocessedFixed == nullptr || preprocessedMoving == nullptr)
  {
    throw std::invalid_argument("the QA check needs the registration's pre-processed images");
  }
  const RegistrationOptions restartOptions = QualityCheckRestartOptions(options, result);
  // Voxels finer than half the restart level are resampled once (anti-aliased) to half of it: every restart then
  // smooths and samples the smaller images (the fast preset's 2 mm voxels are kept as they are).
  typename ImageType::ConstPointer restartFixed = preprocessedFixed;
  typename ImageType::ConstPointer restartMoving = preprocessedMoving;
  const double                     voxel = restartOptions.levels.front() / 2.0;
  auto                             finest = [](const ImageType * image) {
    double s = image->GetSpacing()[0];
    for (unsigned int d = 1; d < VDimension; ++d)
    {
      s = std::min(s, static_cast<double>(image->GetSpacing()[d]));
    }
    return s;
  };
  if (finest(preprocessedFixed) < voxel - 1e-9 || finest(preprocessedMoving) < voxel - 1e-9)
  {
    for (auto * image : { &restartFixed, &restartMoving })
    {
      auto resample = itk::ResampleToCubicVoxelsImageFilter<ImageType>::New();
      resample->SetInput(*image);
      resample->SetVoxelSize(voxel);
      resample->Update();
      *image = resample->GetOutput();
    }
  }
  std::size_t evaluations = 0;
  auto        qa = CheckType::New();
  qa->SetPoints(corners);
  qa->SetCenter(centre);
  qa->SetNumberOfRestarts(check.restarts);
  qa->SetTranslationPerturbation(check.translationMm);
  qa->SetRotationPerturbation(check.rotationDegrees);
  qa->SetDistanceThreshold(check.distanceMm);
  qa->SetGapThreshold(check.gapThreshold);
  qa->SetMaximumDisagreements(check.maximumDisagreements);
  qa->SetRestartFunction([&](const TransformType * start) {
    const auto r = RegisterImages<VDimension>(restartFixed, restartMoving, restartOptions, start);
    evaluations += r.metricEvaluations;
    typename CheckType::RestartEnd end;
    end.transform = dynamic_cast<const TransformType *>(r.transform.GetPointer());
    end.value = r.finalValue;
    return end;
  });
  qa->Evaluate(found);

  QualityCheckResult out;
  out.verdict = CheckType::VerdictName(qa->GetVerdict());
  out.reason = qa->GetReason();
  out.spreadMm = qa->GetSpread();
  out.similarityGap = qa->GetSimilarityGap();
  out.disagreements = qa->GetNumberOfDisagreements();
  out.betterRestarts = qa->GetNumberOfBetterRestarts();
  out.metricEvaluations = evaluations;
  out.seconds = qa->GetSeconds();
  const auto & restarts = qa->GetRestarts();
  out.referenceDriftMm = restarts.front().failed ? std::numeric_limits<double>::quiet_NaN() : restarts.front().distance;
  out.details = Json::Array();
  for (std::size_t k = 0; k < restarts.size(); ++k)
  {
    const auto & r = restarts[k];
    if (k > 0)
    {
      out.failedRestarts += r.failed ? 1 : 0;
      out.distancesMm.push_back(r.failed ? std::numeric_limits<double>::quiet_NaN() : r.distance);
      out.gaps.push_back(r.failed ? std::numeric_limits<double>::quiet_NaN() : r.gap);
    }
    auto item = Json::Object()
                  .Set("restart", k == 0 ? Json("reference") : Json(static_cast<unsigned int>(k)))
                  .Set("start_parameters", r.startParameters);
    if (r.failed)
    {
      item.Set("error", OneLine(r.error));
    }
    else
    {
      item.Set("end_parameters", r.endParameters)
        .Set("value", r.value)
        .Set(k == 0 ? "drift_mm" : "distance_mm", r.distance);
      if (k > 0)
      {
        item.Set("gap", r.gap);
      }
    }
    item.Set("seconds", r.seconds);
    out.details.Push(item);
  }
  return out;
}

Json
QualityCheckJson(const QualityCheckResult & r, const QualityCheckOptions & o, double registrationSeconds)
{
  return Json::Object()
    .Set("verdict", r.verdict)
    .Set("reason", r.reason)
    .Set("evidence",
         Json::Object()
           .Set("restart_spread_mm", r.spreadMm)
           .Set("similarity_gap", r.similarityGap)
           .Set("reference_drift_mm", r.referenceDriftMm)
           .Set("disagreeing_restarts", r.disagreements)
           .Set("better_restarts", r.betterRestarts)
           .Set("failed_restarts", r.failedRestarts))
    .Set("settings", SettingsJson(o))
    .Set("restarts", r.details)
    .Set("metric_evaluations", static_cast<unsigned long long>(r.metricEvaluations))
    .Set("seconds", r.seconds)
    .Set("relative_cost", registrationSeconds > 0.0 ? Json(r.seconds / registrationSeconds) : Json(nullptr));
}

template QualityCheckResult
CheckRegistration<2>(const itk::Image<float, 2> *, const RegistrationOptions &, const RegistrationResult &,
                     const QualityCheckOptions &);
template QualityCheckResult
CheckRegistration<3>(const itk::Image<float, 3> *, const RegistrationOptions &, const RegistrationResult &,
                     const QualityCheckOptions &);
} // namespace tsallis
