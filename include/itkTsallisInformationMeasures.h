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
#ifndef itkTsallisInformationMeasures_h
#define itkTsallisInformationMeasures_h

#include "TsallisRegistrationExport.h"
#include "itkIntTypes.h"
#include "itkTsallisMetricv4Enums.h"

#include <vector>

namespace itk
{
/** \class TsallisInformationMeasures
 * \brief The information measures of a joint histogram and their derivatives with respect to its cells.
 *
 * Holds a joint histogram of weights \f$n(a,b)\f$ (fixed bin \f$a\f$ major: element \f$a \cdot n_B + b\f$), their
 * total \f$N\f$ and the entropic index \f$q\f$. Update() computes the marginals \f$n_A(a) = \sum_b n(a,b)\f$,
 * \f$n_B(b) = \sum_a n(a,b)\f$ and the Tsallis entropies \f$S_q(A), S_q(B), S_q(A,B)\f$ of
 * \f$p = n/N\f$ (TsallisEntropy). From them:
 *
 * Mutual information, by TsallisMetricv4Enums::MutualInformationDefinition:
 * - PseudoAdditive: \f$MI_q = S_q(A) + S_q(B) + (1-q)\,S_q(A)\,S_q(B) - S_q(A,B)\f$ (the paper's),
 * - Additive: \f$MI_q = S_q(A) + S_q(B) - S_q(A,B)\f$,
 * - RelativeEntropy: \f$D_q = \sum p \ln r\,\varphi((q-1)\ln r)\f$ with \f$r = p/(p_A p_B)\f$, Tsallis' relative
 *   entropy of \f$p\f$ to \f$p_A p_B\f$.
 *
 * Normalisation, by TsallisMetricv4Enums::Normalization:
 * - EntropyRatio: \f$(S_q(A) + S_q(B)) / S_q(A,B)\f$ (Studholme's NMI at q = 1; 1 when \f$S_q(A,B) = 0\f$),
 * - OnePlusMutualInformationOverJointEntropy: \f$1 + MI_q / S_q(A,B)\f$ (1 when \f$S_q(A,B) = 0\f$),
 * - EntropyCorrelationCoefficient: \f$2\,MI_q / (S_q(A) + S_q(B))\f$ (Maes' ECC at q = 1; 0 when the sum is 0).
 *
 * The Add*Gradient() functions add \f$\partial F / \partial p(a,b)\f$ of a measure \f$F\f$ to a vector laid out like
 * the histogram, for every occupied cell, up to a constant common to all cells (it cancels, because the
 * probabilities sum to one). They are the chain rule through the entropies; the metrics turn them into the
 * derivative with respect to the transform parameters.
 *
 * This class is plain, non-template code: the joint-histogram metrics (TsallisMutualInformationImageToImageMetricv4,
 * NormalizedTsallisMutualInformationImageToImageMetricv4) and HalfCircleOverlapModel share it, so that each formula
 * is written once.
 *
 * \par Reference
 * H. T. Amaral-Silva, L. O. Murta-Jr, P. M. Azevedo-Marques, L. Wichert-Ana, V. B. S. Prasath, C. Studholme,
 * "Validation of Tsallis Entropy In Inter-Modality Neuroimage Registration" (Tsallis entropy and mutual
 * information sections). C. Studholme, D. L. G. Hill, D. J. Hawkes, "An overlap invariant entropy measure of 3D
 * medical image alignment", Pattern Recognition 32 (1999). F. Maes et al., "Multimodality image registration by
 * maximization of mutual information", IEEE TMI 16 (1997).
 *
 * \ingroup TsallisRegistration
 */
class TsallisRegistration_EXPORT TsallisInformationMeasures
{
public:
  using MutualInformationDefinitionEnum = TsallisMetricv4Enums::MutualInformationDefinition;
  using NormalizationEnum = TsallisMetricv4Enums::Normalization;

  /** Empties the histogram and sets its shape; every cell is zero. */
  void
  Reset(SizeValueType fixedBins, SizeValueType movingBins);

  /** The cells, to be filled between Reset() and Update(). */
  std::vector<double> &
  GetModifiableJointHistogram()
  {
    return m_Joint;
  }

  /** Computes the marginals and the three entropies of index q (q > 0 and finite) for the total weight N > 0. */
  void
  Update(double total, double q);

  const std::vector<double> &
  GetJointHistogram() const
  {
    return m_Joint;
  }
  const std::vector<double> &
  GetFixedMarginal() const
  {
    return m_FixedMarginal;
  }
  const std::vector<double> &
  GetMovingMarginal() const
  {
    return m_MovingMarginal;
  }
  SizeValueType
  GetNumberOfFixedBins() const
  {
    return m_FixedMarginal.size();
  }
  SizeValueType
  GetNumberOfMovingBins() const
  {
    return m_MovingMarginal.size();
  }
  double
  GetTotalWeight() const
  {
    return m_Total;
  }
  double
  GetEntropicIndex() const
  {
    return m_Q;
  }
  double
  GetFixedEntropy() const
  {
    return m_FixedEntropy;
  }
  double
  GetMovingEntropy() const
  {
    return m_MovingEntropy;
  }
  double
  GetJointEntropy() const
  {
    return m_JointEntropy;
  }

  /** \f$MI_q\f$ by the given definition. */
  double
  GetMutualInformation(MutualInformationDefinitionEnum definition) const;

  /** The normalised measure, with \f$MI_q\f$ by the given definition where the normalisation uses it. */
  double
  GetNormalizedMutualInformation(NormalizationEnum normalization, MutualInformationDefinitionEnum definition) const;

  /** Adds \f$c_A\, \partial S_A/\partial p_A(a) + c_B\, \partial S_B/\partial p_B(b) + c_{AB}\,
   * \partial S_{AB}/\partial p(a,b)\f$ to gradient(a,b) for every occupied cell. */
  void
  AddEntropyGradient(double cA, double cB, double cAB, std::vector<double> & gradient) const;

  /** Adds scale times \f$\partial MI_q / \partial p(a,b)\f$ for the given definition. */
  void
  AddMutualInformationGradient(MutualInformationDefinitionEnum definition, double scale,
                               std::vector<double> & gradient) const;

  /** Adds \f$\partial F / \partial p(a,b)\f$ of GetNormalizedMutualInformation(normalization, definition). */
  void
  AddNormalizedMutualInformationGradient(NormalizationEnum normalization, MutualInformationDefinitionEnum definition,
                                         std::vector<double> & gradient) const;

private:
  /** The logarithm of r = p / (pA pB) of an occupied cell. */
  double
  LogRatio(SizeValueType a, SizeValueType b) const;

  std::vector<double> m_Joint;
  std::vector<double> m_FixedMarginal;
  std::vector<double> m_MovingMarginal;
  double              m_Total{ 0.0 };
  double              m_Q{ 1.0 };
  double              m_FixedEntropy{ 0.0 };
  double              m_MovingEntropy{ 0.0 };
  double              m_JointEntropy{ 0.0 };
};
} // end namespace itk

#endif
