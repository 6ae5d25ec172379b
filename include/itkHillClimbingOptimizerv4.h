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
#ifndef itkHillClimbingOptimizerv4_h
#define itkHillClimbingOptimizerv4_h

#include "itkObjectToObjectOptimizerBase.h"
#include "itkTsallisRegistrationMacro.h"

#include <cstdint>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace itk
{
/** \class HillClimbingOptimizerv4Template
 * \brief Best-neighbour hill climbing with step reduction (Studholme, Hill and Hawkes 1997), as a v4 optimiser.
 *
 * The optimiser minimises the value of any v4 metric (ObjectToObjectMetricBaseTemplate) using only
 * \c GetValue(), \c GetParameters() and \c SetParameters(); it never asks for a derivative. It can therefore be
 * given to ImageRegistrationMethodv4::SetOptimizer() like every other v4 optimiser, with any image metric
 * (MeanSquares, Correlation, MattesMutualInformation, the Tsallis metrics of this module, ...).
 *
 * \par Algorithm
 * Let \f$\mathbf{x}\f$ be the current parameters (at StartOptimization(): the metric's current parameters),
 * \f$f\f$ the metric value, \f$h\f$ the current step length (initially InitialStepLength) and
 * \f$\Delta_k(h)\f$ the parameter increment of one step along parameter \f$k\f$ (below). Each iteration
 * evaluates the \f$2m\f$ neighbours
 * \f[
 *   \mathbf{x} \pm \Delta_k(h)\,\mathbf{e}_k, \qquad k = 0 \dots m-1 ,
 * \f]
 * in the order \f$+\mathbf{e}_0, -\mathbf{e}_0, +\mathbf{e}_1, \dots\f$ (parameters with a zero weight are skipped,
 * so \f$m\f$ is the number of parameters with a non-zero weight). If the smallest neighbour value is strictly
 * smaller than \f$f(\mathbf{x})\f$, the optimiser moves to that neighbour (the first one in the order above when
 * several are equally good). Otherwise (no neighbour improves: ties and NaN values never move) it stays and
 * reduces the step, \f$h \leftarrow \rho\, h\f$ with \f$\rho\f$ = StepReductionFactor (0.5 halves it, as in the
 * paper). The value at the current position therefore never increases. The optimisation stops
 * - when the step falls below MinimumStepLength (STEP_TOO_SMALL). The minimum step itself is still used
 *   (a relative tolerance of 16 machine epsilons makes a minimum of exactly InitialStepLength
 *   \f$\times\rho^n\f$ count as reached rather than skipped). At that point no neighbour at the last step
 *   \f$h_{\mathrm{last}} \in [h_{\min}, h_{\min}/\rho)\f$ improved; for a separable quadratic this means that
 *   every parameter is within \f$\Delta_k(h_{\mathrm{last}})/2\f$ of the minimum;
 * - after NumberOfIterations iterations (MAXIMUM_NUMBER_OF_ITERATIONS). One iteration is one round of
 *   \f$2m\f$ neighbour evaluations, and every round ends either with an accepted move or with a step
 *   reduction, so the cap counts accepted moves + step reductions;
 * - when the next round would need more than MaximumNumberOfMetricEvaluations evaluations in total (if that
 *   option is non-zero; reported as MAXIMUM_NUMBER_OF_ITERATIONS with its own description);
 * - when StopOptimization() is called, for example by an observer of IterationEvent (OTHER_ERROR, described
 *   as a user request);
 * - when the metric throws (COSTFUNCTION_ERROR; the metric is put back at the best position found and the
 *   exception is re-thrown, as GradientDescentOptimizerv4 does).
 *
 * \par Parabolic refinement (optional)
 * With ParabolicRefinementStep \f$r > 0\f$, a stop at the minimum step (STEP_TOO_SMALL) is followed by one
 * round of \f$2m\f$ further evaluations \f$f_k^{\pm} = f(\mathbf{x} \pm \Delta_k(r)\,\mathbf{e}_k)\f$ and a
 * move of every parameter at once to the vertex of its parabola through \f$f_k^-, f(\mathbf{x}), f_k^+\f$,
 * \f[
 *   x_k \leftarrow x_k - \frac{f_k^+ - f_k^-}{2\,(f_k^+ - 2 f(\mathbf{x}) + f_k^-)}\,\Delta_k(r) ,
 * \f]
 * clamped to \f$\pm\Delta_k(r)\f$; a parameter whose parabola is not convex does not move. The value is then
 * evaluated once more at the new position (\f$2m + 1\f$ evaluations in all). The climb stops where no neighbour
 * at the last, small step is better, which on a histogram measure can be a ripple of the value (binning,
 * interpolation) a fraction of a millimetre from the broad peak; the parabola over \f$\pm r\f$ (e.g. a quarter
 * of the sampling resolution) sees the peak, not the ripple. The move is therefore kept even when its value is
 * not lower (only a non-finite value puts the climb's end point back), so with this option the final value can be
 * above the climb's. Off (0) by default, which is the paper's method.
 *
 * One StartOptimization() thus costs \f$1 + 2m \times\f$ GetCurrentIteration() metric evaluations (the 1 is
 * the value at the starting position; 2m + 1 more with a parabolic refinement), reported by
 * GetNumberOfMetricEvaluations(). When the optimisation ends, the metric's parameters are those of the best
 * position found (of the refined position, after a parabolic refinement) and GetValue() is its metric value.
 *
 * \par Step length and parameter scales
 * The step is given in the physical units of the parameter scales. ITK defines the scale of parameter \f$k\f$
 * (RegistrationParameterScalesFromShiftBase::EstimateScales(), which RegistrationParameterScalesFromPhysicalShift
 * and ...FromIndexShift use) as the square of the largest shift of the sampled points per unit change of that
 * parameter: with a small variation \f$\delta\f$ (0.01) of parameter \f$k\f$ moving the sampled points by at
 * most \f$d_k(\delta)\f$ (mm for PhysicalShift, voxels for IndexShift),
 * \f[
 *   s_k = \left(\frac{d_k(\delta)}{\delta}\right)^2 .
 * \f]
 * One step of length \f$h\f$ along parameter \f$k\f$ is therefore the parameter increment
 * \f[
 *   \Delta_k(h) = \frac{h\, w_k}{\sqrt{s_k}} ,
 * \f]
 * where \f$w_k\f$ is the optimiser weight of parameter \f$k\f$ (1 when no weights are set; a zero weight holds the
 * parameter fixed). With scales from RegistrationParameterScalesFromPhysicalShift one step moves the image points
 * by at most about \f$h\f$ mm (exactly \f$h\f$ for translations; to first order for rotations and scalings,
 * measured at the points the estimator samples). Without scales (all \f$s_k = 1\f$) the step is in parameter
 * units. Scales are handled as in the base class: set them with SetScales(), or set a ScalesEstimator, which then
 * re-estimates the scales at every StartOptimization() (unless DoEstimateScales is off). Scales must be
 * \f$> \epsilon\f$, finite and one per parameter.
 *
 * \par Use in a multi-resolution registration
 * ImageRegistrationMethodv4 calls StartOptimization() once per level. Each call starts again from the metric's
 * current parameters with the step set to InitialStepLength and the counters at zero; nothing else is carried
 * from one call to the next. Per-level settings (the paper goes from a 6 mm step at 6 mm sampling down to a
 * 1.5/256 mm step at 1.5 mm sampling) belong to the registration set-up: change InitialStepLength and
 * MinimumStepLength from an observer of MultiResolutionIterationEvent, which the registration method invokes
 * before each level's StartOptimization().
 *
 * \par Events
 * StartEvent when the search starts (in ResumeOptimization(), which StartOptimization() calls unless
 * \c doOnlyInitialization), IterationEvent after every
 * iteration (after the move or the step reduction: GetCurrentStepLength() is then the step of the next round),
 * EndEvent once when the optimisation stops.
 *
 * \par Restrictions
 * Metrics whose transform has local support (displacement fields) are refused: a coordinate search over
 * one step per voxel parameter is not what this optimiser is for.
 *
 * \par References
 * C. Studholme, D. L. G. Hill, D. J. Hawkes, "Automated three-dimensional registration of magnetic resonance
 * and positron emission tomography brain images by multiresolution optimization of voxel similarity measures",
 * Medical Physics 24(1) (1997) 25-35.
 *
 * H. T. Amaral-Silva, L. O. Murta-Jr, P. M. Azevedo-Marques, L. Wichert-Ana, V. B. S. Prasath, C. Studholme,
 * "Validation of Tsallis Entropy In Inter-Modality Neuroimage Registration" (the optimiser and step schedule of
 * its experiments).
 *
 * \sa RegularStepGradientDescentOptimizerv4, AmoebaOptimizerv4, RegistrationParameterScalesFromPhysicalShift
 *
 * \ingroup TsallisRegistration
 */
template <typename TInternalComputationValueType = double>
class ITK_TEMPLATE_EXPORT HillClimbingOptimizerv4Template
  : public ObjectToObjectOptimizerBaseTemplate<TInternalComputationValueType>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(HillClimbingOptimizerv4Template);

  /** Standard class type aliases. */
  using Self = HillClimbingOptimizerv4Template;
  using Superclass = ObjectToObjectOptimizerBaseTemplate<TInternalComputationValueType>;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  /** Method for creation through the object factory. */
  itkNewMacro(Self);

  /** Run-time type information (and related methods). */
  itkOverrideGetNameOfClassMacro(HillClimbingOptimizerv4Template);

  using InternalComputationValueType = TInternalComputationValueType;
  using typename Superclass::MeasureType;
  using typename Superclass::MetricType;
  using typename Superclass::NumberOfParametersType;
  using typename Superclass::ParametersType;
  using typename Superclass::ScalesType;
  using typename Superclass::StopConditionDescriptionType;
  using typename Superclass::StopConditionReturnStringType;
  using StopConditionType = StopConditionObjectToObjectOptimizerEnum;

  /** Step length of the first iteration, in the units of the scales (mm with
   * RegistrationParameterScalesFromPhysicalShift; parameter units without scales). Must be > 0. Default 1. */
  itkSetMacro(InitialStepLength, InternalComputationValueType);
  itkGetConstMacro(InitialStepLength, InternalComputationValueType);

  /** The optimisation stops when the step falls below this length. Must be > 0 and <= InitialStepLength.
   * Default 1/256 (the paper's ratio of final to initial step). */
  itkSetMacro(MinimumStepLength, InternalComputationValueType);
  itkGetConstMacro(MinimumStepLength, InternalComputationValueType);

  /** Factor applied to the step when no neighbour improves. Must be in (0, 1). Default 0.5. */
  itkSetMacro(StepReductionFactor, InternalComputationValueType);
  itkGetConstMacro(StepReductionFactor, InternalComputationValueType);

  /** Maximum number of metric evaluations per StartOptimization(), including the one at the starting position;
   * a round of 2m evaluations that would exceed it is not started. 0 (the default) means no limit. */
  itkSetMacro(MaximumNumberOfMetricEvaluations, SizeValueType);
  itkGetConstMacro(MaximumNumberOfMetricEvaluations, SizeValueType);

  // The iteration cap (SetNumberOfIterations/GetNumberOfIterations) is inherited; this class sets its default to
  // 1000. One iteration = one round of neighbour evaluations = one accepted move or one step reduction.

  /** Step length of the next round (InitialStepLength at the start; below MinimumStepLength once the
   * optimisation has stopped for STEP_TOO_SMALL). */
  itkGetConstMacro(CurrentStepLength, InternalComputationValueType);

  /** Number of metric values the search used since the last StartOptimization() (one per neighbour, plus the
   * starting value): GetValue() calls, plus the values reused (GetNumberOfReusedMetricValues()). */
  itkGetConstMacro(NumberOfMetricEvaluations, SizeValueType);

  /** Reuse the value of a position already evaluated since the last StartOptimization() (the same parameters,
   * bit for bit) instead of calling GetValue() again. After a move along \f$+\mathbf{e}_k\f$ the neighbour along
   * \f$-\mathbf{e}_k\f$ is usually the previous position. The search, its path and its result are the same as
   * without reuse for any metric whose value depends only on its parameters (every metric of ITK's v4
   * registration with a fixed sampling, and this module's); default false, so that each value is one GetValue()
   * call, as for ITK's optimisers. MultiResolutionHillClimbingRegistration turns it on. */
  itkSetMacro(ReuseMetricValues, bool);
  itkGetConstMacro(ReuseMetricValues, bool);
  itkBooleanMacro(ReuseMetricValues);

  /** Number of values taken from earlier evaluations since the last StartOptimization() (0 without reuse). */
  itkGetConstMacro(NumberOfReusedMetricValues, SizeValueType);

  /** Half-width of the parabolic refinement after a stop at the minimum step (see above), in the units of the
   * steps; 0 (default) switches it off. Must be finite and >= 0. */
  itkSetMacro(ParabolicRefinementStep, InternalComputationValueType);
  itkGetConstMacro(ParabolicRefinementStep, InternalComputationValueType);

  /** Whether the last StartOptimization() ended with a parabolic refinement, and how far it moved the parameters
   * (the Euclidean norm of the move in the units of the steps, \f$\sqrt{\sum_k (\delta_k / \Delta_k(1))^2}\f$). */
  itkGetConstMacro(Refined, bool);
  itkGetConstMacro(RefinementDistance, InternalComputationValueType);

  /** Number of iterations that moved to a better neighbour since the last StartOptimization(). */
  itkGetConstMacro(NumberOfAcceptedMoves, SizeValueType);

  /** Number of iterations that reduced the step since the last StartOptimization(). */
  itkGetConstMacro(NumberOfStepReductions, SizeValueType);

  /** Why the optimisation stopped, as a code. */
  itkGetConstMacro(StopCondition, StopConditionType);

  /** The type GetStopConditionDescription() returns, as the base class declares it: \c const in ITK 5 and not in
   * ITK 6 (ITK commit 8a1498cd98, "Remove const from const std::string return types", first in 6.0a01), and an
   * override must return exactly that type. */
#if ITK_VERSION_MAJOR >= 6
  using StopConditionDescriptionReturnType = StopConditionReturnStringType;
#else
  using StopConditionDescriptionReturnType = const StopConditionReturnStringType;
#endif

  /** Why the optimisation stopped, in words. */
  StopConditionDescriptionReturnType
  GetStopConditionDescription() const override;

  /** Validate the settings (throws itk::ExceptionObject on bad ones), estimate the scales if a ScalesEstimator is
   * set, evaluate the metric at its current parameters and, unless \c doOnlyInitialization, run the search. */
  void
  StartOptimization(bool doOnlyInitialization = false) override;

  /** Continue the search from the current position and step (after StartOptimization(true), or after a stop). */
  virtual void
  ResumeOptimization();

  /** Stop the search at the end of the current iteration (safe to call from an IterationEvent observer). */
  virtual void
  StopOptimization();

protected:
  HillClimbingOptimizerv4Template();
  ~HillClimbingOptimizerv4Template() override = default;

  void
  PrintSelf(std::ostream & os, Indent indent) const override;

  /** Record a stop condition and stop. */
  void
  Stop(StopConditionType condition, const std::string & description);

  /** The metric value at \c parameters, counted: a GetValue() call (which leaves the metric there), or, with
   * ReuseMetricValues, the value of an earlier evaluation at exactly these parameters. */
  MeasureType
  EvaluateAt(ParametersType & parameters);

  /** The parabolic refinement of \c position (see the class description); returns the description's sentence. */
  std::string
  RefineParabolically(ParametersType & position, const ParametersType & unitIncrement);

  /** Throws unless the step lengths, the step reduction factor and the parabolic refinement step are valid. */
  void
  VerifyStepSettings() const;

  /** The parameter increment of a step of length 1 along each parameter: \f$ w_k / \sqrt{s_k} \f$. */
  ParametersType
  ComputeUnitIncrement() const;

  /** One iteration's search: the value at position +- step along each searched parameter. Returns whether a
   * neighbour is strictly better than \c bestValue (ties and NaN never move); \c bestValue and \c bestNeighbour
   * then hold the best. On a metric error the metric is left at \c position, the stop recorded, and the error
   * rethrown. */
  bool
  SearchNeighbours(ParametersType & position, const ParametersType & unitIncrement, InternalComputationValueType step,
                   MeasureType & bestValue, ParametersType & bestNeighbour);

  /** Stops when the step fell below the minimum (after the parabolic refinement of \c position, when it is on and
   * the evaluation budget allows it), at the maximum number of iterations, or when the next iteration would exceed
   * the maximum number of metric evaluations. */
  void
  CheckStopConditions(ParametersType & position, const ParametersType & unitIncrement);

  InternalComputationValueType m_InitialStepLength;
  InternalComputationValueType m_MinimumStepLength;
  InternalComputationValueType m_StepReductionFactor;
  SizeValueType                m_MaximumNumberOfMetricEvaluations;

  InternalComputationValueType m_CurrentStepLength;
  SizeValueType                m_NumberOfMetricEvaluations;
  SizeValueType                m_NumberOfAcceptedMoves;
  SizeValueType                m_NumberOfStepReductions;
  SizeValueType                m_NumberOfSearchedParameters;

  InternalComputationValueType m_ParabolicRefinementStep{ 0 };
  bool                         m_Refined{ false };
  InternalComputationValueType m_RefinementDistance{ 0 };

  bool                                              m_ReuseMetricValues{ false };
  SizeValueType                                     m_NumberOfReusedMetricValues{ 0 };
  std::map<std::vector<std::uint64_t>, MeasureType> m_EvaluatedValues; // bit patterns of the parameters -> value

  bool                         m_Stop;
  StopConditionType            m_StopCondition;
  StopConditionDescriptionType m_StopConditionDescription;
};

/** The double-precision hill climber, as ITK names its v4 optimisers. */
using HillClimbingOptimizerv4 = HillClimbingOptimizerv4Template<double>;

} // end namespace itk

#ifndef ITK_MANUAL_INSTANTIATION
#  include "itkHillClimbingOptimizerv4.hxx"
#endif

#endif
