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
#include "itkHillClimbingOptimizerv4.h"

#include "itkEuler2DTransform.h"
#include "itkImage.h"
#include "itkImageRegionConstIteratorWithIndex.h"
#include "itkImageRegionIteratorWithIndex.h"
#include "itkImageRegistrationMethodv4.h"
#include "itkMultiThreaderBase.h"
#include "itkMeanSquaresImageToImageMetricv4.h"
#include "itkMultiResolutionHillClimbingRegistration.h"
#include "itkNormalizedTsallisMutualInformationImageToImageMetricv4.h"
#include "itkRegistrationParameterScalesFromPhysicalShift.h"
#include "itkTranslationTransform.h"
#include "itkTsallisRegistrationMacro.h"

#include "itkTsallisThrownMessage.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <sstream>
#include <vector>

namespace
{

/** An analytic cost function as a v4 metric:
 *  f(p) = sum_k a_k (p_k - c_k)^2 + r sum_k (1 - cos(w (p_k - c_k))).
 *  Every GetValue() is logged with the parameters it was evaluated at. */
class AnalyticMetric : public itk::ObjectToObjectMetricBase
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(AnalyticMetric);

  using Self = AnalyticMetric;
  using Superclass = itk::ObjectToObjectMetricBase;
  using Pointer = itk::SmartPointer<Self>;
  using ConstPointer = itk::SmartPointer<const Self>;

  itkNewMacro(Self);
  itkOverrideGetNameOfClassMacro(AnalyticMetric);

  void
  SetBowl(const std::vector<double> & center, const std::vector<double> & curvature)
  {
    m_Center = center;
    m_Curvature = curvature;
    m_Parameters.SetSize(static_cast<unsigned int>(center.size()));
    m_Parameters.Fill(0.0);
  }

  void
  SetRipple(double amplitude, double frequency)
  {
    m_RippleAmplitude = amplitude;
    m_RippleFrequency = frequency;
  }

  double
  Evaluate(const ParametersType & p) const
  {
    double value = 0.0;
    for (unsigned int k = 0; k < p.Size(); ++k)
    {
      const double d = p[k] - m_Center[k];
      value += m_Curvature[k] * d * d + m_RippleAmplitude * (1.0 - std::cos(m_RippleFrequency * d));
    }
    return value;
  }

  void
  Initialize() override
  {}

  MeasureType
  GetValue() const override
  {
    m_Log.push_back(m_Parameters);
    if (m_ThrowAfter > 0 && m_Log.size() > m_ThrowAfter)
    {
      itkExceptionMacro("AnalyticMetric: simulated failure");
    }
    return Evaluate(m_Parameters);
  }

  void
  GetDerivative(DerivativeType & derivative) const override
  {
    derivative.SetSize(m_Parameters.Size());
    for (unsigned int k = 0; k < m_Parameters.Size(); ++k)
    {
      const double d = m_Parameters[k] - m_Center[k];
      derivative[k] =
        2.0 * m_Curvature[k] * d + m_RippleAmplitude * m_RippleFrequency * std::sin(m_RippleFrequency * d);
    }
  }

  void
  GetValueAndDerivative(MeasureType & value, DerivativeType & derivative) const override
  {
    value = GetValue();
    GetDerivative(derivative);
  }

  NumberOfParametersType
  GetNumberOfParameters() const override
  {
    return m_Parameters.Size();
  }

  NumberOfParametersType
  GetNumberOfLocalParameters() const override
  {
    return m_Parameters.Size();
  }

  void
  SetParameters(ParametersType & parameters) override
  {
    m_Parameters = parameters;
  }

  const ParametersType &
  GetParameters() const override
  {
    return m_Parameters;
  }

  bool
  HasLocalSupport() const override
  {
    return m_LocalSupport;
  }

  void
  UpdateTransformParameters(const DerivativeType & derivative, ParametersValueType factor) override
  {
    for (unsigned int k = 0; k < m_Parameters.Size(); ++k)
    {
      m_Parameters[k] += factor * derivative[k];
    }
  }

  mutable std::vector<ParametersType> m_Log;
  size_t                              m_ThrowAfter = 0;
  bool                                m_LocalSupport = false;

protected:
  AnalyticMetric() = default;
  ~AnalyticMetric() override = default;

private:
  ParametersType      m_Parameters;
  std::vector<double> m_Center;
  std::vector<double> m_Curvature;
  double              m_RippleAmplitude = 0.0;
  double              m_RippleFrequency = 1.0;
};

using OptimizerType = itk::HillClimbingOptimizerv4;
using ParametersTypeForTest = OptimizerType::ParametersType;
using StopCondition = itk::StopConditionObjectToObjectOptimizerEnum;

bool
Contains(const std::string & text, const std::string & part)
{
  return text.find(part) != std::string::npos;
}

/** Runs to the minimum step on a separable quadratic bowl and checks the guarantee of the documented
 * termination rule: |x_k - c_k| <= h_last / (2 sqrt(s_k)) < minimum / sqrt(s_k) for factor 0.5. */
void
CheckBowlMinimum(const std::vector<double> & center, const std::vector<double> & curvature,
                 const std::vector<double> & scales)
{
  auto metric = AnalyticMetric::New();
  metric->SetBowl(center, curvature);
  auto optimizer = OptimizerType::New();
  optimizer->SetMetric(metric);
  optimizer->SetInitialStepLength(4.0);
  optimizer->SetMinimumStepLength(4.0 / 256.0);
  OptimizerType::ScalesType s(static_cast<unsigned int>(scales.size()));
  for (unsigned int k = 0; k < scales.size(); ++k)
  {
    s[k] = scales[k];
  }
  optimizer->SetScales(s);
  optimizer->StartOptimization();

  EXPECT_EQ(optimizer->GetStopCondition(), StopCondition::STEP_TOO_SMALL) << optimizer->GetStopConditionDescription();
  const auto & x = metric->GetParameters();
  for (unsigned int k = 0; k < center.size(); ++k)
  {
    EXPECT_LE(std::abs(x[k] - center[k]), optimizer->GetMinimumStepLength() / std::sqrt(scales[k]))
      << "parameter " << k;
  }
  EXPECT_DOUBLE_EQ(optimizer->GetValue(), metric->Evaluate(x));
  EXPECT_LT(optimizer->GetCurrentStepLength(), optimizer->GetMinimumStepLength());
  EXPECT_GE(optimizer->GetCurrentStepLength(), 0.5 * optimizer->GetMinimumStepLength());
  EXPECT_EQ(optimizer->GetCurrentIteration(),
            optimizer->GetNumberOfAcceptedMoves() + optimizer->GetNumberOfStepReductions());
  // Steps 4, 2, ..., 4/256: nine values, each ending with one reduction.
  EXPECT_EQ(optimizer->GetNumberOfStepReductions(), 9u);
  EXPECT_EQ(optimizer->GetNumberOfMetricEvaluations(), 1 + 2 * center.size() * optimizer->GetCurrentIteration());
  EXPECT_EQ(metric->m_Log.size(), optimizer->GetNumberOfMetricEvaluations());
}

} // namespace


TEST(HillClimbingOptimizerv4, ShiftedQuadraticBowlIn6D)
{
  CheckBowlMinimum({ 3.1, -2.7, 0.45, 10.2, -7.3, 1.05 }, { 1, 1, 1, 1, 1, 1 }, { 1, 1, 1, 1, 1, 1 });
}

TEST(HillClimbingOptimizerv4, AnisotropicBowlWithScales)
{
  CheckBowlMinimum({ 0.3, -2.7, 12.5, 0.07, -7.3, 1.05 }, { 100, 1, 0.01, 25, 4, 1 }, { 400, 1, 0.25, 1e4, 1, 16 });
}

// Reusing the values of revisited positions changes neither the path nor the result, only the number of GetValue()
// calls: with dyadic steps and unit scales every accepted move returns to the previous position along one axis, so
// at least one value per move is reused, and no position is ever evaluated twice.
TEST(HillClimbingOptimizerv4, ReusedValuesLeaveThePathUnchanged)
{
  std::vector<ParametersTypeForTest> positions[2];
  std::vector<double>                finalParameters[2];
  itk::SizeValueType                 evaluations[2];
  itk::SizeValueType                 calls[2];
  itk::SizeValueType                 reused[2];
  itk::SizeValueType                 moves[2];
  for (int reuse = 0; reuse < 2; ++reuse)
  {
    auto metric = AnalyticMetric::New();
    metric->SetBowl({ 3.1, -2.7, 0.45, 10.2, -7.3, 1.05 }, { 1, 2, 1, 0.5, 1, 3 });
    metric->SetRipple(0.3, 2.0);
    auto optimizer = OptimizerType::New();
    optimizer->SetMetric(metric);
    optimizer->SetInitialStepLength(4.0);
    optimizer->SetMinimumStepLength(4.0 / 256.0);
    OptimizerType::ScalesType scales(6);
    scales.Fill(1.0);
    optimizer->SetScales(scales);
    optimizer->SetReuseMetricValues(reuse == 1);
    optimizer->AddObserver(itk::IterationEvent(), [&, reuse](const itk::EventObject &) {
      positions[reuse].push_back(metric->GetParameters());
    });
    optimizer->StartOptimization();
    finalParameters[reuse].assign(metric->GetParameters().begin(), metric->GetParameters().end());
    evaluations[reuse] = optimizer->GetNumberOfMetricEvaluations();
    calls[reuse] = metric->m_Log.size();
    reused[reuse] = optimizer->GetNumberOfReusedMetricValues();
    moves[reuse] = optimizer->GetNumberOfAcceptedMoves();
    if (reuse == 1)
    {
      for (std::size_t i = 0; i < metric->m_Log.size(); ++i)
      {
        for (std::size_t j = 0; j < i; ++j)
        {
          EXPECT_NE(metric->m_Log[i], metric->m_Log[j]) << "position evaluated twice: calls " << j << " and " << i;
        }
      }
    }
  }
  EXPECT_EQ(positions[0], positions[1]); // the same position after every iteration
  EXPECT_EQ(finalParameters[0], finalParameters[1]);
  EXPECT_EQ(evaluations[0], evaluations[1]);
  EXPECT_EQ(moves[0], moves[1]);
  EXPECT_GT(moves[1], 10u);
  EXPECT_EQ(reused[0], 0u);
  EXPECT_EQ(calls[0], evaluations[0]);
  EXPECT_GE(reused[1], moves[1]);
  EXPECT_EQ(calls[1], evaluations[1] - reused[1]);
}

TEST(HillClimbingOptimizerv4, NeverAcceptsAWorseValue)
{
  auto metric = AnalyticMetric::New();
  metric->SetBowl({ 2.3, -1.7, 0.9 }, { 0.2, 1.0, 0.5 });
  metric->SetRipple(0.8, 4.0); // many local minima
  auto optimizer = OptimizerType::New();
  optimizer->SetMetric(metric);
  optimizer->SetInitialStepLength(1.3);
  optimizer->SetMinimumStepLength(0.001);

  std::vector<double> values;
  std::vector<double> steps;
  std::vector<double> independent;
  optimizer->AddObserver(itk::IterationEvent(), [&](const itk::EventObject &) {
    values.push_back(optimizer->GetValue());
    steps.push_back(optimizer->GetCurrentStepLength());
    independent.push_back(metric->Evaluate(metric->GetParameters()));
  });
  optimizer->StartOptimization();

  ASSERT_GT(values.size(), 10u);
  const double start = metric->Evaluate(metric->m_Log.front());
  double       previousValue = start;
  double       previousStep = 1.3;
  for (size_t i = 0; i < values.size(); ++i)
  {
    EXPECT_DOUBLE_EQ(values[i], independent[i]) << "iteration " << i;
    if (steps[i] == previousStep)
    {
      EXPECT_LT(values[i], previousValue) << "a move must improve strictly, iteration " << i;
    }
    else
    {
      EXPECT_DOUBLE_EQ(steps[i], 0.5 * previousStep) << "iteration " << i;
      EXPECT_EQ(values[i], previousValue) << "a reduction must not move, iteration " << i;
    }
    previousValue = values[i];
    previousStep = steps[i];
  }
  // No logged evaluation that the optimiser ended on is worse than where it started.
  EXPECT_LE(optimizer->GetValue(), start);
}

TEST(HillClimbingOptimizerv4, ScalesAndWeightsGiveTheFirstNeighboursExactly)
{
  auto metric = AnalyticMetric::New();
  metric->SetBowl({ 0.0, 50.0, 0.0 }, { 1.0, 1.0, 1.0 });
  auto optimizer = OptimizerType::New();
  optimizer->SetMetric(metric);
  optimizer->SetInitialStepLength(3.0);
  optimizer->SetMinimumStepLength(0.5);
  optimizer->SetNumberOfIterations(1);
  OptimizerType::ScalesType scales(3);
  scales[0] = 4.0;
  scales[1] = 0.25;
  scales[2] = 100.0;
  optimizer->SetScales(scales);
  optimizer->StartOptimization();

  // Start + 6 neighbours at +-h / sqrt(s_k).
  ASSERT_EQ(metric->m_Log.size(), 7u);
  const double expected[3] = { 3.0 / 2.0, 3.0 / 0.5, 3.0 / 10.0 };
  for (unsigned int k = 0; k < 3; ++k)
  {
    for (unsigned int sign = 0; sign < 2; ++sign)
    {
      const auto & p = metric->m_Log[1 + 2 * k + sign];
      for (unsigned int j = 0; j < 3; ++j)
      {
        EXPECT_DOUBLE_EQ(p[j], j == k ? (sign == 0 ? expected[k] : -expected[k]) : 0.0);
      }
    }
  }
  // The best neighbour is +6 along parameter 1: the first move is exactly h / sqrt(s_1).
  EXPECT_EQ(metric->GetParameters()[0], 0.0);
  EXPECT_EQ(metric->GetParameters()[1], 6.0);
  EXPECT_EQ(metric->GetParameters()[2], 0.0);
  EXPECT_EQ(optimizer->GetStopCondition(), StopCondition::MAXIMUM_NUMBER_OF_ITERATIONS);

  // Weights multiply the increment; a zero weight holds a parameter fixed and costs no evaluation.
  metric->m_Log.clear();
  OptimizerType::ParametersType origin(3);
  origin.Fill(0.0);
  metric->SetParameters(origin);
  OptimizerType::ScalesType weights(3);
  weights[0] = 0.5;
  weights[1] = 0.0;
  weights[2] = 1.0;
  optimizer->SetWeights(weights);
  optimizer->StartOptimization();
  ASSERT_EQ(metric->m_Log.size(), 5u);
  EXPECT_DOUBLE_EQ(metric->m_Log[1][0], 0.75);
  EXPECT_DOUBLE_EQ(metric->m_Log[2][0], -0.75);
  EXPECT_DOUBLE_EQ(metric->m_Log[3][2], 0.3);
  EXPECT_DOUBLE_EQ(metric->m_Log[4][2], -0.3);
  EXPECT_EQ(optimizer->GetNumberOfMetricEvaluations(), 5u);
}

TEST(HillClimbingOptimizerv4, HandCountedPathAndEvaluations)
{
  // f = (x-3)^2 + (y+1)^2 from (0,0), step 1, minimum 0.5, factor 0.5:
  //  (0,0) f=10 -> (1,0) 5 -> (2,0) 2 -> (3,0) 1 [tie with (2,-1): +x comes first] -> (3,-1) 0,
  //  then no neighbour improves at step 1 and at step 0.5; step 0.25 < 0.5 stops.
  //  6 iterations x 4 neighbours + 1 start = 25 evaluations.
  auto metric = AnalyticMetric::New();
  metric->SetBowl({ 3.0, -1.0 }, { 1.0, 1.0 });
  auto optimizer = OptimizerType::New();
  optimizer->SetMetric(metric);
  optimizer->SetInitialStepLength(1.0);
  optimizer->SetMinimumStepLength(0.5);

  std::vector<std::pair<double, double>> path;
  std::vector<double>                    steps;
  optimizer->AddObserver(itk::IterationEvent(), [&](const itk::EventObject &) {
    path.emplace_back(metric->GetParameters()[0], metric->GetParameters()[1]);
    steps.push_back(optimizer->GetCurrentStepLength());
  });
  optimizer->StartOptimization();

  const std::vector<std::pair<double, double>> expectedPath = { { 1, 0 },  { 2, 0 },  { 3, 0 },
                                                                { 3, -1 }, { 3, -1 }, { 3, -1 } };
  const std::vector<double>                    expectedSteps = { 1, 1, 1, 1, 0.5, 0.25 };
  EXPECT_EQ(path, expectedPath);
  EXPECT_EQ(steps, expectedSteps);
  EXPECT_EQ(optimizer->GetCurrentIteration(), 6u);
  EXPECT_EQ(optimizer->GetNumberOfAcceptedMoves(), 4u);
  EXPECT_EQ(optimizer->GetNumberOfStepReductions(), 2u);
  EXPECT_EQ(optimizer->GetNumberOfMetricEvaluations(), 25u);
  EXPECT_EQ(metric->m_Log.size(), 25u);
  EXPECT_EQ(optimizer->GetValue(), 0.0);
  EXPECT_EQ(optimizer->GetStopCondition(), StopCondition::STEP_TOO_SMALL);
  EXPECT_TRUE(Contains(optimizer->GetStopConditionDescription(), "fell below the minimum step length"))
    << optimizer->GetStopConditionDescription();
}

// The refinement puts every parameter of a quadratic bowl at its minimum, from wherever the climb stopped (the
// parabola through three points of a quadratic is the quadratic), at the cost of 2m + 1 evaluations.
TEST(HillClimbingOptimizerv4, ParabolicRefinementFindsTheMinimumOfAQuadratic)
{
  const std::vector<double> centre = { 0.3, -0.7, 0.45 };
  itk::SizeValueType        withoutRefinement = 0;
  for (double r : { 0.0, 0.5 })
  {
    auto metric = AnalyticMetric::New();
    metric->SetBowl(centre, { 1.0, 4.0, 0.5 });
    auto optimizer = OptimizerType::New();
    optimizer->SetMetric(metric);
    optimizer->SetInitialStepLength(1.0);
    optimizer->SetMinimumStepLength(0.25);
    optimizer->SetParabolicRefinementStep(r);
    optimizer->StartOptimization();
    EXPECT_EQ(optimizer->GetStopCondition(), StopCondition::STEP_TOO_SMALL);
    const auto & p = metric->GetParameters();
    if (r > 0.0)
    {
      for (unsigned int k = 0; k < 3; ++k)
      {
        EXPECT_NEAR(p[k], centre[k], 1e-12) << k;
      }
      EXPECT_NEAR(optimizer->GetValue(), 0.0, 1e-20);
      EXPECT_TRUE(optimizer->GetRefined());
      EXPECT_EQ(optimizer->GetNumberOfMetricEvaluations(), withoutRefinement + 2 * 3 + 1);
      EXPECT_TRUE(Contains(optimizer->GetStopConditionDescription(), "parabolic refinement over +-0.5"))
        << optimizer->GetStopConditionDescription();
    }
    else
    {
      withoutRefinement = optimizer->GetNumberOfMetricEvaluations();
      EXPECT_FALSE(optimizer->GetRefined());
      // The climb alone stops within half its last step (0.25 / 2) of the centre, but not at it.
      double distance2 = 0.0;
      for (unsigned int k = 0; k < 3; ++k)
      {
        EXPECT_LE(std::abs(p[k] - centre[k]), 0.125 + 1e-12) << k;
        distance2 += (p[k] - centre[k]) * (p[k] - centre[k]);
      }
      EXPECT_GT(distance2, 1e-4);
    }
  }
}

// On a bowl with deep ripples (period 0.2), the climb stops in a ripple's well. Over +-0.6 (three periods) the ripple
// adds the same value at x - 0.6, x and x + 0.6, so the parabola is the bowl's: the refinement lands on the centre.
TEST(HillClimbingOptimizerv4, ParabolicRefinementLooksPastRipplesAndIsClamped)
{
  const std::vector<double> centre = { 0.37, -0.61 };
  auto                      climbOnly = AnalyticMetric::New();
  auto                      refined = AnalyticMetric::New();
  double                    distance[2] = { 0.0, 0.0 };
  int                       i = 0;
  for (const auto & metric : { climbOnly, refined })
  {
    metric->SetBowl(centre, { 1.0, 1.0 });
    metric->SetRipple(0.2, 2.0 * 3.141592653589793 / 0.2);
    auto optimizer = OptimizerType::New();
    optimizer->SetMetric(metric);
    optimizer->SetInitialStepLength(1.0);
    optimizer->SetMinimumStepLength(1.0 / 64.0);
    optimizer->SetParabolicRefinementStep(i == 0 ? 0.0 : 0.6);
    optimizer->StartOptimization();
    const auto & p = metric->GetParameters();
    distance[i] = std::hypot(p[0] - centre[0], p[1] - centre[1]);
    ++i;
  }
  EXPECT_GT(distance[0], 0.05); // the climb is caught by a ripple
  EXPECT_LT(distance[1], 1e-9);
  // The refined run climbed the same path, then moved each parameter by at most the refinement step.
  for (unsigned int k = 0; k < 2; ++k)
  {
    EXPECT_LE(std::abs(refined->GetParameters()[k] - climbOnly->GetParameters()[k]), 0.6 + 1e-12) << k;
  }
}

TEST(HillClimbingOptimizerv4, StopConditions)
{
  auto metric = AnalyticMetric::New();
  metric->SetBowl({ 30.0, -20.0 }, { 1.0, 1.0 });
  auto optimizer = OptimizerType::New();
  optimizer->SetMetric(metric);
  optimizer->SetInitialStepLength(1.0);
  optimizer->SetMinimumStepLength(0.01);

  // Iteration cap, far from the minimum: three moves of one step along x.
  optimizer->SetNumberOfIterations(3);
  optimizer->StartOptimization();
  EXPECT_EQ(optimizer->GetStopCondition(), StopCondition::MAXIMUM_NUMBER_OF_ITERATIONS);
  EXPECT_TRUE(Contains(optimizer->GetStopConditionDescription(), "Maximum number of iterations (3)"))
    << optimizer->GetStopConditionDescription();
  EXPECT_EQ(optimizer->GetCurrentIteration(), 3u);
  EXPECT_EQ(metric->GetParameters()[0], 3.0);
  EXPECT_EQ(metric->GetParameters()[1], 0.0);
  EXPECT_EQ(optimizer->GetCurrentStepLength(), 1.0);

  // Evaluation budget: 1 + 4 k <= 10 allows two iterations, which continue from where the last run ended.
  optimizer->SetNumberOfIterations(1000);
  optimizer->SetMaximumNumberOfMetricEvaluations(10);
  optimizer->StartOptimization();
  EXPECT_EQ(optimizer->GetStopCondition(), StopCondition::MAXIMUM_NUMBER_OF_ITERATIONS);
  EXPECT_TRUE(Contains(optimizer->GetStopConditionDescription(), "Maximum number of metric evaluations (10)"))
    << optimizer->GetStopConditionDescription();
  EXPECT_EQ(optimizer->GetCurrentIteration(), 2u);
  EXPECT_EQ(optimizer->GetNumberOfMetricEvaluations(), 9u);
  EXPECT_EQ(metric->GetParameters()[0], 5.0);

  // Minimum step: runs to convergence.
  optimizer->SetMaximumNumberOfMetricEvaluations(0);
  optimizer->StartOptimization();
  EXPECT_EQ(optimizer->GetStopCondition(), StopCondition::STEP_TOO_SMALL);
  EXPECT_NEAR(metric->GetParameters()[0], 30.0, 0.01);
  EXPECT_NEAR(metric->GetParameters()[1], -20.0, 0.01);

  // A cap of zero iterations evaluates the start only.
  optimizer->SetNumberOfIterations(0);
  optimizer->StartOptimization();
  EXPECT_EQ(optimizer->GetStopCondition(), StopCondition::MAXIMUM_NUMBER_OF_ITERATIONS);
  EXPECT_EQ(optimizer->GetNumberOfMetricEvaluations(), 1u);
}

TEST(HillClimbingOptimizerv4, StopOptimizationFromAnObserver)
{
  auto metric = AnalyticMetric::New();
  metric->SetBowl({ 30.0, -20.0 }, { 1.0, 1.0 });
  auto optimizer = OptimizerType::New();
  optimizer->SetMetric(metric);
  optimizer->SetInitialStepLength(1.0);
  optimizer->SetMinimumStepLength(0.01);
  int starts = 0;
  int ends = 0;
  optimizer->AddObserver(itk::StartEvent(), [&](const itk::EventObject &) { ++starts; });
  optimizer->AddObserver(itk::EndEvent(), [&](const itk::EventObject &) { ++ends; });
  optimizer->AddObserver(itk::IterationEvent(), [&](const itk::EventObject &) {
    if (optimizer->GetCurrentIteration() == 4)
    {
      optimizer->StopOptimization();
    }
  });
  optimizer->StartOptimization();
  EXPECT_EQ(optimizer->GetCurrentIteration(), 4u);
  EXPECT_EQ(optimizer->GetNumberOfMetricEvaluations(), 17u);
  EXPECT_EQ(metric->GetParameters()[0], 4.0);
  EXPECT_EQ(optimizer->GetStopCondition(), StopCondition::OTHER_ERROR);
  EXPECT_TRUE(Contains(optimizer->GetStopConditionDescription(), "StopOptimization() was called"))
    << optimizer->GetStopConditionDescription();
  EXPECT_EQ(starts, 1);
  EXPECT_EQ(ends, 1);

  // ResumeOptimization continues from the same position and step.
  optimizer->RemoveAllObservers();
  optimizer->ResumeOptimization();
  EXPECT_EQ(optimizer->GetStopCondition(), StopCondition::STEP_TOO_SMALL);
  EXPECT_NEAR(metric->GetParameters()[0], 30.0, 0.01);
}

TEST(HillClimbingOptimizerv4, SettingsChangeBetweenStartsAndStartFromMetricParameters)
{
  auto metric = AnalyticMetric::New();
  metric->SetBowl({ 1.0, 2.0 }, { 1.0, 1.0 });
  auto optimizer = OptimizerType::New();
  optimizer->SetMetric(metric);
  optimizer->SetInitialStepLength(1.0);
  optimizer->SetMinimumStepLength(0.25);
  optimizer->StartOptimization();
  EXPECT_EQ(metric->GetParameters()[0], 1.0);
  EXPECT_EQ(metric->GetParameters()[1], 2.0);

  // As an observer of MultiResolutionIterationEvent would between levels; the new start is wherever the metric is.
  OptimizerType::ParametersType p(2);
  p[0] = 7.0;
  p[1] = -3.0;
  metric->SetParameters(p);
  metric->m_Log.clear();
  optimizer->SetInitialStepLength(0.125);
  optimizer->SetMinimumStepLength(0.125);
  optimizer->SetNumberOfIterations(1);
  optimizer->StartOptimization();
  ASSERT_EQ(metric->m_Log.size(), 5u);
  EXPECT_EQ(metric->m_Log[0][0], 7.0);
  EXPECT_EQ(metric->m_Log[0][1], -3.0);
  EXPECT_EQ(metric->m_Log[1][0], 7.125);
  EXPECT_EQ(metric->m_Log[2][0], 6.875);
  EXPECT_EQ(optimizer->GetCurrentIteration(), 1u);
  EXPECT_EQ(optimizer->GetNumberOfAcceptedMoves(), 1u);
  EXPECT_EQ(optimizer->GetNumberOfStepReductions(), 0u);
  EXPECT_EQ(metric->GetParameters()[0], 6.875);
}

TEST(HillClimbingOptimizerv4, BadSettingsThrow)
{
  auto metric = AnalyticMetric::New();
  metric->SetBowl({ 1.0, 2.0 }, { 1.0, 1.0 });

  {
    auto optimizer = OptimizerType::New();
    EXPECT_THROW(optimizer->StartOptimization(), itk::ExceptionObject); // no metric
  }
  const auto expectThrow = [&metric](const std::function<void(OptimizerType *)> & configure, const char * what) {
    auto optimizer = OptimizerType::New();
    optimizer->SetMetric(metric);
    configure(optimizer);
    EXPECT_THROW(optimizer->StartOptimization(), itk::ExceptionObject) << what;
  };
  expectThrow(
    [](OptimizerType * o) {
      o->SetInitialStepLength(1.0);
      o->SetMinimumStepLength(2.0);
    },
    "minimum > initial");
  expectThrow([](OptimizerType * o) { o->SetInitialStepLength(0.0); }, "zero initial step");
  expectThrow([](OptimizerType * o) { o->SetInitialStepLength(-1.0); }, "negative initial step");
  expectThrow([](OptimizerType * o) { o->SetMinimumStepLength(0.0); }, "zero minimum step");
  expectThrow([](OptimizerType * o) { o->SetMinimumStepLength(-0.1); }, "negative minimum step");
  expectThrow([](OptimizerType * o) { o->SetInitialStepLength(std::nan("")); }, "NaN initial step");
  expectThrow([](OptimizerType * o) { o->SetStepReductionFactor(0.0); }, "factor 0");
  expectThrow([](OptimizerType * o) { o->SetStepReductionFactor(1.0); }, "factor 1");
  expectThrow([](OptimizerType * o) { o->SetStepReductionFactor(1.5); }, "factor 1.5");
  expectThrow([](OptimizerType * o) { o->SetStepReductionFactor(-0.5); }, "factor -0.5");
  const auto withScales = [](std::vector<double> values) {
    return [values](OptimizerType * o) {
      OptimizerType::ScalesType s(static_cast<unsigned int>(values.size()));
      for (unsigned int k = 0; k < values.size(); ++k)
      {
        s[k] = values[k];
      }
      o->SetScales(s);
    };
  };
  expectThrow(withScales({ 1.0, 0.0 }), "zero scale");
  expectThrow(withScales({ -1.0, 1.0 }), "negative scale");
  expectThrow(withScales({ 1.0, 1.0, 1.0 }), "too many scales");
  expectThrow(withScales({ 1.0 }), "too few scales");
  expectThrow(withScales({ 1.0, std::numeric_limits<double>::infinity() }), "infinite scale");
  expectThrow(
    [](OptimizerType * o) {
      OptimizerType::ScalesType w(2);
      w.Fill(0.0);
      o->SetWeights(w);
    },
    "all weights zero");
  expectThrow(
    [](OptimizerType * o) {
      OptimizerType::ScalesType w(3);
      w.Fill(1.0);
      o->SetWeights(w);
    },
    "wrong number of weights");

  metric->m_LocalSupport = true;
  expectThrow([](OptimizerType *) {}, "local support");
  metric->m_LocalSupport = false;

  // The same optimiser with good settings runs.
  auto optimizer = OptimizerType::New();
  optimizer->SetMetric(metric);
  EXPECT_NO_THROW(optimizer->StartOptimization());

  // The message says what is wrong.
  optimizer->SetMinimumStepLength(5.0);
  try
  {
    optimizer->StartOptimization();
    ADD_FAILURE() << "no exception";
  }
  catch (const itk::ExceptionObject & err)
  {
    EXPECT_TRUE(Contains(err.GetDescription(), "MinimumStepLength (5) must not exceed InitialStepLength (1)"))
      << err.GetDescription();
  }
}

TEST(HillClimbingOptimizerv4, MetricErrorIsReportedAndRethrown)
{
  auto metric = AnalyticMetric::New();
  metric->SetBowl({ 30.0, -20.0 }, { 1.0, 1.0 });
  metric->m_ThrowAfter = 11; // start + two full iterations + 2 evaluations of the third
  auto optimizer = OptimizerType::New();
  optimizer->SetMetric(metric);
  EXPECT_THROW(optimizer->StartOptimization(), itk::ExceptionObject);
  EXPECT_EQ(optimizer->GetStopCondition(), StopCondition::COSTFUNCTION_ERROR);
  EXPECT_TRUE(Contains(optimizer->GetStopConditionDescription(), "simulated failure"))
    << optimizer->GetStopConditionDescription();
  // Back at the best position found (two moves along x).
  EXPECT_EQ(metric->GetParameters()[0], 2.0);
  EXPECT_EQ(metric->GetParameters()[1], 0.0);
}

TEST(HillClimbingOptimizerv4, PrintSelfPrintsEveryMember)
{
  auto metric = AnalyticMetric::New();
  metric->SetBowl({ 1.0 }, { 1.0 });
  auto optimizer = OptimizerType::New();
  EXPECT_EQ(optimizer->GetInitialStepLength(), 1.0);
  EXPECT_EQ(optimizer->GetMinimumStepLength(), 1.0 / 256.0);
  EXPECT_EQ(optimizer->GetStepReductionFactor(), 0.5);
  EXPECT_EQ(optimizer->GetNumberOfIterations(), 1000u);
  EXPECT_EQ(optimizer->GetMaximumNumberOfMetricEvaluations(), 0u);
  optimizer->SetMetric(metric);
  optimizer->StartOptimization();
  std::ostringstream os;
  optimizer->Print(os);
  for (const char * name : { "InitialStepLength: 1",
                             "MinimumStepLength: 0.00390625",
                             "StepReductionFactor: 0.5",
                             "MaximumNumberOfMetricEvaluations: 0",
                             "CurrentStepLength: ",
                             "ParabolicRefinementStep: 0",
                             "NumberOfMetricEvaluations: ",
                             "NumberOfAcceptedMoves: 1",
                             "NumberOfStepReductions: 9",
                             "NumberOfSearchedParameters: 1",
                             "Stop: true",
                             "StopCondition: ",
                             "StopConditionDescription: HillClimbingOptimizerv4Template: Step length" })
  {
    EXPECT_TRUE(Contains(os.str(), name)) << name << "\n" << os.str();
  }
}

namespace
{
using ImageType = itk::Image<float, 2>;

ImageType::Pointer
MakeBlob(double cx, double cy, double spacing)
{
  auto                image = ImageType::New();
  ImageType::SizeType size;
  size.Fill(48);
  image->SetRegions(size);
  ImageType::SpacingType s;
  s.Fill(spacing);
  image->SetSpacing(s);
  image->Allocate();
  itk::ImageRegionIteratorWithIndex<ImageType> it(image, image->GetLargestPossibleRegion());
  for (; !it.IsAtEnd(); ++it)
  {
    ImageType::PointType point;
    image->TransformIndexToPhysicalPoint(it.GetIndex(), point);
    const double dx = point[0] - cx;
    const double dy = point[1] - cy;
    // An anisotropic smooth blob: 100 exp(-(dx^2/2 sx^2 + dy^2/2 sy^2)).
    it.Set(static_cast<float>(100.0 * std::exp(-(dx * dx / (2 * 36.0) + dy * dy / (2 * 25.0)))));
  }
  return image;
}
} // namespace

TEST(HillClimbingOptimizerv4, ScalesEstimatorSetOnTheOptimizerMakesOneStepMovePointsByTheStep)
{
  // Euler2D about the centre of a 20 mm x 20 mm domain: the estimator's scales make one step of h along
  // the angle move the farthest corner by about h mm; translations are in mm already.
  const double spacing = 20.0 / 47.0;
  auto         fixed = MakeBlob(10, 10, spacing);
  auto         moving = MakeBlob(10, 10, spacing);
  using TransformType = itk::Euler2DTransform<double>;
  auto                          transform = TransformType::New();
  TransformType::InputPointType center;
  center.Fill(10.0);
  transform->SetCenter(center);
  using MetricType = itk::MeanSquaresImageToImageMetricv4<ImageType, ImageType>;
  auto metric = MetricType::New();
  metric->SetFixedImage(fixed);
  metric->SetMovingImage(moving);
  metric->SetMovingTransform(transform);
  metric->Initialize();
  auto estimator = itk::RegistrationParameterScalesFromPhysicalShift<MetricType>::New();
  estimator->SetMetric(metric);

  auto optimizer = OptimizerType::New();
  optimizer->SetMetric(metric);
  optimizer->SetScalesEstimator(estimator);
  optimizer->SetInitialStepLength(2.0);
  optimizer->StartOptimization(true); // initialisation only: estimates the scales

  const auto & scales = optimizer->GetScales();
  ASSERT_EQ(scales.Size(), 3u);
  EXPECT_NEAR(scales[1], 1.0, 1e-6);
  EXPECT_NEAR(scales[2], 1.0, 1e-6);
  const double h = 2.0;
  const double angle = h / std::sqrt(scales[0]);
  auto         rotated = TransformType::New();
  rotated->SetCenter(center);
  rotated->SetAngle(angle);
  double maxShift = 0.0;
  for (double x : { 0.0, 20.0 })
  {
    for (double y : { 0.0, 20.0 })
    {
      TransformType::InputPointType p;
      p[0] = x;
      p[1] = y;
      maxShift = std::max(maxShift, p.EuclideanDistanceTo(rotated->TransformPoint(p)));
    }
  }
  EXPECT_NEAR(maxShift, h, 2e-3 * h);
  EXPECT_NEAR(angle, h / (10.0 * std::sqrt(2.0)), 1e-3 * angle);
}

TEST(HillClimbingOptimizerv4, RecoversAKnownShiftInImageRegistrationMethodv4)
{
  // Fixed blob at (24, 22); moving blob at (24 + 3.7, 22 - 2.3): the transform that maps fixed points into the
  // moving image is the translation (3.7, -2.3).
  const double tx = 3.7;
  const double ty = -2.3;
  auto         fixed = MakeBlob(24, 22, 1.0);
  auto         moving = MakeBlob(24 + tx, 22 + ty, 1.0);

  using TransformType = itk::TranslationTransform<double, 2>;
  using MetricType = itk::MeanSquaresImageToImageMetricv4<ImageType, ImageType>;
  using RegistrationType = itk::ImageRegistrationMethodv4<ImageType, ImageType, TransformType>;
  auto metric = MetricType::New();
  auto optimizer = OptimizerType::New();
  auto registration = RegistrationType::New();
  registration->SetFixedImage(fixed);
  registration->SetMovingImage(moving);
  registration->SetMetric(metric);
  registration->SetOptimizer(optimizer);
  auto estimator = itk::RegistrationParameterScalesFromPhysicalShift<MetricType>::New();
  estimator->SetMetric(metric);
  optimizer->SetScalesEstimator(estimator);

  RegistrationType::ShrinkFactorsArrayType shrink(2);
  shrink[0] = 2;
  shrink[1] = 1;
  RegistrationType::SmoothingSigmasArrayType sigmas(2);
  sigmas[0] = 1.0;
  sigmas[1] = 0.0;
  registration->SetNumberOfLevels(2);
  registration->SetShrinkFactorsPerLevel(shrink);
  registration->SetSmoothingSigmasPerLevel(sigmas);

  // Per-level steps set outside the optimiser, as the paper's schedule would be.
  const double initialSteps[2] = { 4.0, 0.5 };
  const double minimumSteps[2] = { 0.5, 0.01 };
  registration->AddObserver(itk::MultiResolutionIterationEvent(), [&](const itk::EventObject &) {
    const auto level = registration->GetCurrentLevel();
    optimizer->SetInitialStepLength(initialSteps[level]);
    optimizer->SetMinimumStepLength(minimumSteps[level]);
  });
  std::vector<double> firstStepPerLevel;
  std::vector<bool>   levelConsistent;
  optimizer->AddObserver(itk::StartEvent(), [&](const itk::EventObject &) {
    firstStepPerLevel.push_back(optimizer->GetCurrentStepLength());
  });
  optimizer->AddObserver(itk::EndEvent(), [&](const itk::EventObject &) {
    levelConsistent.push_back(optimizer->GetNumberOfMetricEvaluations() == 1 + 4 * optimizer->GetCurrentIteration() &&
                              optimizer->GetStopCondition() == StopCondition::STEP_TOO_SMALL);
  });

  registration->Update();

  const auto & result = registration->GetModifiableTransform()->GetParameters();
  std::cout << "Recovered translation " << result << " (applied [" << tx << ", " << ty << "]); final value "
            << optimizer->GetValue() << "; " << optimizer->GetStopConditionDescription() << std::endl;
  EXPECT_NEAR(result[0], tx, 0.1);
  EXPECT_NEAR(result[1], ty, 0.1);
  EXPECT_EQ(firstStepPerLevel, (std::vector<double>{ 4.0, 0.5 }));
  EXPECT_EQ(levelConsistent, (std::vector<bool>{ true, true }));
  EXPECT_NEAR(optimizer->GetValue(), 0.0, 1.0);
}

TEST(MultiResolutionHillClimbingRegistration, NamesTheFirstNonFiniteInputVoxel)
{
  // Smoothing in the pre-processing would spread a NaN over its neighbourhood; the registration must reject the
  // input itself and name the voxel the user has to mend.
  using RegistrationType = itk::MultiResolutionHillClimbingRegistration<ImageType, ImageType>;
  auto run = [](ImageType * fixed, ImageType * moving) -> std::string {
    auto registration = RegistrationType::New();
    registration->SetFixedImage(fixed);
    registration->SetMovingImage(moving);
    registration->SetMetric(itk::NormalizedTsallisMutualInformationImageToImageMetricv4<ImageType>::New());
    registration->SetSamplingResolutions({ 2.0, 1.0 });
    try
    {
      registration->Update();
    }
    catch (const itk::ExceptionObject & e)
    {
      return e.GetDescription();
    }
    return "";
  };
  auto fixed = MakeBlob(24, 22, 1.0);
  auto moving = MakeBlob(24, 22, 1.0);
  moving->SetPixel({ { 5, 9 } }, std::numeric_limits<float>::quiet_NaN());
  moving->SetPixel({ { 30, 40 } }, std::numeric_limits<float>::quiet_NaN());
  const std::string nanMessage = run(fixed, moving);
  EXPECT_NE(nanMessage.find("The moving image has a NaN intensity at index [5, 9]"), std::string::npos) << nanMessage;

  auto fixedInf = MakeBlob(24, 22, 1.0);
  fixedInf->SetPixel({ { 17, 3 } }, -std::numeric_limits<float>::infinity());
  const std::string infMessage = run(fixedInf, MakeBlob(24, 22, 1.0));
  EXPECT_NE(infMessage.find("The fixed image has an infinite intensity at index [17, 3]"), std::string::npos)
    << infMessage;

  // The same images without the bad voxels register (the check does not refuse good input).
  EXPECT_EQ(run(MakeBlob(24, 22, 1.0), MakeBlob(24, 22, 1.0)), "");
}

TEST(MultiResolutionHillClimbingRegistration, SchedulePresets)
{
  using RegistrationType = itk::MultiResolutionHillClimbingRegistration<ImageType, ImageType>;
  const auto paper = RegistrationType::GetPresetSchedule("paper");
  EXPECT_EQ(paper.name, "paper");
  EXPECT_EQ(paper.samplingResolutions, std::vector<double>({ 6.0, 3.0, 1.5 }));
  EXPECT_EQ(paper.finalStepDivisor, 256.0);
  EXPECT_EQ(paper.voxelSize, 0.0);
  EXPECT_EQ(paper.matchedBorderExclusion, 0.0);
  EXPECT_EQ(paper.finalRefinementDivisor, 0.0);
  EXPECT_FALSE(paper.quadratureResolution);
  // ImageType is 2D: the fast preset ends at 1.5 mm there, at 3 mm in 3D.
  const auto fast = RegistrationType::GetPresetSchedule("fast");
  EXPECT_EQ(fast.samplingResolutions, std::vector<double>({ 4.0, 1.5 }));
  const auto fast3D =
    itk::MultiResolutionHillClimbingRegistration<itk::Image<float, 3>>::GetPresetSchedule("fast").samplingResolutions;
  EXPECT_EQ(fast3D, std::vector<double>({ 4.0, 3.0 }));
  EXPECT_EQ(fast.finalStepDivisor, 32.0);
  EXPECT_EQ(fast.matchedBorderExclusion, 0.0);
  EXPECT_EQ(fast.finalRefinementDivisor, 4.0);
  EXPECT_TRUE(fast.quadratureResolution);
  EXPECT_FALSE(fast.blurToMatch);
  EXPECT_TRUE(paper.blurToMatch);
  EXPECT_TRUE(fast.finestLevelParzenWindow);
  EXPECT_FALSE(paper.finestLevelParzenWindow);
  const auto accurate = RegistrationType::GetPresetSchedule("accurate");
  EXPECT_EQ(accurate.samplingResolutions, paper.samplingResolutions);
  EXPECT_EQ(accurate.finalStepDivisor, 256.0);
  EXPECT_EQ(accurate.matchedBorderExclusion, 0.0);
  EXPECT_EQ(accurate.finalRefinementDivisor, 4.0);
  EXPECT_FALSE(accurate.quadratureResolution);
  EXPECT_FALSE(accurate.blurToMatch);
  EXPECT_TRUE(accurate.finestLevelParzenWindow);
  EXPECT_EQ(RegistrationType::GetPresetScheduleName(accurate), "accurate");
  auto blurred = accurate;
  blurred.blurToMatch = true;
  EXPECT_EQ(RegistrationType::GetPresetScheduleName(blurred), "custom");
  auto nearest = accurate;
  nearest.finestLevelParzenWindow = false;
  EXPECT_EQ(RegistrationType::GetPresetScheduleName(nearest), "custom");
  EXPECT_EQ(RegistrationType::GetPresetScheduleNames(), std::vector<std::string>({ "paper", "fast", "accurate" }));
  EXPECT_THROW(RegistrationType::GetPresetSchedule("quick"), itk::ExceptionObject);

  // The name comes from the values, not from the schedule's own name.
  auto renamed = fast;
  renamed.name = "paper";
  EXPECT_EQ(RegistrationType::GetPresetScheduleName(renamed), "fast");
  renamed.voxelSize = 1.0;
  EXPECT_EQ(RegistrationType::GetPresetScheduleName(renamed), "custom");
  for (int field = 0; field < 3; ++field)
  {
    auto changed = fast;
    (field == 0   ? changed.matchedBorderExclusion
     : field == 1 ? changed.finalRefinementDivisor
                  : changed.finalStepDivisor) += 1.0;
    EXPECT_EQ(RegistrationType::GetPresetScheduleName(changed), "custom") << field;
  }
  auto linear = fast;
  linear.quadratureResolution = false;
  EXPECT_EQ(RegistrationType::GetPresetScheduleName(linear), "custom");
  EXPECT_EQ(RegistrationType::GetPresetScheduleName(paper), "paper");

  // A new registration runs the paper's schedule; SetSchedule() sets all three values; a change names it custom.
  auto registration = RegistrationType::New();
  EXPECT_EQ(registration->GetSchedule().name, "paper");
  registration->SetSchedule(fast);
  EXPECT_EQ(registration->GetSamplingResolutions(), fast.samplingResolutions);
  EXPECT_EQ(registration->GetFinalStepDivisor(), 32.0);
  EXPECT_EQ(registration->GetMatchedBorderExclusion(), 0.0);
  EXPECT_FALSE(registration->GetBlurToMatch());
  EXPECT_EQ(registration->GetFinalRefinementDivisor(), 4.0);
  EXPECT_TRUE(registration->GetQuadratureResolution());
  EXPECT_TRUE(registration->GetFinestLevelParzenWindow());
  EXPECT_EQ(registration->GetSchedule().name, "fast");
  registration->SetFinalStepDivisor(64.0);
  EXPECT_EQ(registration->GetSchedule().name, "custom");
  EXPECT_EQ(registration->GetScheduleName(), "custom");
  // By name: the same schedule as SetSchedule(); an unknown name throws and changes nothing.
  registration->SetPresetSchedule("paper");
  EXPECT_EQ(registration->GetScheduleName(), "paper");
  EXPECT_EQ(registration->GetSamplingResolutions(), paper.samplingResolutions);
  registration->SetPresetSchedule("fast");
  EXPECT_EQ(registration->GetScheduleName(), "fast");
  EXPECT_EQ(registration->GetFinalStepDivisor(), 32.0);
  EXPECT_EQ(registration->GetFinalRefinementDivisor(), 4.0);
  EXPECT_THROW(registration->SetPresetSchedule("quick"), itk::ExceptionObject);
  EXPECT_EQ(registration->GetScheduleName(), "fast");
  // The transform kinds (a namespace-scope enum, as ITK's are, so that Python sees them) print their names.
  EXPECT_EQ(registration->GetTransformKind(), RegistrationType::TransformKind::Rigid);
  for (const auto kind : { itk::MultiResolutionHillClimbingRegistrationEnums::TransformKind::Rigid,
                           itk::MultiResolutionHillClimbingRegistrationEnums::TransformKind::VersorRigid,
                           itk::MultiResolutionHillClimbingRegistrationEnums::TransformKind::Similarity,
                           itk::MultiResolutionHillClimbingRegistrationEnums::TransformKind::Affine })
  {
    registration->SetTransformKind(kind);
    EXPECT_EQ(registration->GetTransformKind(), kind);
  }
  std::ostringstream kindName;
  kindName << RegistrationType::TransformKind::Similarity;
  EXPECT_EQ(kindName.str(), "itk::MultiResolutionHillClimbingRegistrationEnums::TransformKind::Similarity");
  registration->SetFinalStepDivisor(64.0);
  auto bad = fast;
  bad.finalStepDivisor = 0.5;
  EXPECT_THROW(registration->SetSchedule(bad), itk::ExceptionObject);
  bad = fast;
  bad.samplingResolutions = { 2.0, 4.0 };
  EXPECT_THROW(registration->SetSchedule(bad), itk::ExceptionObject);
  for (double value : { -1.0, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity() })
  {
    EXPECT_THROW(registration->SetMatchedBorderExclusion(value), itk::ExceptionObject) << value;
    EXPECT_THROW(registration->SetFinalRefinementDivisor(value), itk::ExceptionObject) << value;
  }
}

// MatchedBorderExclusion leaves out ceil(k sigma_d / s_d) voxels on each side of the blurred image only, with the
// matching sigma of the chosen resolution model; an axis that would keep less than half its voxels stays whole.
TEST(MultiResolutionHillClimbingRegistration, MatchedBorderExclusionCropsTheBlurredImageByKSigmas)
{
  using RegistrationType = itk::MultiResolutionHillClimbingRegistration<ImageType, ImageType>;
  const auto fixed = MakeBlob(24.0, 22.0, 1.0);  // 1 mm pixels, FWHM 1 mm: blurred to the moving's 4 mm
  const auto moving = MakeBlob(25.0, 22.0, 1.0); // FWHM 4 mm: left alone
  const auto size = fixed->GetLargestPossibleRegion().GetSize();
  for (bool quadrature : { false, true })
  {
    for (double k : { 0.0, 2.0, 3.0 })
    {
      auto registration = RegistrationType::New();
      registration->SetFixedImage(fixed);
      registration->SetMovingImage(moving);
      registration->SetMetric(itk::NormalizedTsallisMutualInformationImageToImageMetricv4<ImageType>::New());
      registration->SetSamplingResolutions({ 4.0, 2.0 });
      registration->SetFinalStepDivisor(4.0);
      registration->SetResampleToCubicVoxels(false);
      registration->SetFixedImageFWHM(1.0);
      registration->SetMovingImageFWHM(4.0);
      registration->SetQuadratureResolution(quadrature);
      registration->SetMatchedBorderExclusion(k);
      registration->Update();
      // Independent closed form of the matching sigma (mm): sqrt(target^2 - source^2) / (2 sqrt(2 ln 2)).
      const double source = quadrature ? std::sqrt(2.0) : 1.0;
      const double target = quadrature ? std::sqrt(17.0) : 4.0;
      const double sigma = std::sqrt(target * target - source * source) / (2.0 * std::sqrt(2.0 * std::log(2.0)));
      const auto   margin = static_cast<itk::SizeValueType>(std::ceil(k * sigma));
      const auto   region = registration->GetPreprocessedFixedImage()->GetLargestPossibleRegion();
      for (unsigned int d = 0; d < 2; ++d)
      {
        EXPECT_EQ(region.GetSize(d), size[d] - 2 * margin) << "k " << k << " quadrature " << quadrature;
        EXPECT_NEAR(
          registration->GetPreprocessedFixedImage()->GetOrigin()[d], fixed->GetOrigin()[d] + margin * 1.0, 1e-9);
      }
      EXPECT_EQ(registration->GetPreprocessedMovingImage()->GetLargestPossibleRegion().GetSize(), size);
    }
  }
  // 20 sigmas would leave less than half of each axis: nothing is cut.
  auto registration = RegistrationType::New();
  registration->SetFixedImage(fixed);
  registration->SetMovingImage(moving);
  registration->SetMetric(itk::NormalizedTsallisMutualInformationImageToImageMetricv4<ImageType>::New());
  registration->SetSamplingResolutions({ 4.0, 2.0 });
  registration->SetResampleToCubicVoxels(false);
  registration->SetFixedImageFWHM(1.0);
  registration->SetMovingImageFWHM(4.0);
  registration->SetMatchedBorderExclusion(20.0);
  registration->Update();
  EXPECT_EQ(registration->GetPreprocessedFixedImage()->GetLargestPossibleRegion().GetSize(), size);
}

// With BlurToMatch off, resolution matching blurs nothing but still decides the border left out of the sharper
// image: the same ceil(k sigma_d / s_d) margin, and every kept pixel equals the input pixel at the same point.
TEST(MultiResolutionHillClimbingRegistration, BlurToMatchOffKeepsValuesAndCropsTheSameBorder)
{
  using RegistrationType = itk::MultiResolutionHillClimbingRegistration<ImageType, ImageType>;
  const auto fixed = MakeBlob(24.0, 22.0, 1.0);
  const auto moving = MakeBlob(25.0, 22.0, 1.0);
  const auto size = fixed->GetLargestPossibleRegion().GetSize();
  for (bool blurToMatch : { true, false })
  {
    auto registration = RegistrationType::New();
    EXPECT_TRUE(registration->GetBlurToMatch()); // the paper's default
    registration->SetFixedImage(fixed);
    registration->SetMovingImage(moving);
    registration->SetMetric(itk::NormalizedTsallisMutualInformationImageToImageMetricv4<ImageType>::New());
    registration->SetSamplingResolutions({ 4.0, 2.0 });
    registration->SetFinalStepDivisor(4.0);
    registration->SetResampleToCubicVoxels(false);
    registration->SetFixedImageFWHM(1.0);
    registration->SetMovingImageFWHM(4.0);
    registration->SetMatchedBorderExclusion(2.0);
    registration->SetBlurToMatch(blurToMatch);
    registration->Update();
    // sigma = sqrt(4^2 - 1^2) / 2.3548 = 1.645 mm: 2 sigmas are 4 pixels of 1 mm.
    const auto * preprocessed = registration->GetPreprocessedFixedImage();
    const auto   region = preprocessed->GetLargestPossibleRegion();
    EXPECT_EQ(region.GetSize(0), size[0] - 8);
    EXPECT_EQ(region.GetSize(1), size[1] - 8);
    double largestChange = 0.0;
    for (itk::ImageRegionConstIteratorWithIndex<ImageType> it(preprocessed, region); !it.IsAtEnd(); ++it)
    {
      // The input pixel at the same physical point (the crop moves the origin, not the index start).
      ImageType::PointType point;
      preprocessed->TransformIndexToPhysicalPoint(it.GetIndex(), point);
      ImageType::IndexType index;
      ASSERT_TRUE(fixed->TransformPhysicalPointToIndex(point, index));
      largestChange = std::max(largestChange, std::abs(static_cast<double>(it.Get() - fixed->GetPixel(index))));
    }
    if (blurToMatch)
    {
      EXPECT_GT(largestChange, 0.05);
    }
    else
    {
      EXPECT_EQ(largestChange, 0.0);
    }
    EXPECT_EQ(registration->GetSchedule().blurToMatch, blurToMatch);
    EXPECT_EQ(registration->GetPreprocessedMovingImage()->GetLargestPossibleRegion().GetSize(), size);
  }
}

// The fast schedule recovers a shift the test applied itself, with the same result for 1 and 2 threads (nearest-bin
// histograms, and the fixed-point Parzen window histograms of its last level, are integer sums, so the values, and
// hence the path, do not depend on the work split). Its result does not depend on the FWHMs given (it neither blurs
// nor leaves out a border), unless a border exclusion is asked for.
TEST(MultiResolutionHillClimbingRegistration, FastScheduleRecoversAKnownShiftForAnyThreadCount)
{
  using RegistrationType = itk::MultiResolutionHillClimbingRegistration<ImageType, ImageType>;
  const auto              fixed = MakeBlob(24.0, 22.0, 1.0);
  const auto              moving = MakeBlob(26.5, 20.75, 1.0); // moving = fixed shifted by (2.5, -1.25) mm
  const itk::ThreadIdType savedThreads = itk::MultiThreaderBase::GetGlobalDefaultNumberOfThreads();
  // No FWHMs; a moving FWHM of 4 and of 8 mm; and 4 mm with a border of 2 matching sigmas (in quadrature) left out
  // of the fixed blob: the refinement, the quadrature rule and the border exclusion all run.
  struct Variant
  {
    double movingFWHM;
    double border;
  };
  const Variant       variants[] = { { 0.0, 0.0 }, { 4.0, 0.0 }, { 8.0, 0.0 }, { 4.0, 2.0 } };
  std::vector<double> unbordered;
  for (const auto & variant : variants)
  {
    std::vector<double> results[2];
    for (unsigned int threads : { 1u, 2u })
    {
      itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(threads);
      auto registration = RegistrationType::New();
      registration->SetFixedImage(fixed);
      registration->SetMovingImage(moving);
      auto metric = itk::NormalizedTsallisMutualInformationImageToImageMetricv4<ImageType>::New();
      metric->SetNumberOfHistogramBins(32);
      registration->SetMetric(metric);
      registration->SetSchedule(RegistrationType::GetPresetSchedule("fast"));
      if (variant.movingFWHM > 0.0)
      {
        registration->SetFixedImageFWHM(1.0);
        registration->SetMovingImageFWHM(variant.movingFWHM);
      }
      registration->SetMatchedBorderExclusion(variant.border);
      registration->Update();
      EXPECT_EQ(metric->GetNumberOfWorkUnitsUsed(), threads);
      const auto & last = registration->GetLevelReports().back();
      EXPECT_NE(last.stopCondition.find("parabolic refinement"), std::string::npos) << last.stopCondition;
      const auto size = registration->GetPreprocessedFixedImage()->GetLargestPossibleRegion().GetSize();
      const auto spacing = registration->GetPreprocessedFixedImage()->GetSpacing();
      // 2 sigmas of sqrt(17 - 2) / 2.3548 mm = 3.29 mm: 4 pixels of 1 mm off each side, before the 1.5 mm
      // resampling; nothing left out without the border exclusion.
      EXPECT_NEAR(size[0] * spacing[0], variant.border > 0.0 ? 48.0 - 8.0 : 48.0, 1.5) << variant.movingFWHM;
      const auto * transform = registration->GetTransform();
      // Fixed -> moving: the translation of the blob centre.
      ImageType::PointType centre;
      centre[0] = 24.0;
      centre[1] = 22.0;
      const auto mapped = transform->TransformPoint(centre);
      EXPECT_NEAR(mapped[0], 26.5, 0.1) << variant.movingFWHM << ' ' << variant.border;
      EXPECT_NEAR(mapped[1], 20.75, 0.1) << variant.movingFWHM << ' ' << variant.border;
      results[threads - 1].assign(transform->GetParameters().begin(), transform->GetParameters().end());
    }
    EXPECT_EQ(results[0], results[1]) << variant.movingFWHM << ' ' << variant.border;
    if (variant.border == 0.0)
    {
      if (unbordered.empty())
      {
        unbordered = results[0];
      }
      EXPECT_EQ(results[0], unbordered) << "the FWHM " << variant.movingFWHM << " changed the fast preset's result";
    }
    else
    {
      EXPECT_NE(results[0], unbordered) << "the border exclusion changed nothing";
    }
  }
  itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(savedThreads);
}

namespace
{
/** NMI that throws from its ThrowAt-th evaluation on (0: never), as a measure does when the search leaves the
 * overlap. */
class FailingNMIMetric : public itk::NormalizedTsallisMutualInformationImageToImageMetricv4<ImageType>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(FailingNMIMetric);
  using Self = FailingNMIMetric;
  using Superclass = itk::NormalizedTsallisMutualInformationImageToImageMetricv4<ImageType>;
  using Pointer = itk::SmartPointer<Self>;
  itkNewMacro(Self);

  MeasureType
  GetValue() const override
  {
    ++m_Evaluations;
    if (m_ThrowAt > 0 && m_Evaluations >= m_ThrowAt)
    {
      itkExceptionMacro("simulated loss of overlap");
    }
    return Superclass::GetValue();
  }

  mutable unsigned int m_Evaluations{ 0 };
  unsigned int         m_ThrowAt{ 0 };

protected:
  FailingNMIMetric() = default;
  ~FailingNMIMetric() override = default;
};
} // namespace

// An exception from inside a level reaches the caller with the level, its sampling and how far the search had moved
// the transform's centre (here from the identity, the blobs' grids being the same) appended; its own text is kept.
TEST(MultiResolutionHillClimbingRegistration, AnErrorInsideALevelSaysWhichLevelAndHowFarTheSearchHadMoved)
{
  using RegistrationType = itk::MultiResolutionHillClimbingRegistration<ImageType, ImageType>;
  const auto fixed = MakeBlob(24.0, 22.0, 1.0);
  const auto moving = MakeBlob(30.0, 17.0, 1.0);
  const auto run = [&](unsigned int throwAt, std::string & message) {
    auto registration = RegistrationType::New();
    registration->SetFixedImage(fixed);
    registration->SetMovingImage(moving);
    auto metric = FailingNMIMetric::New();
    metric->SetNumberOfHistogramBins(32);
    metric->m_ThrowAt = throwAt;
    registration->SetMetric(metric);
    registration->SetSchedule(RegistrationType::GetPresetSchedule("paper"));
    message = itk::TsallisTest::ThrownMessage([&] { registration->Update(); });
    return registration;
  };
  std::string  none;
  const auto   complete = run(0, none);
  const auto & reports = complete->GetLevelReports();
  ASSERT_EQ(none, "");
  ASSERT_EQ(reports.size(), 3u);
  // The metric is also evaluated once per level by the registration method (its initialisation) and before
  // the first level; fail well inside level 2.
  const unsigned int throwAt = static_cast<unsigned int>(reports[0].metricEvaluations) + 10;
  ASSERT_LT(throwAt, reports[0].metricEvaluations + reports[1].metricEvaluations);
  std::string message;
  const auto  failed = run(throwAt, message);
  EXPECT_NE(message.find("simulated loss of overlap (during level 2 of 3, 3 mm sampling, after "), std::string::npos)
    << message;
  const std::string moved = " evaluations of the measure; the search had moved the transform's centre ";
  const std::size_t at = message.find(moved);
  ASSERT_NE(at, std::string::npos) << message;
  std::istringstream distanceText(message.substr(at + moved.size()));
  double             distance = -1.0;
  std::string        unit;
  ASSERT_TRUE(distanceText >> distance >> unit) << message;
  EXPECT_EQ(unit, "mm");
  const double expected = failed->GetTransform()->GetTranslation().GetNorm();
  EXPECT_GT(expected, 1.0); // level 1 moved it towards the shift of (6, -5) mm
  EXPECT_NEAR(distance, expected, 1e-4 * expected) << message;
  EXPECT_EQ(message.substr(message.size() - std::string(" mm from where it started)").size()),
            " mm from where it started)");

  // An error before any level (a NaN voxel) is passed on as it was.
  auto nanImage = MakeBlob(24.0, 22.0, 1.0);
  nanImage->SetPixel({ { 3, 4 } }, std::numeric_limits<float>::quiet_NaN());
  auto registration = RegistrationType::New();
  registration->SetFixedImage(nanImage);
  registration->SetMovingImage(moving);
  registration->SetMetric(FailingNMIMetric::New());
  const std::string nanMessage = itk::TsallisTest::ThrownMessage([&] { registration->Update(); });
  EXPECT_NE(nanMessage, "") << "no exception";
  EXPECT_EQ(nanMessage.find("(during level"), std::string::npos) << nanMessage;
}

// An image too thin for the pyramid's smoothing (SmoothingRecursiveGaussianImageFilter needs 4 voxels along every
// axis) is refused before the pyramid, with the level, the image and the axis; a schedule without smoothing runs.
TEST(MultiResolutionHillClimbingRegistration, AnImageTooThinForTheSmoothingOfALevelIsNamed)
{
  using Image3D = itk::Image<float, 3>;
  using RegistrationType = itk::MultiResolutionHillClimbingRegistration<Image3D, Image3D>;
  auto thin = Image3D::New();
  thin->SetRegions(Image3D::SizeType{ { 30, 30, 3 } }); // 1 mm voxels: 20 x 20 x 2 after the 1.5 mm resampling
  thin->Allocate();
  for (itk::ImageRegionIteratorWithIndex<Image3D> it(thin, thin->GetLargestPossibleRegion()); !it.IsAtEnd(); ++it)
  {
    const double dx = it.GetIndex()[0] - 14.0;
    const double dy = it.GetIndex()[1] - 16.0;
    it.Set(static_cast<float>(100.0 * std::exp(-(dx * dx / 50.0 + dy * dy / 30.0)) + it.GetIndex()[2]));
  }
  const auto run = [&](const std::vector<double> & levels) {
    auto registration = RegistrationType::New();
    registration->SetFixedImage(thin);
    registration->SetMovingImage(thin);
    auto metric = itk::NormalizedTsallisMutualInformationImageToImageMetricv4<Image3D>::New();
    metric->SetNumberOfHistogramBins(16);
    registration->SetMetric(metric);
    registration->SetSamplingResolutions(levels);
    registration->SetFinalStepDivisor(4.0);
    return itk::TsallisTest::ThrownMessage([&] { registration->Update(); });
  };
  const std::string message = run({ 6.0, 3.0, 1.5 });
  EXPECT_NE(message.find("Level 1 of 3 (6 mm sampling) smooths the images with a Gaussian of sigma 2.467"),
            std::string::npos)
    << message;
  EXPECT_NE(message.find("needs at least 4 voxels along every axis, and the pre-processed fixed image has 2 along "
                         "axis 2 ([20, 20, 2] voxels of [1.5, 1.5, 1.5] mm)"),
            std::string::npos)
    << message;
  EXPECT_EQ(run({ 1.5 }), "");
}

// FinestLevelParzenWindow: with the hill climber and a final step below finest/16, the last level climbs with the
// metric's own estimation down to finest/16 and a Parzen-window stage follows down to the final step (an extra
// level report); with a final step of finest/16 or more the whole last level uses Parzen windows. The caller's
// estimation is restored afterwards, other metrics are left alone, and the climb on the continuous value recovers a
// shift the test applied itself.
TEST(MultiResolutionHillClimbingRegistration, FinestLevelParzenWindowSwitchesOnlyTheLastLevel)
{
  using RegistrationType = itk::MultiResolutionHillClimbingRegistration<ImageType, ImageType>;
  using MetricType = itk::NormalizedTsallisMutualInformationImageToImageMetricv4<ImageType>;
  using Estimation = itk::TsallisMetricv4Enums::HistogramEstimation;
  const auto fixed = MakeBlob(24.0, 22.0, 1.0);
  const auto moving = MakeBlob(26.5, 20.75, 1.0); // moving = fixed shifted by (2.5, -1.25) mm
  EXPECT_EQ(RegistrationType::ParzenStageStartDivisor, 16.0);
  for (double finalStepDivisor : { 32.0, 8.0 })
  {
    for (auto own : { Estimation::NearestBin, Estimation::ParzenWindow })
    {
      for (bool finestParzen : { false, true })
      {
        auto registration = RegistrationType::New();
        EXPECT_FALSE(registration->GetFinestLevelParzenWindow()); // the paper's default
        registration->SetFixedImage(fixed);
        registration->SetMovingImage(moving);
        auto metric = MetricType::New();
        metric->SetNumberOfHistogramBins(32);
        metric->SetHistogramEstimation(own);
        registration->SetMetric(metric);
        registration->SetSamplingResolutions({ 4.0, 2.0, 1.0 });
        registration->SetFinalStepDivisor(finalStepDivisor);
        registration->SetFinalRefinementDivisor(4.0);
        registration->SetResampleToCubicVoxels(false);
        registration->SetFinestLevelParzenWindow(finestParzen);
        std::vector<Estimation> perLevel;
        registration->AddObserver(itk::IterationEvent(), [&](const itk::EventObject &) {
          perLevel.push_back(metric->GetHistogramEstimation());
        });
        registration->Update();
        const bool              stage = finestParzen && finalStepDivisor > 16.0;
        std::vector<Estimation> expected{ own, own, finestParzen && !stage ? Estimation::ParzenWindow : own };
        if (stage)
        {
          expected.push_back(Estimation::ParzenWindow);
        }
        EXPECT_EQ(perLevel, expected) << own << ' ' << finestParzen << ' ' << finalStepDivisor;
        const auto & reports = registration->GetLevelReports();
        ASSERT_EQ(reports.size(), expected.size());
        // The refinement ends the last climb only.
        for (std::size_t l = 0; l < reports.size(); ++l)
        {
          EXPECT_EQ(reports[l].stopCondition.find("parabolic refinement") != std::string::npos, l + 1 == reports.size())
            << l << ": " << reports[l].stopCondition;
        }
        if (stage)
        {
          EXPECT_EQ(reports[2].minimumStepLength, 1.0 / 16.0);
          EXPECT_EQ(reports[3].level, 3u);
          EXPECT_EQ(reports[3].samplingResolution, 1.0);
          EXPECT_EQ(reports[3].initialStepLength, 1.0 / 16.0);
          EXPECT_EQ(reports[3].minimumStepLength, 1.0 / 32.0);
        }
        else
        {
          EXPECT_EQ(reports[2].minimumStepLength, 1.0 / finalStepDivisor);
        }
        EXPECT_EQ(metric->GetHistogramEstimation(), own);
        // The final value is the last climb's measure at the result.
        metric->SetHistogramEstimation(finestParzen ? Estimation::ParzenWindow : own);
        EXPECT_EQ(registration->GetFinalMetricValue(), metric->GetValue());
        metric->SetHistogramEstimation(own);
        ImageType::PointType centre;
        centre[0] = 24.0;
        centre[1] = 22.0;
        const auto mapped = registration->GetTransform()->TransformPoint(centre);
        EXPECT_NEAR(mapped[0], 26.5, 0.1) << own << ' ' << finestParzen;
        EXPECT_NEAR(mapped[1], 20.75, 0.1) << own << ' ' << finestParzen;
      }
    }
  }

  // A metric without a joint histogram runs exactly as without the option.
  std::vector<double> results[2];
  for (bool finestParzen : { false, true })
  {
    auto registration = RegistrationType::New();
    registration->SetFixedImage(fixed);
    registration->SetMovingImage(moving);
    registration->SetMetric(itk::MeanSquaresImageToImageMetricv4<ImageType, ImageType>::New());
    registration->SetSamplingResolutions({ 4.0, 2.0 });
    registration->SetFinalStepDivisor(8.0);
    registration->SetResampleToCubicVoxels(false);
    registration->SetFinestLevelParzenWindow(finestParzen);
    registration->Update();
    results[finestParzen].assign(registration->GetTransform()->GetParameters().begin(),
                                 registration->GetTransform()->GetParameters().end());
  }
  EXPECT_EQ(results[0], results[1]);
}
