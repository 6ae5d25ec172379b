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
#ifndef itkNormalizedTsallisMutualInformationImageToImageMetricv4_h
#define itkNormalizedTsallisMutualInformationImageToImageMetricv4_h

#include "itkTsallisJointHistogramImageToImageMetricv4.h"
#include "itkTsallisRegistrationMacro.h"

namespace itk
{
/** \class NormalizedTsallisMutualInformationImageToImageMetricv4
 * \brief Normalised mutual information built from Tsallis entropies, for ITK's v4 registration framework.
 *
 * From the Tsallis entropies of the fixed marginal (A), the moving marginal (B) and the joint histogram (estimated
 * as described in TsallisJointHistogramImageToImageMetricv4), the similarity is, by SetNormalization():
 * - EntropyRatio (default): \f[ NMI_q = \frac{S_q(A) + S_q(B)}{S_q(A,B)}, \f] Studholme's overlap-invariant NMI at
 *   q = 1;
 * - OnePlusMutualInformationOverJointEntropy: \f[ NMI_q = 1 + \frac{MI_q}{S_q(A,B)}, \f] with the MI definition of
 *   SetMutualInformationDefinition() (for the Additive definition this equals EntropyRatio);
 * - EntropyCorrelationCoefficient: \f[ ECC_q = \frac{2\,MI_q}{S_q(A) + S_q(B)}, \f] Maes' ECC at q = 1
 *   (\f$ECC = 2 - 2/NMI\f$ there, a monotone function of NMI, so value-only optimisers find the same optimum).
 *
 * GetValue() returns minus the similarity. When the overlap's joint histogram has a single occupied bin
 * (\f$S_q(A,B) = 0\f$, hence \f$S_q(A) = S_q(B) = 0\f$), the ratio is 0/0: the value is then defined as that of
 * images without shared information, 1 for the two NMI forms and 0 for ECC, with a zero derivative.
 *
 * \par References
 * C. Studholme, D. L. G. Hill, D. J. Hawkes, "An overlap invariant entropy measure of 3D medical image alignment",
 * Pattern Recognition 32 (1999) 71-86.
 * F. Maes et al., "Multimodality image registration by maximization of mutual information", IEEE TMI 16 (1997).
 * H. T. Amaral-Silva, L. O. Murta-Jr, P. M. Azevedo-Marques, L. Wichert-Ana, V. B. S. Prasath, C. Studholme,
 * "Validation of Tsallis Entropy In Inter-Modality Neuroimage Registration".
 *
 * \sa TsallisMutualInformationImageToImageMetricv4
 * \ingroup TsallisRegistration
 */
template <typename TFixedImage, typename TMovingImage = TFixedImage, typename TVirtualImage = TFixedImage,
          typename TInternalComputationValueType = double,
          typename TMetricTraits =
            DefaultImageToImageMetricTraitsv4<TFixedImage, TMovingImage, TVirtualImage, TInternalComputationValueType>>
class ITK_TEMPLATE_EXPORT NormalizedTsallisMutualInformationImageToImageMetricv4
  : public TsallisJointHistogramImageToImageMetricv4<TFixedImage, TMovingImage, TVirtualImage,
                                                     TInternalComputationValueType, TMetricTraits>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(NormalizedTsallisMutualInformationImageToImageMetricv4);

  using Self = NormalizedTsallisMutualInformationImageToImageMetricv4;
  using Superclass = TsallisJointHistogramImageToImageMetricv4<TFixedImage, TMovingImage, TVirtualImage,
                                                               TInternalComputationValueType, TMetricTraits>;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkOverrideGetNameOfClassMacro(NormalizedTsallisMutualInformationImageToImageMetricv4);

  using MutualInformationDefinitionEnum = typename Superclass::MutualInformationDefinitionEnum;
  using NormalizationEnum = TsallisMetricv4Enums::Normalization;

  /** EntropyRatio (default), OnePlusMutualInformationOverJointEntropy or EntropyCorrelationCoefficient. */
  itkSetEnumMacro(Normalization, NormalizationEnum);
  itkGetConstMacro(Normalization, NormalizationEnum);

  /** The MI definition used by the two normalisations built on MI_q (default PseudoAdditive). */
  itkSetEnumMacro(MutualInformationDefinition, MutualInformationDefinitionEnum);
  itkGetConstMacro(MutualInformationDefinition, MutualInformationDefinitionEnum);

protected:
  NormalizedTsallisMutualInformationImageToImageMetricv4() = default;
  ~NormalizedTsallisMutualInformationImageToImageMetricv4() override = default;

  double
  ComputeSimilarity() const override
  {
    return this->GetInformationMeasures().GetNormalizedMutualInformation(m_Normalization,
                                                                         m_MutualInformationDefinition);
  }

  void
  ComputeSimilarityGradient(std::vector<double> & gradient) const override
  {
    this->GetInformationMeasures().AddNormalizedMutualInformationGradient(
      m_Normalization, m_MutualInformationDefinition, gradient);
  }

  void
  PrintSelf(std::ostream & os, Indent indent) const override
  {
    Superclass::PrintSelf(os, indent);
    os << indent << "Normalization: " << m_Normalization << std::endl;
    os << indent << "MutualInformationDefinition: " << m_MutualInformationDefinition << std::endl;
  }

private:
  NormalizationEnum               m_Normalization{ NormalizationEnum::EntropyRatio };
  MutualInformationDefinitionEnum m_MutualInformationDefinition{ MutualInformationDefinitionEnum::PseudoAdditive };
};
} // end namespace itk

#endif
