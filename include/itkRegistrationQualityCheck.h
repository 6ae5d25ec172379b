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
#ifndef itkRegistrationQualityCheck_h
#define itkRegistrationQualityCheck_h

#include "itkMatrixOffsetTransformBase.h"
#include "itkObject.h"
#include "itkObjectFactory.h"
#include "itkTsallisRegistrationMacro.h"

#include <functional>
#include <string>
#include <vector>

namespace itk
{
/** \class RegistrationQualityCheck
 * \brief Says, without a ground truth, whether a linear registration result is the optimum its measure finds from
 * around it: short restarts from perturbed starts, their spread and their similarity gap.
 *
 * A registration that ends in the wrong optimum returns a transform and a final value like one that succeeds. This
 * check runs \f$K + 1\f$ short registrations through a function the caller gives (any measure, optimiser, schedule
 * and linear transform; SetRestartFunction()): one from the result \f$T\f$ itself (the reference), and \f$K\f$ from
 * rigid perturbations of it about the centre \f$\mathbf{c}\f$ (SetCenter()),
 * \f[
 *   S_k(\mathbf{x}) = T\bigl(\mathbf{c} + R_k(\mathbf{x} - \mathbf{c}) + \mathbf{t}_k\bigr), \qquad
 *   \|\mathbf{t}_k\| = t, \quad \angle R_k = \theta ,
 * \f]
 * with \f$t\f$ = TranslationPerturbation (mm) and \f$\theta\f$ = RotationPerturbation (degrees). The design is fixed
 * (no random numbers): in 3D the translation directions \f$\mathbf{d}_k\f$ are spread over the sphere (a Fibonacci
 * lattice), the rotation axis of start \f$k\f$ is \f$\mathbf{d}_{k+1}\f$ and
 * its sign alternates; in 2D the directions are \f$\pi/4 + 2\pi k/K\f$ and the rotation sign alternates. The starts
 * have the class of \f$T\f$ (a clone with the composed matrix and offset), so a rigid result gives rigid starts.
 *
 * Each short registration \f$k\f$ ends at a transform \f$E_k\f$ with a metric value \f$f_k\f$ (a cost: lower is
 * better; the reference's \f$E_0, f_0\f$). With the points \f$\mathbf{p}_j\f$ of SetPoints() (for example the corners
 * of the fixed image), the distance of two transforms is the mean \f$\frac{1}{J}\sum_j \|A(\mathbf{p}_j) -
 * B(\mathbf{p}_j)\|\f$ (mm). The evidence:
 * - the drift \f$\delta_0 = d(E_0, T)\f$ of the reference restart;
 * - the distances \f$\delta_k = d(E_k, E_0)\f$, and the spread \f$\max_k \delta_k\f$;
 * - the gaps \f$g_k = (f_0 - f_k)/|f_0|\f$ (relative; \f$|f_0| = 0\f$ uses 1): \f$g_k > 0\f$ when restart \f$k\f$
 *   found a better value than the reference, and the similarity gap \f$\max_k g_k\f$.
 *
 * Restart \f$k\f$ \e disagrees when \f$\delta_k >\f$ DistanceThreshold, and \e beats the result when it disagrees
 * and \f$g_k >\f$ GapThreshold. The verdict is Suspect when at least one restart beats the result, or when at least
 * MaximumDisagreements restarts disagree (default 2; 0: this rule is off), or when the reference itself drifts farther
 * than DistanceThreshold, or when the reference registration fails; otherwise Pass. A perturbed restart that fails
 * (throws) counts as disagreeing. The cost is bounded by the \f$K + 1\f$ short registrations; GetSeconds() reports
 * it.
 *
 * What the check cannot see: an optimum that every restart returns to, and that no restart improves on, but which
 * is not the true alignment (a measure whose best value is wrong, or a basin wider than the perturbation).
 *
 * The restarts are run one after the other in a fixed order, so the evidence is as reproducible as the restart
 * function (the module's registrations give the same result for any number of threads).
 *
 * This is an extension of the paper's method (Amaral-Silva et al., "Validation of Tsallis entropy in inter-modality
 * neuroimage registration"): the paper evaluates registrations with a ground truth only.
 *
 * \ingroup TsallisRegistration
 */
template <unsigned int VDimension, typename TParametersValueType = double>
class ITK_TEMPLATE_EXPORT RegistrationQualityCheck : public Object
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(RegistrationQualityCheck);

  using Self = RegistrationQualityCheck;
  using Superclass = Object;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkOverrideGetNameOfClassMacro(RegistrationQualityCheck);

  static constexpr unsigned int Dimension = VDimension;

  using TransformType = MatrixOffsetTransformBase<TParametersValueType, VDimension, VDimension>;
  using TransformPointer = typename TransformType::Pointer;
  using TransformConstPointer = typename TransformType::ConstPointer;
  using PointType = typename TransformType::InputPointType;

  /** What a short registration returns: the transform it ended at (a MatrixOffsetTransformBase) and its final
   * metric value (a cost). */
  struct RestartEnd
  {
    TransformConstPointer transform;
    double                value{ 0.0 };
  };

  /** Runs one short registration from the given start. Throwing counts as a failed restart. */
  using RestartFunctionType = std::function<RestartEnd(const TransformType * start)>;

  enum class Verdict : uint8_t
  {
    Pass,
    Suspect
  };

  /** One short registration of the check (index 0: the reference, from the result). */
  struct Restart
  {
    std::vector<double> startParameters;
    std::vector<double> endParameters; ///< empty when it failed
    double              value{ 0.0 };
    double              distance{ 0.0 }; ///< mm: to the result (reference) or to the reference's end (others)
    double              gap{ 0.0 };      ///< (f_0 - f_k) / |f_0|; 0 for the reference
    bool                failed{ false };
    std::string         error;
    double              seconds{ 0.0 };
  };

  void
  SetRestartFunction(const RestartFunctionType & function)
  {
    m_RestartFunction = function;
    this->Modified();
  }

  /** The points where distances are measured (at least one), in the fixed (input) space of the transforms. */
  void
  SetPoints(const std::vector<PointType> & points)
  {
    m_Points = points;
    this->Modified();
  }
  const std::vector<PointType> &
  GetPoints() const
  {
    return m_Points;
  }

  /** The centre of the perturbations (fixed space), for example the centre of the fixed image. */
  itkSetMacro(Center, PointType);
  itkGetConstReferenceMacro(Center, PointType);

  /** K, the perturbed restarts (at least 1; default 4). */
  itkSetMacro(NumberOfRestarts, unsigned int);
  itkGetConstMacro(NumberOfRestarts, unsigned int);
  /** t in mm (> 0; default 15). */
  itkSetMacro(TranslationPerturbation, double);
  itkGetConstMacro(TranslationPerturbation, double);
  /** theta in degrees (>= 0; default 15). */
  itkSetMacro(RotationPerturbation, double);
  itkGetConstMacro(RotationPerturbation, double);
  /** mm (> 0; default 15). */
  itkSetMacro(DistanceThreshold, double);
  itkGetConstMacro(DistanceThreshold, double);
  /** Relative value gap above which a disagreeing restart beats the result (>= 0; default 0.001). */
  itkSetMacro(GapThreshold, double);
  itkGetConstMacro(GapThreshold, double);
  /** Disagreeing restarts that make the result suspect by themselves (0: off; default 2). The defaults (15 mm, 2 of 4)
   * were chosen on capture-range runs of two phantom generators, see the module's README (QA verdict). */
  itkSetMacro(MaximumDisagreements, unsigned int);
  itkGetConstMacro(MaximumDisagreements, unsigned int);

  /** The perturbed start k of the design for a result (also used by Evaluate()). */
  TransformPointer
  MakeStart(const TransformType * result, unsigned int k) const;

  /** Runs the K + 1 restarts for the result and decides. Throws ExceptionObject for bad settings (no restart
   * function, no points, non-finite or out-of-range thresholds, a null result). */
  void
  Evaluate(const TransformType * result);

  itkGetConstMacro(Verdict, Verdict);
  /** "pass" or "suspect". */
  static const char *
  VerdictName(Verdict verdict)
  {
    return verdict == Verdict::Pass ? "pass" : "suspect";
  }
  /** The reason of a Suspect verdict, in words (empty for Pass). */
  const std::string &
  GetReason() const
  {
    return m_Reason;
  }
  const std::vector<Restart> &
  GetRestarts() const
  {
    return m_Restarts;
  }
  /** max_k delta_k (mm), over the perturbed restarts that did not fail. */
  itkGetConstMacro(Spread, double);
  /** max_k g_k, over the perturbed restarts that did not fail (can be negative: every restart worse). */
  itkGetConstMacro(SimilarityGap, double);
  itkGetConstMacro(NumberOfDisagreements, unsigned int);
  itkGetConstMacro(NumberOfBetterRestarts, unsigned int);
  /** Wall time of Evaluate() in seconds. */
  itkGetConstMacro(Seconds, double);

  /** What the rule decides from the evidence of a check (see the class comment). */
  struct Decision
  {
    Verdict      verdict{ Verdict::Pass };
    std::string  reason; ///< empty for Pass
    double       spread{ 0.0 };
    double       similarityGap{ 0.0 }; ///< 0 when every perturbed restart failed
    unsigned int disagreements{ 0 };
    unsigned int betterRestarts{ 0 };
  };

  /** The rule of Evaluate() on evidence alone: the reference's drift (mm; NaN when the reference failed), and per
   * perturbed restart its distance to the reference's end (mm) and its gap (NaN for a failed restart). Evaluate()
   * decides with it; it also decides recorded evidence again under other thresholds (an ROC sweep) without running
   * a registration. Throws ExceptionObject when the two lists differ in length or a threshold is out of range. */
  static Decision
  Decide(double referenceDrift, const std::vector<double> & distances, const std::vector<double> & gaps,
         double distanceThreshold, double gapThreshold, unsigned int maximumDisagreements);

  /** The mean distance of two transforms at points (mm). */
  static double
  Distance(const TransformType * a, const TransformType * b, const std::vector<PointType> & points);

protected:
  RegistrationQualityCheck() = default;
  ~RegistrationQualityCheck() override = default;
  void
  PrintSelf(std::ostream & os, Indent indent) const override;

private:
  RestartFunctionType    m_RestartFunction;
  std::vector<PointType> m_Points;
  PointType              m_Center{};
  unsigned int           m_NumberOfRestarts{ 4 };
  double                 m_TranslationPerturbation{ 15.0 };
  double                 m_RotationPerturbation{ 15.0 };
  double                 m_DistanceThreshold{ 15.0 };
  double                 m_GapThreshold{ 0.001 };
  unsigned int           m_MaximumDisagreements{ 2 };

  Verdict              m_Verdict{ Verdict::Pass };
  std::string          m_Reason;
  std::vector<Restart> m_Restarts;
  double               m_Spread{ 0.0 };
  double               m_SimilarityGap{ 0.0 };
  unsigned int         m_NumberOfDisagreements{ 0 };
  unsigned int         m_NumberOfBetterRestarts{ 0 };
  double               m_Seconds{ 0.0 };
};
} // namespace itk

#ifndef ITK_MANUAL_INSTANTIATION
#  include "itkRegistrationQualityCheck.hxx"
#endif

#endif
