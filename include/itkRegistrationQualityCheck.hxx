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
#ifndef itkRegistrationQualityCheck_hxx
#define itkRegistrationQualityCheck_hxx

#include "itkRegistrationQualityCheck.h"
#include "itkMath.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

namespace itk
{
template <unsigned int VDimension, typename TParametersValueType>
double
RegistrationQualityCheck<VDimension, TParametersValueType>::Distance(const TransformType * a, const TransformType * b,
                                                                     const std::vector<PointType> & points)
{
  if (a == nullptr || b == nullptr || points.empty())
  {
    itkGenericExceptionMacro("RegistrationQualityCheck::Distance needs two transforms and at least one point");
  }
  double sum = 0.0;
  for (const auto & p : points)
  {
    sum += a->TransformPoint(p).EuclideanDistanceTo(b->TransformPoint(p));
  }
  return sum / static_cast<double>(points.size());
}

template <unsigned int VDimension, typename TParametersValueType>
auto
RegistrationQualityCheck<VDimension, TParametersValueType>::MakeStart(const TransformType * result,
                                                                      unsigned int          k) const -> TransformPointer
{
  if (result == nullptr)
  {
    itkExceptionMacro("No result transform");
  }
  using MatrixType = typename TransformType::MatrixType;
  using VectorType = typename TransformType::OutputVectorType;
  const unsigned int K = std::max(m_NumberOfRestarts, 1u);
  const double       sign = (k % 2 == 0) ? 1.0 : -1.0;
  const double       angle = sign * m_RotationPerturbation * Math::pi / 180.0;
  MatrixType         rotation;
  rotation.SetIdentity();
  VectorType translation;
  translation.Fill(0.0);
  if constexpr (VDimension == 2)
  {
    const double direction = Math::pi / 4.0 + 2.0 * Math::pi * k / K;
    translation[0] = m_TranslationPerturbation * std::cos(direction);
    translation[1] = m_TranslationPerturbation * std::sin(direction);
    rotation[0][0] = std::cos(angle);
    rotation[0][1] = -std::sin(angle);
    rotation[1][0] = std::sin(angle);
    rotation[1][1] = std::cos(angle);
  }
  else if constexpr (VDimension == 3)
  {
    // A Fibonacci lattice of K directions on the sphere.
    auto direction = [K](unsigned int i) {
      const double z = 1.0 - (2.0 * i + 1.0) / K;
      const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
      const double phi = i * Math::pi * (3.0 - std::sqrt(5.0));
      return std::array<double, 3>{ r * std::cos(phi), r * std::sin(phi), z };
    };
    const auto d = direction(k % K);
    const auto u = direction((k + 1) % K);
    for (unsigned int i = 0; i < 3; ++i)
    {
      translation[i] = m_TranslationPerturbation * d[i];
    }
    // Rodrigues: R = cos a I + sin a [u]x + (1 - cos a) u u^T.
    const double c = std::cos(angle);
    const double s = std::sin(angle);
    const double cross[3][3] = { { 0.0, -u[2], u[1] }, { u[2], 0.0, -u[0] }, { -u[1], u[0], 0.0 } };
    for (unsigned int i = 0; i < 3; ++i)
    {
      for (unsigned int j = 0; j < 3; ++j)
      {
        rotation[i][j] = (i == j ? c : 0.0) + s * cross[i][j] + (1.0 - c) * u[i] * u[j];
      }
    }
  }
  else
  {
    // Other dimensions: translations along the axes in turn, no rotation.
    translation[k % VDimension] = sign * m_TranslationPerturbation;
  }
  // S(x) = T(c + R (x - c) + t) = M R x + M (c - R c + t) + o.
  const MatrixType M = result->GetMatrix();
  VectorType       inner;
  for (unsigned int i = 0; i < VDimension; ++i)
  {
    inner[i] = m_Center[i] + translation[i];
    for (unsigned int j = 0; j < VDimension; ++j)
    {
      inner[i] -= rotation[i][j] * m_Center[j];
    }
  }
  const VectorType offset = M * inner + result->GetOffset();
  auto             clone = result->Clone();
  TransformPointer start = dynamic_cast<TransformType *>(clone.GetPointer());
  if (start.IsNull())
  {
    itkExceptionMacro("The result (" << result->GetNameOfClass() << ") cannot be cloned as a matrix-offset transform");
  }
  try
  {
    start->SetMatrix(M * rotation);
  }
  catch (const ExceptionObject & e)
  {
    itkExceptionMacro("A perturbed start cannot be represented by a " << result->GetNameOfClass() << ": "
                                                                      << e.GetDescription());
  }
  start->SetOffset(offset);
  return start;
}

template <unsigned int VDimension, typename TParametersValueType>
void
RegistrationQualityCheck<VDimension, TParametersValueType>::Evaluate(const TransformType * result)
{
  if (result == nullptr)
  {
    itkExceptionMacro("No result transform to check");
  }
  if (!m_RestartFunction)
  {
    itkExceptionMacro("No restart function: SetRestartFunction() first");
  }
  if (m_Points.empty())
  {
    itkExceptionMacro("No points to measure distances at: SetPoints() first");
  }
  if (m_NumberOfRestarts < 1)
  {
    itkExceptionMacro("The check needs at least 1 perturbed restart");
  }
  if (!(m_TranslationPerturbation > 0.0) || !std::isfinite(m_TranslationPerturbation))
  {
    itkExceptionMacro("The translation perturbation must be a positive finite number of mm, not "
                      << m_TranslationPerturbation);
  }
  if (!(m_RotationPerturbation >= 0.0) || !std::isfinite(m_RotationPerturbation))
  {
    itkExceptionMacro("The rotation perturbation must be a finite number of degrees >= 0, not "
                      << m_RotationPerturbation);
  }
  if (!(m_DistanceThreshold > 0.0) || !std::isfinite(m_DistanceThreshold))
  {
    itkExceptionMacro("The distance threshold must be a positive finite number of mm, not " << m_DistanceThreshold);
  }
  if (!(m_GapThreshold >= 0.0) || !std::isfinite(m_GapThreshold))
  {
    itkExceptionMacro("The gap threshold must be a finite number >= 0, not " << m_GapThreshold);
  }
  const auto start = std::chrono::steady_clock::now();
  m_Restarts.clear();
  m_Reason.clear();
  m_Spread = 0.0;
  m_SimilarityGap = -std::numeric_limits<double>::infinity();
  m_NumberOfDisagreements = 0;
  m_NumberOfBetterRestarts = 0;

  auto run = [this](const TransformType * from, TransformConstPointer & end) {
    Restart    r;
    const auto t0 = std::chrono::steady_clock::now();
    r.startParameters.assign(from->GetParameters().begin(), from->GetParameters().end());
    try
    {
      RestartEnd e = m_RestartFunction(from);
      if (e.transform.IsNull() || !std::isfinite(e.value))
      {
        r.failed = true;
        r.error = e.transform.IsNull() ? "no transform" : "a value that is not finite";
      }
      else
      {
        end = e.transform;
        r.value = e.value;
        r.endParameters.assign(end->GetParameters().begin(), end->GetParameters().end());
      }
    }
    catch (const ExceptionObject & ex)
    {
      r.failed = true;
      r.error = ex.GetDescription();
    }
    catch (const std::exception & ex)
    {
      r.failed = true;
      r.error = ex.what();
    }
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
  };

  TransformConstPointer referenceEnd;
  {
    auto    clone = result->Clone();
    Restart reference = run(dynamic_cast<const TransformType *>(clone.GetPointer()), referenceEnd);
    if (!reference.failed)
    {
      reference.distance = Distance(referenceEnd, result, m_Points);
    }
    m_Restarts.push_back(reference);
  }
  // Copies: m_Restarts grows below.
  const bool        referenceFailed = m_Restarts.front().failed;
  const double      referenceValue = m_Restarts.front().value;
  const double      referenceDrift = m_Restarts.front().distance;
  const std::string referenceError = m_Restarts.front().error;
  const double      scale = referenceValue != 0.0 ? std::abs(referenceValue) : 1.0;
  std::string       reason;
  if (referenceFailed)
  {
    reason = "the restart from the result failed (" + referenceError + ")";
  }
  else
  {
    constexpr double    nan = std::numeric_limits<double>::quiet_NaN();
    std::vector<double> distances;
    std::vector<double> gaps;
    for (unsigned int k = 0; k < m_NumberOfRestarts; ++k)
    {
      const auto            from = this->MakeStart(result, k);
      TransformConstPointer end;
      Restart               r = run(from, end);
      if (!r.failed)
      {
        r.distance = Distance(end, referenceEnd, m_Points);
        r.gap = (referenceValue - r.value) / scale;
      }
      distances.push_back(r.failed ? nan : r.distance);
      gaps.push_back(r.failed ? nan : r.gap);
      m_Restarts.push_back(r);
    }
    const Decision decision =
      Decide(referenceDrift, distances, gaps, m_DistanceThreshold, m_GapThreshold, m_MaximumDisagreements);
    reason = decision.reason;
    m_Spread = decision.spread;
    m_SimilarityGap = decision.similarityGap;
    m_NumberOfDisagreements = decision.disagreements;
    m_NumberOfBetterRestarts = decision.betterRestarts;
  }
  if (!std::isfinite(m_SimilarityGap))
  {
    m_SimilarityGap = 0.0;
  }
  m_Reason = reason;
  m_Verdict = m_Reason.empty() ? Verdict::Pass : Verdict::Suspect;
  m_Seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

template <unsigned int VDimension, typename TParametersValueType>
auto
RegistrationQualityCheck<VDimension, TParametersValueType>::Decide(double                      referenceDrift,
                                                                   const std::vector<double> & distances,
                                                                   const std::vector<double> & gaps,
                                                                   double distanceThreshold, double gapThreshold,
                                                                   unsigned int maximumDisagreements) -> Decision
{
  if (distances.size() != gaps.size())
  {
    itkGenericExceptionMacro("Decide: " << distances.size() << " distances but " << gaps.size() << " gaps");
  }
  if (!(distanceThreshold > 0.0) || !std::isfinite(distanceThreshold))
  {
    itkGenericExceptionMacro("The distance threshold must be a positive finite number of mm, not "
                             << distanceThreshold);
  }
  if (!(gapThreshold >= 0.0) || !std::isfinite(gapThreshold))
  {
    itkGenericExceptionMacro("The gap threshold must be a finite number >= 0, not " << gapThreshold);
  }
  Decision d;
  if (std::isnan(referenceDrift))
  {
    d.verdict = Verdict::Suspect;
    d.reason = "the restart from the result failed";
    return d;
  }
  double gap = -std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < distances.size(); ++k)
  {
    if (std::isnan(distances[k]) || std::isnan(gaps[k]))
    {
      ++d.disagreements; // a failed restart disagrees
      continue;
    }
    d.spread = std::max(d.spread, distances[k]);
    gap = std::max(gap, gaps[k]);
    if (distances[k] > distanceThreshold)
    {
      ++d.disagreements;
      if (gaps[k] > gapThreshold)
      {
        ++d.betterRestarts;
      }
    }
  }
  d.similarityGap = std::isfinite(gap) ? gap : 0.0;
  std::ostringstream reason;
  if (referenceDrift > distanceThreshold)
  {
    reason << "the restart from the result moved " << referenceDrift << " mm away from it";
  }
  else if (d.betterRestarts > 0)
  {
    reason << d.betterRestarts << " of " << distances.size() << " perturbed restarts ended more than "
           << distanceThreshold << " mm away with a better value (similarity gap " << gap << ")";
  }
  else if (maximumDisagreements > 0 && d.disagreements >= maximumDisagreements)
  {
    reason << d.disagreements << " of " << distances.size() << " perturbed restarts ended more than "
           << distanceThreshold << " mm away (spread " << d.spread << " mm)";
  }
  d.reason = reason.str();
  d.verdict = d.reason.empty() ? Verdict::Pass : Verdict::Suspect;
  return d;
}

template <unsigned int VDimension, typename TParametersValueType>
void
RegistrationQualityCheck<VDimension, TParametersValueType>::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "Points: " << m_Points.size() << '\n';
  os << indent << "Center: " << m_Center << '\n';
  os << indent << "NumberOfRestarts: " << m_NumberOfRestarts << '\n';
  os << indent << "TranslationPerturbation: " << m_TranslationPerturbation << '\n';
  os << indent << "RotationPerturbation: " << m_RotationPerturbation << '\n';
  os << indent << "DistanceThreshold: " << m_DistanceThreshold << '\n';
  os << indent << "GapThreshold: " << m_GapThreshold << '\n';
  os << indent << "MaximumDisagreements: " << m_MaximumDisagreements << '\n';
  os << indent << "Verdict: " << VerdictName(m_Verdict) << '\n';
  os << indent << "Spread: " << m_Spread << '\n';
  os << indent << "SimilarityGap: " << m_SimilarityGap << '\n';
  os << indent << "Seconds: " << m_Seconds << '\n';
}
} // namespace itk

#endif
