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
#ifndef itkMultiResolutionHillClimbingRegistration_hxx
#define itkMultiResolutionHillClimbingRegistration_hxx

#include "itkMultiResolutionHillClimbingRegistration.h"

#include "itkAffineTransform.h"
#include "itkCastImageFilter.h"
#include "itkEuler2DTransform.h"
#include "itkEuler3DTransform.h"
#include "itkGaussianResolutionMatchingImageFilter.h"
#include "itkRegistrationParameterScalesFromPhysicalShift.h"
#include "itkRegularStepGradientDescentOptimizerv4.h"
#include "itkResampleToCubicVoxelsImageFilter.h"
#include "itkRegionOfInterestImageFilter.h"
#include "itkRigid2DTransform.h"
#include "itkSimilarity2DTransform.h"
#include "itkSimilarity3DTransform.h"
#include "itkVersorRigid3DTransform.h"

#include <chrono>
#include <cmath>
#include <sstream>
#include <type_traits>

namespace itk
{
namespace MultiResolutionHillClimbingRegistrationDetail
{
inline double
Seconds()
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

template <typename TImage>
typename TImage::PointType
GeometricCentre(const TImage * image)
{
  const auto &                                    region = image->GetLargestPossibleRegion();
  ContinuousIndex<double, TImage::ImageDimension> index;
  for (unsigned int d = 0; d < TImage::ImageDimension; ++d)
  {
    index[d] = region.GetIndex(d) + 0.5 * (static_cast<double>(region.GetSize(d)) - 1.0);
  }
  typename TImage::PointType centre;
  image->TransformContinuousIndexToPhysicalPoint(index, centre);
  return centre;
}

/** The image as float pixels: a float image itself (no copy: the pre-processing only reads it), any other one cast. */
template <typename TInternalImage, typename TImage>
typename TInternalImage::Pointer
ToInternalImage(const TImage * image)
{
  if constexpr (std::is_same<TImage, TInternalImage>::value)
  {
    return const_cast<TInternalImage *>(image);
  }
  else
  {
    auto cast = CastImageFilter<TImage, TInternalImage>::New();
    cast->SetInput(image);
    cast->Update();
    typename TInternalImage::Pointer output = cast->GetOutput();
    output->DisconnectPipeline();
    return output;
  }
}
} // namespace MultiResolutionHillClimbingRegistrationDetail

template <typename TFixedImage, typename TMovingImage>
MultiResolutionHillClimbingRegistration<TFixedImage, TMovingImage>::MultiResolutionHillClimbingRegistration()
{
  auto optimizer = HillClimbingOptimizerType::New();
  optimizer->SetStepReductionFactor(0.5);
  // The metric's value depends only on the transform within a level: the revisited neighbours need no evaluation.
  optimizer->SetReuseMetricValues(true);
  m_Optimizer = optimizer;
}

template <typename TFixedImage, typename TMovingImage>
auto
MultiResolutionHillClimbingRegistration<TFixedImage, TMovingImage>::GetPresetSchedule(const std::string & name)
  -> Schedule
{
  if (name == "paper")
  {
    return Schedule{ "paper", { 6.0, 3.0, 1.5 }, 256.0, 0.0, 0.0, 0.0, false };
  }
  if (name == "fast")
  {
    const double finest = ImageDimension == 2 ? 1.5 : 3.0;
    return Schedule{ "fast", { 4.0, finest }, 32.0, 0.0, 0.0, 4.0, true, false, true };
  }
  if (name == "accurate")
  {
    return Schedule{ "accurate", { 6.0, 3.0, 1.5 }, 256.0, 0.0, 0.0, 4.0, false, false, true };
  }
  itkGenericExceptionMacro("Unknown schedule preset '" << name << "': the presets are paper, fast and accurate.");
}

template <typename TFixedImage, typename TMovingImage>
std::vector<std::string>
MultiResolutionHillClimbingRegistration<TFixedImage, TMovingImage>::GetPresetScheduleNames()
{
  return { "paper", "fast", "accurate" };
}

template <typename TFixedImage, typename TMovingImage>
void
MultiResolutionHillClimbingRegistration<TFixedImage, TMovingImage>::SetSchedule(const Schedule & schedule)
{
  if (!(schedule.finalStepDivisor >= 1.0) || !std::isfinite(schedule.finalStepDivisor))
  {
    itkExceptionMacro("The final step divisor must be a finite number of at least 1, not "
                      << schedule.finalStepDivisor);
  }
  if (!(schedule.voxelSize >= 0.0) || !std::isfinite(schedule.voxelSize))
  {
    itkExceptionMacro("The voxel size must be 0 (the finest resolution) or a positive finite number, not "
                      << schedule.voxelSize);
  }
  this->SetSamplingResolutions(schedule.samplingResolutions);
  this->SetFinalStepDivisor(schedule.finalStepDivisor);
  this->SetVoxelSize(schedule.voxelSize);
  this->SetMatchedBorderExclusion(schedule.matchedBorderExclusion);
  this->SetFinalRefinementDivisor(schedule.finalRefinementDivisor);
  this->SetQuadratureResolution(schedule.quadratureResolution);
  this->SetBlurToMatch(schedule.blurToMatch);
  this->SetFinestLevelParzenWindow(schedule.finestLevelParzenWindow);
}

template <typename TFixedImage, typename TMovingImage>
void
MultiResolutionHillClimbingRegistration<TFixedImage, TMovingImage>::SetMatchedBorderExclusion(double sigmas)
{
  if (!(sigmas >= 0.0) || !std::isfinite(sigmas))
  {
    itkExceptionMacro("The matched border exclusion must be 0 (off) or a positive finite number of sigmas, not "
                      << sigmas);
  }
  if (sigmas != m_MatchedBorderExclusion)
  {
    m_MatchedBorderExclusion = sigmas;
    this->Modified();
  }
}

template <typename TFixedImage, typename TMovingImage>
void
MultiResolutionHillClimbingRegistration<TFixedImage, TMovingImage>::SetFinalRefinementDivisor(double divisor)
{
  if (!(divisor >= 0.0) || !std::isfinite(divisor))
  {
    itkExceptionMacro("The final refinement divisor must be 0 (off) or a positive finite number, not " << divisor);
  }
  if (divisor != m_FinalRefinementDivisor)
  {
    m_FinalRefinementDivisor = divisor;
    this->Modified();
  }
}

template <typename TFixedImage, typename TMovingImage>
std::string
MultiResolutionHillClimbingRegistration<TFixedImage, TMovingImage>::GetPresetScheduleName(const Schedule & schedule)
{
  for (const auto & name : GetPresetScheduleNames())
  {
    const Schedule preset = GetPresetSchedule(name);
    if (preset.samplingResolutions == schedule.samplingResolutions &&
        preset.finalStepDivisor == schedule.finalStepDivisor && preset.voxelSize == schedule.voxelSize &&
        preset.matchedBorderExclusion == schedule.matchedBorderExclusion &&
        preset.finalRefinementDivisor == schedule.finalRefinementDivisor &&
        preset.quadratureResolution == schedule.quadratureResolution && preset.blurToMatch == schedule.blurToMatch &&
        preset.finestLevelParzenWindow == schedule.finestLevelParzenWindow)
    {
      return name;
    }
  }
  return "custom";
}

template <typename TFixedImage, typename TMovingImage>
auto
MultiResolutionHillClimbingRegistration<TFixedImage, TMovingImage>::GetSchedule() const -> Schedule
{
  Schedule current{ "",
                    m_SamplingResolutions,
                    m_FinalStepDivisor,
                    m_VoxelSize,
                    m_MatchedBorderExclusion,
                    m_FinalRefinementDivisor,
                    m_QuadratureResolution,
                    m_BlurToMatch,
                    m_FinestLevelParzenWindow };
  current.name = GetPresetScheduleName(current);
  return current;
}

template <typename TFixedImage, typename TMovingImage>
void
MultiResolutionHillClimbingRegistration<TFixedImage, TMovingImage>::SetSamplingResolutions(
  const std::vector<double> & resolutions)
{
  if (resolutions.empty())
  {
    itkExceptionMacro("At least one sampling resolution is needed");
  }
  for (std::size_t l = 0; l < resolutions.size(); ++l)
  {
    if (!(resolutions[l] > 0.0) || !std::isfinite(resolutions[l]))
    {
      itkExceptionMacro("Sampling resolutions must be positive and finite, not " << resolutions[l]);
    }
    if (l > 0 && resolutions[l] > resolutions[l - 1])
    {
      itkExceptionMacro("Sampling resolutions must go from coarse to fine (" << resolutions[l - 1] << " then "
                                                                             << resolutions[l] << ")");
    }
  }
  m_SamplingResolutions = resolutions;
  this->Modified();
}

template <typename TFixedImage, typename TMovingImage>
auto
MultiResolutionHillClimbingRegistration<TFixedImage, TMovingImage>::CreateTransform(TransformKind kind)
  -> TransformPointer
{
  TransformPointer transform;
  if constexpr (ImageDimension == 3)
  {
    switch (kind)
    {
      case TransformKind::Rigid:
        transform = Euler3DTransform<double>::New().GetPointer();
        break;
      case TransformKind::VersorRigid:
        transform = VersorRigid3DTransform<double>::New().GetPointer();
        break;
      case TransformKind::Similarity:
        transform = Similarity3DTransform<double>::New().GetPointer();
        break;
      case TransformKind::Affine:
        transform = AffineTransform<double, 3>::New().GetPointer();
        break;
    }
  }
  else if constexpr (ImageDimension == 2)
  {
    switch (kind)
    {
      case TransformKind::Rigid:
        transform = Euler2DTransform<double>::New().GetPointer();
        break;
      case TransformKind::VersorRigid:
        transform = Rigid2DTransform<double>::New().GetPointer();
        break;
      case TransformKind::Similarity:
        transform = Similarity2DTransform<double>::New().GetPointer();
        break;
      case TransformKind::Affine:
        transform = AffineTransform<double, 2>::New().GetPointer();
        break;
    }
  }
  else
  {
    if (kind == TransformKind::Affine)
    {
      transform = AffineTransform<double, ImageDimension>::New().GetPointer();
    }
  }
  if (transform.IsNull())
  {
    itkGenericExceptionMacro("MultiResolutionHillClimbingRegistration: no such transform in " << ImageDimension << "D");
  }
  return transform;
}

template <typename TFixedImage, typename TMovingImage>
std::vector<unsigned int>
MultiResolutionHillClimbingRegistration<TFixedImage, TMovingImage>::ComputeShrinkFactors(
  const typename InternalImageType::SpacingType & spacing, double resolution)
{
  std::vector<unsigned int> factors(ImageDimension);
  for (unsigned int d = 0; d < ImageDimension; ++d)
  {
    factors[d] = static_cast<unsigned int>(std::max<long>(1, std::lround(resolution / spacing[d])));
  }
  return factors;
}

template <typename TFixedImage, typename TMovingImage>
double
MultiResolutionHillClimbingRegistration<TFixedImage, TMovingImage>::ComputeSmoothingSigma(double resolution,
                                                                                          double voxelSize)
{
  const double d2 = resolution * resolution - voxelSize * voxelSize;
  return d2 > 0.0 ? std::sqrt(d2) / 2.354820045030949 : 0.0;
}

template <typename TFixedImage, typename TMovingImage>
auto
MultiResolutionHillClimbingRegistration<TFixedImage, TMovingImage>::Preprocess(
  const InternalImageType * image, double ownFWHM, const typename InternalImageType::SpacingType & otherSpacing,
  double otherFWHM) const -> InternalImagePointer
{
  InternalImagePointer result = const_cast<InternalImageType *>(image);
  if (ownFWHM > 0.0 && otherFWHM > 0.0)
  {
    using MatchType = GaussianResolutionMatchingImageFilter<InternalImageType>;
    typename MatchType::ArrayType source, target;
    bool                          blur = false;
    for (unsigned int d = 0; d < ImageDimension; ++d)
    {
      source[d] = this->EffectiveResolution(ownFWHM, image->GetSpacing()[d]);
      target[d] = std::max(source[d], this->EffectiveResolution(otherFWHM, otherSpacing[d]));
      blur = blur || target[d] > source[d];
    }
    if (blur && m_BlurToMatch)
    {
      auto match = MatchType::New();
      match->SetInput(result);
      match->SetSourceFWHM(source);
      match->SetTargetFWHM(target);
      match->Update();
      result = match->GetOutput();
      result->DisconnectPipeline();
    }
    if (blur && m_MatchedBorderExclusion > 0.0)
    {
      result = this->ExcludeBorder(result, MatchType::ComputeSigmas(source, target));
    }
  }
  if (m_ResampleToCubicVoxels)
  {
    auto resample = ResampleToCubicVoxelsImageFilter<InternalImageType>::New();
    resample->SetInput(result);
    resample->SetVoxelSize(m_VoxelSize > 0.0 ? m_VoxelSize : m_SamplingResolutions.back());
    resample->Update();
    result = resample->GetOutput();
    result->DisconnectPipeline();
  }
  return result;
}

template <typename TFixedImage, typename TMovingImage>
double
MultiResolutionHillClimbingRegistration<TFixedImage, TMovingImage>::EffectiveResolution(double fwhm,
                                                                                        double spacing) const
{
  return m_QuadratureResolution ? std::sqrt(fwhm * fwhm + spacing * spacing) : std::max(fwhm, spacing);
}

template <typename TFixedImage, typename TMovingImage>
auto
MultiResolutionHillClimbingRegistration<TFixedImage, TMovingImage>::ExcludeBorder(
  InternalImageType * image, const FixedArray<double, ImageDimension> & sigmas) const -> InternalImagePointer
{
  auto region = image->GetLargestPossibleRegion();
  bool crop = false;
  for (unsigned int d = 0; d < ImageDimension; ++d)
  {
    const auto size = static_cast<IndexValueType>(region.GetSize(d));
    const auto margin =
      static_cast<IndexValueType>(std::ceil(m_MatchedBorderExclusion * sigmas[d] / image->GetSpacing()[d]));
    if (margin > 0 && 2 * (size - 2 * margin) >= size)
    {
      region.SetIndex(d, region.GetIndex(d) + margin);
      region.SetSize(d, static_cast<SizeValueType>(size - 2 * margin));
      crop = true;
    }
  }
  if (!crop)
  {
    return image;
  }
  auto roi = RegionOfInterestImageFilter<InternalImageType, InternalImageType>::New();
  roi->SetInput(image);
  roi->SetRegionOfInterest(region);
  roi->Update();
  InternalImagePointer result = roi->GetOutput();
  result->DisconnectPipeline();
  return result;
}

template <typename TFixedImage, typename TMovingImage>
void
MultiResolutionHillClimbingRegistration<TFixedImage, TMovingImage>::InitializeTransform()
{
  if (m_Transform.IsNull())
  {
    m_Transform = CreateTransform(m_TransformKind);
  }
  m_Transform->SetIdentity();
  if (m_InitialTransform.IsNotNull())
  {
    const auto * initial = dynamic_cast<const TransformType *>(m_InitialTransform.GetPointer());
    if (initial == nullptr)
    {
      itkExceptionMacro("The initial transform (" << m_InitialTransform->GetNameOfClass()
                                                  << ") is not a matrix-and-offset transform");
    }
    m_Transform->SetCenter(initial->GetCenter());
    try
    {
      m_Transform->SetMatrix(initial->GetMatrix());
    }
    catch (const ExceptionObject &)
    {
      itkExceptionMacro("The initial transform's matrix cannot be represented by a " << m_Transform->GetNameOfClass());
    }
    m_Transform->SetTranslation(initial->GetTranslation());
    return;
  }
  using namespace MultiResolutionHillClimbingRegistrationDetail;
  const auto                               fixedCentre = GeometricCentre(m_FixedImage.GetPointer());
  const auto                               movingCentre = GeometricCentre(m_MovingImage.GetPointer());
  typename TransformType::InputPointType   centre;
  typename TransformType::OutputVectorType translation;
  for (unsigned int d = 0; d < ImageDimension; ++d)
  {
    centre[d] = fixedCentre[d];
    translation[d] = movingCentre[d] - fixedCentre[d];
  }
  m_Transform->SetCenter(centre);
  m_Transform->SetTranslation(translation);
}

template <typename TFixedImage, typename TMovingImage>
SizeValueType
MultiResolutionHillClimbingRegistration<TFixedImage, TMovingImage>::OptimizerEvaluations() const
{
  if (const auto * hill = dynamic_cast<const HillClimbingOptimizerType *>(m_Optimizer.GetPointer()))
  {
    return hill->GetNumberOfMetricEvaluations();
  }
  return m_Optimizer->GetCurrentIteration();
}

template <typename TFixedImage, typename TMovingImage>
void
MultiResolutionHillClimbingRegistration<TFixedImage, TMovingImage>::BeginLevel(unsigned int level)
{
  this->EndLevel();
  const unsigned int last = static_cast<unsigned int>(m_SamplingResolutions.size()) - 1;
  LevelReport        report;
  report.level = level;
  report.samplingResolution = m_SamplingResolutions[level];
  report.shrinkFactors = ComputeShrinkFactors(m_PreprocessedFixedImage->GetSpacing(), report.samplingResolution);
  report.smoothingSigma = m_Registration->GetSmoothingSigmasPerLevel()[level];
  report.initialStepLength = report.samplingResolution;
  report.minimumStepLength =
    level < last ? m_SamplingResolutions[level + 1] : m_SamplingResolutions[last] / m_FinalStepDivisor;
  const bool parzenStage = level == last && this->HasParzenStage();
  if (parzenStage)
  {
    // The nearest-bin climb stops where the Parzen stage starts, which refines instead.
    report.minimumStepLength =
      std::max(report.minimumStepLength, m_SamplingResolutions[last] / ParzenStageStartDivisor);
  }
  if (auto * hill = dynamic_cast<HillClimbingOptimizerType *>(m_Optimizer.GetPointer()))
  {
    hill->SetInitialStepLength(report.initialStepLength);
    hill->SetMinimumStepLength(report.minimumStepLength);
    hill->SetParabolicRefinementStep(level == last && !parzenStage && m_FinalRefinementDivisor > 0.0
                                       ? m_SamplingResolutions[last] / m_FinalRefinementDivisor
                                       : 0.0);
  }
  else if (auto * rsgd = dynamic_cast<RegularStepGradientDescentOptimizerv4<double> *>(m_Optimizer.GetPointer()))
  {
    rsgd->SetLearningRate(report.initialStepLength);
    rsgd->SetMinimumStepLength(report.minimumStepLength);
  }
  if (m_FinestLevelParzenWindow && !parzenStage)
  {
    // Another optimiser: the whole last level in Parzen windows.
    if (auto * histogramMetric = dynamic_cast<JointHistogramMetricType *>(m_Metric.GetPointer()))
    {
      histogramMetric->SetHistogramEstimation(level == last ? TsallisMetricv4Enums::HistogramEstimation::ParzenWindow
                                                            : m_MetricHistogramEstimation);
    }
  }
  m_LevelReports.push_back(report);
  m_LevelStartTime = MultiResolutionHillClimbingRegistrationDetail::Seconds();
}

template <typename TFixedImage, typename TMovingImage>
bool
MultiResolutionHillClimbingRegistration<TFixedImage, TMovingImage>::HasParzenStage() const
{
  return m_FinestLevelParzenWindow && dynamic_cast<const HillClimbingOptimizerType *>(m_Optimizer.GetPointer()) &&
         dynamic_cast<const JointHistogramMetricType *>(m_Metric.GetPointer()) &&
         m_SamplingResolutions.back() / m_FinalStepDivisor < m_SamplingResolutions.back() / ParzenStageStartDivisor;
}

template <typename TFixedImage, typename TMovingImage>
void
MultiResolutionHillClimbingRegistration<TFixedImage, TMovingImage>::RunParzenStage()
{
  // The finest level's images, virtual domain and transform are still the metric's: climb on from the result of
  // the nearest-bin climb with the continuous Parzen-window value.
  auto *             hill = dynamic_cast<HillClimbingOptimizerType *>(m_Optimizer.GetPointer());
  auto *             histogramMetric = dynamic_cast<JointHistogramMetricType *>(m_Metric.GetPointer());
  const unsigned int last = static_cast<unsigned int>(m_SamplingResolutions.size()) - 1;
  LevelReport        report = m_LevelReports.back();
  report.level = last + 1;
  report.initialStepLength = m_SamplingResolutions[last] / ParzenStageStartDivisor;
  report.minimumStepLength = m_SamplingResolutions[last] / m_FinalStepDivisor;
  report.stopCondition.clear();
  histogramMetric->SetHistogramEstimation(TsallisMetricv4Enums::HistogramEstimation::ParzenWindow);
  hill->SetInitialStepLength(report.initialStepLength);
  hill->SetMinimumStepLength(report.minimumStepLength);
  hill->SetParabolicRefinementStep(
    m_FinalRefinementDivisor > 0.0 ? m_SamplingResolutions[last] / m_FinalRefinementDivisor : 0.0);
  m_LevelReports.push_back(report);
  m_LevelStartTime = MultiResolutionHillClimbingRegistrationDetail::Seconds();
  m_Optimizer->StartOptimization();
  this->EndLevel();
}

template <typename TFixedImage, typename TMovingImage>
void
MultiResolutionHillClimbingRegistration<TFixedImage, TMovingImage>::EndLevel()
{
  if (m_LevelReports.empty() || !m_LevelReports.back().stopCondition.empty())
  {
    return;
  }
  LevelReport & report = m_LevelReports.back();
  report.seconds = MultiResolutionHillClimbingRegistrationDetail::Seconds() - m_LevelStartTime;
  report.finalValue = m_Optimizer->GetCurrentMetricValue();
  report.metricEvaluations = this->OptimizerEvaluations();
  if (const auto * hill = dynamic_cast<const HillClimbingOptimizerType *>(m_Optimizer.GetPointer()))
  {
    report.reusedMetricValues = hill->GetNumberOfReusedMetricValues();
  }
  report.iterations = m_Optimizer->GetCurrentIteration();
  report.stopCondition = m_Optimizer->GetStopConditionDescription();
  if (report.stopCondition.empty())
  {
    report.stopCondition = "(none given)";
  }
  report.parameters = m_Transform->GetParameters();
  m_NumberOfMetricEvaluations += report.metricEvaluations;
  m_NumberOfReusedMetricValues += report.reusedMetricValues;
  this->InvokeEvent(IterationEvent());
}

template <typename TFixedImage, typename TMovingImage>
void
MultiResolutionHillClimbingRegistration<TFixedImage, TMovingImage>::AddLevelContext(ExceptionObject & e) const
{
  if (m_LevelReports.empty() || !m_LevelReports.back().stopCondition.empty() || m_Transform.IsNull())
  {
    return; // not thrown inside a level
  }
  const LevelReport & report = m_LevelReports.back();
  const auto          moved = m_Transform->GetTranslation() - m_StartTranslation;
  std::ostringstream  context;
  context << e.GetDescription() << " (during level " << report.level + 1 << " of " << m_SamplingResolutions.size()
          << ", " << report.samplingResolution << " mm sampling, after " << this->OptimizerEvaluations()
          << " evaluations of the measure; the search had moved the transform's centre " << moved.GetNorm()
          << " mm from where it started)";
  e.SetDescription(context.str());
}

template <typename TFixedImage, typename TMovingImage>
void
MultiResolutionHillClimbingRegistration<TFixedImage, TMovingImage>::VerifySmoothable(const InternalImageType * image,
                                                                                     const char *              name,
                                                                                     unsigned int              level,
                                                                                     double sigma) const
{
  // ImageRegistrationMethodv4 smooths each level with a SmoothingRecursiveGaussianImageFilter, whose recursive
  // filters need at least 4 voxels along every axis; say so in terms of the schedule before the pyramid starts.
  constexpr SizeValueType minimumVoxels = 4;
  const auto              size = image->GetLargestPossibleRegion().GetSize();
  for (unsigned int d = 0; d < ImageDimension; ++d)
  {
    if (size[d] < minimumVoxels)
    {
      itkExceptionMacro("Level " << level + 1 << " of " << m_SamplingResolutions.size() << " ("
                                 << m_SamplingResolutions[level] << " mm sampling) smooths the images with a Gaussian "
                                 << "of sigma " << sigma << " mm, which needs at least " << minimumVoxels
                                 << " voxels along every axis, and the pre-processed " << name << " image has "
                                 << size[d] << " along axis " << d << " (" << size << " voxels of "
                                 << image->GetSpacing() << " mm): use a schedule whose levels are all its finest one "
                                 << "(no smoothing), or an image that covers more along that axis.");
    }
  }
}

template <typename TFixedImage, typename TMovingImage>
void
MultiResolutionHillClimbingRegistration<TFixedImage, TMovingImage>::VerifyFiniteIntensities(
  const InternalImageType * image, const char * name) const
{
  const float *       pixels = image->GetBufferPointer();
  const SizeValueType n = image->GetBufferedRegion().GetNumberOfPixels();
  for (SizeValueType i = 0; i < n; ++i)
  {
    if (!std::isfinite(pixels[i]))
    {
      itkExceptionMacro("The " << name << " image has " << (std::isnan(pixels[i]) ? "a NaN" : "an infinite")
                               << " intensity at index " << image->ComputeIndex(static_cast<OffsetValueType>(i))
                               << ": registration needs finite intensities everywhere (replace such voxels, or "
                                  "crop them away, first).");
    }
  }
}

template <typename TFixedImage, typename TMovingImage>
void
MultiResolutionHillClimbingRegistration<TFixedImage, TMovingImage>::Update()
{
  if (m_FixedImage.IsNull() || m_MovingImage.IsNull())
  {
    itkExceptionMacro("Both a fixed and a moving image are needed");
  }
  if (m_Metric.IsNull())
  {
    itkExceptionMacro("No metric was set");
  }
  if (m_Optimizer.IsNull())
  {
    itkExceptionMacro("No optimizer was set");
  }
  if (!(m_FinalStepDivisor >= 1.0) || !std::isfinite(m_FinalStepDivisor))
  {
    itkExceptionMacro("FinalStepDivisor must be at least 1, not " << m_FinalStepDivisor);
  }
  if (m_VoxelSize < 0.0 || !std::isfinite(m_VoxelSize) || m_FixedImageFWHM < 0.0 || m_MovingImageFWHM < 0.0 ||
      !std::isfinite(m_FixedImageFWHM) || !std::isfinite(m_MovingImageFWHM))
  {
    itkExceptionMacro("VoxelSize and the FWHMs must be finite and non-negative");
  }
  this->InvokeEvent(StartEvent());
  m_LevelReports.clear();
  m_NumberOfMetricEvaluations = 0;
  m_NumberOfReusedMetricValues = 0;

  // 1. Pre-processing, of float images (an input that is one already is used as it is, not copied).
  using namespace MultiResolutionHillClimbingRegistrationDetail;
  const InternalImagePointer fixed = ToInternalImage<InternalImageType>(m_FixedImage.GetPointer());
  const InternalImagePointer moving = ToInternalImage<InternalImageType>(m_MovingImage.GetPointer());
  // Smoothing would spread a NaN over its whole neighbourhood, so check the inputs before pre-processing, where
  // the voxel can still be named.
  VerifyFiniteIntensities(fixed, "fixed");
  VerifyFiniteIntensities(moving, "moving");
  m_PreprocessedFixedImage = this->Preprocess(fixed, m_FixedImageFWHM, moving->GetSpacing(), m_MovingImageFWHM);
  m_PreprocessedMovingImage = this->Preprocess(moving, m_MovingImageFWHM, fixed->GetSpacing(), m_FixedImageFWHM);

  // 2. Starting estimate.
  this->InitializeTransform();
  m_StartTranslation = m_Transform->GetTranslation();

  // 3. The pyramid.
  const unsigned int numberOfLevels = static_cast<unsigned int>(m_SamplingResolutions.size());
  m_Registration = RegistrationType::New();
  m_Registration->SetFixedImage(m_PreprocessedFixedImage);
  m_Registration->SetMovingImage(m_PreprocessedMovingImage);
  m_Registration->SetMetric(m_Metric);
  m_Registration->SetOptimizer(m_Optimizer);
  m_Registration->SetInitialTransform(m_Transform);
  m_Registration->InPlaceOn();
  m_Registration->SetNumberOfLevels(numberOfLevels);
  const auto spacing = m_PreprocessedFixedImage->GetSpacing();
  double     finestSpacing = spacing[0];
  for (unsigned int d = 1; d < ImageDimension; ++d)
  {
    finestSpacing = std::min(finestSpacing, spacing[d]);
  }
  typename RegistrationType::SmoothingSigmasArrayType sigmas(numberOfLevels);
  for (unsigned int l = 0; l < numberOfLevels; ++l)
  {
    const auto factors = ComputeShrinkFactors(spacing, m_SamplingResolutions[l]);
    typename RegistrationType::ShrinkFactorsPerDimensionContainerType shrink;
    for (unsigned int d = 0; d < ImageDimension; ++d)
    {
      shrink[d] = factors[d];
    }
    m_Registration->SetShrinkFactorsPerDimension(l, shrink);
    sigmas[l] = ComputeSmoothingSigma(m_SamplingResolutions[l], finestSpacing);
    if (sigmas[l] > 0.0)
    {
      this->VerifySmoothable(m_PreprocessedFixedImage, "fixed", l, sigmas[l]);
      this->VerifySmoothable(m_PreprocessedMovingImage, "moving", l, sigmas[l]);
    }
  }
  m_Registration->SetSmoothingSigmasPerLevel(sigmas);
  m_Registration->SmoothingSigmasAreSpecifiedInPhysicalUnitsOn();

  // 4. Steps in mm: scales from physical shifts, per-level steps from MultiResolutionIterationEvent.
  using ScalesType = RegistrationParameterScalesFromPhysicalShift<MetricType>;
  auto scales = ScalesType::New();
  scales->SetMetric(m_Metric);
  m_Optimizer->SetScalesEstimator(scales);
  m_Optimizer->SetDoEstimateScales(true);
  m_Registration->AddObserver(MultiResolutionIterationEvent(),
                              [this](const EventObject &) { this->BeginLevel(m_Registration->GetCurrentLevel()); });

  // FinestLevelParzenWindow changes the metric's histogram estimation per level: restore the caller's afterwards,
  // also when the registration throws.
  auto * histogramMetric = dynamic_cast<JointHistogramMetricType *>(m_Metric.GetPointer());
  if (histogramMetric != nullptr)
  {
    m_MetricHistogramEstimation = histogramMetric->GetHistogramEstimation();
  }
  const auto restoreHistogramEstimation = [this, histogramMetric] {
    if (histogramMetric != nullptr)
    {
      histogramMetric->SetHistogramEstimation(m_MetricHistogramEstimation);
    }
  };
  try
  {
    m_Registration->Update();
    this->EndLevel();
    if (this->HasParzenStage())
    {
      this->RunParzenStage();
    }
    // The value (and any entropies the metric keeps) at the final transform, finest level.
    m_FinalMetricValue = m_Metric->GetValue();
  }
  catch (ExceptionObject & e)
  {
    restoreHistogramEstimation();
    this->AddLevelContext(e);
    throw;
  }
  catch (...)
  {
    restoreHistogramEstimation();
    throw;
  }
  restoreHistogramEstimation();
  this->InvokeEvent(EndEvent());
}

template <typename TFixedImage, typename TMovingImage>
void
MultiResolutionHillClimbingRegistration<TFixedImage, TMovingImage>::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "FixedImage: " << m_FixedImage.GetPointer() << std::endl;
  os << indent << "MovingImage: " << m_MovingImage.GetPointer() << std::endl;
  os << indent << "Metric: " << m_Metric.GetPointer() << std::endl;
  os << indent << "Optimizer: " << m_Optimizer.GetPointer() << std::endl;
  os << indent << "Transform: " << m_Transform.GetPointer() << std::endl;
  os << indent << "TransformKind: " << m_TransformKind << std::endl;
  os << indent << "InitialTransform: " << m_InitialTransform.GetPointer() << std::endl;
  os << indent << "SamplingResolutions:";
  for (double r : m_SamplingResolutions)
  {
    os << ' ' << r;
  }
  os << std::endl;
  os << indent << "FinalStepDivisor: " << m_FinalStepDivisor << std::endl;
  os << indent << "ResampleToCubicVoxels: " << m_ResampleToCubicVoxels << std::endl;
  os << indent << "VoxelSize: " << m_VoxelSize << std::endl;
  os << indent << "MatchedBorderExclusion: " << m_MatchedBorderExclusion << std::endl;
  os << indent << "FinalRefinementDivisor: " << m_FinalRefinementDivisor << std::endl;
  os << indent << "QuadratureResolution: " << m_QuadratureResolution << std::endl;
  os << indent << "BlurToMatch: " << m_BlurToMatch << std::endl;
  os << indent << "FinestLevelParzenWindow: " << m_FinestLevelParzenWindow << std::endl;
  os << indent << "FixedImageFWHM: " << m_FixedImageFWHM << std::endl;
  os << indent << "MovingImageFWHM: " << m_MovingImageFWHM << std::endl;
  os << indent << "PreprocessedFixedImage: " << m_PreprocessedFixedImage.GetPointer() << std::endl;
  os << indent << "PreprocessedMovingImage: " << m_PreprocessedMovingImage.GetPointer() << std::endl;
  os << indent << "Registration: " << m_Registration.GetPointer() << std::endl;
  os << indent << "LevelReports: " << m_LevelReports.size() << std::endl;
  os << indent << "LevelStartTime: " << m_LevelStartTime << std::endl;
  os << indent << "FinalMetricValue: " << m_FinalMetricValue << std::endl;
  os << indent << "NumberOfMetricEvaluations: " << m_NumberOfMetricEvaluations << std::endl;
  os << indent << "NumberOfReusedMetricValues: " << m_NumberOfReusedMetricValues << std::endl;
}
} // namespace itk

#endif
