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
#ifndef itkHillClimbingOptimizerv4_hxx
#define itkHillClimbingOptimizerv4_hxx

#include "itkHillClimbingOptimizerv4.h"

#include "itkMath.h"

#include <cmath>
#include <cstring>
#include <initializer_list>
#include <limits>

namespace itk
{

template <typename TInternalComputationValueType>
HillClimbingOptimizerv4Template<TInternalComputationValueType>::HillClimbingOptimizerv4Template()
  : m_InitialStepLength(1.0)
  , m_MinimumStepLength(1.0 / 256.0)
  , m_StepReductionFactor(0.5)
  , m_MaximumNumberOfMetricEvaluations(0)
  , m_CurrentStepLength(1.0)
  , m_NumberOfMetricEvaluations(0)
  , m_NumberOfAcceptedMoves(0)
  , m_NumberOfStepReductions(0)
  , m_NumberOfSearchedParameters(0)
  , m_Stop(false)
  , m_StopCondition(StopConditionType::OTHER_ERROR)
{
  this->m_NumberOfIterations = 1000;
  this->m_StopConditionDescription << this->GetNameOfClass() << ": StartOptimization() has not been called.";
}


template <typename TInternalComputationValueType>
typename HillClimbingOptimizerv4Template<TInternalComputationValueType>::StopConditionDescriptionReturnType
HillClimbingOptimizerv4Template<TInternalComputationValueType>::GetStopConditionDescription() const
{
  return this->m_StopConditionDescription.str();
}


template <typename TInternalComputationValueType>
void
HillClimbingOptimizerv4Template<TInternalComputationValueType>::StartOptimization(bool doOnlyInitialization)
{
  itkDebugMacro("StartOptimization");

  if (this->m_Metric.IsNull())
  {
    itkExceptionMacro("No metric is set: call SetMetric() before StartOptimization().");
  }
  if (this->m_Metric->HasLocalSupport())
  {
    itkExceptionMacro("The metric's transform has local support (a dense transform); hill climbing over one "
                      "parameter at a time is not supported for it.");
  }
  if (this->m_Metric->GetNumberOfParameters() == 0)
  {
    itkExceptionMacro("The metric has no parameters to optimize.");
  }
  this->VerifyStepSettings();

  // Scales estimation (when a ScalesEstimator is set) and the base checks: one scale and one weight per local
  // parameter, scales > epsilon (so zero and negative scales are refused).
  Superclass::StartOptimization(doOnlyInitialization);

  for (SizeValueType k = 0; k < this->m_Scales.Size(); ++k)
  {
    if (!std::isfinite(this->m_Scales[k]))
    {
      itkExceptionMacro("Parameter scales must be finite; scale " << k << " is " << this->m_Scales[k] << ".");
    }
  }
  SizeValueType numberOfSearchedParameters = this->m_Metric->GetNumberOfParameters();
  if (this->m_Weights.Size() > 0)
  {
    numberOfSearchedParameters = 0;
    for (SizeValueType k = 0; k < this->m_Weights.Size(); ++k)
    {
      if (!std::isfinite(this->m_Weights[k]))
      {
        itkExceptionMacro("Parameter weights must be finite; weight " << k << " is " << this->m_Weights[k] << ".");
      }
      if (Math::NotExactlyEquals(this->m_Weights[k], 0.0))
      {
        ++numberOfSearchedParameters;
      }
    }
    if (numberOfSearchedParameters == 0)
    {
      itkExceptionMacro("All parameter weights are zero: there is nothing to optimize.");
    }
  }
  this->m_NumberOfSearchedParameters = numberOfSearchedParameters;

  this->m_CurrentIteration = 0;
  this->m_NumberOfMetricEvaluations = 0;
  this->m_NumberOfReusedMetricValues = 0;
  this->m_EvaluatedValues.clear();
  this->m_NumberOfAcceptedMoves = 0;
  this->m_NumberOfStepReductions = 0;
  this->m_Refined = false;
  this->m_RefinementDistance = 0;
  this->m_CurrentStepLength = this->m_InitialStepLength;
  this->m_Stop = false;
  this->m_StopCondition = StopConditionType::OTHER_ERROR;
  this->m_StopConditionDescription.str("");

  ParametersType start(this->m_Metric->GetParameters());
  try
  {
    this->m_CurrentMetricValue = this->EvaluateAt(start);
  }
  catch (const ExceptionObject & err)
  {
    this->Stop(StopConditionType::COSTFUNCTION_ERROR,
               std::string("metric error at the starting position: ") + err.GetDescription());
    throw;
  }
  if (std::isnan(this->m_CurrentMetricValue))
  {
    itkExceptionMacro("The metric value at the starting position is NaN.");
  }

  if (!doOnlyInitialization)
  {
    this->ResumeOptimization();
  }
}


template <typename TInternalComputationValueType>
void
HillClimbingOptimizerv4Template<TInternalComputationValueType>::VerifyStepSettings() const
{
  if (!(std::isfinite(this->m_InitialStepLength) && this->m_InitialStepLength > 0))
  {
    itkExceptionMacro("InitialStepLength must be a positive finite number; it is " << this->m_InitialStepLength << ".");
  }
  if (!(std::isfinite(this->m_MinimumStepLength) && this->m_MinimumStepLength > 0))
  {
    itkExceptionMacro("MinimumStepLength must be a positive finite number; it is " << this->m_MinimumStepLength << ".");
  }
  if (this->m_MinimumStepLength > this->m_InitialStepLength)
  {
    itkExceptionMacro("MinimumStepLength (" << this->m_MinimumStepLength << ") must not exceed InitialStepLength ("
                                            << this->m_InitialStepLength << ").");
  }
  if (!(std::isfinite(this->m_ParabolicRefinementStep) && this->m_ParabolicRefinementStep >= 0))
  {
    itkExceptionMacro("ParabolicRefinementStep must be 0 (off) or a positive finite number; it is "
                      << this->m_ParabolicRefinementStep << ".");
  }
  if (!(this->m_StepReductionFactor > 0 && this->m_StepReductionFactor < 1))
  {
    itkExceptionMacro("StepReductionFactor must lie strictly between 0 and 1; it is " << this->m_StepReductionFactor
                                                                                      << ".");
  }
}


template <typename TInternalComputationValueType>
void
HillClimbingOptimizerv4Template<TInternalComputationValueType>::ResumeOptimization()
{
  if (this->m_Metric.IsNull())
  {
    itkExceptionMacro("No metric is set: call SetMetric() and StartOptimization() first.");
  }
  const NumberOfParametersType numberOfParameters = this->m_Metric->GetNumberOfParameters();
  if (this->m_Scales.Size() != numberOfParameters)
  {
    itkExceptionMacro("ResumeOptimization() needs StartOptimization() first (scales have "
                      << this->m_Scales.Size() << " values for " << numberOfParameters << " parameters).");
  }

  this->m_Stop = false;
  this->m_StopCondition = StopConditionType::OTHER_ERROR;
  this->m_StopConditionDescription.str("");

  const ParametersType unitIncrement = this->ComputeUnitIncrement();
  ParametersType       position(this->m_Metric->GetParameters());
  ParametersType       bestNeighbour(position);

  this->InvokeEvent(StartEvent());
  this->CheckStopConditions(position, unitIncrement);

  while (!this->m_Stop)
  {
    const InternalComputationValueType step = this->m_CurrentStepLength;
    MeasureType                        bestValue = this->m_CurrentMetricValue;
    if (this->SearchNeighbours(position, unitIncrement, step, bestValue, bestNeighbour))
    {
      position = bestNeighbour;
      this->m_CurrentMetricValue = bestValue;
      ++this->m_NumberOfAcceptedMoves;
    }
    else
    {
      this->m_CurrentStepLength = step * this->m_StepReductionFactor;
      ++this->m_NumberOfStepReductions;
    }
    this->m_Metric->SetParameters(position);
    ++this->m_CurrentIteration;

    this->InvokeEvent(IterationEvent());

    if (!this->m_Stop)
    {
      this->CheckStopConditions(position, unitIncrement);
    }
  }
}


template <typename TInternalComputationValueType>
auto
HillClimbingOptimizerv4Template<TInternalComputationValueType>::ComputeUnitIncrement() const -> ParametersType
{
  const NumberOfParametersType numberOfParameters = this->m_Metric->GetNumberOfParameters();
  ParametersType               unitIncrement(numberOfParameters);
  for (NumberOfParametersType k = 0; k < numberOfParameters; ++k)
  {
    const InternalComputationValueType weight = this->m_Weights.Size() > 0 ? this->m_Weights[k] : 1.0;
    unitIncrement[k] = weight / std::sqrt(this->m_Scales[k]);
  }
  return unitIncrement;
}


template <typename TInternalComputationValueType>
bool
HillClimbingOptimizerv4Template<TInternalComputationValueType>::SearchNeighbours(ParametersType &       position,
                                                                                 const ParametersType & unitIncrement,
                                                                                 InternalComputationValueType step,
                                                                                 MeasureType &                bestValue,
                                                                                 ParametersType & bestNeighbour)
{
  bool           improved = false;
  ParametersType neighbour(position);
  try
  {
    for (NumberOfParametersType k = 0; k < position.Size(); ++k)
    {
      if (Math::ExactlyEquals(unitIncrement[k], 0.0))
      {
        continue;
      }
      for (const InternalComputationValueType direction : { 1.0, -1.0 })
      {
        neighbour = position;
        neighbour[k] += direction * step * unitIncrement[k];
        const MeasureType value = this->EvaluateAt(neighbour);
        if (value < bestValue) // strict: ties and NaN never move
        {
          bestValue = value;
          bestNeighbour = neighbour;
          improved = true;
        }
      }
    }
  }
  catch (const ExceptionObject & err)
  {
    this->m_Metric->SetParameters(position);
    this->Stop(StopConditionType::COSTFUNCTION_ERROR,
               std::string("metric error during iteration ") + std::to_string(this->m_CurrentIteration) + ": " +
                 err.GetDescription());
    throw;
  }
  return improved;
}


template <typename TInternalComputationValueType>
void
HillClimbingOptimizerv4Template<TInternalComputationValueType>::CheckStopConditions(
  ParametersType & position, const ParametersType & unitIncrement)
{
  const SizeValueType                evaluationsPerIteration = 2 * this->m_NumberOfSearchedParameters;
  const InternalComputationValueType tolerance = 16 * std::numeric_limits<InternalComputationValueType>::epsilon();
  std::ostringstream                 description;
  if (this->m_CurrentStepLength < this->m_MinimumStepLength * (1 - tolerance))
  {
    description << "Step length " << this->m_CurrentStepLength << " fell below the minimum step length "
                << this->m_MinimumStepLength << " after " << this->m_CurrentIteration << " iterations ("
                << this->m_NumberOfAcceptedMoves << " moves, " << this->m_NumberOfStepReductions << " step reductions, "
                << this->m_NumberOfMetricEvaluations << " metric evaluations).";
    if (this->m_ParabolicRefinementStep > 0 &&
        (this->m_MaximumNumberOfMetricEvaluations == 0 ||
         this->m_NumberOfMetricEvaluations + evaluationsPerIteration + 1 <= this->m_MaximumNumberOfMetricEvaluations))
    {
      description << this->RefineParabolically(position, unitIncrement);
    }
    this->Stop(StopConditionType::STEP_TOO_SMALL, description.str());
  }
  else if (this->m_CurrentIteration >= this->m_NumberOfIterations)
  {
    description << "Maximum number of iterations (" << this->m_NumberOfIterations << ") reached with step length "
                << this->m_CurrentStepLength << " (minimum " << this->m_MinimumStepLength << "; "
                << this->m_NumberOfMetricEvaluations << " metric evaluations).";
    this->Stop(StopConditionType::MAXIMUM_NUMBER_OF_ITERATIONS, description.str());
  }
  else if (this->m_MaximumNumberOfMetricEvaluations > 0 &&
           this->m_NumberOfMetricEvaluations + evaluationsPerIteration > this->m_MaximumNumberOfMetricEvaluations)
  {
    description << "Maximum number of metric evaluations (" << this->m_MaximumNumberOfMetricEvaluations
                << ") would be exceeded by the next iteration (" << this->m_NumberOfMetricEvaluations << " done, "
                << evaluationsPerIteration << " per iteration) after " << this->m_CurrentIteration
                << " iterations, with step length " << this->m_CurrentStepLength << ".";
    this->Stop(StopConditionType::MAXIMUM_NUMBER_OF_ITERATIONS, description.str());
  }
}


template <typename TInternalComputationValueType>
void
HillClimbingOptimizerv4Template<TInternalComputationValueType>::StopOptimization()
{
  if (this->m_Stop)
  {
    return;
  }
  if (this->m_StopConditionDescription.str().empty())
  {
    this->m_StopCondition = StopConditionType::OTHER_ERROR;
    this->m_StopConditionDescription << this->GetNameOfClass() << ": StopOptimization() was called after "
                                     << this->m_CurrentIteration << " iterations (step length "
                                     << this->m_CurrentStepLength << ").";
  }
  itkDebugMacro("StopOptimization: " << this->GetStopConditionDescription());
  this->m_Stop = true;
  this->InvokeEvent(EndEvent());
}


template <typename TInternalComputationValueType>
void
HillClimbingOptimizerv4Template<TInternalComputationValueType>::Stop(StopConditionType   condition,
                                                                     const std::string & description)
{
  this->m_StopCondition = condition;
  this->m_StopConditionDescription.str("");
  this->m_StopConditionDescription << this->GetNameOfClass() << ": " << description;
  this->StopOptimization();
}


template <typename TInternalComputationValueType>
std::string
HillClimbingOptimizerv4Template<TInternalComputationValueType>::RefineParabolically(
  ParametersType & position, const ParametersType & unitIncrement)
{
  const InternalComputationValueType r = this->m_ParabolicRefinementStep;
  ParametersType                     refined(position);
  ParametersType                     neighbour(position);
  InternalComputationValueType       distance2 = 0;
  MeasureType                        value;
  try
  {
    const MeasureType centre = this->m_CurrentMetricValue; // the value at position
    for (NumberOfParametersType k = 0; k < position.Size(); ++k)
    {
      if (Math::ExactlyEquals(unitIncrement[k], 0.0))
      {
        continue;
      }
      neighbour = position;
      neighbour[k] += r * unitIncrement[k];
      const MeasureType plus = this->EvaluateAt(neighbour);
      neighbour[k] = position[k] - r * unitIncrement[k];
      const MeasureType minus = this->EvaluateAt(neighbour);
      const MeasureType curvature = plus - 2 * centre + minus;
      if (curvature > 0 && std::isfinite(curvature) && std::isfinite(plus - minus))
      {
        const InternalComputationValueType t = std::max(-r, std::min(r, -(plus - minus) * r / (2 * curvature)));
        refined[k] += t * unitIncrement[k];
        distance2 += t * t;
      }
    }
    value = this->EvaluateAt(refined);
  }
  catch (const ExceptionObject & err)
  {
    this->m_Metric->SetParameters(position);
    this->Stop(StopConditionType::COSTFUNCTION_ERROR,
               std::string("metric error during the parabolic refinement: ") + err.GetDescription());
    throw;
  }
  std::ostringstream description;
  if (!std::isfinite(value))
  {
    this->m_Metric->SetParameters(position);
    description << " The parabolic refinement over +-" << r << " gave a non-finite value; the climb's end is kept.";
    return description.str();
  }
  description << " The parabolic refinement over +-" << r << " moved the parameters by " << std::sqrt(distance2)
              << " (value " << this->m_CurrentMetricValue << " -> " << value << ").";
  position = refined;
  this->m_CurrentMetricValue = value;
  this->m_Metric->SetParameters(position);
  this->m_Refined = true;
  this->m_RefinementDistance = std::sqrt(distance2);
  return description.str();
}


template <typename TInternalComputationValueType>
auto
HillClimbingOptimizerv4Template<TInternalComputationValueType>::EvaluateAt(ParametersType & parameters) -> MeasureType
{
  ++this->m_NumberOfMetricEvaluations;
  std::vector<std::uint64_t> key;
  if (this->m_ReuseMetricValues)
  {
    key.resize(parameters.Size());
    for (SizeValueType k = 0; k < parameters.Size(); ++k)
    {
      const double value = parameters[k];
      std::memcpy(&key[k], &value, sizeof(value));
    }
    const auto found = this->m_EvaluatedValues.find(key);
    if (found != this->m_EvaluatedValues.end())
    {
      ++this->m_NumberOfReusedMetricValues;
      return found->second;
    }
  }
  this->m_Metric->SetParameters(parameters);
  const MeasureType value = this->m_Metric->GetValue();
  if (this->m_ReuseMetricValues)
  {
    this->m_EvaluatedValues.emplace(std::move(key), value);
  }
  return value;
}


template <typename TInternalComputationValueType>
void
HillClimbingOptimizerv4Template<TInternalComputationValueType>::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);

  os << indent << "InitialStepLength: " << this->m_InitialStepLength << std::endl;
  os << indent << "MinimumStepLength: " << this->m_MinimumStepLength << std::endl;
  os << indent << "StepReductionFactor: " << this->m_StepReductionFactor << std::endl;
  os << indent << "MaximumNumberOfMetricEvaluations: " << this->m_MaximumNumberOfMetricEvaluations << std::endl;
  os << indent << "CurrentStepLength: " << this->m_CurrentStepLength << std::endl;
  os << indent << "ParabolicRefinementStep: " << this->m_ParabolicRefinementStep << std::endl;
  os << indent << "NumberOfMetricEvaluations: " << this->m_NumberOfMetricEvaluations << std::endl;
  os << indent << "ReuseMetricValues: " << (this->m_ReuseMetricValues ? "true" : "false") << std::endl;
  os << indent << "NumberOfReusedMetricValues: " << this->m_NumberOfReusedMetricValues << std::endl;
  os << indent << "NumberOfAcceptedMoves: " << this->m_NumberOfAcceptedMoves << std::endl;
  os << indent << "NumberOfStepReductions: " << this->m_NumberOfStepReductions << std::endl;
  os << indent << "NumberOfSearchedParameters: " << this->m_NumberOfSearchedParameters << std::endl;
  os << indent << "Stop: " << (this->m_Stop ? "true" : "false") << std::endl;
  os << indent << "StopCondition: " << this->m_StopCondition << std::endl;
  os << indent << "StopConditionDescription: " << this->m_StopConditionDescription.str() << std::endl;
}

} // end namespace itk

#endif
