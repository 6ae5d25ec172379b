/*=========================================================================
 *  Tests of the corpus phantom generators (apps/tsallis/phantom/
 *  tsallisCorpusPhantoms.h): grids, poses, truths checked against the
 *  images themselves, determinism, and the intensity models.
 *=========================================================================*/
#include "tsallisCommon.h"
#include "tsallisCorpusPhantoms.h"

#include "itkLinearInterpolateImageFunction.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>

namespace fs = std::filesystem;

namespace
{
bool
CorpusDataRequired()
{
  const char * v = std::getenv("TSALLIS_REQUIRE_DATA");
  return v != nullptr && std::string(v) == "1";
}

std::string
TemplateDirectory()
{
  return fs::path(TSALLIS_COLIN27).parent_path().string();
}

#define TSALLIS_NEED_TEMPLATES(generator)                                                                              \
  for (const auto & input : tsallis::CorpusPhantomInputs(generator, TemplateDirectory()))                              \
  {                                                                                                                    \
    if (!fs::exists(input))                                                                                            \
    {                                                                                                                  \
      if (CorpusDataRequired())                                                                                        \
      {                                                                                                                \
        FAIL() << "missing test data " << input << " (TSALLIS_REQUIRE_DATA=1)";                                        \
      }                                                                                                                \
      GTEST_SKIP() << "missing test data " << input;                                                                   \
    }                                                                                                                  \
  }

/** Noise-free phantoms of both generators, seed 3, made once. */
class TsallisCorpusPhantoms : public ::testing::Test
{
protected:
  static const tsallis::CorpusPhantom &
  Get(const std::string & generator)
  {
    auto & slot = s_Phantoms[generator];
    if (!slot)
    {
      slot = std::make_unique<tsallis::CorpusPhantom>(
        tsallis::SynthesiseCorpusPhantom(generator, TemplateDirectory(), 3, false));
    }
    return *slot;
  }
  static void
  TearDownTestSuite()
  {
    s_Phantoms.clear();
  }
  static std::map<std::string, std::unique_ptr<tsallis::CorpusPhantom>> s_Phantoms;
};
std::map<std::string, std::unique_ptr<tsallis::CorpusPhantom>> TsallisCorpusPhantoms::s_Phantoms;

/** Of the MR voxels inside the head (value above mrThreshold) that the truth maps into the moving field of view, the
 * fraction whose mapped point the moving image also shows inside the head (value above movingThreshold); and the same
 * for a truth shifted by shift mm along x. */
double
HeadAgreement(const tsallis::PhantomImageType * mr, double mrThreshold, const tsallis::PhantomImageType * moving,
              double movingThreshold, const tsallis::PhantomTransformType * truth, double shift)
{
  auto interpolator = itk::LinearInterpolateImageFunction<tsallis::PhantomImageType, double>::New();
  interpolator->SetInputImage(moving);
  std::size_t                          inside = 0;
  std::size_t                          agree = 0;
  const auto                           size = mr->GetLargestPossibleRegion().GetSize();
  tsallis::PhantomImageType::IndexType index;
  for (index[2] = 0; index[2] < static_cast<long>(size[2]); index[2] += 1)
  {
    for (index[1] = 0; index[1] < static_cast<long>(size[1]); index[1] += 3)
    {
      for (index[0] = 0; index[0] < static_cast<long>(size[0]); index[0] += 3)
      {
        if (mr->GetPixel(index) <= mrThreshold)
        {
          continue;
        }
        itk::Point<double, 3> p;
        mr->TransformIndexToPhysicalPoint(index, p);
        auto q = truth->TransformPoint(p);
        q[0] += shift;
        if (!interpolator->IsInsideBuffer(q))
        {
          continue;
        }
        ++inside;
        agree += interpolator->Evaluate(q) > movingThreshold ? 1 : 0;
      }
    }
  }
  EXPECT_GT(inside, 5000u);
  return static_cast<double>(agree) / static_cast<double>(std::max<std::size_t>(inside, 1));
}

double
Mean(const tsallis::PhantomImageType * image)
{
  double     sum = 0.0;
  const auto n = image->GetPixelContainer()->Size();
  for (std::size_t i = 0; i < n; ++i)
  {
    sum += image->GetBufferPointer()[i];
  }
  return sum / static_cast<double>(n);
}
} // namespace

TEST(TsallisCorpusPhantomNames, GeneratorsAndErrors)
{
  EXPECT_EQ(tsallis::PhantomGeneratorNames(), (std::vector<std::string>{ "colin-rire", "fuzzy", "modern" }));
  EXPECT_NO_THROW(tsallis::VerifyPhantomGeneratorName("modern"));
  EXPECT_THROW(tsallis::VerifyPhantomGeneratorName("Modern"), std::invalid_argument);
  EXPECT_THROW(tsallis::SynthesiseCorpusPhantom("colin-rire", TemplateDirectory(), 1, false), std::invalid_argument);
  EXPECT_THROW(tsallis::SynthesiseCorpusPhantom("fuzzy", "/nonexistent-templates", 1, false), tsallis::InputError);
  const auto inputs = tsallis::CorpusPhantomInputs("fuzzy", "/t");
  ASSERT_EQ(inputs.size(), 3u);
  EXPECT_EQ(inputs[2], "/t/ch2better.nii.gz");
  EXPECT_EQ(tsallis::CorpusPhantomInputs("modern", "/t")[2], "/t/aal.nii.gz");
}

TEST_F(TsallisCorpusPhantoms, Grids)
{
  TSALLIS_NEED_TEMPLATES("modern");
  TSALLIS_NEED_TEMPLATES("fuzzy");
  const auto & fuzzy = Get("fuzzy");
  EXPECT_EQ(fuzzy.extension, ".mha");
  EXPECT_EQ(fuzzy.pet.image->GetLargestPossibleRegion().GetSize(), (itk::Size<3>{ { 128, 128, 15 } }));
  EXPECT_EQ(fuzzy.pet.image->GetSpacing()[2], 8.0);
  EXPECT_EQ(fuzzy.mr.image->GetSpacing()[2], 4.0);

  const auto & modern = Get("modern");
  EXPECT_EQ(modern.extension, ".nrrd");
  EXPECT_EQ(modern.ct.image->GetLargestPossibleRegion().GetSize(), (itk::Size<3>{ { 512, 512, 100 } }));
  EXPECT_EQ(modern.ct.image->GetSpacing()[2], 1.5);
  EXPECT_EQ(modern.pet.image->GetSpacing()[0], 2.0);
  EXPECT_EQ(modern.pet.image->GetSpacing()[2], 2.0);
  // The CT's gantry tilt of 12 degrees about x, the PET's flipped x and y axes; both centred on the origin.
  const auto & tilt = modern.ct.image->GetDirection();
  EXPECT_NEAR(tilt(1, 1), std::cos(12.0 * 3.14159265358979323846 / 180.0), 1e-12);
  EXPECT_NEAR(tilt(2, 1), std::sin(12.0 * 3.14159265358979323846 / 180.0), 1e-12);
  EXPECT_EQ(modern.pet.image->GetDirection()(0, 0), -1.0);
  EXPECT_EQ(modern.pet.image->GetDirection()(1, 1), -1.0);
  for (const auto * m : { &modern.ct, &modern.pet, &modern.mr })
  {
    EXPECT_LT(m->geometry.Centre().EuclideanDistanceTo(itk::Point<double, 3>()), 1e-9) << m->name;
  }
}

TEST_F(TsallisCorpusPhantoms, TruthIsTheComposedPose)
{
  for (const std::string generator : { "fuzzy", "modern" })
  {
    TSALLIS_NEED_TEMPLATES(generator);
    const auto & phantom = Get(generator);
    for (const auto * moving : { &phantom.ct, &phantom.pet })
    {
      const auto & truth = moving == &phantom.ct ? phantom.ctTruth : phantom.petTruth;
      for (const double x : { -60.0, 0.0, 70.0 })
      {
        itk::Point<double, 3> p = phantom.mr.geometry.Centre();
        p[0] += x;
        p[1] -= 0.5 * x;
        p[2] += 0.3 * x;
        const auto viaTruth = moving->imageToModel->TransformPoint(truth->TransformPoint(p));
        EXPECT_LT(viaTruth.EuclideanDistanceTo(phantom.mr.imageToModel->TransformPoint(p)), 1e-9)
          << generator << " " << moving->name;
      }
    }
  }
}

TEST_F(TsallisCorpusPhantoms, TruthAlignsTheHeadsOfTheImages)
{
  for (const std::string generator : { "fuzzy", "modern" })
  {
    TSALLIS_NEED_TEMPLATES(generator);
    const auto & phantom = Get(generator);
    // The head's soft tissue and brain: MR above 40 % of its white-matter level, CT above -500 HU. The truth makes
    // them agree nearly everywhere; 4 mm off it, the head's border disagrees.
    const double mrThreshold = 40.0;
    const double right = HeadAgreement(phantom.mr.image, mrThreshold, phantom.ct.image, -500.0, phantom.ctTruth, 0.0);
    const double wrong = HeadAgreement(phantom.mr.image, mrThreshold, phantom.ct.image, -500.0, phantom.ctTruth, 4.0);
    EXPECT_GT(right, 0.99) << generator << ": " << right << " (4 mm off: " << wrong << ")";
    EXPECT_LT(wrong, right - 0.01) << generator;
    // The PET: activity above 0.3 where the MR shows the head.
    const double pet = HeadAgreement(phantom.mr.image, mrThreshold, phantom.pet.image, 0.3, phantom.petTruth, 0.0);
    const double petWrong = HeadAgreement(phantom.mr.image, mrThreshold, phantom.pet.image, 0.3, phantom.petTruth, 8.0);
    EXPECT_GT(pet, 0.9) << generator << ": " << pet << " (8 mm off: " << petWrong << ")";
    EXPECT_LT(petWrong, pet) << generator;
  }
}

TEST_F(TsallisCorpusPhantoms, DeterministicPerSeedAndPosesInRange)
{
  TSALLIS_NEED_TEMPLATES("modern");
  const auto & phantom = Get("modern");
  const auto   again = tsallis::SynthesiseCorpusPhantom("modern", TemplateDirectory(), 3, false);
  EXPECT_EQ(again.petTruth->GetParameters(), phantom.petTruth->GetParameters());
  const auto * a = again.pet.image->GetBufferPointer();
  EXPECT_TRUE(std::equal(a, a + again.pet.image->GetPixelContainer()->Size(), phantom.pet.image->GetBufferPointer()));
  const auto other = tsallis::SynthesiseCorpusPhantom("modern", TemplateDirectory(), 4, true);
  EXPECT_NE(other.petTruth->GetParameters(), phantom.petTruth->GetParameters());
  for (const auto * m : { &other.mr, &other.ct, &other.pet })
  {
    for (unsigned int k = 0; k < 3; ++k)
    {
      EXPECT_LE(std::abs(m->rotationDegrees[k]), 10.0) << m->name;
      EXPECT_LE(std::abs(m->translationMm[k]), k == 2 && m == &other.mr ? 30.0 : 10.0) << m->name;
    }
  }
  // Poisson counts: with noise every PET value is a whole number of counts (8 per unit of activity).
  const auto * p = other.pet.image->GetBufferPointer();
  for (std::size_t i = 0; i < other.pet.image->GetPixelContainer()->Size(); i += 997)
  {
    EXPECT_NEAR(p[i] * 8.0, std::round(p[i] * 8.0), 1e-3);
  }
}

TEST_F(TsallisCorpusPhantoms, IntensityModels)
{
  for (const std::string generator : { "fuzzy", "modern" })
  {
    TSALLIS_NEED_TEMPLATES(generator);
    const auto & phantom = Get(generator);
    const auto * ct = phantom.ct.image->GetBufferPointer();
    std::size_t  bone = 0;
    std::size_t  air = 0;
    const auto   n = phantom.ct.image->GetPixelContainer()->Size();
    for (std::size_t i = 0; i < n; ++i)
    {
      bone += ct[i] > 600.0f ? 1 : 0;
      air += ct[i] < -990.0f ? 1 : 0;
    }
    EXPECT_GT(static_cast<double>(bone) / n, 0.005) << generator;
    EXPECT_GT(static_cast<double>(air) / n, 0.2) << generator;
    EXPECT_GT(Mean(phantom.pet.image), 0.3) << generator;
    const auto json = tsallis::DescribeCorpusPhantom(phantom).Dump();
    EXPECT_NE(json.find("\"generator\": \"" + generator + "\""), std::string::npos) << json.substr(0, 300);
    EXPECT_NE(json.find("psf_fwhm_mm_model_xyz"), std::string::npos);
  }
}
