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

#include "itkOverlapSamplingImageToImageMetricv4.h"
#include "itkTsallisEntropy.h"
#include "itkTsallisInformationMeasures.h"
#include "itkTsallisMetricv4Enums.h"
#include "itkTsallisRegistrationMacro.h"

#include <cstdint>
#include <vector>

namespace itk
{
namespace TsallisMetricDetail
{
struct NearestBinInteriorRow;
}

/** \class TsallisJointHistogramImageToImageMetricv4
 * \brief The joint-histogram layer of the Tsallis information metrics: builds \f$n(a,b)\f$ over the overlap,
 * its entropies of index q, and the derivative of a measure of it.
 *
 * The joint histogram \f$n(a,b)\f$ of fixed intensity bin \f$a\f$ and moving intensity bin \f$b\f$ counts the
 * samples of the overlap (OverlapSamplingImageToImageMetricv4: the overlap rule, the trilinear moving values, the
 * fast and general paths). With \f$N = \sum n\f$, \f$p(a,b) = n(a,b)/N\f$ and the marginals \f$p_A, p_B\f$ give the
 * entropies \f$S_q(A), S_q(B), S_q(A,B)\f$ (TsallisEntropy) and the measures built on them
 * (TsallisInformationMeasures). An evaluation is: build the histogram, compute the entropies, the subclass's
 * similarity \f$F\f$ (ComputeSimilarity()), and, when asked, its derivative (ComputeSimilarityGradient()).
 *
 * Bin mapping: the bins of each image span that image's intensity range \f$[v_{min}, v_{max}]\f$ over the whole
 * image (computed in Initialize(), masks ignored): \f$a = \lfloor (v - v_{min}) / (v_{max} - v_{min}) \cdot
 * n_{bins} \rfloor\f$ clamped to \f$[0, n_{bins} - 1]\f$.
 *
 * Histogram estimation (TsallisMetricv4Enums::HistogramEstimation):
 * - NearestBin (default): each sample adds 1 to one bin pair; integer per-work-unit histograms are summed, so the
 *   value is bit-identical for any number of work units. The value is piecewise constant in the parameters, so it
 *   has no useful derivative: GetDerivative() and GetValueAndDerivative() throw an itk::ExceptionObject in this
 *   mode. Use it with a value-only optimiser such as HillClimbingOptimizerv4. On the fast path the fixed bins are
 *   precomputed (by Initialize() when the virtual grid is the fixed grid; otherwise, as on a shrunk pyramid level,
 *   tabulated on the virtual grid at the second evaluation that samples the fixed image the same way), and the
 *   interior of each row is counted by a kernel that uses AVX2 vector instructions when the processor has them
 *   (float moving images); it gives the same counts as the scalar kernel, bit for bit, for both estimations.
 *   SetUseSIMD(false), or the environment variable TSALLIS_REGISTRATION_SIMD=0, selects the scalar kernels.
 * - ParzenWindow: the fixed value falls in one bin, the moving value \f$m\f$ is spread with a cubic B-spline
 *   \f$\beta^3\f$ over four bins centred on \f$c = (m - m_{min})/(m_{max}-m_{min})\, n_{bins} - \frac12\f$; the
 *   moving axis carries two padding bins on each side (\f$n_{bins}+4\f$ bins). The weights are added in fixed point
 *   (units of \f$2^{-32}\f$, each sample exactly one), so that this value too is bit-identical for any number of
 *   work units, and rows of the fast path are visited as for NearestBin. The value is differentiable and
 *   \f[ \frac{\partial F}{\partial \mu} = \frac1N \sum_x \sum_b \frac{\partial F}{\partial p(a_x,b)}
 *       \frac{d\beta^3(b - c(x))}{d m}\, \nabla m(x) \cdot \frac{\partial T(x)}{\partial \mu}. \f]
 *
 * Errors: q <= 0 or not finite, fewer than 2 bins, and the sampling layer's errors (NaN, constant images, a
 * moving interpolator that is not linear, no sample in the overlap) throw an itk::ExceptionObject with a message
 * saying which.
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
  : public OverlapSamplingImageToImageMetricv4<TFixedImage, TMovingImage, TVirtualImage, TInternalComputationValueType,
                                               TMetricTraits>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(TsallisJointHistogramImageToImageMetricv4);

  using Self = TsallisJointHistogramImageToImageMetricv4;
  using Superclass = OverlapSamplingImageToImageMetricv4<TFixedImage, TMovingImage, TVirtualImage,
                                                         TInternalComputationValueType, TMetricTraits>;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkOverrideGetNameOfClassMacro(TsallisJointHistogramImageToImageMetricv4);

  using typename Superclass::DerivativeType;
  using typename Superclass::DerivativeValueType;
  using typename Superclass::FixedImagePixelType;
  using typename Superclass::FixedImageType;
  using typename Superclass::MeasureType;
  using typename Superclass::MovingImagePixelType;
  using typename Superclass::MovingImageType;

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

  /** Use the AVX2 nearest-bin kernel when the processor has AVX2 and TSALLIS_REGISTRATION_SIMD is not 0 (default
   * true). Either kernel gives the same histogram, bit for bit. */
  itkSetMacro(UseSIMD, bool);
  itkGetConstMacro(UseSIMD, bool);
  itkBooleanMacro(UseSIMD);

  /** True when the last evaluation counted (part of) its samples with the AVX2 kernel. */
  itkGetConstMacro(UsedSIMD, bool);

  /** True when this processor has the AVX2 kernel and the environment does not disable it. */
  static bool
  IsSIMDAvailable();

  /** Tsallis entropies of index q of the last evaluation's fixed marginal, moving marginal and joint histogram. */
  double
  GetFixedEntropy() const
  {
    return m_Measures.GetFixedEntropy();
  }
  double
  GetMovingEntropy() const
  {
    return m_Measures.GetMovingEntropy();
  }
  double
  GetJointEntropy() const
  {
    return m_Measures.GetJointEntropy();
  }

  /** Mutual information of index q of the last evaluation, by the given definition. */
  double
  GetMutualInformation(MutualInformationDefinitionEnum definition) const
  {
    return m_Measures.GetMutualInformation(definition);
  }

  /** The histogram, marginals, entropies and measures of the last evaluation. */
  const TsallisInformationMeasures &
  GetInformationMeasures() const
  {
    return m_Measures;
  }

  /** Number of bins of the moving axis of the stored histogram: n_bins, plus 4 padding bins in Parzen mode. */
  SizeValueType
  GetNumberOfMovingHistogramBins() const;

  /** Joint histogram of the last evaluation, fixed bin major: element a * GetNumberOfMovingHistogramBins() + b. */
  const std::vector<double> &
  GetJointHistogram() const
  {
    return m_Measures.GetJointHistogram();
  }

  /** True: evaluations build the joint histogram, so that GetJointHistogram(), the entropies and
   * GetMutualInformation() describe the last evaluation. */
  bool
  ComputesEntropies() const override
  {
    return true;
  }

  /** The sampling layer's checks, then the fixed bin of every fixed voxel (for the nearest-bin fast path). */
  void
  Initialize() override;

  MeasureType
  GetValue() const override;

  void
  GetDerivative(DerivativeType & derivative) const override;

  void
  GetValueAndDerivative(MeasureType & value, DerivativeType & derivative) const override;

protected:
  TsallisJointHistogramImageToImageMetricv4() = default;
  ~TsallisJointHistogramImageToImageMetricv4() override = default;

  void
  PrintSelf(std::ostream & os, Indent indent) const override;

  using typename Superclass::FastRow;
  using typename Superclass::GradientSums;
  using typename Superclass::SamplingGeometry;

  /** The similarity F (to be maximised) from the entropies and histogram of the last evaluation. */
  virtual double
  ComputeSimilarity() const = 0;

  /** Adds dF/dp(a,b) to gradient (zero-filled, same layout as the stored histogram) for every bin, up to a
   * constant common to all bins (it cancels because the probabilities sum to one). */
  virtual void
  ComputeSimilarityGradient(std::vector<double> & gradient) const = 0;

  /** Adds cA dS_A/dp_A(a) + cB dS_B/dp_B(b) + cAB dS_AB/dp(a,b) to gradient(a,b) (the chain rule through the
   * entropies) for every occupied bin. */
  void
  AddEntropyGradient(double cA, double cB, double cAB, std::vector<double> & gradient) const
  {
    m_Measures.AddEntropyGradient(cA, cB, cAB, gradient);
  }

  /** Adds scale * dMI_q/dp(a,b) for the given definition to gradient. */
  void
  AddMutualInformationGradient(MutualInformationDefinitionEnum definition, double scale,
                               std::vector<double> & gradient) const
  {
    m_Measures.AddMutualInformationGradient(definition, scale, gradient);
  }

private:
  struct BinMapping;
  struct HistogramSums;

  /** Builds the histogram (and, when derivative is given, the derivative of F). Returns F. */
  double
  Evaluate(DerivativeType * derivative) const;

  /** Pass 1: fills m_Measures's histogram; returns the number of samples of the overlap. */
  SizeValueType
  BuildJointHistogram(const SamplingGeometry & geometry, const BinMapping & bins) const;

  /** Pass 2: dF/dmu from the histogram gradient of F. */
  void
  ComputeDerivative(const SamplingGeometry & geometry, const BinMapping & bins, DerivativeType & derivative) const;

  /** Where the fast path reads the fixed bin of a sample: interpolated anew (None), from the bins of the fixed
   * voxels precomputed by Initialize() when the virtual grid is the fixed grid (FixedGrid), or from a table of the
   * bins of the virtual samples when it is not (VirtualGrid; a shrunk pyramid level, for example). */
  enum class FixedBinSource
  {
    None,
    FixedGrid,
    VirtualGrid
  };

  /** The fast path's samples of one work unit with their fixed bins: rowBegin(n) before a row of n samples,
   * interior(row, fixedBinRow) may count the row's interior itself and returns where the per-sample loop starts in
   * it, sample(fixedBin, m) for every other sample. */
  template <typename TRowBegin, typename TInterior, typename TSample>
  void
  VisitBinnedRows(const SamplingGeometry & geometry, ThreadIdType workUnit, const BinMapping & bins,
                  FixedBinSource source, TRowBegin && rowBegin, TInterior && interior, TSample && sample) const;

  /** The fixed bins of this evaluation. The virtual-grid table is made the second time in a row that an evaluation
   * samples the fixed image the same way (same fixed index map, virtual region and bins), so that a registration,
   * which evaluates many transforms per level, builds it once per level, and a caller who changes the fixed
   * transform at every evaluation never pays for it. Its bins are those the interpolation would give, bit for
   * bit. */
  FixedBinSource
  ChooseFixedBins(const SamplingGeometry & geometry, const BinMapping & bins) const;

  /** The fixed bins of a row (nullptr for FixedBinSource::None); the row's interior is narrowed to where the
   * virtual-grid table has a bin. */
  const std::uint16_t *
  FixedBinRow(const SamplingGeometry & geometry, FixedBinSource source, FastRow & row) const;

  /** A virtual sample outside the fixed image, in the virtual-grid table. */
  static constexpr std::uint16_t NoFixedBin = 0xFFFF;

  /** Adds one sample's cubic B-spline window, in fixed point (ParzenUnit in all), to the histogram counts. */
  static void
  AddParzenWindow(const BinMapping & bins, SizeValueType fixedBin, double m, std::uint64_t * counts);

  /** The weight of one sample in the fixed-point ParzenWindow histogram. */
  static constexpr std::uint64_t ParzenUnit = std::uint64_t{ 1 } << 32;

  /** The nearest-bin fast path over one work unit (rows clipped, interior rows counted by the scalar or AVX2
   * kernel). */
  void
  CountNearestBinFast(const SamplingGeometry & geometry, ThreadIdType workUnit, const BinMapping & bins,
                      FixedBinSource source, std::uint64_t * counts, SizeValueType & validPoints, bool simd,
                      bool & usedSIMD) const;

  /** The parts of the AVX2 kernels' row description that do not change from row to row; returns whether the
   * kernels can run (float moving pixels, the precomputed fixed bins read with unit stride, 32-bit offsets). */
  bool
  PrepareInteriorKernel(const SamplingGeometry & geometry, const BinMapping & bins, FixedBinSource source,
                        TsallisMetricDetail::NearestBinInteriorRow & kernel) const;

  /** An AVX2 interior kernel (CountNearestBinInteriorAVX2 or AddParzenWindowInteriorAVX2). */
  using InteriorKernelFunction = IndexValueType (*)(unsigned int, const TsallisMetricDetail::NearestBinInteriorRow &,
                                                    IndexValueType, IndexValueType);

  /** Runs the kernel over a row's interior when simd (otherwise nothing); counts its samples in valid and returns
   * the first sample it left to the scalar loop. */
  static IndexValueType
  RunInteriorKernel(InteriorKernelFunction function, bool simd, const FastRow & row, const std::uint16_t * fixedBinRow,
                    TsallisMetricDetail::NearestBinInteriorRow & kernel, SizeValueType & valid, bool & usedSIMD);

  /** The ParzenWindow fast path over one work unit (rows clipped, interior rows added by the scalar or AVX2
   * kernel, bit-identical). */
  void
  AddParzenWindowFast(const SamplingGeometry & geometry, ThreadIdType workUnit, const BinMapping & bins,
                      FixedBinSource source, std::uint64_t * counts, SizeValueType & validPoints, bool simd,
                      bool & usedSIMD) const;

  double                  m_EntropicIndex{ 1.0 };
  SizeValueType           m_NumberOfHistogramBins{ 64 };
  HistogramEstimationEnum m_HistogramEstimation{ HistogramEstimationEnum::NearestBin };
  bool                    m_UseSIMD{ true };

  std::vector<std::uint16_t>          m_FixedBins; // fixed bin of every fixed voxel (NearestBin fast path)
  SizeValueType                       m_FixedBinsNumberOfBins{ 0 };
  mutable std::vector<std::uint16_t>  m_VirtualFixedBins;     // fixed bin of every virtual sample, or NoFixedBin
  mutable std::vector<IndexValueType> m_VirtualFixedRange;    // per row: first and one past the last sample with a bin
  mutable std::vector<double>         m_VirtualFixedBinsKey;  // the sampling the table was made for
  mutable std::vector<double>         m_LastFixedSamplingKey; // the previous evaluation's
  mutable TsallisInformationMeasures  m_Measures;
  mutable bool                        m_ParzenHistogram{ false };
  mutable bool                        m_UsedSIMD{ false };
};
} // end namespace itk

#ifndef ITK_MANUAL_INSTANTIATION
#  include "itkTsallisJointHistogramImageToImageMetricv4.hxx"
#endif

#endif
