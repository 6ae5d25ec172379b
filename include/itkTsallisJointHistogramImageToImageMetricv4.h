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
#ifndef itkTsallisJointHistogramImageToImageMetricv4_h
#define itkTsallisJointHistogramImageToImageMetricv4_h

#include "itkImageToImageMetricv4.h"
#include "itkMultiThreaderBase.h"
#include "itkTsallisEntropy.h"
#include "itkTsallisMetricv4Enums.h"

#include <cstdint>
#include <type_traits>
#include <vector>

namespace itk
{
/** \class TsallisJointHistogramImageToImageMetricv4
 * \brief Joint-histogram machinery shared by the Tsallis information metrics.
 *
 * The joint histogram \f$n(a,b)\f$ of fixed intensity bin \f$a\f$ and moving intensity bin \f$b\f$ is built over
 * the overlap: every virtual-domain sample (all voxels of the virtual domain, or the sampled point set) whose
 * fixed point is valid (inside the fixed image and the fixed mask) and whose mapped moving point lies inside
 * the moving image (continuous index in \f$[-\frac12, N_d - \frac12)\f$ along every axis, as for ITK's
 * interpolators) and inside the moving mask. With \f$N = \sum n\f$, \f$p(a,b) = n(a,b)/N\f$ and the marginals
 * \f$p_A, p_B\f$ give the entropies \f$S_q(A), S_q(B), S_q(A,B)\f$ (see TsallisEntropy).
 *
 * Bin mapping: the bins of each image span that image's intensity range \f$[v_{min}, v_{max}]\f$ over the whole
 * image (computed in Initialize(), masks ignored): \f$a = \lfloor (v - v_{min}) / (v_{max} - v_{min}) \cdot
 * n_{bins} \rfloor\f$ clamped to \f$[0, n_{bins} - 1]\f$.
 *
 * The moving value at a mapped point is always obtained by trilinear (bilinear in 2D) interpolation of the moving
 * image, the paper's choice, computed by this class together with its exact gradient; the moving interpolator of
 * the base class must therefore be a LinearInterpolateImageFunction (the default). Fixed values at virtual points
 * that are not fixed voxels use the fixed interpolator.
 *
 * Histogram estimation (TsallisMetricv4Enums::HistogramEstimation):
 * - NearestBin (default): each sample adds 1 to one bin pair; integer per-work-unit histograms are summed, so the
 *   value is bit-identical for any number of work units. The value is piecewise constant in the parameters, so it
 *   has no useful derivative: GetDerivative() and GetValueAndDerivative() throw an itk::ExceptionObject in this
 *   mode. Use it with a value-only optimiser such as HillClimbingOptimizerv4.
 * - ParzenWindow: the fixed value falls in one bin, the moving value \f$m\f$ is spread with a cubic B-spline
 *   \f$\beta^3\f$ over four bins centred on \f$c = (m - m_{min})/(m_{max}-m_{min})\, n_{bins} - \frac12\f$; the
 *   moving axis carries two padding bins on each side (\f$n_{bins}+4\f$ bins). The value is differentiable and
 *   \f[ \frac{\partial F}{\partial \mu} = \frac1N \sum_x \sum_b \frac{\partial F}{\partial p(a_x,b)}
 *       \frac{d\beta^3(b - c(x))}{d m}\, \nabla m(x) \cdot \frac{\partial T(x)}{\partial \mu}. \f]
 *
 * Affine transforms (MatrixOffsetTransformBase: rigid, similarity, affine; TranslationTransform; IdentityTransform;
 * and CompositeTransforms of these, which is what ImageRegistrationMethodv4 hands to its metric) on a dense
 * virtual domain without masks take a fast path: no virtual call per voxel, the mapped fixed and moving continuous
 * indices are stepped along rows (each row clipped to the range that maps inside the images), fixed values are
 * read directly when the virtual grid is the fixed grid and interpolated linearly otherwise (shrunk pyramid
 * levels), and the transform Jacobian, which is affine in the point for these transforms, is applied once per
 * evaluation instead of once per voxel. Every other configuration (any other transform, masks, sampled point
 * sets, local-support transforms) uses a general path with the same results up to rounding.
 *
 * Errors: q <= 0 or not finite, fewer than 2 bins, images with NaN or infinite intensities, constant images
 * (zero entropy: the measure has no information about alignment), a moving interpolator that is not linear, and
 * evaluations in which no sample lies in the overlap (no overlap under the current transform, or an empty mask)
 * throw an itk::ExceptionObject with a message saying which.
 *
 * After every evaluation GetFixedEntropy(), GetMovingEntropy(), GetJointEntropy() (of index q) and
 * GetNumberOfValidPoints() describe the histogram that produced the value.
 *
 * \par References
 * H. T. Amaral-Silva, L. O. Murta-Jr, P. M. Azevedo-Marques, L. Wichert-Ana, V. B. S. Prasath, C. Studholme,
 * "Validation of Tsallis Entropy In Inter-Modality Neuroimage Registration" (Registration algorithm section).
 * D. Mattes et al., "PET-CT image registration in the chest using free-form deformations", IEEE TMI 22 (2003).
 *
 * \ingroup TsallisRegistration
 */
template <typename TFixedImage, typename TMovingImage = TFixedImage, typename TVirtualImage = TFixedImage,
          typename TInternalComputationValueType = double,
          typename TMetricTraits =
            DefaultImageToImageMetricTraitsv4<TFixedImage, TMovingImage, TVirtualImage, TInternalComputationValueType>>
class ITK_TEMPLATE_EXPORT TsallisJointHistogramImageToImageMetricv4
  : public ImageToImageMetricv4<TFixedImage, TMovingImage, TVirtualImage, TInternalComputationValueType, TMetricTraits>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(TsallisJointHistogramImageToImageMetricv4);

  using Self = TsallisJointHistogramImageToImageMetricv4;
  using Superclass =
    ImageToImageMetricv4<TFixedImage, TMovingImage, TVirtualImage, TInternalComputationValueType, TMetricTraits>;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkTypeMacro(TsallisJointHistogramImageToImageMetricv4, ImageToImageMetricv4);

  using MeasureType = typename Superclass::MeasureType;
  using DerivativeType = typename Superclass::DerivativeType;
  using DerivativeValueType = typename DerivativeType::ValueType;
  using FixedImageType = typename Superclass::FixedImageType;
  using FixedImagePointType = typename Superclass::FixedImagePointType;
  using FixedImagePixelType = typename Superclass::FixedImagePixelType;
  using MovingImageType = typename Superclass::MovingImageType;
  using MovingImagePointType = typename Superclass::MovingImagePointType;
  using MovingImagePixelType = typename Superclass::MovingImagePixelType;
  using MovingTransformType = typename Superclass::MovingTransformType;
  using JacobianType = typename Superclass::JacobianType;
  using VirtualImageType = typename Superclass::VirtualImageType;
  using VirtualIndexType = typename Superclass::VirtualIndexType;
  using VirtualPointType = typename Superclass::VirtualPointType;
  using VirtualRegionType = typename Superclass::VirtualRegionType;
  using NumberOfParametersType = typename Superclass::NumberOfParametersType;

  static constexpr unsigned int VirtualImageDimension = TVirtualImage::ImageDimension;
  static constexpr unsigned int FixedImageDimension = TFixedImage::ImageDimension;
  static constexpr unsigned int MovingImageDimension = TMovingImage::ImageDimension;
  static_assert(FixedImageDimension == MovingImageDimension && FixedImageDimension == VirtualImageDimension,
                "The Tsallis metrics need fixed, moving and virtual images of the same dimension.");
  static_assert(std::is_arithmetic<FixedImagePixelType>::value && std::is_arithmetic<MovingImagePixelType>::value,
                "The Tsallis metrics need scalar fixed and moving images.");

  using HistogramEstimationEnum = TsallisMetricv4Enums::HistogramEstimation;
  using MutualInformationDefinitionEnum = TsallisMetricv4Enums::MutualInformationDefinition;

  /** Entropic index q > 0 (default 1: Shannon). Throws for q <= 0 or a value that is not finite. */
  virtual void
  SetEntropicIndex(double q);
  itkGetConstMacro(EntropicIndex, double);

  /** Number of bins of each image's intensity axis (default 64, at least 2). */
  virtual void
  SetNumberOfHistogramBins(SizeValueType numberOfBins);
  itkGetConstMacro(NumberOfHistogramBins, SizeValueType);

  /** NearestBin (default, the paper's) or ParzenWindow (differentiable). */
  itkSetEnumMacro(HistogramEstimation, HistogramEstimationEnum);
  itkGetConstMacro(HistogramEstimation, HistogramEstimationEnum);

  /** Tsallis entropies of index q of the last evaluation's fixed marginal, moving marginal and joint histogram. */
  itkGetConstMacro(FixedEntropy, double);
  itkGetConstMacro(MovingEntropy, double);
  itkGetConstMacro(JointEntropy, double);

  /** Mutual information of index q of the last evaluation, by the given definition. */
  double
  GetMutualInformation(MutualInformationDefinitionEnum definition) const;

  /** Intensity range of each image used by the bin mapping (set by Initialize()). */
  itkGetConstMacro(FixedIntensityMinimum, double);
  itkGetConstMacro(FixedIntensityMaximum, double);
  itkGetConstMacro(MovingIntensityMinimum, double);
  itkGetConstMacro(MovingIntensityMaximum, double);

  /** Number of bins of the moving axis of the stored histogram: n_bins, plus 4 padding bins in Parzen mode. */
  SizeValueType
  GetNumberOfMovingHistogramBins() const;

  /** Joint histogram of the last evaluation, fixed bin major: element a * GetNumberOfMovingHistogramBins() + b. */
  const std::vector<double> &
  GetJointHistogram() const
  {
    return m_JointHistogram;
  }

  /** True when the last evaluation used the fast path for matrix-offset transforms. */
  itkGetConstMacro(UsedFastPath, bool);

  /** True when evaluations build the joint histogram, so that GetJointHistogram(), the entropies and
   * GetMutualInformation() describe the last evaluation; false for measures built on sample moments (such as
   * FastCorrelationImageToImageMetricv4), whose histogram and entropies stay empty. */
  bool
  ComputesEntropies() const
  {
    return !this->UsesSampleMoments();
  }

  void
  Initialize() override;

  MeasureType
  GetValue() const override;

  void
  GetDerivative(DerivativeType & derivative) const override;

  void
  GetValueAndDerivative(MeasureType & value, DerivativeType & derivative) const override;

  /** The work-unit count is this class's own (its threads do not go through the base class threaders). */
  void
  SetMaximumNumberOfWorkUnits(const ThreadIdType number) override;
  ThreadIdType
  GetMaximumNumberOfWorkUnits() const override;
  ThreadIdType
  GetNumberOfWorkUnitsUsed() const override;

protected:
  TsallisJointHistogramImageToImageMetricv4();
  ~TsallisJointHistogramImageToImageMetricv4() override = default;

  void
  PrintSelf(std::ostream & os, Indent indent) const override;

  /** The similarity F (to be maximised) from the entropies and histogram of the last evaluation. */
  virtual double
  ComputeSimilarity() const = 0;

  /** Adds dF/dp(a,b) to gradient (zero-filled, same layout as the stored histogram) for every bin, up to a
   * constant common to all bins (it cancels because the probabilities sum to one). */
  virtual void
  ComputeSimilarityGradient(std::vector<double> & gradient) const = 0;

  /** Sums over the samples of the overlap (the samples the histogram would count), with the fixed value f and the
   * moving value m measured from the middle of each image's intensity range, which keeps one-pass variances
   * accurate. */
  struct SampleMoments
  {
    SizeValueType count{ 0 };
    double        f{ 0.0 };
    double        m{ 0.0 };
    double        ff{ 0.0 };
    double        mm{ 0.0 };
    double        fm{ 0.0 };

    /** Adds one sample (already measured from the centres); count is kept by the caller. */
    void
    Add(double fixedValue, double movingValue)
    {
      f += fixedValue;
      m += movingValue;
      ff += fixedValue * fixedValue;
      mm += movingValue * movingValue;
      fm += fixedValue * movingValue;
    }
    /** Adds the sums of another set of samples. */
    void
    Add(const SampleMoments & other)
    {
      count += other.count;
      f += other.f;
      m += other.m;
      ff += other.ff;
      mm += other.mm;
      fm += other.fm;
    }
  };

  /** True for measures built on SampleMoments instead of the joint histogram (default false). Such measures then
   * get ComputeSimilarityFromMoments() called after each evaluation, on the same sampling paths (fast or general)
   * and with the same overlap rule and errors; they have no derivative. */
  virtual bool
  UsesSampleMoments() const
  {
    return false;
  }
  virtual double
  ComputeSimilarityFromMoments(const SampleMoments & moments) const;

  /** Adds cA dS_A/dp_A(a) + cB dS_B/dp_B(b) + cAB dS_AB/dp(a,b) to gradient(a,b) (the chain rule through the
   * entropies) for every occupied bin. */
  void
  AddEntropyGradient(double cA, double cB, double cAB, std::vector<double> & gradient) const;

  /** Adds scale * dMI_q/dp(a,b) for the given definition to gradient. */
  void
  AddMutualInformationGradient(MutualInformationDefinitionEnum definition, double scale,
                               std::vector<double> & gradient) const;

private:
  struct Geometry;
  struct WorkUnitAccumulator;

  void
  ComputeIntensityRange(const ImageBase<FixedImageDimension> * image, const void * buffer, bool isFixed,
                        double & minimum, double & maximum) const;

  /** Builds the histogram (and, when gradient is given, the derivative of F). Returns F. */
  double
  Evaluate(DerivativeType * derivative) const;

  bool
  CanUseFastPath() const;

  bool
  IsFixedGridAligned() const;

  template <typename TVisitor>
  void
  VisitSamplesFast(const Geometry & geometry, ThreadIdType workUnit, ThreadIdType numberOfWorkUnits, bool needGradient,
                   TVisitor & visitor) const;

  /** The fast path's sample loop. Without VMoments it counts each sample in the bin pair
   * (int((f - fixedOrigin) * fixedScale), int((m - movingOrigin) * movingScale)), each clamped to [0, bins - 1];
   * with VMoments it adds (f - fixedOrigin, m - movingOrigin) to *moments and ignores the scales and counts. */
  template <bool VMoments>
  void
  AccumulateNearestBinFast(const Geometry & geometry, ThreadIdType workUnit, ThreadIdType numberOfWorkUnits,
                           double fixedOrigin, double fixedScale, double movingOrigin, double movingScale,
                           std::uint64_t * counts, SampleMoments * moments, SizeValueType & validPoints) const;

  template <typename TVisitor>
  void
  VisitSamplesGeneric(const Geometry & geometry, ThreadIdType workUnit, ThreadIdType numberOfWorkUnits,
                      bool needGradient, TVisitor & visitor) const;

  template <typename TFunction>
  void
  ParallelizeWorkUnits(ThreadIdType numberOfWorkUnits, TFunction && function) const;

  double                     m_EntropicIndex{ 1.0 };
  SizeValueType              m_NumberOfHistogramBins{ 64 };
  HistogramEstimationEnum    m_HistogramEstimation{ HistogramEstimationEnum::NearestBin };
  ThreadIdType               m_MaximumNumberOfWorkUnits;
  mutable ThreadIdType       m_NumberOfWorkUnitsUsed{ 1 };
  MultiThreaderBase::Pointer m_Threader;

  double m_FixedIntensityMinimum{ 0.0 };
  double m_FixedIntensityMaximum{ 0.0 };
  double m_MovingIntensityMinimum{ 0.0 };
  double m_MovingIntensityMaximum{ 0.0 };

  std::vector<std::uint16_t>  m_FixedBins; // fixed bin of every fixed voxel (NearestBin fast path)
  SizeValueType               m_FixedBinsNumberOfBins{ 0 };
  mutable std::vector<double> m_JointHistogram;
  mutable std::vector<double> m_FixedMarginal;
  mutable std::vector<double> m_MovingMarginal;
  mutable double              m_TotalWeight{ 0.0 };
  mutable double              m_FixedEntropy{ 0.0 };
  mutable double              m_MovingEntropy{ 0.0 };
  mutable double              m_JointEntropy{ 0.0 };
  mutable bool                m_UsedFastPath{ false };
  mutable bool                m_ParzenHistogram{ false };
};
} // end namespace itk

#ifndef ITK_MANUAL_INSTANTIATION
#  include "itkTsallisJointHistogramImageToImageMetricv4.hxx"
#endif

#endif
