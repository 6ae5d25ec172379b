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

#include "itkTsallisJointHistogramImageToImageMetricv4.h"

#include <cmath>

namespace itk
{
/** \class FastCorrelationImageToImageMetricv4
 * \brief Minus the squared correlation coefficient of fixed and moving intensities over the overlap, the value of
 * ITK's CorrelationImageToImageMetricv4, on this module's fast sampling path; value only.
 *
 * Over the samples x of the overlap (the same samples, overlap rule and trilinear moving values as the Tsallis
 * metrics; see TsallisJointHistogramImageToImageMetricv4), with fixed values f and moving values m,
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
 * such as HillClimbingOptimizerv4, as the paper's "Correlation" measure is. The histogram options of the base
 * class (entropic index, bins, estimation) do not affect it, and its entropies are not computed (ComputesEntropies()
 * is false).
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
  : public TsallisJointHistogramImageToImageMetricv4<TFixedImage, TMovingImage, TVirtualImage,
                                                     TInternalComputationValueType, TMetricTraits>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(FastCorrelationImageToImageMetricv4);

  using Self = FastCorrelationImageToImageMetricv4;
  using Superclass = TsallisJointHistogramImageToImageMetricv4<TFixedImage, TMovingImage, TVirtualImage,
                                                               TInternalComputationValueType, TMetricTraits>;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;
  using SampleMoments = typename Superclass::SampleMoments;

  itkNewMacro(Self);
  itkTypeMacro(FastCorrelationImageToImageMetricv4, TsallisJointHistogramImageToImageMetricv4);

  /** The correlation coefficient rho of the last evaluation (0 when an image is constant over the overlap). */
  itkGetConstMacro(CorrelationCoefficient, double);

protected:
  FastCorrelationImageToImageMetricv4() = default;
  ~FastCorrelationImageToImageMetricv4() override = default;

  bool
  UsesSampleMoments() const override
  {
    return true;
  }

  double
  ComputeSimilarityFromMoments(const SampleMoments & s) const override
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

  // The histogram hooks are not used: UsesSampleMoments() routes every evaluation to the moments.
  double
  ComputeSimilarity() const override
  {
    return 0.0;
  }
  void
  ComputeSimilarityGradient(std::vector<double> &) const override
  {}

  void
  PrintSelf(std::ostream & os, Indent indent) const override
  {
    Superclass::PrintSelf(os, indent);
    os << indent << "CorrelationCoefficient: " << m_CorrelationCoefficient << std::endl;
  }

private:
  mutable double m_CorrelationCoefficient{ 0.0 };
};
} // end namespace itk

#endif
