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
// The paper's registration as one call, for the 'register' subcommand, the experiments and the tests:
// itk::MultiResolutionHillClimbingRegistration with a measure chosen by name (itk::TsallisMetricFactory).
// The heavy templates are instantiated once, in tsallisRegistration.cxx, for 2D and 3D float images.
#ifndef tsallisRegistration_h
#define tsallisRegistration_h

#include "tsallisJson.h"

#include "itkImage.h"
#include "itkTransform.h"

#include <functional>
#include <string>
#include <vector>

namespace tsallis
{
/** One level of the pyramid, as reported after it ends. */
struct RegistrationLevelSummary
{
  unsigned int        level{ 0 };
  double              samplingResolution{ 0.0 }; ///< mm
  double              smoothingSigma{ 0.0 };     ///< mm
  double              initialStepLength{ 0.0 };  ///< mm
  double              minimumStepLength{ 0.0 };  ///< mm
  double              value{ 0.0 };              ///< metric value (minus the similarity) at the level's end
  std::size_t         metricEvaluations{ 0 };
  std::size_t         reusedMetricValues{ 0 }; ///< of metricEvaluations, reused from an earlier evaluation
  std::size_t         iterations{ 0 };
  double              seconds{ 0.0 };
  std::string         stopCondition;
  std::vector<double> parameters;
};

struct RegistrationOptions
{
  /** The schedule preset whose values levels, finalStepDivisor and voxelSize started from (paper | fast | accurate);
   * the results record the schedule actually run (the preset's name, or "custom" when an option changed it). */
  std::string         preset{ "paper" };
  std::string         metric{ "nmi" }; ///< a TsallisMetricFactory name, optionally "name:q"
  double              q{ 1.0 };        ///< entropic index of mit and nmit (ignored when the name has ":q")
  bool                qGiven{ false }; ///< whether q was given explicitly (an error for measures without q)
  unsigned int        bins{ 64 };
  std::string         transform{ "euler" }; ///< euler | versor | similarity | affine
  std::vector<double> levels{ 6.0, 3.0, 1.5 };
  double              finalStepDivisor{ 256.0 };
  bool                resampleToCubicVoxels{ true };
  double              voxelSize{ 0.0 }; ///< 0: the finest level
  /** Whether levels are the preset's (ReadScheduleOptions without --levels) rather than given: they are the 3D
   * preset's, and a 2D registration then runs the 2D preset's levels (the fast preset ends at 1.5 mm in 2D, 2 mm
   * in 3D). Levels given explicitly are always run as given. */
  bool   levelsFromPreset{ false };
  double matchedBorderExclusion{ 0.0 };    ///< sigmas; the preset's (MultiResolutionHillClimbingRegistration)
  double finalRefinementDivisor{ 0.0 };    ///< 0: no parabolic refinement; the preset's
  bool   quadratureResolution{ false };    ///< the preset's
  bool   blurToMatch{ true };              ///< resolution matching blurs the sharper image; the preset's
  bool   finestLevelParzenWindow{ false }; ///< the last level's histogram in Parzen windows; the preset's
  double fixedFWHM{ 0.0 };                 ///< mm; resolution matching when both are > 0
  double movingFWHM{ 0.0 };                ///< mm
  /** hill-climbing (the paper's HillClimbingOptimizerv4) or regular-step (RegularStepGradientDescentOptimizerv4 with
   * the same per-level schedule, for comparison; needs a differentiable measure: mattes or ncc, or mi, nmi, ecc, mit,
   * nmit, whose histograms then use Parzen windows instead of nearest bins). */
  std::string  optimizer{ "hill-climbing" };
  unsigned int maximumIterationsPerLevel{ 200 }; ///< regular-step only
  /** Called after every level (for progress output). */
  std::function<void(const RegistrationLevelSummary &)> progress;
  /** Called after every optimiser iteration with the level, the iteration within the level and the metric value
   * (minus the similarity): the information-measure tracking of the paper's figures 2 and 3. */
  std::function<void(unsigned int level, std::size_t iteration, double value)> iterationProgress;
};

struct RegistrationResult
{
  unsigned int                          dimension{ 0 };
  std::string                           metric; ///< the name without ":q"
  double                                q{ 1.0 };
  bool                                  hasEntropicIndex{ false };
  double                                finalValue{ 0.0 }; ///< metric value at the final transform, finest level
  bool                                  hasEntropies{ false };
  double                                fixedEntropy{ 0.0 };
  double                                movingEntropy{ 0.0 };
  double                                jointEntropy{ 0.0 };
  std::string                           transformClass;
  std::vector<double>                   parameters;
  std::vector<double>                   fixedParameters;
  std::vector<std::vector<double>>      homogeneousMatrix; ///< (D+1)x(D+1), fixed physical -> moving physical
  std::string                           schedule; ///< paper | fast | custom (MultiResolutionHillClimbingRegistration)
  std::size_t                           metricEvaluations{ 0 };
  std::size_t                           reusedMetricValues{ 0 };
  double                                seconds{ 0.0 };
  std::vector<RegistrationLevelSummary> levels;
  itk::TransformBase::Pointer           transform; ///< the final transform (an itk::MatrixOffsetTransformBase)
  /** The images the pyramid was built from (after resolution matching, border exclusion and cubic resampling; an
   * itk::Image<float, dimension> each), for checks that climb again on the same data (tsallisQualityCheck.h). */
  itk::DataObject::Pointer preprocessedFixed;
  itk::DataObject::Pointer preprocessedMoving;
};

class ArgumentParser;

/** Declares --preset NAME (paper | fast | accurate; default defaultPreset: register's is accurate, the studies' paper)
 * and the schedule options it sets: levelsOption (register and clinical: "levels"; capture-range: "pyramid") and
 * "final-step-divisor". */
void
AddScheduleOptions(ArgumentParser & parser, const std::string & levelsOption,
                   const std::string & defaultPreset = "paper");

/** Reads them into options: the preset's levels, final step divisor and voxel size, each replaced by its option
 * when that option is given. */
void
ReadScheduleOptions(const ArgumentParser & parser, const std::string & levelsOption, RegistrationOptions & options);

/** The name of the schedule of options (paper, fast, or custom when no preset has these values). */
std::string
ScheduleName(const RegistrationOptions & options);

/** Adds to a study's settings record (an object) what decides its registrations' results: preset, pyramid, final
 * step divisor, bins, cubic voxels, voxel size, FWHMs, transform, and the fast preset's refinement, quadrature and
 * border exclusion when set (so that the records of paper-preset studies stay as they were). */
void
AddRegistrationRecord(Json & record, const RegistrationOptions & options);

/** Maps the tool's transform names (euler, versor, similarity, affine) to a check; throws on others. */
void
VerifyTransformName(const std::string & name);

/** Validates options that do not need the images (metric name, q, bins, levels); throws std::invalid_argument with
 * a one-line message. */
void
VerifyRegistrationOptions(const RegistrationOptions & options);

/** Registers moving to fixed. initialTransform may be null (image centres aligned, no rotation). Throws
 * itk::ExceptionObject on failure (for example images that do not overlap). */
template <unsigned int VDimension>
RegistrationResult
RegisterImages(const itk::Image<float, VDimension> * fixed, const itk::Image<float, VDimension> * moving,
               const RegistrationOptions &                            options,
               const itk::Transform<double, VDimension, VDimension> * initialTransform = nullptr);

/** Resamples moving onto fixed's grid through transform (linear interpolation, 0 outside). */
template <unsigned int VDimension>
typename itk::Image<float, VDimension>::Pointer
ResampleMovingImage(const itk::Image<float, VDimension> * fixed, const itk::Image<float, VDimension> * moving,
                    const itk::TransformBase * transform);

extern template RegistrationResult
RegisterImages<2>(const itk::Image<float, 2> *, const itk::Image<float, 2> *, const RegistrationOptions &,
                  const itk::Transform<double, 2, 2> *);
extern template RegistrationResult
RegisterImages<3>(const itk::Image<float, 3> *, const itk::Image<float, 3> *, const RegistrationOptions &,
                  const itk::Transform<double, 3, 3> *);
extern template itk::Image<float, 2>::Pointer
ResampleMovingImage<2>(const itk::Image<float, 2> *, const itk::Image<float, 2> *, const itk::TransformBase *);
extern template itk::Image<float, 3>::Pointer
ResampleMovingImage<3>(const itk::Image<float, 3> *, const itk::Image<float, 3> *, const itk::TransformBase *);
} // namespace tsallis

#endif
