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
#ifndef itkFastCorrelationImageToImageMetricv4_h
#define itkFastCorrelationImageToImageMetricv4_h

#include "itkOverlapSamplingImageToImageMetricv4.h"
#include "itkTsallisRegistrationMacro.h"

#include <cmath>

namespace itk
{
/** \class FastCorrelationImageToImageMetricv4
 * \brief Minus the squared correlation coefficient of fixed and moving intensities over the overlap, the value of
 * ITK's CorrelationImageToImageMetricv4, on this module's fast sampling path; value only.
 *
 * Over the samples x of the overlap (the same samples, overlap rule and trilinear moving values as the Tsallis
 * metrics; see OverlapSamplingImageToImageMetricv4), with fixed values f and moving values m,
 * \f[ \rho = \frac{\sum (f - \bar f)(m - \bar m)}{\sqrt{\sum (f - \bar f)^2 \sum (m - \bar m)^2}}, \qquad
 *     \mathrm{GetValue}() = -\rho^2 \f]
 * (0 when either image is constant over the overlap, as in ITK). Squaring makes the measure blind to the sign of
 * the intensity relation, as ITK's. Rigid and affine transforms take the fast path of the Tsallis metrics (no
 * virtual call per voxel; TsallisMetricBenchmark compares its speed with CorrelationImageToImageMetricv4); any
 * other transform, masks and sampled point sets take the general path.
 *
 * The sums are taken in one pass, in double, with f and m measured from the middle of each image's intensity range,
 * which keeps the variances accurate; for a given number of work units the value is reproducible. It agrees with a
 * two-pass computation in long double to about 1e-12 relative, and with CorrelationImageToImageMetricv4 to about
 * 1e-8 (that metric rounds every interpolated moving value to the moving pixel type); both count the same samples.
 *
 * It has no derivative (GetDerivative() and GetValueAndDerivative() throw): use it with a value-only optimiser
 * such as HillClimbingOptimizerv4, as the paper's "Correlation" measure is. It is built on the sampling layer
 * (OverlapSamplingImageToImageMetricv4) with a visitor that adds the sums of the moments; it has no histogram, bins
 * or entropic index (ComputesEntropies() is false).
 *
 * \par References
 * H. T. Amaral-Silva et al., "Validation of Tsallis Entropy In Inter-Modality Neuroimage Registration" (the
 * correlation measure of the capture-range experiment).
 *
 * \sa CorrelationImageToImageMetricv4
 * \ingroup TsallisRegistration
 */
template <typename TFixedImage, typename TMovingImage = TFixedImage, typename TVirtualImage = TFixedImage,
          typename TInternalComputationValueType = double,
          typename TMetricTraits =
            DefaultImageToImageMetricTraitsv4<TFixedImage, TMovingImage, TVirtualImage, TInternalComputationValueType>>
class ITK_TEMPLATE_EXPORT FastCorrelationImageToImageMetricv4
  : public OverlapSamplingImageToImageMetricv4<TFixedImage, TMovingImage, TVirtualImage, TInternalComputationValueType,
                                               TMetricTraits>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(FastCorrelationImageToImageMetricv4);

  using Self = FastCorrelationImageToImageMetricv4;
  using Superclass = OverlapSamplingImageToImageMetricv4<TFixedImage, TMovingImage, TVirtualImage,
                                                         TInternalComputationValueType, TMetricTraits>;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;
  using typename Superclass::DerivativeType;
  using typename Superclass::MeasureType;

  itkNewMacro(Self);
  itkOverrideGetNameOfClassMacro(FastCorrelationImageToImageMetricv4);

  /** The correlation coefficient rho of the last evaluation (0 when an image is constant over the overlap). */
  itkGetConstMacro(CorrelationCoefficient, double);

  MeasureType
  GetValue() const override;

  /** Throw: the measure is computed for its value only. */
  void
  GetDerivative(DerivativeType & derivative) const override;
  void
  GetValueAndDerivative(MeasureType & value, DerivativeType & derivative) const override;

protected:
  FastCorrelationImageToImageMetricv4() = default;
  ~FastCorrelationImageToImageMetricv4() override = default;

  using typename Superclass::FastRow;
  using typename Superclass::GradientSums;
  using typename Superclass::SamplingGeometry;

  /** Sums over the samples of the overlap, with the fixed value f and the moving value m measured from the middle
   * of each image's intensity range, which keeps one-pass variances accurate. Cache-line aligned, so that work units
   * adding to their own sums never share a line. */
  struct alignas(64) SampleMoments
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

  /** rho^2 from the sums (and rho kept for GetCorrelationCoefficient()). */
  double
  ComputeSimilarityFromMoments(const SampleMoments & s) const
  {
    const auto   n = static_cast<double>(s.count);
    const double sff = s.ff - s.f * s.f / n;
    const double smm = s.mm - s.m * s.m / n;
    const double sfm = s.fm - s.f * s.m / n;
    const double denominator = sff * smm;
    // ITK's threshold for an image that is constant over the overlap.
    m_CorrelationCoefficient = denominator > NumericTraits<double>::epsilon() ? sfm / std::sqrt(denominator) : 0.0;
    return m_CorrelationCoefficient * m_CorrelationCoefficient;
  }

  void
  PrintSelf(std::ostream & os, Indent indent) const override
  {
    Superclass::PrintSelf(os, indent);
    os << indent << "CorrelationCoefficient: " << m_CorrelationCoefficient << std::endl;
  }

private:
  /** The sums of one work unit on the fast path: rows clipped, interior samples read without tests. */
  void
  AccumulateFast(const SamplingGeometry & geometry, ThreadIdType workUnit, double fixedCentre, double movingCentre,
                 SampleMoments & moments) const;

  mutable double m_CorrelationCoefficient{ 0.0 };
};

template <typename TFixedImage, typename TMovingImage, typename TVirtualImage, typename TInternalComputationValueType,
          typename TMetricTraits>
void
FastCorrelationImageToImageMetricv4<TFixedImage, TMovingImage, TVirtualImage, TInternalComputationValueType,
                                    TMetricTraits>::AccumulateFast(const SamplingGeometry & g, ThreadIdType workUnit,
                                                                   double fixedCentre, double movingCentre,
                                                                   SampleMoments & moments) const
{
  SampleMoments sums;
  SizeValueType valid = 0;
  auto          visitRow = [&](const FastRow & r) {
    auto exactSample = [&](IndexValueType x) {
      double          frac[Superclass::Dimension];
      OffsetValueType offset;
      double          fixedValue;
      if (r.MovingSample(x, frac, offset) && r.FixedValue(x, fixedValue))
      {
        sums.Add(fixedValue - fixedCentre, g.Lerp(frac, offset) - movingCentre);
        ++valid;
      }
    };
    for (IndexValueType x = r.begin; x < r.innerBegin; ++x)
    {
      exactSample(x);
    }
    for (IndexValueType x = r.innerBegin; x < r.innerEnd; ++x)
    {
      double          frac[Superclass::Dimension];
      OffsetValueType offset;
      r.InteriorSample(x, frac, offset);
      sums.Add(static_cast<double>(r.fixedRow[x * g.fixedStride[0]]) - fixedCentre,
               g.Lerp(frac, offset) - movingCentre);
    }
    valid += static_cast<SizeValueType>(r.innerEnd - r.innerBegin);
    for (IndexValueType x = r.innerEnd; x < r.end; ++x)
    {
      exactSample(x);
    }
  };
  this->VisitRows(g, workUnit, true, visitRow);
  moments = sums;
  moments.count = valid;
}

template <typename TFixedImage, typename TMovingImage, typename TVirtualImage, typename TInternalComputationValueType,
          typename TMetricTraits>
auto
FastCorrelationImageToImageMetricv4<TFixedImage, TMovingImage, TVirtualImage, TInternalComputationValueType,
                                    TMetricTraits>::GetValue() const -> MeasureType
{
  this->VerifyInputsSet();
  this->VerifyInitialized();
  SamplingGeometry g;
  this->PrepareSampling(g, false);
  // One pass of sums per work unit, added in work-unit order.
  const double fixedCentre = 0.5 * (this->GetFixedIntensityMinimum() + this->GetFixedIntensityMaximum());
  const double movingCentre = 0.5 * (this->GetMovingIntensityMinimum() + this->GetMovingIntensityMaximum());
  std::vector<SampleMoments> moments(g.numberOfWorkUnits);
  this->ParallelizeWorkUnits(g, [&](ThreadIdType w) {
    if (g.fast)
    {
      AccumulateFast(g, w, fixedCentre, movingCentre, moments[w]);
      return;
    }
    GradientSums sums;
    auto         visitor = [&](double f, double m) {
      moments[w].Add(f - fixedCentre, m - movingCentre);
      return 0.0;
    };
    this->VisitSamples(g, w, false, visitor, sums);
    moments[w].count = sums.validPoints;
  });
  SampleMoments total;
  for (const auto & m : moments)
  {
    total.Add(m);
  }
  this->m_NumberOfValidPoints = total.count;
  this->ThrowIfNoOverlap(g, total.count);
  const double similarity = this->ComputeSimilarityFromMoments(total);
  this->m_Value = -similarity;
  return static_cast<MeasureType>(-similarity);
}

template <typename TFixedImage, typename TMovingImage, typename TVirtualImage, typename TInternalComputationValueType,
          typename TMetricTraits>
void
FastCorrelationImageToImageMetricv4<TFixedImage, TMovingImage, TVirtualImage, TInternalComputationValueType,
                                    TMetricTraits>::GetDerivative(DerivativeType &) const
{
  this->VerifyInputsSet();
  itkExceptionMacro("This measure is computed for its value only (use it with a value-only optimiser such as "
                    "HillClimbingOptimizerv4): it has no derivative.");
}

template <typename TFixedImage, typename TMovingImage, typename TVirtualImage, typename TInternalComputationValueType,
          typename TMetricTraits>
void
FastCorrelationImageToImageMetricv4<TFixedImage, TMovingImage, TVirtualImage, TInternalComputationValueType,
                                    TMetricTraits>::GetValueAndDerivative(MeasureType &    value,
                                                                          DerivativeType & derivative) const
{
  value = NumericTraits<MeasureType>::max();
  this->GetDerivative(derivative);
}
} // end namespace itk

#endif
