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
// Registrations with a known ground truth: ITK's classic 2D multi-modal pairs (the misalignment they were made
// with) and a 3D Colin27 pair misaligned by the test itself.
#include "tsallisCommon.h"
#include "tsallisRegistration.h"

#include "itkEuler2DTransform.h"
#include "itkEuler3DTransform.h"
#include "itkImageFileReader.h"
#include "itkImageRegionIterator.h"
#include "itkLinearInterpolateImageFunction.h"
#include "itkMatrixOffsetTransformBase.h"
#include "itkMultiResolutionHillClimbingRegistration.h"
#include "itkMultiThreaderBase.h"
#include "itkResampleImageFilter.h"
#include "itkBinShrinkImageFilter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <string>

namespace
{
constexpr double degree = 3.14159265358979323846 / 180.0;

bool
DataRequired()
{
  const char * value = std::getenv("TSALLIS_REQUIRE_DATA");
  return value != nullptr && std::string(value) == "1";
}

bool
Exists(const std::string & path)
{
  return std::ifstream(path).good();
}

#define TSALLIS_NEED_FILE(path)                                                                                        \
  if (!Exists(path))                                                                                                   \
  {                                                                                                                    \
    if (DataRequired())                                                                                                \
    {                                                                                                                  \
      FAIL() << "missing test data " << (path);                                                                        \
    }                                                                                                                  \
    GTEST_SKIP() << "missing test data " << (path);                                                                    \
  }

template <unsigned int D>
typename itk::Image<float, D>::Pointer
Read(const std::string & path)
{
  auto reader = itk::ImageFileReader<itk::Image<float, D>>::New();
  reader->SetFileName(path);
  reader->Update();
  return reader->GetOutput();
}

// ITK's T1 and PD slice pair, the PD rotated by 10 degrees and shifted by (13, 17) mm. Use as
// `if (!ReadClassicPair(fixed, moving)) return;`: when a file is missing the test is skipped (failed under
// TSALLIS_REQUIRE_DATA=1) and this returns false.
bool
ReadClassicPair(itk::Image<float, 2>::Pointer & fixed, itk::Image<float, 2>::Pointer & moving)
{
  const std::string data = TSALLIS_ITK_EXAMPLES_DATA;
  const std::string fixedPath = data + "/BrainT1SliceBorder20.png";
  const std::string movingPath = data + "/BrainProtonDensitySliceR10X13Y17.png";
  bool              found = false;
  [&]() {
    TSALLIS_NEED_FILE(fixedPath);
    TSALLIS_NEED_FILE(movingPath);
    found = true;
  }();
  if (!found)
  {
    return false;
  }
  fixed = Read<2>(fixedPath);
  moving = Read<2>(movingPath);
  return true;
}

template <unsigned int D>
const itk::MatrixOffsetTransformBase<double, D, D> *
AsMatrixOffset(const tsallis::RegistrationResult & result)
{
  return dynamic_cast<const itk::MatrixOffsetTransformBase<double, D, D> *>(result.transform.GetPointer());
}

// Largest distance between the images of the fixed image's corners under two transforms (RIRE-style error).
template <unsigned int D>
double
CornerError(const itk::Image<float, D> * fixed, const itk::Transform<double, D, D> * a,
            const itk::Transform<double, D, D> * b)
{
  double     worst = 0.0;
  const auto size = fixed->GetLargestPossibleRegion().GetSize();
  for (unsigned int corner = 0; corner < (1u << D); ++corner)
  {
    typename itk::Image<float, D>::IndexType index;
    for (unsigned int d = 0; d < D; ++d)
    {
      index[d] = (corner >> d) & 1u ? static_cast<itk::IndexValueType>(size[d]) - 1 : 0;
    }
    typename itk::Image<float, D>::PointType p;
    fixed->TransformIndexToPhysicalPoint(index, p);
    worst = std::max(worst, a->TransformPoint(p).EuclideanDistanceTo(b->TransformPoint(p)));
  }
  return worst;
}

// The 2D pair BrainT1SliceBorder20 / BrainProtonDensitySliceR10X13Y17: ITK's Software Guide (ImageRegistration6,
// the same moving image against the aligned BrainProtonDensitySliceBorder20) reports the fixed -> moving Euler2D
// transform angle 0.174527 rad (10 degrees), centre (111.204, 131.591) (the fixed image's centre of mass),
// translation (12.4528, 16.0766) mm. The images' names say "10 degrees, 13 and 17 mm" about an unstated centre;
// at the fixed image's geometric centre (110, 128) ITK's result is a translation of (13.10, 15.92) mm, so the
// test uses ITK's documented transform as the ground truth. Positive angles rotate +x towards +y.
itk::Euler2DTransform<double>::Pointer
SoftwareGuideTruth()
{
  auto                                          truth = itk::Euler2DTransform<double>::New();
  itk::Euler2DTransform<double>::InputPointType centre;
  centre[0] = 111.204;
  centre[1] = 131.591;
  truth->SetCenter(centre);
  truth->SetAngle(0.174527);
  itk::Euler2DTransform<double>::OutputVectorType t;
  t[0] = 12.4528;
  t[1] = 16.0766;
  truth->SetTranslation(t);
  return truth;
}

double
Angle2D(const itk::MatrixOffsetTransformBase<double, 2, 2> * t)
{
  return std::atan2(t->GetMatrix()[1][0], t->GetMatrix()[0][0]);
}

// Translation error at the centre of the fixed image.
double
CentreError2D(const itk::Image<float, 2> * fixed, const itk::Transform<double, 2, 2> * a,
              const itk::Transform<double, 2, 2> * b)
{
  itk::ContinuousIndex<double, 2> ci;
  ci[0] = 0.5 * (fixed->GetLargestPossibleRegion().GetSize(0) - 1.0);
  ci[1] = 0.5 * (fixed->GetLargestPossibleRegion().GetSize(1) - 1.0);
  itk::Point<double, 2> c;
  fixed->TransformContinuousIndexToPhysicalPoint(ci, c);
  return a->TransformPoint(c).EuclideanDistanceTo(b->TransformPoint(c));
}

class ClassicPair : public ::testing::TestWithParam<std::string>
{};

TEST_P(ClassicPair, RecoversTenDegreesAndTheShift)
{
  itk::Image<float, 2>::Pointer fixed, moving;
  if (!ReadClassicPair(fixed, moving))
  {
    return;
  }

  tsallis::RegistrationOptions options;
  options.metric = GetParam();
  const auto   result = tsallis::RegisterImages<2>(fixed, moving, options);
  const auto * found = AsMatrixOffset<2>(result);
  ASSERT_NE(found, nullptr);
  auto truth = SoftwareGuideTruth();
  std::cout << GetParam() << ": angle error " << Angle2D(found) / degree - 0.174527 / degree << " deg, centre error "
            << CentreError2D(fixed, found, truth) << " mm, corner error " << CornerError<2>(fixed, found, truth)
            << " mm\n";
  EXPECT_NEAR(Angle2D(found) / degree, 10.0, 0.5) << GetParam();
  EXPECT_LT(CentreError2D(fixed, found, truth), 0.5) << GetParam();
  EXPECT_LT(CornerError<2>(fixed, found, truth), 1.5) << GetParam();
  EXPECT_EQ(result.levels.size(), 3u);
  EXPECT_GT(result.metricEvaluations, 0u);
}

INSTANTIATE_TEST_SUITE_P(Measures, ClassicPair, ::testing::Values("mi", "nmi", "mit:1", "nmit:1"));

TEST(ClassicPair, DirectionCosinesArePhysical)
{
  // Both images carry 30 degree direction cosines; the moving content is shifted by 13, 17 voxels along the image
  // axes, i.e. by D (13, 17) mm in physical space, with no rotation.
  const std::string data = TSALLIS_ITK_EXAMPLES_DATA;
  const std::string fixedPath = data + "/BrainT1SliceBorder20DirectionPlus30.mhd";
  const std::string movingPath = data + "/BrainProtonDensitySliceShifted13x17yDirectionPlus30.mhd";
  TSALLIS_NEED_FILE(fixedPath);
  TSALLIS_NEED_FILE(movingPath);
  auto fixed = Read<2>(fixedPath);
  auto moving = Read<2>(movingPath);
  for (const char * metric : { "mi", "nmit:1" })
  {
    tsallis::RegistrationOptions options;
    options.metric = metric;
    const auto   result = tsallis::RegisterImages<2>(fixed, moving, options);
    const auto * found = AsMatrixOffset<2>(result);
    ASSERT_NE(found, nullptr);
    auto                                            truth = itk::Euler2DTransform<double>::New();
    itk::Euler2DTransform<double>::OutputVectorType shift;
    const auto &                                    D = fixed->GetDirection();
    shift[0] = D[0][0] * 13.0 + D[0][1] * 17.0;
    shift[1] = D[1][0] * 13.0 + D[1][1] * 17.0;
    truth->SetTranslation(shift);
    std::cout << metric << ": angle " << Angle2D(found) / degree << " deg, centre error "
              << CentreError2D(fixed, found, truth) << " mm\n";
    EXPECT_NEAR(Angle2D(found) / degree, 0.0, 0.5) << metric;
    EXPECT_LT(CentreError2D(fixed, found, truth), 0.5) << metric;
  }
}

TEST(ClassicPair, TsallisAtQOneIsShannon)
{
  // mit and nmit at q = 1 must give bit-for-bit the transforms of mi and nmi.
  itk::Image<float, 2>::Pointer fixed, moving;
  if (!ReadClassicPair(fixed, moving))
  {
    return;
  }
  for (const auto & pair : { std::make_pair("mi", "mit"), std::make_pair("nmi", "nmit") })
  {
    tsallis::RegistrationOptions shannon, tsallisq;
    shannon.metric = pair.first;
    tsallisq.metric = pair.second;
    tsallisq.q = 1.0;
    tsallisq.qGiven = true;
    const auto a = tsallis::RegisterImages<2>(fixed, moving, shannon);
    const auto b = tsallis::RegisterImages<2>(fixed, moving, tsallisq);
    EXPECT_EQ(a.parameters, b.parameters) << pair.first;
    EXPECT_EQ(a.finalValue, b.finalValue) << pair.first;
    EXPECT_EQ(a.metricEvaluations, b.metricEvaluations) << pair.first;
  }
}

TEST(ClassicPair, EccFollowsNmiStepForStep)
{
  // ECC = 2 - 2/NMI is an increasing function of NMI and the hill climber only compares values, so ecc must take
  // exactly the steps of nmi and end at the same transform, with ECC's value of the final NMI. This is why the
  // paper's "Correlation" row, which differs from its NMI row, cannot be ECC computed from the same histogram.
  itk::Image<float, 2>::Pointer fixed, moving;
  if (!ReadClassicPair(fixed, moving))
  {
    return;
  }
  tsallis::RegistrationOptions nmiOptions, eccOptions;
  nmiOptions.metric = "nmi";
  eccOptions.metric = "ecc";
  std::vector<double> nmiPath, eccPath; // the value after every iteration of every level
  nmiOptions.iterationProgress = [&nmiPath](unsigned int, std::size_t, double value) { nmiPath.push_back(value); };
  eccOptions.iterationProgress = [&eccPath](unsigned int, std::size_t, double value) { eccPath.push_back(value); };
  const auto nmi = tsallis::RegisterImages<2>(fixed, moving, nmiOptions);
  const auto ecc = tsallis::RegisterImages<2>(fixed, moving, eccOptions);
  EXPECT_EQ(ecc.parameters, nmi.parameters);
  EXPECT_EQ(ecc.metricEvaluations, nmi.metricEvaluations);
  ASSERT_EQ(ecc.levels.size(), nmi.levels.size());
  for (std::size_t level = 0; level < nmi.levels.size(); ++level)
  {
    EXPECT_EQ(ecc.levels[level].parameters, nmi.levels[level].parameters) << "level " << level;
    EXPECT_EQ(ecc.levels[level].metricEvaluations, nmi.levels[level].metricEvaluations) << "level " << level;
  }
  ASSERT_EQ(eccPath.size(), nmiPath.size());
  ASSERT_GT(nmiPath.size(), 10u);
  for (std::size_t i = 0; i < nmiPath.size(); ++i)
  {
    ASSERT_NEAR(eccPath[i], -(2.0 - 2.0 / -nmiPath[i]), 1e-12) << "iteration " << i;
  }
  // GetValue() is minus the similarity; both values follow from the final entropies, H_A + H_B over H_AB and
  // 2 MI / (H_A + H_B).
  ASSERT_TRUE(nmi.hasEntropies && ecc.hasEntropies);
  const double marginals = nmi.fixedEntropy + nmi.movingEntropy;
  EXPECT_NEAR(-nmi.finalValue, marginals / nmi.jointEntropy, 1e-12);
  EXPECT_NEAR(-ecc.finalValue, 2.0 * (marginals - nmi.jointEntropy) / marginals, 1e-12);
  EXPECT_NEAR(ecc.finalValue, -(2.0 - 2.0 / -nmi.finalValue), 1e-12);
  EXPECT_GT(-ecc.finalValue, 0.0);
  EXPECT_LT(-ecc.finalValue, 1.0); // ECC is in [0, 1], NMI in [1, 2]: the two values differ
}

TEST(Colin27, RecoversARigidMisalignmentThisTestApplied)
{
  const std::string path = TSALLIS_COLIN27;
  TSALLIS_NEED_FILE(path);
  using Image3D = itk::Image<float, 3>;
  auto colin = Read<3>(path);
  // A small fixed image: 3 mm cubic voxels (60 x 72 x 60), each the mean of 3 x 3 x 3 voxels of Colin27.
  auto shrink = itk::BinShrinkImageFilter<Image3D, Image3D>::New();
  shrink->SetInput(colin);
  shrink->SetShrinkFactors(3);
  shrink->Update();
  Image3D::Pointer fixed = shrink->GetOutput();

  // Ground truth fixed -> moving: rotations of 6, -4 and 8 degrees about the image centre, translation (9, -6, 5) mm.
  auto                            truth = itk::Euler3DTransform<double>::New();
  itk::ContinuousIndex<double, 3> ci;
  for (unsigned int d = 0; d < 3; ++d)
  {
    ci[d] = 0.5 * (fixed->GetLargestPossibleRegion().GetSize(d) - 1.0);
  }
  Image3D::PointType centre;
  fixed->TransformContinuousIndexToPhysicalPoint(ci, centre);
  truth->SetCenter(centre);
  truth->SetRotation(6.0 * degree, -4.0 * degree, 8.0 * degree);
  itk::Euler3DTransform<double>::OutputVectorType t;
  t[0] = 9.0;
  t[1] = -6.0;
  t[2] = 5.0;
  truth->SetTranslation(t);

  // moving(y) = g(fixed(truth^-1(y))): resampling through truth^-1, with a non-monotonic intensity map g so that
  // the pair is "multi-modal".
  auto resample = itk::ResampleImageFilter<Image3D, Image3D, double>::New();
  resample->SetInput(fixed);
  resample->SetTransform(truth->GetInverseTransform());
  resample->SetInterpolator(itk::LinearInterpolateImageFunction<Image3D, double>::New());
  resample->SetOutputParametersFromImage(fixed);
  resample->SetDefaultPixelValue(0.0f);
  resample->Update();
  Image3D::Pointer moving = resample->GetOutput();
  float            maximum = 0.0f;
  for (itk::ImageRegionIterator<Image3D> it(moving, moving->GetLargestPossibleRegion()); !it.IsAtEnd(); ++it)
  {
    maximum = std::max(maximum, it.Get());
  }
  for (itk::ImageRegionIterator<Image3D> it(moving, moving->GetLargestPossibleRegion()); !it.IsAtEnd(); ++it)
  {
    const double v = it.Get() / maximum - 0.45;
    it.Set(static_cast<float>(1000.0 * v * v));
  }

  for (const char * metric : { "nmi", "mit:0.9" })
  {
    tsallis::RegistrationOptions options;
    options.metric = metric;
    options.levels = { 12.0, 6.0, 3.0 };
    const auto   result = tsallis::RegisterImages<3>(fixed, moving, options);
    const auto * found = AsMatrixOffset<3>(result);
    ASSERT_NE(found, nullptr);
    std::cout << metric << ": corner error " << CornerError<3>(fixed, found, truth) << " mm\n";
    EXPECT_LT(CornerError<3>(fixed, found, truth), 1.0) << metric;
  }
}
} // namespace

// --preset and the options it sets, as register, capture-range and clinical read them.
TEST(RegistrationSchedule, PresetsAndTheOptionsThatReplaceThem)
{
  auto read = [](const std::vector<std::string> & arguments) {
    tsallis::ArgumentParser parser("tsallis register", "Register.");
    tsallis::AddScheduleOptions(parser, "levels");
    EXPECT_TRUE(parser.Parse(arguments));
    tsallis::RegistrationOptions options;
    tsallis::ReadScheduleOptions(parser, "levels", options);
    return options;
  };
  const auto paper = read({});
  EXPECT_EQ(paper.preset, "paper");
  EXPECT_EQ(paper.levels, std::vector<double>({ 6.0, 3.0, 1.5 }));
  EXPECT_EQ(paper.finalStepDivisor, 256.0);
  EXPECT_EQ(tsallis::ScheduleName(paper), "paper");
  const auto fast = read({ "--preset", "fast" });
  EXPECT_EQ(fast.levels, std::vector<double>({ 4.0, 3.0 }));
  EXPECT_EQ(fast.finalStepDivisor, 32.0);
  EXPECT_EQ(tsallis::ScheduleName(fast), "fast");
  EXPECT_TRUE(fast.levelsFromPreset);
  EXPECT_FALSE(read({ "--preset", "fast", "--levels", "4,3" }).levelsFromPreset);
  const auto custom = read({ "--preset", "fast", "--levels", "3,1.5" });
  EXPECT_EQ(custom.levels, std::vector<double>({ 3.0, 1.5 }));
  EXPECT_EQ(custom.finalStepDivisor, 32.0);
  EXPECT_EQ(tsallis::ScheduleName(custom), "custom");
  EXPECT_EQ(tsallis::ScheduleName(read({ "--final-step-divisor", "256" })), "paper");
  try
  {
    read({ "--preset", "quick" });
    ADD_FAILURE() << "an unknown preset was accepted";
  }
  catch (const tsallis::UsageError & e)
  {
    EXPECT_EQ(std::string(e.what()), "tsallis register: --preset must be one of paper, fast, accurate, got 'quick'");
  }
  // The accurate preset: the paper's levels with the refinement and no-blur settings; the same values given
  // one by one on top of the paper preset are named accurate too.
  const auto accurate = read({ "--preset", "accurate" });
  EXPECT_EQ(accurate.levels, std::vector<double>({ 6.0, 3.0, 1.5 }));
  EXPECT_EQ(accurate.matchedBorderExclusion, 0.0);
  EXPECT_EQ(accurate.finalRefinementDivisor, 4.0);
  EXPECT_FALSE(accurate.blurToMatch);
  EXPECT_FALSE(accurate.quadratureResolution);
  EXPECT_TRUE(accurate.finestLevelParzenWindow);
  EXPECT_FALSE(read({ "--preset", "paper" }).finestLevelParzenWindow);
  EXPECT_EQ(tsallis::ScheduleName(accurate), "accurate");
  EXPECT_EQ(
    tsallis::ScheduleName(read(
      { "--preset", "paper", "--refinement-divisor", "4", "--match-blur", "off", "--finest-histogram", "parzen" })),
    "accurate");
  EXPECT_EQ(tsallis::ScheduleName(read({ "--preset", "accurate", "--finest-histogram", "nearest" })), "custom");
  EXPECT_FALSE(read({ "--preset", "fast", "--finest-histogram", "nearest" }).finestLevelParzenWindow);
  EXPECT_EQ(tsallis::ScheduleName(read({ "--preset", "accurate", "--match-blur", "on" })), "custom");
  EXPECT_EQ(tsallis::ScheduleName(read({ "--preset", "fast", "--quadrature", "off" })), "custom");
  EXPECT_TRUE(read({ "--match-blur", "on" }).blurToMatch);
  // A command's own default preset (register: accurate).
  tsallis::ArgumentParser parser("tsallis register", "Register.");
  tsallis::AddScheduleOptions(parser, "levels", "accurate");
  EXPECT_TRUE(parser.Parse(std::vector<std::string>{}));
  tsallis::RegistrationOptions options;
  tsallis::ReadScheduleOptions(parser, "levels", options);
  EXPECT_EQ(tsallis::ScheduleName(options), "accurate");
  // Bad values of the new options are usage errors.
  for (const std::vector<std::string> & bad : { std::vector<std::string>{ "--match-blur", "maybe" },
                                                std::vector<std::string>{ "--border-exclusion", "-1" },
                                                std::vector<std::string>{ "--quadrature", "yes" },
                                                std::vector<std::string>{ "--finest-histogram", "linear" } })
  {
    EXPECT_THROW(read(bad), tsallis::UsageError) << bad[0];
  }
}

// The fast preset on ITK's 2D pair: the schedule is recorded, the result agrees with the Software Guide's, and it is
// the same for 1 and 2 threads.
TEST(RegistrationSchedule, FastPresetOnTheClassicPairForOneAndTwoThreads)
{
  itk::Image<float, 2>::Pointer fixed, moving;
  if (!ReadClassicPair(fixed, moving))
  {
    return;
  }
  tsallis::RegistrationOptions options;
  options.metric = "nmi";
  // The options as the tool's --preset fast sets them: the 3D preset's values, whose levels mean the 2D preset's in
  // 2D (4, 1.5 mm).
  options.preset = "fast";
  const auto schedule = itk::MultiResolutionHillClimbingRegistration<itk::Image<float, 3>>::GetPresetSchedule("fast");
  options.levels = schedule.samplingResolutions;
  options.finalStepDivisor = schedule.finalStepDivisor;
  options.voxelSize = schedule.voxelSize;
  options.matchedBorderExclusion = schedule.matchedBorderExclusion;
  options.finalRefinementDivisor = schedule.finalRefinementDivisor;
  options.quadratureResolution = schedule.quadratureResolution;
  options.blurToMatch = schedule.blurToMatch;
  options.finestLevelParzenWindow = schedule.finestLevelParzenWindow;
  options.levelsFromPreset = true;
  std::vector<double>     parameters[2];
  const itk::ThreadIdType saved = itk::MultiThreaderBase::GetGlobalDefaultNumberOfThreads();
  for (unsigned int threads : { 1u, 2u })
  {
    itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(threads);
    const auto result = tsallis::RegisterImages<2>(fixed, moving, options);
    EXPECT_EQ(result.schedule, "fast");
    // Two levels and the Parzen-window stage of the last one, from 1.5/16 to 1.5/32 mm.
    ASSERT_EQ(result.levels.size(), 3u);
    EXPECT_EQ(result.levels[1].samplingResolution, 1.5);
    EXPECT_EQ(result.levels[1].minimumStepLength, 1.5 / 16.0);
    EXPECT_EQ(result.levels[2].samplingResolution, 1.5);
    EXPECT_EQ(result.levels[2].initialStepLength, 1.5 / 16.0);
    EXPECT_EQ(result.levels[2].minimumStepLength, 1.5 / 32.0);
    // The last climb's stop condition tells of the parabolic refinement over 1.5 / 4 mm.
    EXPECT_NE(result.levels[2].stopCondition.find("parabolic refinement over +-0.375"), std::string::npos)
      << result.levels[2].stopCondition;
    EXPECT_EQ(result.levels[0].stopCondition.find("parabolic"), std::string::npos);
    EXPECT_EQ(result.levels[1].stopCondition.find("parabolic"), std::string::npos);
    const auto * found = AsMatrixOffset<2>(result);
    ASSERT_NE(found, nullptr);
    auto truth = SoftwareGuideTruth();
    std::cout << "fast preset, " << threads << " thread(s): corner error " << CornerError<2>(fixed, found, truth)
              << " mm, " << result.metricEvaluations << " evaluations\n";
    EXPECT_NEAR(Angle2D(found) / degree, 10.0, 0.5);
    // Issue 17's requirement for the fast preset on this pair.
    EXPECT_LT(CornerError<2>(fixed, found, truth), 0.2);
    parameters[threads - 1] = result.parameters;
  }
  itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(saved);
  EXPECT_EQ(parameters[0], parameters[1]);

  // Levels given explicitly (--preset fast --levels 4,3) are run as given, in 2D too.
  options.levelsFromPreset = false;
  const auto given = tsallis::RegisterImages<2>(fixed, moving, options);
  ASSERT_EQ(given.levels.size(), 3u);
  EXPECT_EQ(given.levels[1].samplingResolution, 3.0);
  EXPECT_EQ(given.schedule, "custom");
}
