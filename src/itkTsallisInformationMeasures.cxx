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
#include "itkTsallisInformationMeasures.h"

#include "itkMacro.h"
#include "itkTsallisEntropy.h"

#include <algorithm>
#include <cmath>

namespace itk
{
void
TsallisInformationMeasures::Reset(SizeValueType fixedBins, SizeValueType movingBins)
{
  m_Joint.assign(fixedBins * movingBins, 0.0);
  m_FixedMarginal.assign(fixedBins, 0.0);
  m_MovingMarginal.assign(movingBins, 0.0);
  m_Total = 0.0;
  m_FixedEntropy = 0.0;
  m_MovingEntropy = 0.0;
  m_JointEntropy = 0.0;
}

void
TsallisInformationMeasures::Update(double total, double q)
{
  TsallisEntropy::VerifyEntropicIndex(q);
  if (!(total > 0.0))
  {
    itkGenericExceptionMacro("TsallisInformationMeasures: the total weight must be positive, got " << total << '.');
  }
  const SizeValueType fixedBins = m_FixedMarginal.size();
  const SizeValueType movingBins = m_MovingMarginal.size();
  if (m_Joint.size() != fixedBins * movingBins)
  {
    itkGenericExceptionMacro("TsallisInformationMeasures: the histogram has " << m_Joint.size() << " cells, not "
                                                                              << fixedBins << " x " << movingBins
                                                                              << "; call Reset() first.");
  }
  m_Total = total;
  m_Q = q;
  std::fill(m_FixedMarginal.begin(), m_FixedMarginal.end(), 0.0);
  std::fill(m_MovingMarginal.begin(), m_MovingMarginal.end(), 0.0);
  for (SizeValueType a = 0; a < fixedBins; ++a)
  {
    for (SizeValueType b = 0; b < movingBins; ++b)
    {
      const double h = m_Joint[a * movingBins + b];
      m_FixedMarginal[a] += h;
      m_MovingMarginal[b] += h;
    }
  }
  m_FixedEntropy = TsallisEntropy::FromWeights(m_FixedMarginal.data(), fixedBins, total, q);
  m_MovingEntropy = TsallisEntropy::FromWeights(m_MovingMarginal.data(), movingBins, total, q);
  m_JointEntropy = TsallisEntropy::FromWeights(m_Joint.data(), m_Joint.size(), total, q);
}

double
TsallisInformationMeasures::LogRatio(SizeValueType a, SizeValueType b) const
{
  const double n = m_Joint[a * m_MovingMarginal.size() + b];
  return std::log(n * m_Total / (m_FixedMarginal[a] * m_MovingMarginal[b]));
}

double
TsallisInformationMeasures::GetMutualInformation(MutualInformationDefinitionEnum definition) const
{
  const double q = m_Q;
  switch (definition)
  {
    case MutualInformationDefinitionEnum::PseudoAdditive:
      return TsallisEntropy::PseudoAdditiveSum(m_FixedEntropy, m_MovingEntropy, q) - m_JointEntropy;
    case MutualInformationDefinitionEnum::Additive:
      return m_FixedEntropy + m_MovingEntropy - m_JointEntropy;
    case MutualInformationDefinitionEnum::RelativeEntropy: {
      // D_q = sum p ln r phi((q-1) ln r), r = p / (pA pB) = n N / (nA nB).
      const double        d = q - 1.0;
      const double        N = m_Total;
      const SizeValueType movingBins = m_MovingMarginal.size();
      double              sum = 0.0;
      for (SizeValueType a = 0; a < m_FixedMarginal.size(); ++a)
      {
        for (SizeValueType b = 0; b < movingBins; ++b)
        {
          const double n = m_Joint[a * movingBins + b];
          if (n > 0.0)
          {
            const double logR = LogRatio(a, b);
            sum += (n / N) * logR * TsallisEntropy::ExpM1OverX(d * logR);
          }
        }
      }
      return sum;
    }
  }
  return 0.0;
}

double
TsallisInformationMeasures::GetNormalizedMutualInformation(NormalizationEnum               normalization,
                                                           MutualInformationDefinitionEnum definition) const
{
  const double sA = m_FixedEntropy;
  const double sB = m_MovingEntropy;
  const double sAB = m_JointEntropy;
  switch (normalization)
  {
    case NormalizationEnum::EntropyRatio:
      return sAB > 0.0 ? (sA + sB) / sAB : 1.0;
    case NormalizationEnum::OnePlusMutualInformationOverJointEntropy:
      return sAB > 0.0 ? 1.0 + this->GetMutualInformation(definition) / sAB : 1.0;
    case NormalizationEnum::EntropyCorrelationCoefficient:
      return sA + sB > 0.0 ? 2.0 * this->GetMutualInformation(definition) / (sA + sB) : 0.0;
  }
  return 0.0;
}

void
TsallisInformationMeasures::AddEntropyGradient(double cA, double cB, double cAB, std::vector<double> & gradient) const
{
  const double        q = m_Q;
  const double        inverseTotal = 1.0 / m_Total;
  const SizeValueType fixedBins = m_FixedMarginal.size();
  const SizeValueType movingBins = m_MovingMarginal.size();
  std::vector<double> dB(movingBins);
  for (SizeValueType b = 0; b < movingBins; ++b)
  {
    dB[b] = cB * TsallisEntropy::TermDerivative(m_MovingMarginal[b] * inverseTotal, q);
  }
  for (SizeValueType a = 0; a < fixedBins; ++a)
  {
    const double dA = cA * TsallisEntropy::TermDerivative(m_FixedMarginal[a] * inverseTotal, q);
    for (SizeValueType b = 0; b < movingBins; ++b)
    {
      const SizeValueType i = a * movingBins + b;
      if (m_Joint[i] > 0.0)
      {
        gradient[i] += dA + dB[b] + cAB * TsallisEntropy::TermDerivative(m_Joint[i] * inverseTotal, q);
      }
    }
  }
}

void
TsallisInformationMeasures::AddMutualInformationGradient(MutualInformationDefinitionEnum definition, double scale,
                                                         std::vector<double> & gradient) const
{
  const double q = m_Q;
  switch (definition)
  {
    case MutualInformationDefinitionEnum::PseudoAdditive:
      this->AddEntropyGradient(
        scale * (1.0 + (1.0 - q) * m_MovingEntropy), scale * (1.0 + (1.0 - q) * m_FixedEntropy), -scale, gradient);
      return;
    case MutualInformationDefinitionEnum::Additive:
      this->AddEntropyGradient(scale, scale, -scale, gradient);
      return;
    case MutualInformationDefinitionEnum::RelativeEntropy:
      break;
  }
  // dD/dp(a,b) = q ln r phi(d ln r) - U_A(a) - U_B(b) (+ a constant), U_B(b) = sum_a p r^d / p_B(b).
  const double        d = q - 1.0;
  const SizeValueType fixedBins = m_FixedMarginal.size();
  const SizeValueType movingBins = m_MovingMarginal.size();
  std::vector<double> UA(fixedBins, 0.0);
  std::vector<double> UB(movingBins, 0.0);
  for (SizeValueType a = 0; a < fixedBins; ++a)
  {
    for (SizeValueType b = 0; b < movingBins; ++b)
    {
      const double n = m_Joint[a * movingBins + b];
      if (n > 0.0)
      {
        const double rd = std::exp(d * LogRatio(a, b));
        UA[a] += n * rd;
        UB[b] += n * rd;
      }
    }
  }
  for (SizeValueType a = 0; a < fixedBins; ++a)
  {
    UA[a] = m_FixedMarginal[a] > 0.0 ? UA[a] / m_FixedMarginal[a] : 0.0;
  }
  for (SizeValueType b = 0; b < movingBins; ++b)
  {
    UB[b] = m_MovingMarginal[b] > 0.0 ? UB[b] / m_MovingMarginal[b] : 0.0;
  }
  for (SizeValueType a = 0; a < fixedBins; ++a)
  {
    for (SizeValueType b = 0; b < movingBins; ++b)
    {
      if (m_Joint[a * movingBins + b] > 0.0)
      {
        const double logR = LogRatio(a, b);
        gradient[a * movingBins + b] += scale * (q * logR * TsallisEntropy::ExpM1OverX(d * logR) - UA[a] - UB[b]);
      }
    }
  }
}

void
TsallisInformationMeasures::AddNormalizedMutualInformationGradient(NormalizationEnum               normalization,
                                                                   MutualInformationDefinitionEnum definition,
                                                                   std::vector<double> &           gradient) const
{
  const double sA = m_FixedEntropy;
  const double sB = m_MovingEntropy;
  const double sAB = m_JointEntropy;
  switch (normalization)
  {
    case NormalizationEnum::EntropyRatio:
      if (sAB > 0.0)
      {
        // d[(sA + sB)/sAB] = (dsA + dsB)/sAB - (sA + sB)/sAB^2 dsAB
        this->AddEntropyGradient(1.0 / sAB, 1.0 / sAB, -(sA + sB) / (sAB * sAB), gradient);
      }
      return;
    case NormalizationEnum::OnePlusMutualInformationOverJointEntropy:
      if (sAB > 0.0)
      {
        const double mi = this->GetMutualInformation(definition);
        this->AddMutualInformationGradient(definition, 1.0 / sAB, gradient);
        this->AddEntropyGradient(0.0, 0.0, -mi / (sAB * sAB), gradient);
      }
      return;
    case NormalizationEnum::EntropyCorrelationCoefficient:
      if (sA + sB > 0.0)
      {
        const double mi = this->GetMutualInformation(definition);
        const double sum = sA + sB;
        this->AddMutualInformationGradient(definition, 2.0 / sum, gradient);
        this->AddEntropyGradient(-2.0 * mi / (sum * sum), -2.0 * mi / (sum * sum), 0.0, gradient);
      }
      return;
  }
}
} // end namespace itk
