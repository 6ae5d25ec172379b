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
#include "itkHalfCircleOverlapModel.h"

#include "itkMacro.h"
#include "itkTsallisEntropy.h"
#include "itkTsallisInformationMeasures.h"

#include <algorithm>
#include <cmath>

namespace itk
{
namespace
{
using PointType = HalfCircleOverlapModel::PointType;

double
Cross(const PointType & a, const PointType & b)
{
  return a[0] * b[1] - a[1] * b[0];
}

double
Dot(const PointType & a, const PointType & b)
{
  return a[0] * b[0] + a[1] * b[1];
}

/** Signed angle from a to b (radians, in (-pi, pi]); 0 if either is the origin. */
double
AngleBetween(const PointType & a, const PointType & b)
{
  return std::atan2(Cross(a, b), Dot(a, b));
}

PointType
MakePoint(double x, double y)
{
  PointType p;
  p[0] = x;
  p[1] = y;
  return p;
}

/** Signed area of the disc of radius r centred at the origin intersected with the triangle (0, a, b). */
double
TriangleDiscArea(const PointType & a, const PointType & b, double r)
{
  const double r2 = r * r;
  const double dx = b[0] - a[0];
  const double dy = b[1] - a[1];
  const double qa = dx * dx + dy * dy;
  if (qa == 0.0)
  {
    return 0.0;
  }
  const double aa = Dot(a, a);
  const double bb = Dot(b, b);
  if (aa <= r2 && bb <= r2)
  {
    return 0.5 * Cross(a, b); // the whole triangle is inside the disc
  }
  // Points a + t (b - a) on the circle: qa t^2 + 2 qb t + qc = 0.
  const double qb = a[0] * dx + a[1] * dy;
  const double qc = aa - r2;
  const double discriminant = qb * qb - qa * qc;
  const double sector = 0.5 * r2 * AngleBetween(a, b);
  if (discriminant <= 0.0)
  {
    return sector; // the line misses the disc (or touches it): a circular sector only
  }
  const double root = std::sqrt(discriminant);
  const double t1 = (-qb - root) / qa;
  const double t2 = (-qb + root) / qa;
  if (t2 <= 0.0 || t1 >= 1.0)
  {
    return sector; // the chord lies outside the segment
  }
  // Sector (a .. p1), triangle (0, p1, p2) inside the disc, sector (p2 .. b). An end point inside the disc is used
  // as it is: recomputing it as a + t (b - a) would move it by round-off, and the angle between two vectors
  // near the origin (a vertex on the disc centre) is meaningless.
  const bool      aInside = t1 <= 0.0;
  const bool      bInside = t2 >= 1.0;
  const PointType p1 = aInside ? a : MakePoint(a[0] + t1 * dx, a[1] + t1 * dy);
  const PointType p2 = bInside ? b : MakePoint(a[0] + t2 * dx, a[1] + t2 * dy);
  double          area = 0.5 * Cross(p1, p2);
  if (!aInside)
  {
    area += 0.5 * r2 * AngleBetween(a, p1);
  }
  if (!bInside)
  {
    area += 0.5 * r2 * AngleBetween(p2, b);
  }
  return area;
}

void
VerifyFieldOfView(double theta, double fieldOfView)
{
  if (!std::isfinite(theta))
  {
    itkGenericExceptionMacro("HalfCircleOverlapModel: the rotation angle must be finite, got " << theta << '.');
  }
  if (!std::isfinite(fieldOfView) || fieldOfView <= 0.0)
  {
    itkGenericExceptionMacro("HalfCircleOverlapModel: the field of view must be a finite number greater than 0, got "
                             << fieldOfView << '.');
  }
}
} // namespace

void
HalfCircleOverlapModel::SetRadius(double radius)
{
  if (!std::isfinite(radius) || radius <= 0.0)
  {
    itkExceptionMacro("The radius must be a finite number greater than 0, got " << radius << '.');
  }
  if (radius != m_Radius)
  {
    m_Radius = radius;
    this->Modified();
  }
}

void
HalfCircleOverlapModel::SetHalfHeight(double halfHeight)
{
  if (!std::isfinite(halfHeight) || halfHeight <= 0.0)
  {
    itkExceptionMacro("The half height must be a finite number greater than 0, got " << halfHeight << '.');
  }
  if (halfHeight != m_HalfHeight)
  {
    m_HalfHeight = halfHeight;
    this->Modified();
  }
}

HalfCircleOverlapModel::PolygonType
HalfCircleOverlapModel::ClipPolygonByHalfPlane(const PolygonType & polygon, double nx, double ny, double c)
{
  PolygonType  clipped;
  const size_t n = polygon.size();
  clipped.reserve(n + 1);
  for (size_t i = 0; i < n; ++i)
  {
    const PointType & p = polygon[i];
    const PointType & next = polygon[(i + 1) % n];
    const double      dp = nx * p[0] + ny * p[1] - c;
    const double      dn = nx * next[0] + ny * next[1] - c;
    if (dp <= 0.0)
    {
      clipped.push_back(p);
    }
    if ((dp < 0.0 && dn > 0.0) || (dp > 0.0 && dn < 0.0))
    {
      const double t = dp / (dp - dn);
      clipped.push_back(MakePoint(p[0] + t * (next[0] - p[0]), p[1] + t * (next[1] - p[1])));
    }
  }
  return clipped;
}

double
HalfCircleOverlapModel::ComputePolygonArea(const PolygonType & polygon)
{
  double       twiceArea = 0.0;
  const size_t n = polygon.size();
  for (size_t i = 0; i < n; ++i)
  {
    twiceArea += Cross(polygon[i], polygon[(i + 1) % n]);
  }
  return 0.5 * twiceArea;
}

double
HalfCircleOverlapModel::ComputePolygonDiscIntersectionArea(const PolygonType & polygon, double radius)
{
  if (!std::isfinite(radius) || radius <= 0.0)
  {
    itkGenericExceptionMacro("HalfCircleOverlapModel: the disc radius must be a finite number greater than 0, got "
                             << radius << '.');
  }
  double       area = 0.0;
  const size_t n = polygon.size();
  for (size_t i = 0; i < n; ++i)
  {
    area += TriangleDiscArea(polygon[i], polygon[(i + 1) % n], radius);
  }
  return area;
}

HalfCircleOverlapModel::PolygonType
HalfCircleOverlapModel::ComputeOverlapPolygon(double theta, double fieldOfView) const
{
  VerifyFieldOfView(theta, fieldOfView);
  const double c = std::cos(theta);
  const double s = std::sin(theta);
  const double w = 0.5 * fieldOfView;
  const double h = m_HalfHeight;
  // Field of view of B, counter-clockwise, rotated by theta.
  const double corners[4][2] = { { -w, -h }, { w, -h }, { w, h }, { -w, h } };
  PolygonType  polygon;
  for (const auto & corner : corners)
  {
    polygon.push_back(MakePoint(c * corner[0] - s * corner[1], s * corner[0] + c * corner[1]));
  }
  // Intersect with the strip |y| <= H of image A.
  polygon = ClipPolygonByHalfPlane(polygon, 0.0, 1.0, h);
  polygon = ClipPolygonByHalfPlane(polygon, 0.0, -1.0, h);
  return polygon;
}

double
HalfCircleOverlapModel::ComputeOverlapArea(double theta, double fieldOfView) const
{
  return ComputePolygonArea(this->ComputeOverlapPolygon(theta, fieldOfView));
}

HalfCircleOverlapModel::JointAreas
HalfCircleOverlapModel::ComputeJointAreas(double theta, double fieldOfView) const
{
  const PolygonType overlap = this->ComputeOverlapPolygon(theta, fieldOfView);
  const double      c = std::cos(theta);
  const double      s = std::sin(theta);
  // Half plane of A's object: y >= 0, i.e. -y <= 0. Of B's object: -x sin + y cos >= 0, i.e. x sin - y cos <= 0.
  const PolygonType inA = ClipPolygonByHalfPlane(overlap, 0.0, -1.0, 0.0);
  const PolygonType inB = ClipPolygonByHalfPlane(overlap, s, -c, 0.0);
  const PolygonType inAB = ClipPolygonByHalfPlane(inA, s, -c, 0.0);

  const double total = ComputePolygonArea(overlap);
  const double objectA = ComputePolygonDiscIntersectionArea(inA, m_Radius);
  const double objectB = ComputePolygonDiscIntersectionArea(inB, m_Radius);
  const double objectAB = ComputePolygonDiscIntersectionArea(inAB, m_Radius);

  JointAreas areas;
  areas.ObjectObject = std::max(objectAB, 0.0);
  areas.ObjectBackground = std::max(objectA - objectAB, 0.0);
  areas.BackgroundObject = std::max(objectB - objectAB, 0.0);
  areas.BackgroundBackground = std::max(total - objectA - objectB + objectAB, 0.0);
  return areas;
}

HalfCircleOverlapModel::Measures
HalfCircleOverlapModel::ComputeMeasuresFromAreas(const JointAreas & areas, double q)
{
  TsallisEntropy::VerifyEntropicIndex(q);
  const double joint[4] = {
    areas.ObjectObject, areas.ObjectBackground, areas.BackgroundObject, areas.BackgroundBackground
  };
  for (const double v : joint)
  {
    if (!std::isfinite(v) || v < 0.0)
    {
      itkGenericExceptionMacro("HalfCircleOverlapModel: histogram cells must be finite and non-negative, got " << v
                                                                                                               << '.');
    }
  }
  const double total = areas.GetTotal();
  if (!(total > 0.0))
  {
    itkGenericExceptionMacro("HalfCircleOverlapModel: the overlap area must be positive, got " << total << '.');
  }
  // The 2 x 2 histogram (object / background in A, then in B), measured with Shannon entropies and with index q.
  TsallisInformationMeasures histogram;
  histogram.Reset(2, 2);
  std::copy(joint, joint + 4, histogram.GetModifiableJointHistogram().begin());

  using Definition = TsallisInformationMeasures::MutualInformationDefinitionEnum;
  using Normalization = TsallisInformationMeasures::NormalizationEnum;
  Measures m;
  m.Q = q;
  histogram.Update(total, 1.0);
  m.EntropyA = histogram.GetFixedEntropy();
  m.EntropyB = histogram.GetMovingEntropy();
  m.JointEntropy = histogram.GetJointEntropy();
  m.MutualInformation = histogram.GetMutualInformation(Definition::Additive);
  if (m.JointEntropy > 0.0)
  {
    m.NormalizedMutualInformation =
      histogram.GetNormalizedMutualInformation(Normalization::EntropyRatio, Definition::Additive);
  }
  if (m.EntropyA + m.EntropyB > 0.0)
  {
    m.EntropyCorrelationCoefficient =
      histogram.GetNormalizedMutualInformation(Normalization::EntropyCorrelationCoefficient, Definition::Additive);
  }

  histogram.Update(total, q);
  m.TsallisEntropyA = histogram.GetFixedEntropy();
  m.TsallisEntropyB = histogram.GetMovingEntropy();
  m.TsallisJointEntropy = histogram.GetJointEntropy();
  m.TsallisMutualInformation = histogram.GetMutualInformation(Definition::PseudoAdditive);
  if (m.TsallisJointEntropy > 0.0)
  {
    m.NormalizedTsallisMutualInformation =
      histogram.GetNormalizedMutualInformation(Normalization::EntropyRatio, Definition::PseudoAdditive);
  }
  return m;
}

HalfCircleOverlapModel::Measures
HalfCircleOverlapModel::ComputeMeasures(double theta, double fieldOfView, double q) const
{
  TsallisEntropy::VerifyEntropicIndex(q);
  return ComputeMeasuresFromAreas(this->ComputeJointAreas(theta, fieldOfView), q);
}

void
HalfCircleOverlapModel::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "Radius: " << m_Radius << std::endl;
  os << indent << "HalfHeight: " << m_HalfHeight << std::endl;
}
} // end namespace itk
