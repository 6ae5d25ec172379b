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
// itk::RegistrationQualityCheck with restart functions whose optima are known in closed form: the geometry of the
// perturbed starts, the evidence (drift, distances, gaps) and every rule of the verdict.
#include "itkAffineTransform.h"
#include "itkEuler2DTransform.h"
#include "itkEuler3DTransform.h"
#include "itkRegistrationQualityCheck.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace
{
using Check3D = itk::RegistrationQualityCheck<3>;
using Point3D = Check3D::PointType;

std::vector<Point3D>
BoxCorners(double half)
{
  std::vector<Point3D> corners;
  for (unsigned int c = 0; c < 8; ++c)
  {
    Point3D p;
    for (unsigned int d = 0; d < 3; ++d)
    {
      p[d] = ((c >> d) & 1u) ? half : -half;
    }
    corners.push_back(p);
  }
  return corners;
}

/** A pure translation by (x, y, z) about the origin, as an Euler3DTransform. */
itk::Euler3DTransform<double>::Pointer
Translation(double x, double y, double z)
{
  auto                                            t = itk::Euler3DTransform<double>::New();
  itk::Euler3DTransform<double>::OutputVectorType v;
  v[0] = x;
  v[1] = y;
  v[2] = z;
  t->SetTranslation(v);
  return t;
}

/** A landscape of two optima, A (cost -1) at translation 0 and B (cost valueB) at translation (bx, 0, 0): a climb
 * ends at the optimum whose translation is closer to the start's (ties to A). */
Check3D::RestartFunctionType
TwoOptima(double bx, double valueB, unsigned int * calls = nullptr)
{
  return [=](const Check3D::TransformType * start) {
    if (calls != nullptr)
    {
      ++*calls;
    }
    const auto   t = start->GetOffset();
    const double toA = t.GetNorm();
    auto         tb = t;
    tb[0] -= bx;
    const double        toB = tb.GetNorm();
    Check3D::RestartEnd end;
    end.transform = toB < toA ? Translation(bx, 0.0, 0.0).GetPointer() : Translation(0.0, 0.0, 0.0).GetPointer();
    end.value = toB < toA ? valueB : -1.0;
    return end;
  };
}

Check3D::Pointer
NewCheck(const Check3D::RestartFunctionType & function)
{
  auto check = Check3D::New();
  check->SetRestartFunction(function);
  check->SetPoints(BoxCorners(50.0));
  Point3D centre;
  centre.Fill(0.0);
  check->SetCenter(centre);
  return check;
}
} // namespace

// Every start is the result composed with a rigid move of exactly t mm and theta degrees about the centre, of the
// result's class; the design has no random numbers (the same starts every time).
TEST(RegistrationQualityCheck, PerturbedStartsHaveTheGivenSizeAndTheResultsClass)
{
  auto    check = NewCheck(TwoOptima(100.0, -2.0));
  Point3D centre;
  centre[0] = 10.0;
  centre[1] = -20.0;
  centre[2] = 5.0;
  check->SetCenter(centre);
  check->SetNumberOfRestarts(6);
  check->SetTranslationPerturbation(12.0);
  check->SetRotationPerturbation(20.0);
  auto result = itk::Euler3DTransform<double>::New();
  result->SetRotation(0.1, -0.2, 0.3);
  result->SetTranslation(Translation(3.0, 4.0, -5.0)->GetTranslation());
  result->SetCenter(centre);
  std::vector<std::array<double, 3>> directions;
  for (unsigned int k = 0; k < 6; ++k)
  {
    const auto start = check->MakeStart(result, k);
    EXPECT_STREQ(start->GetNameOfClass(), "Euler3DTransform");
    // S(c) = T(c + t): the centre moves by |M t| = t.
    EXPECT_NEAR(start->TransformPoint(centre).EuclideanDistanceTo(result->TransformPoint(centre)), 12.0, 1e-9);
    // The rotation between S and T: M^T M' = R, angle from its trace.
    const auto   r = result->GetMatrix().GetTranspose() * start->GetMatrix().GetVnlMatrix();
    const double trace = r(0, 0) + r(1, 1) + r(2, 2);
    EXPECT_NEAR(std::acos((trace - 1.0) / 2.0) * 180.0 / itk::Math::pi, 20.0, 1e-9);
    const auto again = check->MakeStart(result, k);
    EXPECT_EQ(start->GetParameters(), again->GetParameters());
    const auto d = result->GetInverseTransform()->TransformPoint(start->TransformPoint(centre)) - centre;
    directions.push_back({ d[0], d[1], d[2] });
  }
  // Six different directions.
  for (std::size_t i = 0; i < directions.size(); ++i)
  {
    for (std::size_t j = i + 1; j < directions.size(); ++j)
    {
      const double dx = directions[i][0] - directions[j][0];
      const double dy = directions[i][1] - directions[j][1];
      const double dz = directions[i][2] - directions[j][2];
      EXPECT_GT(std::sqrt(dx * dx + dy * dy + dz * dz), 1.0) << i << " " << j;
    }
  }
  // Affine results give affine starts; 2D starts have the size asked too.
  auto affine = itk::AffineTransform<double, 3>::New();
  EXPECT_STREQ(check->MakeStart(affine, 0)->GetNameOfClass(), "AffineTransform");
  auto check2D = itk::RegistrationQualityCheck<2>::New();
  check2D->SetTranslationPerturbation(7.0);
  check2D->SetRotationPerturbation(10.0);
  auto result2D = itk::Euler2DTransform<double>::New();
  for (unsigned int k = 0; k < 4; ++k)
  {
    const auto s = check2D->MakeStart(result2D, k);
    EXPECT_STREQ(s->GetNameOfClass(), "Euler2DTransform");
    EXPECT_NEAR(s->GetOffset().GetNorm(), 7.0, 1e-9);
    EXPECT_NEAR(std::abs(std::atan2(s->GetMatrix()[1][0], s->GetMatrix()[0][0])) * 180.0 / itk::Math::pi, 10.0, 1e-9);
  }
}

// One optimum: every restart comes back, spread 0, gap 0, pass; K + 1 registrations.
TEST(RegistrationQualityCheck, OneOptimumPasses)
{
  unsigned int calls = 0;
  auto         check = NewCheck(TwoOptima(1000.0, -2.0, &calls));
  check->Evaluate(Translation(0.0, 0.0, 0.0));
  EXPECT_EQ(check->GetVerdict(), Check3D::Verdict::Pass);
  EXPECT_EQ(calls, 5u);
  ASSERT_EQ(check->GetRestarts().size(), 5u);
  EXPECT_EQ(check->GetSpread(), 0.0);
  EXPECT_EQ(check->GetSimilarityGap(), 0.0);
  EXPECT_EQ(check->GetNumberOfDisagreements(), 0u);
  EXPECT_TRUE(check->GetReason().empty());
  EXPECT_GE(check->GetSeconds(), 0.0);
}

// The result sits in the worse optimum A while B (20 mm away) is better: the restart that reaches B beats it.
TEST(RegistrationQualityCheck, ABetterOptimumWithinReachIsSuspect)
{
  auto check = NewCheck(TwoOptima(20.0, -2.0));
  check->SetTranslationPerturbation(20.0); // the first start (x component 0.66) ends in B
  check->Evaluate(Translation(0.0, 0.0, 0.0));
  EXPECT_EQ(check->GetVerdict(), Check3D::Verdict::Suspect);
  EXPECT_GE(check->GetNumberOfBetterRestarts(), 1u);
  EXPECT_DOUBLE_EQ(check->GetSpread(), 20.0);       // B is 20 mm from A at every point
  EXPECT_DOUBLE_EQ(check->GetSimilarityGap(), 1.0); // (-1 - -2) / |-1|
  EXPECT_NE(check->GetReason().find("better value"), std::string::npos);
  for (const auto & r : check->GetRestarts())
  {
    EXPECT_FALSE(r.failed);
  }
  // The same landscape seen from B: the restarts that fall into A are worse, so B passes.
  check->Evaluate(Translation(20.0, 0.0, 0.0));
  EXPECT_EQ(check->GetVerdict(), Check3D::Verdict::Pass);
  EXPECT_DOUBLE_EQ(check->GetSimilarityGap(), 0.0); // the restarts that stay in B
  unsigned int inA = 0;
  for (std::size_t k = 1; k < check->GetRestarts().size(); ++k)
  {
    const auto & r = check->GetRestarts()[k];
    if (r.distance > 10.0)
    {
      ++inA;
      EXPECT_DOUBLE_EQ(r.distance, 20.0);
      EXPECT_DOUBLE_EQ(r.gap, -0.5); // (-2 - -1) / |-2|
    }
  }
  EXPECT_EQ(inA, check->GetNumberOfDisagreements());
  // With the disagreement rule on, B's disagreeing restarts make it suspect by themselves.
  const unsigned int disagreements = check->GetNumberOfDisagreements();
  ASSERT_GE(disagreements, 1u);
  check->SetMaximumDisagreements(disagreements);
  check->Evaluate(Translation(20.0, 0.0, 0.0));
  EXPECT_EQ(check->GetVerdict(), Check3D::Verdict::Suspect);
  check->SetMaximumDisagreements(disagreements + 1);
  check->Evaluate(Translation(20.0, 0.0, 0.0));
  EXPECT_EQ(check->GetVerdict(), Check3D::Verdict::Pass);
  // A better optimum that is nearer than the distance threshold is the same optimum: pass.
  auto near = NewCheck(TwoOptima(8.0, -2.0));
  near->Evaluate(Translation(0.0, 0.0, 0.0));
  EXPECT_EQ(near->GetVerdict(), Check3D::Verdict::Pass);
  EXPECT_GT(near->GetSimilarityGap(), 0.0);
  // A gap below the gap threshold does not count.
  auto small = NewCheck(TwoOptima(20.0, -1.0005));
  small->SetTranslationPerturbation(20.0);
  small->Evaluate(Translation(0.0, 0.0, 0.0));
  EXPECT_EQ(small->GetVerdict(), Check3D::Verdict::Pass);
}

// A result that is not an optimum at all: the restart from it moves away, suspect.
TEST(RegistrationQualityCheck, AResultTheRestartLeavesIsSuspect)
{
  auto check = NewCheck(TwoOptima(1000.0, -2.0));
  check->Evaluate(Translation(30.0, 0.0, 0.0)); // every climb ends at A, 30 mm away
  EXPECT_EQ(check->GetVerdict(), Check3D::Verdict::Suspect);
  EXPECT_DOUBLE_EQ(check->GetRestarts().front().distance, 30.0);
  EXPECT_NE(check->GetReason().find("moved 30 mm"), std::string::npos);
}

// Restarts that throw: the reference makes the verdict suspect; a perturbed one counts as disagreeing.
TEST(RegistrationQualityCheck, FailedRestarts)
{
  auto check = NewCheck([](const Check3D::TransformType *) -> Check3D::RestartEnd {
    throw std::runtime_error("too few samples in the overlap");
  });
  check->Evaluate(Translation(0.0, 0.0, 0.0));
  EXPECT_EQ(check->GetVerdict(), Check3D::Verdict::Suspect);
  EXPECT_NE(check->GetReason().find("too few samples"), std::string::npos);
  EXPECT_EQ(check->GetRestarts().size(), 1u);
  unsigned int calls = 0;
  auto         some = NewCheck([&calls](const Check3D::TransformType *) {
    if (calls++ == 2)
    {
      throw std::runtime_error("no overlap");
    }
    return Check3D::RestartEnd{ Translation(0.0, 0.0, 0.0).GetPointer(), -1.0 };
  });
  some->Evaluate(Translation(0.0, 0.0, 0.0));
  EXPECT_EQ(some->GetVerdict(), Check3D::Verdict::Pass);
  EXPECT_EQ(some->GetNumberOfDisagreements(), 1u);
  EXPECT_TRUE(some->GetRestarts()[2].failed);
  some->SetMaximumDisagreements(1);
  calls = 0;
  some->Evaluate(Translation(0.0, 0.0, 0.0));
  EXPECT_EQ(some->GetVerdict(), Check3D::Verdict::Suspect);
}

TEST(RegistrationQualityCheck, BadSettingsThrow)
{
  auto identity = Translation(0.0, 0.0, 0.0);
  auto check = Check3D::New();
  EXPECT_THROW(check->Evaluate(identity), itk::ExceptionObject); // no function
  check = NewCheck(TwoOptima(20.0, -2.0));
  EXPECT_THROW(check->Evaluate(nullptr), itk::ExceptionObject);
  check->SetPoints({});
  EXPECT_THROW(check->Evaluate(identity), itk::ExceptionObject);
  check->SetPoints(BoxCorners(1.0));
  for (double bad : { 0.0, -1.0, std::nan("") })
  {
    check->SetTranslationPerturbation(bad);
    EXPECT_THROW(check->Evaluate(identity), itk::ExceptionObject) << bad;
    check->SetTranslationPerturbation(15.0);
    check->SetDistanceThreshold(bad);
    EXPECT_THROW(check->Evaluate(identity), itk::ExceptionObject) << bad;
    check->SetDistanceThreshold(10.0);
  }
  check->SetGapThreshold(-0.1);
  EXPECT_THROW(check->Evaluate(identity), itk::ExceptionObject);
  check->SetGapThreshold(0.001);
  check->SetNumberOfRestarts(0);
  EXPECT_THROW(check->Evaluate(identity), itk::ExceptionObject);
  // A restart function that returns no transform or a NaN value is a failed restart, not a wrong number.
  auto nan = NewCheck([](const Check3D::TransformType *) {
    return Check3D::RestartEnd{ Translation(0.0, 0.0, 0.0).GetPointer(), std::nan("") };
  });
  nan->Evaluate(identity);
  EXPECT_EQ(nan->GetVerdict(), Check3D::Verdict::Suspect);
  EXPECT_TRUE(nan->GetRestarts().front().failed);
}

// The rule on evidence alone, in closed cases, and the same decision as Evaluate() made from the evidence it
// recorded (so that recorded studies can be decided again under other thresholds).
TEST(RegistrationQualityCheck, DecideIsTheRuleOfEvaluate)
{
  const double nan = std::nan("");
  // Two of four restarts 20 mm away, both worse: suspect with 2 disagreements at 15 mm, pass at 25 mm or M = 3.
  const std::vector<double> distances{ 1.0, 20.0, 20.0, 2.0 };
  const std::vector<double> worse{ -0.1, -0.2, -0.3, 0.0005 };
  auto                      d = Check3D::Decide(0.5, distances, worse, 15.0, 0.001, 2);
  EXPECT_EQ(d.verdict, Check3D::Verdict::Suspect);
  EXPECT_EQ(d.disagreements, 2u);
  EXPECT_EQ(d.betterRestarts, 0u);
  EXPECT_DOUBLE_EQ(d.spread, 20.0);
  EXPECT_DOUBLE_EQ(d.similarityGap, 0.0005);
  EXPECT_EQ(d.reason, "2 of 4 perturbed restarts ended more than 15 mm away (spread 20 mm)");
  EXPECT_EQ(Check3D::Decide(0.5, distances, worse, 25.0, 0.001, 2).verdict, Check3D::Verdict::Pass);
  EXPECT_EQ(Check3D::Decide(0.5, distances, worse, 15.0, 0.001, 3).verdict, Check3D::Verdict::Pass);
  EXPECT_EQ(Check3D::Decide(0.5, distances, worse, 15.0, 0.001, 0).verdict, Check3D::Verdict::Pass);
  // One far restart with a better value beats the result whatever the disagreement count.
  const std::vector<double> better{ -0.1, 0.01, -0.3, 0.0 };
  d = Check3D::Decide(0.5, distances, better, 15.0, 0.001, 0);
  EXPECT_EQ(d.verdict, Check3D::Verdict::Suspect);
  EXPECT_EQ(d.betterRestarts, 1u);
  EXPECT_NE(d.reason.find("1 of 4 perturbed restarts ended more than 15 mm away with a better value"),
            std::string::npos);
  EXPECT_EQ(Check3D::Decide(0.5, distances, better, 15.0, 0.02, 0).verdict, Check3D::Verdict::Pass);
  // The reference's drift, a failed reference (NaN drift) and failed restarts (NaN) disagree.
  EXPECT_EQ(Check3D::Decide(16.0, distances, worse, 15.0, 0.001, 0).verdict, Check3D::Verdict::Suspect);
  EXPECT_EQ(Check3D::Decide(nan, distances, worse, 15.0, 0.001, 0).reason, "the restart from the result failed");
  d = Check3D::Decide(0.0, { nan, nan, 1.0, 1.0 }, { nan, nan, 0.0, 0.0 }, 15.0, 0.001, 2);
  EXPECT_EQ(d.verdict, Check3D::Verdict::Suspect);
  EXPECT_EQ(d.disagreements, 2u);
  d = Check3D::Decide(0.0, { nan }, { nan }, 15.0, 0.001, 2);
  EXPECT_EQ(d.verdict, Check3D::Verdict::Pass); // one failed restart of one, below 2
  EXPECT_EQ(d.similarityGap, 0.0);
  // Bad evidence or thresholds throw.
  EXPECT_THROW(Check3D::Decide(0.0, { 1.0 }, {}, 15.0, 0.001, 2), itk::ExceptionObject);
  EXPECT_THROW(Check3D::Decide(0.0, { 1.0 }, { 0.0 }, 0.0, 0.001, 2), itk::ExceptionObject);
  EXPECT_THROW(Check3D::Decide(0.0, { 1.0 }, { 0.0 }, 15.0, -1.0, 2), itk::ExceptionObject);

  // Evaluate() on the two-optima landscapes, for several thresholds: Decide() on its recorded evidence agrees.
  for (const double bx : { 8.0, 20.0, 1000.0 })
  {
    for (const double from : { 0.0, bx, 30.0 })
    {
      for (const unsigned int m : { 0u, 1u, 2u })
      {
        auto check = NewCheck(TwoOptima(bx, -2.0));
        check->SetTranslationPerturbation(20.0);
        check->SetMaximumDisagreements(m);
        check->Evaluate(Translation(from, 0.0, 0.0));
        std::vector<double> ds;
        std::vector<double> gs;
        for (std::size_t k = 1; k < check->GetRestarts().size(); ++k)
        {
          ds.push_back(check->GetRestarts()[k].distance);
          gs.push_back(check->GetRestarts()[k].gap);
        }
        const auto again = Check3D::Decide(
          check->GetRestarts().front().distance, ds, gs, check->GetDistanceThreshold(), check->GetGapThreshold(), m);
        EXPECT_EQ(again.verdict, check->GetVerdict()) << bx << " " << from << " " << m;
        EXPECT_EQ(again.reason, check->GetReason());
        EXPECT_EQ(again.disagreements, check->GetNumberOfDisagreements());
        EXPECT_EQ(again.betterRestarts, check->GetNumberOfBetterRestarts());
        EXPECT_EQ(again.spread, check->GetSpread());
        EXPECT_EQ(again.similarityGap, check->GetSimilarityGap());
      }
    }
  }
}
