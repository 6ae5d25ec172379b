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
#include "itkTsallisEntropy.h"

#include "itkMacro.h"
#include "itkTsallisInformationMeasures.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace
{
// Direct textbook formula, independent of the library's stable form.
double
DirectTsallis(const std::vector<double> & p, double q)
{
  double sum = 0.0;
  for (double v : p)
  {
    if (v > 0.0)
    {
      sum += std::pow(v, q);
    }
  }
  return (1.0 - sum) / (q - 1.0);
}

double
DirectShannon(const std::vector<double> & p)
{
  double h = 0.0;
  for (double v : p)
  {
    if (v > 0.0)
    {
      h -= v * std::log(v);
    }
  }
  return h;
}

double
Entropy(const std::vector<double> & p, double q)
{
  return itk::TsallisEntropy::FromWeights(p.data(), p.size(), 1.0, q);
}
} // namespace

TEST(TsallisEntropy, UniformDistributionClosedForm)
{
  for (unsigned int W : { 2u, 7u, 64u, 4096u })
  {
    const std::vector<double> p(W, 1.0 / W);
    for (double q : { 0.3, 0.5, 0.9, 1.1, 1.5, 2.0, 3.0 })
    {
      const double expected = (1.0 - std::pow(static_cast<double>(W), 1.0 - q)) / (q - 1.0);
      EXPECT_NEAR(Entropy(p, q), expected, 1e-12 * std::max(1.0, expected)) << "W=" << W << " q=" << q;
    }
    EXPECT_NEAR(Entropy(p, 1.0), std::log(static_cast<double>(W)), 1e-12);
  }
}

TEST(TsallisEntropy, TwoLevelDistributionAgainstDirectFormula)
{
  // p = (x, 1 - x): S_q = (1 - x^q - (1-x)^q) / (q - 1).
  for (double x : { 0.01, 0.2, 0.5, 0.93 })
  {
    const std::vector<double> p{ x, 1.0 - x };
    for (double q : { 0.3, 0.9, 1.1, 2.0 })
    {
      const double expected = (1.0 - std::pow(x, q) - std::pow(1.0 - x, q)) / (q - 1.0);
      EXPECT_NEAR(Entropy(p, q), expected, 1e-13);
    }
    EXPECT_NEAR(Entropy(p, 1.0), -x * std::log(x) - (1.0 - x) * std::log(1.0 - x), 1e-15);
  }
}

TEST(TsallisEntropy, WeightsNeedNoNormalisation)
{
  const std::vector<double> counts{ 3.0, 0.0, 5.0, 12.0 };
  std::vector<double>       p;
  for (double c : counts)
  {
    p.push_back(c / 20.0);
  }
  for (double q : { 0.5, 1.0, 2.0 })
  {
    EXPECT_NEAR(itk::TsallisEntropy::FromWeights(counts.data(), counts.size(), 20.0, q), Entropy(p, q), 1e-15);
  }
}

TEST(TsallisEntropy, ContinuousAtQEqualOne)
{
  const std::vector<double> p{ 0.05, 0.1, 0.15, 0.2, 0.5 };
  const double              shannon = DirectShannon(p);
  EXPECT_NEAR(Entropy(p, 1.0), shannon, 1e-15);
  for (double q : { 1.0 - 1e-6, 1.0 + 1e-6, 1.0 - 1e-9, 1.0 + 1e-12 })
  {
    EXPECT_NEAR(Entropy(p, q), shannon, 1e-5) << "q=" << q;
  }
  // Away from 1 the stable form agrees with the textbook formula.
  for (double q : { 0.999, 1.001, 0.9, 1.2 })
  {
    EXPECT_NEAR(Entropy(p, q), DirectTsallis(p, q), 1e-10) << "q=" << q;
  }
}

TEST(TsallisEntropy, PseudoAdditivityOfIndependentSystems)
{
  const std::vector<double> pa{ 0.1, 0.6, 0.3 };
  const std::vector<double> pb{ 0.25, 0.25, 0.4, 0.1 };
  std::vector<double>       pab;
  for (double a : pa)
  {
    for (double b : pb)
    {
      pab.push_back(a * b);
    }
  }
  for (double q : { 0.3, 0.9, 1.0, 1.1, 2.0 })
  {
    const double sA = Entropy(pa, q);
    const double sB = Entropy(pb, q);
    EXPECT_NEAR(Entropy(pab, q), itk::TsallisEntropy::PseudoAdditiveSum(sA, sB, q), 1e-13) << "q=" << q;
    // The correction (1-q) S_A S_B is positive for q < 1 and negative for q > 1.
    if (q < 1.0)
    {
      EXPECT_GT(Entropy(pab, q), sA + sB);
    }
    if (q > 1.0)
    {
      EXPECT_LT(Entropy(pab, q), sA + sB);
    }
  }
}

TEST(TsallisEntropy, TermDerivativeMatchesFiniteDifferences)
{
  for (double q : { 0.5, 1.0, 1.5 })
  {
    for (double p : { 0.01, 0.2, 0.7 })
    {
      const double h = 1e-6;
      // Term(p) = (p - p^q)/(q - 1), whose derivative is (1 - q p^(q-1))/(q - 1) (-(ln p + 1) at q = 1).
      const double fd = (itk::TsallisEntropy::Term(p + h, q) - itk::TsallisEntropy::Term(p - h, q)) / (2.0 * h);
      const double exact = (q == 1.0) ? -(std::log(p) + 1.0) : (1.0 - q * std::pow(p, q - 1.0)) / (q - 1.0);
      EXPECT_NEAR(itk::TsallisEntropy::TermDerivative(p, q), exact, 1e-12) << "q=" << q << " p=" << p;
      EXPECT_NEAR(itk::TsallisEntropy::TermDerivative(p, q), fd, 1e-6) << "q=" << q << " p=" << p;
    }
  }
}

TEST(TsallisEntropy, ExpM1OverXIsAccurateEverywhere)
{
  EXPECT_EQ(itk::TsallisEntropy::ExpM1OverX(0.0), 1.0);
  for (double x : { -30.0, -1.0, -1e-3, -1e-6, 1e-8, 1e-4, 0.5, 20.0 })
  {
    EXPECT_NEAR(itk::TsallisEntropy::ExpM1OverX(x), std::expm1(x) / x, 1e-14 * std::max(1.0, std::expm1(x) / x));
  }
}

TEST(TsallisEntropy, InvalidEntropicIndexThrows)
{
  EXPECT_THROW(itk::TsallisEntropy::VerifyEntropicIndex(0.0), itk::ExceptionObject);
  EXPECT_THROW(itk::TsallisEntropy::VerifyEntropicIndex(-1.0), itk::ExceptionObject);
  EXPECT_THROW(itk::TsallisEntropy::VerifyEntropicIndex(std::numeric_limits<double>::quiet_NaN()),
               itk::ExceptionObject);
  EXPECT_THROW(itk::TsallisEntropy::VerifyEntropicIndex(std::numeric_limits<double>::infinity()), itk::ExceptionObject);
  EXPECT_NO_THROW(itk::TsallisEntropy::VerifyEntropicIndex(1e-3));
  const std::vector<double> p{ 1.0 };
  EXPECT_THROW(itk::TsallisEntropy::FromWeights(p.data(), 1, 0.0, 1.0), itk::ExceptionObject);
}

// ---------------------------------------------------------------------------------------------------------------
// TsallisInformationMeasures: closed forms of 2 x 2 histograms, and the histogram gradient of every measure against
// finite differences that keep the total fixed.
namespace
{
using Measures = itk::TsallisInformationMeasures;
using Definition = Measures::MutualInformationDefinitionEnum;
using Normalization = Measures::NormalizationEnum;

Measures
MakeMeasures(const std::vector<double> & joint, itk::SizeValueType fixedBins, itk::SizeValueType movingBins, double q)
{
  Measures m;
  m.Reset(fixedBins, movingBins);
  m.GetModifiableJointHistogram() = joint;
  double total = 0.0;
  for (double v : joint)
  {
    total += v;
  }
  m.Update(total, q);
  return m;
}
} // namespace

TEST(TsallisInformationMeasures, IndependentAndIdenticalTwoByTwoHistograms)
{
  for (double q : { 0.7, 1.0, 1.3 })
  {
    const double s = q == 1.0 ? std::log(2.0) : (1.0 - 2.0 * std::pow(0.5, q)) / (q - 1.0); // S_q(1/2, 1/2)
    // Independent uniform A and B: p = 1/4 everywhere; S_AB = S_q of four equal cells.
    const double sAB = q == 1.0 ? std::log(4.0) : (1.0 - 4.0 * std::pow(0.25, q)) / (q - 1.0);
    const auto   independent = MakeMeasures({ 3.0, 3.0, 3.0, 3.0 }, 2, 2, q);
    EXPECT_NEAR(independent.GetFixedEntropy(), s, 1e-14);
    EXPECT_NEAR(independent.GetMovingEntropy(), s, 1e-14);
    EXPECT_NEAR(independent.GetJointEntropy(), sAB, 1e-14);
    EXPECT_NEAR(independent.GetMutualInformation(Definition::PseudoAdditive), 0.0, 1e-14); // pseudo-additivity
    EXPECT_NEAR(independent.GetMutualInformation(Definition::RelativeEntropy), 0.0, 1e-14);
    EXPECT_NEAR(independent.GetMutualInformation(Definition::Additive), 2.0 * s - sAB, 1e-14);
    EXPECT_NEAR(independent.GetNormalizedMutualInformation(Normalization::EntropyRatio, Definition::PseudoAdditive),
                2.0 * s / sAB,
                1e-14);

    // A = B: the joint entropy is each marginal's, MI_q = 2 S + (1 - q) S^2 - S, NMI = 2, ECC = MI_q / S.
    const auto   identical = MakeMeasures({ 5.0, 0.0, 0.0, 5.0 }, 2, 2, q);
    const double mi = s + (1.0 - q) * s * s;
    EXPECT_NEAR(identical.GetJointEntropy(), s, 1e-14);
    EXPECT_NEAR(identical.GetMutualInformation(Definition::PseudoAdditive), mi, 1e-14);
    EXPECT_NEAR(
      identical.GetNormalizedMutualInformation(Normalization::EntropyRatio, Definition::PseudoAdditive), 2.0, 1e-14);
    EXPECT_NEAR(identical.GetNormalizedMutualInformation(Normalization::EntropyCorrelationCoefficient,
                                                         Definition::PseudoAdditive),
                mi / s,
                1e-14);
    EXPECT_NEAR(identical.GetNormalizedMutualInformation(Normalization::OnePlusMutualInformationOverJointEntropy,
                                                         Definition::PseudoAdditive),
                1.0 + mi / s,
                1e-14);
  }
  // One occupied cell: all entropies are zero and the normalisations take their documented values.
  const auto single = MakeMeasures({ 0.0, 7.0, 0.0, 0.0 }, 2, 2, 1.2);
  EXPECT_EQ(single.GetJointEntropy(), 0.0);
  EXPECT_EQ(single.GetNormalizedMutualInformation(Normalization::EntropyRatio, Definition::PseudoAdditive), 1.0);
  EXPECT_EQ(
    single.GetNormalizedMutualInformation(Normalization::EntropyCorrelationCoefficient, Definition::PseudoAdditive),
    0.0);
}

TEST(TsallisInformationMeasures, GradientsMatchFiniteDifferences)
{
  // A 3 x 4 histogram with every cell occupied (the gradient is that of the occupied cells).
  const std::vector<double> joint = { 5.0, 1.0, 2.5, 0.7, 0.3, 4.0, 1.1, 2.0, 1.7, 0.9, 3.3, 0.4 };
  double                    total = 0.0;
  for (double v : joint)
  {
    total += v;
  }
  const Normalization normalizations[] = { Normalization::EntropyRatio,
                                           Normalization::OnePlusMutualInformationOverJointEntropy,
                                           Normalization::EntropyCorrelationCoefficient };
  const Definition    definitions[] = { Definition::PseudoAdditive, Definition::Additive, Definition::RelativeEntropy };
  for (double q : { 0.8, 1.0, 1.5 })
  {
    for (int measure = 0; measure < 12; ++measure)
    {
      const bool          isMI = measure < 3;
      const Definition    definition = definitions[measure % 3];
      const Normalization normalization = normalizations[isMI ? 0 : (measure - 3) / 3];
      auto                value = [&](const std::vector<double> & h) {
        const auto m = MakeMeasures(h, 3, 4, q);
        return isMI ? m.GetMutualInformation(definition) : m.GetNormalizedMutualInformation(normalization, definition);
      };
      const auto          m = MakeMeasures(joint, 3, 4, q);
      std::vector<double> gradient(joint.size(), 0.0);
      if (isMI)
      {
        m.AddMutualInformationGradient(definition, 1.0, gradient);
      }
      else
      {
        m.AddNormalizedMutualInformationGradient(normalization, definition, gradient);
      }
      // Moving weight w from cell j to cell i keeps the total: dF/dw = (g_i - g_j) / N in terms of p = n / N.
      const double w = 1e-6 * total;
      for (std::size_t i = 0; i < joint.size(); ++i)
      {
        const std::size_t j = (i + 5) % joint.size();
        auto              plus = joint;
        auto              minus = joint;
        plus[i] += w;
        plus[j] -= w;
        minus[i] -= w;
        minus[j] += w;
        const double numeric = (value(plus) - value(minus)) / (2.0 * w / total);
        EXPECT_NEAR(gradient[i] - gradient[j], numeric, 1e-6 * (1.0 + std::abs(numeric)))
          << "q " << q << " measure " << measure << " cells " << i << ", " << j;
      }
    }
  }
}

TEST(TsallisInformationMeasures, RefusesAnEmptyHistogramAndABadIndex)
{
  Measures m;
  m.Reset(2, 2);
  EXPECT_THROW(m.Update(0.0, 1.0), itk::ExceptionObject);
  EXPECT_THROW(m.Update(1.0, 0.0), itk::ExceptionObject);
  m.GetModifiableJointHistogram().resize(3);
  EXPECT_THROW(m.Update(1.0, 1.0), itk::ExceptionObject);
}
