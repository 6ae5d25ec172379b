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
#ifndef itkMultiResolutionHillClimbingRegistration_h
#define itkMultiResolutionHillClimbingRegistration_h

#include "itkHillClimbingOptimizerv4.h"
#include "itkImageRegistrationMethodv4.h"
#include "itkImageToImageMetricv4.h"
#include "itkMatrixOffsetTransformBase.h"
#include "itkMultiResolutionHillClimbingRegistrationEnums.h"
#include "itkTsallisJointHistogramImageToImageMetricv4.h"
#include "itkObject.h"
#include "itkTsallisRegistrationMacro.h"

#include <string>
#include <vector>

namespace itk
{
/** \class MultiResolutionHillClimbingRegistration
 * \brief The registration pipeline of Amaral-Silva et al.: pre-processing, a Gaussian pyramid at given sampling
 * resolutions, and a multi-resolution hill climber, built on ImageRegistrationMethodv4.
 *
 * Update() runs, in order:
 * -# Pre-processing of both images, as float images (a float input is read in place, not copied; the inputs are not
 *    modified):
 *    - optional resolution matching (only when both FixedImageFWHM and MovingImageFWHM are positive): along every
 *      image axis d the effective resolution of an image is \f$e_d = \max(\mathrm{FWHM}, s_d)\f$ (a voxel cannot
 *      resolve less than its size; \f$\sqrt{\mathrm{FWHM}^2 + s_d^2}\f$ with QuadratureResolution), the target
 *      is the broader of the two, \f$t_d = \max(e^F_d, e^M_d)\f$, and each image is blurred by
 *      GaussianResolutionMatchingImageFilter from \f$e_d\f$ to \f$t_d\f$ (so only the sharper modality is
 *      blurred, e.g. the MR to the PET's 8.5 mm). The per-axis rule assumes the two images' axes are roughly
 *      parallel, as they are for scanners' axial volumes;
 *    - resampling to cubic voxels of size \f$v\f$ (VoxelSize, by default the finest sampling resolution) with
 *      ResampleToCubicVoxelsImageFilter (trilinear when upsampling, Gaussian blur before downsampling).
 * -# The starting estimate: the given InitialTransform copied into the optimised transform, or, without one, the
 *    image centres aligned with no rotation (what CenteredTransformInitializer::GeometryOn() computes): centre of
 *    rotation at the fixed image's geometric centre, translation = moving centre - fixed centre.
 * -# ImageRegistrationMethodv4 with one level per sampling resolution \f$r_l\f$ (SamplingResolutions,
 *    default 6, 3, 1.5 mm). Level l samples the fixed image (the virtual domain) with shrink factors
 *    \f$\max(1, \mathrm{round}(r_l / v_d))\f$ per axis, \f$v_d\f$ being the pre-processed fixed image's spacing,
 *    and smooths both images with a Gaussian of standard deviation
 *    \f[ \sigma_l = \frac{\sqrt{\max(0, r_l^2 - v^2)}}{2\sqrt{2\ln 2}} \quad \text{(mm)}, \f]
 *    so that an image of resolution \f$v\f$ gets resolution (FWHM) \f$r_l\f$ before being sampled every
 *    \f$r_l\f$ mm: a Gaussian pyramid whose level l has \f$r_l\f$ sampling and \f$r_l\f$ resolution, the paper's
 *    "6x6x6 mm" down to "1.5x1.5x1.5 mm". Using ITK's own pyramid (rather than resampling the images per level)
 *    keeps the method a plain ImageRegistrationMethodv4 that users can observe and extend; with cubic voxels of
 *    size \f$r_{\mathrm{last}}\f$ and resolutions that are integer multiples of it (6, 3, 1.5) the shrink
 *    factors are exact (4, 2, 1).
 * -# The optimiser (by default HillClimbingOptimizerv4 with step reduction 0.5) gets, from an observer of
 *    MultiResolutionIterationEvent (which ImageRegistrationMethodv4 invokes before each level's
 *    StartOptimization()), InitialStepLength \f$= r_l\f$ and MinimumStepLength \f$= r_{l+1}\f$, or
 *    \f$r_{\mathrm{last}} / \f$FinalStepDivisor (default 256) at the last level: the paper's "started at
 *    6x6x6 mm with step 6 mm and terminated at 1.5x1.5x1.5 mm and step 1.50/256 mm". Steps are in mm because the
 *    parameter scales come from RegistrationParameterScalesFromPhysicalShift (re-estimated at every level). A
 *    RegularStepGradientDescentOptimizerv4 given instead gets the same schedule as LearningRate and
 *    MinimumStepLength; other optimisers are used as configured.
 *
 * The result, GetTransform(), maps fixed-image physical points to moving-image physical points (ITK's
 * convention: resampling the moving image with it onto the fixed grid aligns the two). The transform is rigid by
 * default (Euler3DTransform in 3D, Euler2DTransform in 2D); VersorRigid3DTransform (Rigid2DTransform in 2D),
 * Similarity and Affine transforms are selectable with SetTransformKind(), or any MatrixOffsetTransformBase with
 * SetTransform().
 *
 * After every level the object invokes an IterationEvent; GetLevelReports().back() then describes that level
 * (resolution, steps, value, metric evaluations, time, stop condition). StartEvent and EndEvent bracket Update().
 *
 * The metric must be set (any v4 image metric of the internal float images, e.g. from TsallisMetricFactory).
 *
 * \par References
 * H. T. Amaral-Silva, L. O. Murta-Jr, P. M. Azevedo-Marques, L. Wichert-Ana, V. B. S. Prasath, C. Studholme,
 * "Validation of Tsallis Entropy In Inter-Modality Neuroimage Registration", section "Registration algorithm".
 *
 * C. Studholme, D. L. G. Hill, D. J. Hawkes, "Automated three-dimensional registration of magnetic resonance and
 * positron emission tomography brain images by multiresolution optimization of voxel similarity measures",
 * Medical Physics 24(1) (1997) 25-35.
 *
 * \sa HillClimbingOptimizerv4, ResampleToCubicVoxelsImageFilter, GaussianResolutionMatchingImageFilter
 * \ingroup TsallisRegistration
 */
template <typename TFixedImage, typename TMovingImage = TFixedImage>
class ITK_TEMPLATE_EXPORT MultiResolutionHillClimbingRegistration : public Object
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(MultiResolutionHillClimbingRegistration);

  using Self = MultiResolutionHillClimbingRegistration;
  using Superclass = Object;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkOverrideGetNameOfClassMacro(MultiResolutionHillClimbingRegistration);

  static constexpr unsigned int ImageDimension = TFixedImage::ImageDimension;
  static_assert(TMovingImage::ImageDimension == ImageDimension, "fixed and moving images need the same dimension");

  using FixedImageType = TFixedImage;
  using MovingImageType = TMovingImage;
  /** The pre-processed images, the metric's and the registration method's image type. */
  using InternalImageType = Image<float, ImageDimension>;
  using InternalImagePointer = typename InternalImageType::Pointer;

  using TransformType = MatrixOffsetTransformBase<double, ImageDimension, ImageDimension>;
  using TransformPointer = typename TransformType::Pointer;
  using InitialTransformType = Transform<double, ImageDimension, ImageDimension>;
  using MetricType = ImageToImageMetricv4<InternalImageType, InternalImageType, InternalImageType, double>;
  /** The initial step of the Parzen stage of FinestLevelParzenWindow: the finest resolution over this. */
  static constexpr double ParzenStageStartDivisor = 16.0;

  /** The metrics whose histogram estimation FinestLevelParzenWindow switches. */
  using JointHistogramMetricType =
    TsallisJointHistogramImageToImageMetricv4<InternalImageType, InternalImageType, InternalImageType, double>;
  using OptimizerType = ObjectToObjectOptimizerBaseTemplate<double>;
  using HillClimbingOptimizerType = HillClimbingOptimizerv4Template<double>;
  using RegistrationType =
    ImageRegistrationMethodv4<InternalImageType, InternalImageType, TransformType, InternalImageType>;
  using ParametersType = typename TransformType::ParametersType;

  /** The transforms SetTransformKind() creates (see MultiResolutionHillClimbingRegistrationEnums). */
  using TransformKind = MultiResolutionHillClimbingRegistrationEnums::TransformKind;

  /** What happened at one level of the pyramid. */
  struct LevelReport
  {
    unsigned int              level{ 0 };
    double                    samplingResolution{ 0.0 }; ///< r_l, mm
    std::vector<unsigned int> shrinkFactors;             ///< per axis of the fixed image
    double                    smoothingSigma{ 0.0 };     ///< mm
    double                    initialStepLength{ 0.0 };  ///< mm
    double                    minimumStepLength{ 0.0 };  ///< mm
    double                    finalValue{ 0.0 };         ///< optimiser's value at the end of the level
    SizeValueType             metricEvaluations{ 0 };
    SizeValueType             reusedMetricValues{ 0 }; ///< of metricEvaluations, values reused, not evaluated
    SizeValueType             iterations{ 0 };
    double                    seconds{ 0.0 };
    std::string               stopCondition;
    ParametersType            parameters; ///< transform parameters at the end of the level
  };

  itkSetConstObjectMacro(FixedImage, FixedImageType);
  itkGetConstObjectMacro(FixedImage, FixedImageType);
  itkSetConstObjectMacro(MovingImage, MovingImageType);
  itkGetConstObjectMacro(MovingImage, MovingImageType);

  /** The similarity measure (required). */
  itkSetObjectMacro(Metric, MetricType);
  itkGetModifiableObjectMacro(Metric, MetricType);

  /** The optimiser; by default a HillClimbingOptimizerv4 with step reduction 0.5. */
  itkSetObjectMacro(Optimizer, OptimizerType);
  itkGetModifiableObjectMacro(Optimizer, OptimizerType);

  /** The transform to optimise (its type is kept); by default one of TransformKind is created at Update(). */
  itkSetObjectMacro(Transform, TransformType);
  itkGetModifiableObjectMacro(Transform, TransformType);

  /** Which transform Update() creates when none was set. Default Rigid. */
  itkSetEnumMacro(TransformKind, TransformKind);
  itkGetEnumMacro(TransformKind, TransformKind);

  /** Creates a transform of the given kind (identity). */
  static TransformPointer
  CreateTransform(TransformKind kind);

  /** Optional starting estimate (fixed -> moving), copied into the optimised transform; it must be a
   * MatrixOffsetTransformBase whose matrix the optimised transform can represent (a rotation for rigid ones). */
  itkSetConstObjectMacro(InitialTransform, InitialTransformType);
  itkGetConstObjectMacro(InitialTransform, InitialTransformType);

  /** A schedule of the pipeline: the pyramid's sampling resolutions (mm, coarsest first), the last level's final
   * step (finest resolution / finalStepDivisor) and the edge of the cubic voxels of the pre-processing (0: the
   * finest resolution). */
  struct Schedule
  {
    std::string         name;
    std::vector<double> samplingResolutions;
    double              finalStepDivisor{ 256.0 };
    double              voxelSize{ 0.0 };
    double              matchedBorderExclusion{ 0.0 };
    double              finalRefinementDivisor{ 0.0 };
    bool                quadratureResolution{ false };
    bool                blurToMatch{ true };
    bool                finestLevelParzenWindow{ false };
  };

  /** The named schedules:
   * - "paper" (the default): 6, 3, 1.5 mm, final step 1.5/256 mm, 1.5 mm voxels, no border exclusion, no
   *   refinement; the paper's, whose capture range the validation study measures;
   * - "fast": in 3D 4, 3 mm, final step 3/32 mm, 3 mm voxels (a quarter to an eighth of the paper's samples at
   *   its last level, and three fewer halvings of the last step); in 2D 4, 1.5 mm, final step 1.5/32 mm, 1.5 mm
   *   pixels, because a 2 mm grid leaves a 256 x 256 mm slice 16384 samples for the 4096 cells of a 64 x 64 joint
   *   histogram. Both take voxel sizes into the effective resolution in quadrature (QuadratureResolution), do not
   *   blur the sharper image when resolutions are given (BlurToMatch off), leave out no border
   *   (MatchedBorderExclusion 0), and end with a parabolic refinement over a quarter of the finest resolution
   *   (FinalRefinementDivisor 4), after a Parzen-window stage from finest/16 mm (FinestLevelParzenWindow);
   * - "accurate": the paper's levels and steps (6, 3, 1.5 mm, final step 1.5/256 mm), no matching blur and no border
   *   exclusion, a Parzen-window stage from 1.5/16 mm (FinestLevelParzenWindow) and the parabolic refinement over
   *   1.5/4 mm.
   * Neither fast nor accurate uses the images' FWHMs (SetFixedImageFWHM, SetMovingImageFWHM) unless BlurToMatch or
   * MatchedBorderExclusion is set: their results do not depend on an assumed PET resolution.
   * The fast and accurate values were chosen on phantoms of four generators (colin-rire, fuzzy, modern, inia), each
   * value the one whose worst ratio to elastix's error over the generators was the smallest, and then measured on a
   * fifth that no choice was made on (itk-head): see the README's "Accuracy across phantom generators".
   * Throws itk::ExceptionObject for any other name. */
  static Schedule
  GetPresetSchedule(const std::string & name);

  /** The names GetPresetSchedule() accepts, "paper" first. */
  static std::vector<std::string>
  GetPresetScheduleNames();

  /** The name of the preset whose resolutions, final step divisor and voxel size the given schedule has (its own
   * name is not looked at), or "custom". */
  static std::string
  GetPresetScheduleName(const Schedule & schedule);

  /** Sets SamplingResolutions, FinalStepDivisor and VoxelSize from a schedule (checked as each setter checks). */
  void
  SetSchedule(const Schedule & schedule);

  /** The current SamplingResolutions, FinalStepDivisor and VoxelSize, named after the preset they equal, or
   * "custom". */
  Schedule
  GetSchedule() const;

  /** Sets the schedule of the named preset, SetSchedule(GetPresetSchedule(name)), for callers that choose a preset
   * by name (Python, command lines). Throws itk::ExceptionObject for a name GetPresetScheduleNames() lacks, and
   * then changes nothing. */
  void
  SetPresetSchedule(const std::string & name)
  {
    this->SetSchedule(GetPresetSchedule(name));
  }

  /** The name of the preset the current schedule equals, or "custom" (GetSchedule().name). */
  std::string
  GetScheduleName() const
  {
    return this->GetSchedule().name;
  }

  /** Sampling resolutions of the pyramid, coarsest first, in mm; positive and non-increasing. Default 6, 3, 1.5. */
  void
  SetSamplingResolutions(const std::vector<double> & resolutions);
  const std::vector<double> &
  GetSamplingResolutions() const
  {
    return m_SamplingResolutions;
  }

  /** The last level's minimum step is the finest resolution divided by this. Default 256. */
  itkSetMacro(FinalStepDivisor, double);
  itkGetConstMacro(FinalStepDivisor, double);

  /** The effective resolution of an image along axis d for resolution matching: off (default, the paper's)
   * \f$e_d = \max(\mathrm{FWHM}, s_d)\f$; on \f$e_d = \sqrt{\mathrm{FWHM}^2 + s_d^2}\f$, the voxel's own
   * response (a slice profile of width \f$s_d\f$) taken as a Gaussian of FWHM \f$s_d\f$ and added in quadrature.
   * For a PET of 8.5 mm FWHM and 8 mm slices that is 11.7 mm along z instead of 8.5 mm. */
  itkSetMacro(QuadratureResolution, bool);
  itkGetConstMacro(QuadratureResolution, bool);
  itkBooleanMacro(QuadratureResolution);

  /** After resolution matching, the voxels of a blurred image closer to one of its faces than this many sigmas of
   * the matching blur (per axis, \f$\lceil k\sigma_d / s_d \rceil\f$ voxels) are left out of the registration,
   * along every axis that keeps at least half its voxels. The blur there used intensities beyond the image (ITK's
   * zero-flux boundary), which the other, truly blurred modality does not show; on the phantom's thin MR slab
   * (26 slices of 4 mm, blurred to PET resolution) those end slices pull the PET about 1 mm along z.
   * Default 0 (off, the paper's); must be finite and >= 0. Images that resolution matching would not blur are not
   * cropped; with BlurToMatch off, the sharper image is cropped by the same margin without being blurred. */
  void
  SetMatchedBorderExclusion(double sigmas);
  itkGetConstMacro(MatchedBorderExclusion, double);

  /** Whether resolution matching blurs the sharper image (default on, the paper's). Off, the images keep their own
   * resolutions, and resolution matching only decides the border that MatchedBorderExclusion leaves out of the
   * sharper image: the margin \f$\lceil k\sigma_d / s_d \rceil\f$ of the blur that would have matched it, where the
   * blurrier image's values depend on anatomy beyond the sharper image's field of view (a thin MR slab against a
   * PET of 12 mm axial resolution). Measured on the validation corpus (README, "Accuracy across phantom
   * generators"): for PET the Gaussian blur of the MR biases the optimum by about 1 mm, mostly along the slab's axis,
   * the more so the more the assumed PET FWHM overestimates the real one. */
  itkSetMacro(BlurToMatch, bool);
  itkGetConstMacro(BlurToMatch, bool);
  itkBooleanMacro(BlurToMatch);

  /** Whether the last level ends with the joint histogram estimated in Parzen windows (default off, the paper's
   * nearest bins). It applies to the metrics of this module that estimate a joint histogram
   * (TsallisJointHistogramImageToImageMetricv4 and its subclasses: mi, nmi, mit, nmit, ecc); other metrics are not
   * changed, and the metric's own HistogramEstimation is restored after Update(). With nearest bins the value is
   * piecewise constant in the parameters: at the finest level, where the steps become a fraction of a voxel, the
   * climb stops on one of the plateaus around the optimum, on noisy PET up to 2 mm from it on the validation
   * corpus. The cubic B-spline window makes the value continuous, so that the finest steps and the parabolic
   * refinement follow the measure's real slope; an evaluation costs about 3.5 times a nearest-bin one.
   * With HillClimbingOptimizerv4 and a final step below \f$r_{\mathrm{last}}/16\f$, the last level climbs with
   * nearest bins down to the step \f$r_{\mathrm{last}}/16\f$ and a Parzen stage follows (an extra LevelReport,
   * level number = number of levels) from that step down to the final step, with the parabolic refinement;
   * otherwise the whole last level uses Parzen windows. FinalMetricValue is then the Parzen-window value. */
  itkSetMacro(FinestLevelParzenWindow, bool);
  itkGetConstMacro(FinestLevelParzenWindow, bool);
  itkBooleanMacro(FinestLevelParzenWindow);

  /** When positive and the optimiser is a HillClimbingOptimizerv4, the last level ends with the optimiser's
   * parabolic refinement over \f$\pm r_{\mathrm{last}} / D\f$ mm (HillClimbingOptimizerv4::
   * SetParabolicRefinementStep()); earlier levels never refine. Default 0 (off, the paper's); must be finite and
   * >= 0. */
  void
  SetFinalRefinementDivisor(double divisor);
  itkGetConstMacro(FinalRefinementDivisor, double);

  /** Resample both images to cubic voxels before registering. Default on. */
  itkSetMacro(ResampleToCubicVoxels, bool);
  itkGetConstMacro(ResampleToCubicVoxels, bool);
  itkBooleanMacro(ResampleToCubicVoxels);

  /** Edge of the cubic voxels, mm; 0 (default) means the finest sampling resolution. */
  itkSetMacro(VoxelSize, double);
  itkGetConstMacro(VoxelSize, double);

  /** Resolutions (impulse-response FWHM, mm) of the two images; resolution matching runs only when both are
   * positive. Default 0 (no matching). Typical: MR 1, CT 1, PET 8.5. */
  itkSetMacro(FixedImageFWHM, double);
  itkGetConstMacro(FixedImageFWHM, double);
  itkSetMacro(MovingImageFWHM, double);
  itkGetConstMacro(MovingImageFWHM, double);

  /** Runs pre-processing and registration. Throws itk::ExceptionObject on bad input or a failing metric. */
  void
  Update();

  /** After Update(): the final transform, fixed -> moving (the optimised transform itself). */
  const TransformType *
  GetOutputTransform() const
  {
    return m_Transform.GetPointer();
  }

  /** After Update(): the metric value at the final transform at the finest level (one extra evaluation, so that
   * entropies a metric reports after GetValue() belong to the final transform). */
  itkGetConstMacro(FinalMetricValue, double);

  /** After Update(): metric values used by all levels (the final extra evaluation not included). */
  itkGetConstMacro(NumberOfMetricEvaluations, SizeValueType);

  /** After Update(): of GetNumberOfMetricEvaluations(), the values the hill climber reused from an earlier
   * evaluation at the same parameters (HillClimbingOptimizerv4::SetReuseMetricValues(), on for the default
   * optimiser) instead of evaluating the metric; the path and the result do not change. */
  itkGetConstMacro(NumberOfReusedMetricValues, SizeValueType);

  const std::vector<LevelReport> &
  GetLevelReports() const
  {
    return m_LevelReports;
  }

  /** After Update(): the pre-processed images the metric compared. */
  itkGetModifiableObjectMacro(PreprocessedFixedImage, InternalImageType);
  itkGetModifiableObjectMacro(PreprocessedMovingImage, InternalImageType);

  /** After Update(): the ImageRegistrationMethodv4 that ran. */
  itkGetModifiableObjectMacro(Registration, RegistrationType);

  /** Shrink factors of a fixed image of this spacing for sampling resolution r: max(1, round(r / s_d)). */
  static std::vector<unsigned int>
  ComputeShrinkFactors(const typename InternalImageType::SpacingType & spacing, double resolution);

  /** Smoothing sigma (mm) taking an image of resolution voxelSize to resolution r. */
  static double
  ComputeSmoothingSigma(double resolution, double voxelSize);

protected:
  MultiResolutionHillClimbingRegistration();
  ~MultiResolutionHillClimbingRegistration() override = default;

  void
  PrintSelf(std::ostream & os, Indent indent) const override;

private:
  /** Throws, naming the first voxel, when the image has a NaN or infinite intensity. */
  void
  VerifyFiniteIntensities(const InternalImageType * image, const char * name) const;

  /** max(fwhm, spacing), or sqrt(fwhm^2 + spacing^2) with QuadratureResolution. */
  double
  EffectiveResolution(double fwhm, double spacing) const;
  /** The image without the border MatchedBorderExclusion leaves out, for these matching sigmas (mm). */
  InternalImagePointer
  ExcludeBorder(InternalImageType * image, const FixedArray<double, ImageDimension> & sigmas) const;
  InternalImagePointer
  Preprocess(const InternalImageType * image, double ownFWHM, const typename InternalImageType::SpacingType & other,
             double otherFWHM) const;
  void
  InitializeTransform();
  void
  BeginLevel(unsigned int level);
  void
  EndLevel();

  /** FinestLevelParzenWindow with the hill climber and a final step below the Parzen stage's first step. */
  bool
  HasParzenStage() const;

  /** The Parzen stage after the last level (FinestLevelParzenWindow). */
  void
  RunParzenStage();
  SizeValueType
  OptimizerEvaluations() const;

  /** Throws, naming the level, the image and the axis, when the pyramid's smoothing at that level could not run on
   * the image (fewer than 4 voxels along an axis). */
  void
  VerifySmoothable(const InternalImageType * image, const char * name, unsigned int level, double sigma) const;

  /** Appends to the description of an exception thrown inside a level which level it was, after how many
   * evaluations, and how far the search had moved the transform's centre from its start: a search that wandered out
   * of the images' overlap (a level too coarse for the images) then says so. */
  void
  AddLevelContext(ExceptionObject & e) const;

  typename FixedImageType::ConstPointer       m_FixedImage;
  typename MovingImageType::ConstPointer      m_MovingImage;
  typename MetricType::Pointer                m_Metric;
  typename OptimizerType::Pointer             m_Optimizer;
  TransformPointer                            m_Transform;
  TransformKind                               m_TransformKind{ TransformKind::Rigid };
  typename InitialTransformType::ConstPointer m_InitialTransform;
  std::vector<double>                         m_SamplingResolutions{ 6.0, 3.0, 1.5 };
  double                                      m_FinalStepDivisor{ 256.0 };
  bool                                        m_ResampleToCubicVoxels{ true };
  double                                      m_VoxelSize{ 0.0 };
  double                                      m_MatchedBorderExclusion{ 0.0 };
  double                                      m_FinalRefinementDivisor{ 0.0 };
  bool                                        m_QuadratureResolution{ false };
  bool                                        m_BlurToMatch{ true };
  bool                                        m_FinestLevelParzenWindow{ false };
  double                                      m_FixedImageFWHM{ 0.0 };
  double                                      m_MovingImageFWHM{ 0.0 };

  InternalImagePointer                      m_PreprocessedFixedImage;
  InternalImagePointer                      m_PreprocessedMovingImage;
  typename RegistrationType::Pointer        m_Registration;
  std::vector<LevelReport>                  m_LevelReports;
  double                                    m_LevelStartTime{ 0.0 };
  double                                    m_FinalMetricValue{ 0.0 };
  typename TransformType::OutputVectorType  m_StartTranslation{};
  TsallisMetricv4Enums::HistogramEstimation m_MetricHistogramEstimation{
    TsallisMetricv4Enums::HistogramEstimation::NearestBin
  };
  SizeValueType m_NumberOfMetricEvaluations{ 0 };
  SizeValueType m_NumberOfReusedMetricValues{ 0 };
};
} // namespace itk

#ifndef ITK_MANUAL_INSTANTIATION
#  include "itkMultiResolutionHillClimbingRegistration.hxx"
#endif

#endif
