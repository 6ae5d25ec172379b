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
#ifndef itkTsallisMutualInformationImageToImageMetricv4_h
#define itkTsallisMutualInformationImageToImageMetricv4_h

#include "itkTsallisJointHistogramImageToImageMetricv4.h"
#include "itkTsallisRegistrationMacro.h"

namespace itk
{
/** \class TsallisMutualInformationImageToImageMetricv4
 * \brief Mutual information built from Tsallis entropies of entropic index q, for ITK's v4 registration framework.
 *
 * With the Tsallis entropies \f$S_q\f$ of the fixed marginal (A), the moving marginal (B) and the joint histogram
 * (see TsallisJointHistogramImageToImageMetricv4 for how the histogram is estimated), the similarity is, by
 * SetMutualInformationDefinition():
 * - PseudoAdditive (default): \f[ MI_q = S_q(A) + S_q(B) + (1-q)\,S_q(A)\,S_q(B) - S_q(A,B), \f]
 *   which is zero for independent images because Tsallis entropy is pseudo-additive;
 * - Additive (Furuichi's mutual entropy): \f[ MI_q = S_q(A) + S_q(B) - S_q(A,B); \f]
 * - RelativeEntropy: \f[ D_q(P_{AB} \,\|\, P_A P_B) = \frac{\sum_{a,b} p(a,b)^q\,(p_A(a)\,p_B(b))^{1-q} - 1}{q-1}. \f]
 *
 * All three equal Shannon mutual information \f$H(A) + H(B) - H(A,B)\f$ (natural logarithm) at q = 1, which is
 * computed as the limit, not by dividing by q - 1. GetValue() returns \f$-MI_q\f$ (v4 metrics are minimised).
 *
 * Typical use, the paper's set-up: 64 bins, NearestBin histogram, HillClimbingOptimizerv4 in an
 * ImageRegistrationMethodv4. With HistogramEstimation::ParzenWindow the metric also provides an analytic
 * derivative for gradient-based optimisers.
 *
 * \par References
 * H. T. Amaral-Silva, L. O. Murta-Jr, P. M. Azevedo-Marques, L. Wichert-Ana, V. B. S. Prasath, C. Studholme,
 * "Validation of Tsallis Entropy In Inter-Modality Neuroimage Registration".
 * S. Furuichi, "Information theoretical properties of Tsallis entropies", J. Math. Phys. 47 (2006) 023302.
 *
 * \sa NormalizedTsallisMutualInformationImageToImageMetricv4
 * \ingroup TsallisRegistration
 */
template <typename TFixedImage, typename TMovingImage = TFixedImage, typename TVirtualImage = TFixedImage,
          typename TInternalComputationValueType = double,
          typename TMetricTraits =
            DefaultImageToImageMetricTraitsv4<TFixedImage, TMovingImage, TVirtualImage, TInternalComputationValueType>>
class ITK_TEMPLATE_EXPORT TsallisMutualInformationImageToImageMetricv4
  : public TsallisJointHistogramImageToImageMetricv4<TFixedImage, TMovingImage, TVirtualImage,
                                                     TInternalComputationValueType, TMetricTraits>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(TsallisMutualInformationImageToImageMetricv4);

  using Self = TsallisMutualInformationImageToImageMetricv4;
  using Superclass = TsallisJointHistogramImageToImageMetricv4<TFixedImage, TMovingImage, TVirtualImage,
                                                               TInternalComputationValueType, TMetricTraits>;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkOverrideGetNameOfClassMacro(TsallisMutualInformationImageToImageMetricv4);

  using MutualInformationDefinitionEnum = typename Superclass::MutualInformationDefinitionEnum;

  /** PseudoAdditive (default), Additive or RelativeEntropy. */
  itkSetEnumMacro(MutualInformationDefinition, MutualInformationDefinitionEnum);
  itkGetConstMacro(MutualInformationDefinition, MutualInformationDefinitionEnum);

protected:
  TsallisMutualInformationImageToImageMetricv4() = default;
  ~TsallisMutualInformationImageToImageMetricv4() override = default;

  double
  ComputeSimilarity() const override
  {
    return this->GetMutualInformation(m_MutualInformationDefinition);
  }

  void
  ComputeSimilarityGradient(std::vector<double> & gradient) const override
  {
    this->AddMutualInformationGradient(m_MutualInformationDefinition, 1.0, gradient);
  }

  void
  PrintSelf(std::ostream & os, Indent indent) const override
  {
    Superclass::PrintSelf(os, indent);
    os << indent << "MutualInformationDefinition: " << m_MutualInformationDefinition << std::endl;
  }

private:
  MutualInformationDefinitionEnum m_MutualInformationDefinition{ MutualInformationDefinitionEnum::PseudoAdditive };
};
} // end namespace itk

#endif
