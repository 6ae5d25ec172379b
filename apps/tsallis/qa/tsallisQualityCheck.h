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
// The QA verdict of 'tsallis register --qa' and of the studies' --qa: itk::RegistrationQualityCheck with short
// restarts of the tool's own registration (tsallis::RegisterImages): the same measure, transform, optimiser, bins
// and resolution matching, on the first level of the schedule that was run.
#ifndef tsallisQualityCheck_h
#define tsallisQualityCheck_h

#include "tsallisJson.h"
#include "tsallisRegistration.h"

#include <string>
#include <vector>

namespace tsallis
{
class ArgumentParser;

/** The settings of the check (itk::RegistrationQualityCheck's, same names). */
struct QualityCheckOptions
{
  bool         enabled{ false };
  unsigned int restarts{ 4 };
  double       translationMm{ 15.0 };
  double       rotationDegrees{ 15.0 };
  double       distanceMm{ 15.0 };
  double       gapThreshold{ 0.001 };
  unsigned int maximumDisagreements{ 2 };
};

/** The verdict and its evidence. */
struct QualityCheckResult
{
  std::string         verdict; ///< "pass" or "suspect"
  std::string         reason;  ///< empty for pass
  double              spreadMm{ 0.0 };
  double              similarityGap{ 0.0 };
  double              referenceDriftMm{ 0.0 };
  unsigned int        disagreements{ 0 };
  unsigned int        betterRestarts{ 0 };
  unsigned int        failedRestarts{ 0 };
  std::vector<double> distancesMm; ///< per perturbed restart (NaN when it failed)
  std::vector<double> gaps;        ///< per perturbed restart (NaN when it failed)
  std::size_t         metricEvaluations{ 0 };
  double              seconds{ 0.0 };
  Json                details; ///< every restart: start and end parameters, value, distance, gap, seconds
  bool
  Suspect() const
  {
    return verdict == "suspect";
  }
};

/** Declares --qa and the check's options (--qa-restarts, --qa-perturbation, --qa-distance, --qa-gap,
 * --qa-disagreements); withFailOnSuspect adds --fail-on-suspect (register only). */
void
AddQualityCheckOptions(ArgumentParser & parser, bool withFailOnSuspect);

/** Declares the verdict's thresholds alone: --qa-distance, --qa-gap, --qa-disagreements (also for 'tsallis report',
 * which decides recorded evidence again). */
void
AddQualityRuleOptions(ArgumentParser & parser);

/** Reads them (enabled by --qa, or by --fail-on-suspect). Throws UsageError for values out of range. */
QualityCheckOptions
ReadQualityCheckOptions(const ArgumentParser & parser, bool withFailOnSuspect);

/** Throws std::invalid_argument for values out of range. */
void
VerifyQualityCheckOptions(const QualityCheckOptions & options);

/** Adds the check's settings to a study's settings record (only when enabled, so that the records of studies
 * without --qa stay as they were). */
void
AddQualityCheckRecord(Json & record, const QualityCheckOptions & options);

/** The coarsest level the restarts climb at (mm). */
constexpr double QualityCheckMaximumLevel = 4.0;

/** The restart options: those of the registration, on its first level (at most QualityCheckMaximumLevel) only,
 * ending at half that level (the step at
 * which the schedule's first level ends when it has a second), no parabolic refinement, nearest-bin histograms, no
 * progress callbacks, and no pre-processing: the restarts run on the registration's pre-processed images
 * (RegistrationResult::preprocessedFixed, preprocessedMoving), so that they climb the landscape of its first level. */
RegistrationOptions
QualityCheckRestartOptions(const RegistrationOptions & options, const RegistrationResult & result);

/** Runs the check of a result of RegisterImages<VDimension>(fixed, moving, options, ...): distances at the corner
 * voxel centres of the fixed image, perturbations about its centre, restarts on the result's pre-processed images
 * (so the moving image itself is not needed).
 * Throws std::invalid_argument for bad options. */
template <unsigned int VDimension>
QualityCheckResult
CheckRegistration(const itk::Image<float, VDimension> * fixed, const RegistrationOptions & options,
                  const RegistrationResult & result, const QualityCheckOptions & check);

/** The JSON object of 'register --output-json': verdict, reason, evidence, restarts and times. */
Json
QualityCheckJson(const QualityCheckResult & result, const QualityCheckOptions & options, double registrationSeconds);

extern template QualityCheckResult
CheckRegistration<2>(const itk::Image<float, 2> *, const RegistrationOptions &, const RegistrationResult &,
                     const QualityCheckOptions &);
extern template QualityCheckResult
CheckRegistration<3>(const itk::Image<float, 3> *, const RegistrationOptions &, const RegistrationResult &,
                     const QualityCheckOptions &);
} // namespace tsallis

#endif
