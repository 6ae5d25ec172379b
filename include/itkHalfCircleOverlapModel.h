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
#ifndef itkHalfCircleOverlapModel_h
#define itkHalfCircleOverlapModel_h

#include "TsallisRegistrationExport.h"

#include "itkObject.h"
#include "itkObjectFactory.h"
#include "itkPoint.h"
#include "itkTsallisRegistrationMacro.h"

#include <vector>

namespace itk
{
/** \class HalfCircleOverlapModel
 * \brief Exact joint histogram of Studholme's 2D half-circle model of rotational misalignment with a limited
 * field of view, and the information measures computed from it.
 *
 * The model (Studholme, Hill and Hawkes 1999, section 3) has two binary images of the same object, a half disc,
 * which differ by a rotation \f$\theta\f$ about the disc centre and by their field of view. All coordinates are in
 * the frame of image A, with the disc centre at the origin; R is the disc radius (Radius) and H the half height of
 * both fields of view (HalfHeight).
 *
 * - Image A is defined on the horizontal strip \f$D_A = \{(x,y) : |y| \le H\}\f$ (unlimited horizontal extent).
 *   Its object is the upper half disc \f$O_A = \{x^2 + y^2 \le R^2,\ y \ge 0\}\f$, everything else in
 *   \f$D_A\f$ is background.
 * - Image B, in its own frame, is defined on the rectangle \f$\{|x| \le F/2,\ |y| \le H\}\f$, F being the
 *   field of view (FOV), and has the same object (upper half disc of radius R). Image B is rotated by
 *   \f$\theta\f$ (counter-clockwise) about the origin together with its field of view:
 *   \f$D_B = R_\theta\{|x| \le F/2, |y| \le H\}\f$ and
 *   \f$O_B = \{x^2 + y^2 \le R^2,\ -x\sin\theta + y\cos\theta \ge 0\}\f$.
 * - The overlap is \f$\Omega = D_A \cap D_B\f$, a convex polygon. The joint histogram of the (object,
 *   background) labels has the four cells
 *   \f[
 *     p(a, b) = \frac{|\Omega \cap A_a \cap B_b|}{|\Omega|}, \qquad a, b \in \{\mathrm{object},
 *     \mathrm{background}\},
 *   \f]
 *   where \f$A_{\mathrm{object}} = O_A\f$, \f$A_{\mathrm{background}} = D_A \setminus O_A\f$ and likewise for B.
 *   At \f$\theta = 0\f$ the two images agree everywhere on \f$\Omega\f$; at \f$\theta = \pi\f$ the two half
 *   discs are disjoint. The object may be cut by a field of view (F < 2R or H < R); nothing requires the object to
 *   fit.
 *
 * The areas are computed exactly, with no sampling: \f$\Omega\f$, \f$\Omega \cap \{y \ge 0\}\f$,
 * \f$\Omega \cap \{-x\sin\theta + y\cos\theta \ge 0\}\f$ and the intersection of both are convex polygons
 * obtained by half-plane clipping; the area of a polygon P intersected with the disc is the sum over its edges
 * \f$(v_i, v_{i+1})\f$ of the signed area of the disc intersected with the triangle \f$(0, v_i, v_{i+1})\f$
 * (a triangle part plus circular sectors). The four cells follow by inclusion-exclusion:
 * \f$n_{oo} = |\Omega\cap O_A\cap O_B|\f$, \f$n_{ob} = |\Omega\cap O_A| - n_{oo}\f$,
 * \f$n_{bo} = |\Omega\cap O_B| - n_{oo}\f$, \f$n_{bb} = |\Omega| - n_{oo} - n_{ob} - n_{bo}\f$
 * (round-off below zero is clamped to zero).
 *
 * From this histogram (natural logarithms, Tsallis entropies from itk::TsallisEntropy, DESIGN.md section 2):
 * \f[
 *   \mathrm{MI} = H_A + H_B - H_{AB}, \quad \mathrm{NMI} = \frac{H_A + H_B}{H_{AB}}, \quad
 *   \mathrm{ECC} = \frac{2\,\mathrm{MI}}{H_A + H_B},
 * \f]
 * \f[
 *   \mathrm{MI}_q = S_A + S_B + (1 - q) S_A S_B - S_{AB}, \qquad \mathrm{NMI}_q = \frac{S_A + S_B}{S_{AB}},
 * \f]
 * with \f$S_q = (1 - \sum p^q)/(q - 1)\f$ and \f$S_1 = H\f$, so that \f$\mathrm{MI}_1 = \mathrm{MI}\f$ and
 * \f$\mathrm{NMI}_1 = \mathrm{NMI}\f$. When the overlap contains a single label (no entropy at all) NMI, ECC and
 * NMI_q are defined as 1, 0 and 1 (the images carry no information about each other).
 *
 * Angles are in radians; lengths in the same (arbitrary) unit as the radius.
 *
 * \par References
 * C. Studholme, D. L. G. Hill, D. J. Hawkes, "An overlap invariant entropy measure of 3D medical image alignment",
 * Pattern Recognition 32 (1999) 71-86.
 * H. T. Amaral-Silva, L. O. Murta-Jr, P. M. Azevedo-Marques, L. Wichert-Ana, V. B. S. Prasath, C. Studholme,
 * "Validation of Tsallis Entropy In Inter-Modality Neuroimage Registration" (Simulation Experiment).
 * F. Maes et al., "Multimodality image registration by maximization of mutual information", IEEE TMI 16 (1997).
 *
 * \ingroup TsallisRegistration
 */
class TsallisRegistration_EXPORT HalfCircleOverlapModel : public Object
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(HalfCircleOverlapModel);

  using Self = HalfCircleOverlapModel;
  using Superclass = Object;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkOverrideGetNameOfClassMacro(HalfCircleOverlapModel);

  using PointType = Point<double, 2>;
  /** A polygon as its vertices in counter-clockwise order (the last vertex connects to the first). */
  using PolygonType = std::vector<PointType>;

  /** The four cells of the joint histogram as areas (not normalised). The first label is image A's,
   * the second image B's. */
  struct JointAreas
  {
    double ObjectObject{ 0.0 };
    double ObjectBackground{ 0.0 };
    double BackgroundObject{ 0.0 };
    double BackgroundBackground{ 0.0 };

    /** Area of the overlap, the sum of the four cells. */
    double
    GetTotal() const
    {
      return ObjectObject + ObjectBackground + BackgroundObject + BackgroundBackground;
    }
  };

  /** Every measure of one joint histogram at one entropic index q. */
  struct Measures
  {
    double EntropyA{ 0.0 };     ///< Shannon \f$H_A\f$
    double EntropyB{ 0.0 };     ///< Shannon \f$H_B\f$
    double JointEntropy{ 0.0 }; ///< Shannon \f$H_{AB}\f$
    double MutualInformation{ 0.0 };
    double NormalizedMutualInformation{ 1.0 };
    double EntropyCorrelationCoefficient{ 0.0 };
    double Q{ 1.0 };                   ///< entropic index of the Tsallis values below
    double TsallisEntropyA{ 0.0 };     ///< \f$S_q(A)\f$
    double TsallisEntropyB{ 0.0 };     ///< \f$S_q(B)\f$
    double TsallisJointEntropy{ 0.0 }; ///< \f$S_q(A,B)\f$
    double TsallisMutualInformation{ 0.0 };
    double NormalizedTsallisMutualInformation{ 1.0 };
  };

  /** Disc radius R (default 1). Must be finite and positive; otherwise an exception is thrown. */
  virtual void
  SetRadius(double radius);
  itkGetConstMacro(Radius, double);

  /** Half height H of both fields of view (default 1.5 R = 1.5). Must be finite and positive. */
  virtual void
  SetHalfHeight(double halfHeight);
  itkGetConstMacro(HalfHeight, double);

  /** Overlap domain \f$\Omega\f$ for rotation theta (radians) and field of view F (full width of image B). */
  PolygonType
  ComputeOverlapPolygon(double theta, double fieldOfView) const;

  /** Area of the overlap domain \f$|\Omega|\f$. */
  double
  ComputeOverlapArea(double theta, double fieldOfView) const;

  /** Exact areas of the four cells of the joint histogram. Throws for a non-finite theta or a field of view that
   * is not finite and positive. */
  JointAreas
  ComputeJointAreas(double theta, double fieldOfView) const;

  /** All measures for rotation theta, field of view F and entropic index q (q > 0). */
  Measures
  ComputeMeasures(double theta, double fieldOfView, double q = 1.0) const;

  /** All measures of a given 2x2 histogram (areas or counts; non-negative, positive total). */
  static Measures
  ComputeMeasuresFromAreas(const JointAreas & areas, double q = 1.0);

  /** Shoelace area of a polygon (positive for counter-clockwise vertices). */
  static double
  ComputePolygonArea(const PolygonType & polygon);

  /** Signed area of the disc of the given radius centred at the origin intersected with the polygon (exact:
   * triangle and circular-sector pieces per edge). Positive for counter-clockwise vertices. */
  static double
  ComputePolygonDiscIntersectionArea(const PolygonType & polygon, double radius);

  /** The part of a convex polygon where \f$n_x x + n_y y \le c\f$ (Sutherland-Hodgman clipping). */
  static PolygonType
  ClipPolygonByHalfPlane(const PolygonType & polygon, double nx, double ny, double c);

protected:
  HalfCircleOverlapModel() = default;
  ~HalfCircleOverlapModel() override = default;

  void
  PrintSelf(std::ostream & os, Indent indent) const override;

private:
  double m_Radius{ 1.0 };
  double m_HalfHeight{ 1.5 };
};
} // end namespace itk

#endif
