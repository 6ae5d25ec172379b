/*=========================================================================
 *  Tests of the corpus phantom generators (apps/tsallis/phantom/
 *  tsallisCorpusPhantoms.h): grids, poses, truths checked against the
 *  images themselves, determinism, and the intensity models.
 *=========================================================================*/
#include "tsallisCommon.h"
#include "tsallisCorpusPhantoms.h"
#include "tsallisRire.h"

#include "itkLinearInterpolateImageFunction.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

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

/** Where a generator's inputs are: ITK's example data for itk-head, mricron-data's templates for the others. */
std::string
DataDirectory(const std::string & generator)
{
  return generator == "itk-head" ? std::string(TSALLIS_ITK_EXAMPLES_DATA) : TemplateDirectory();
}

#define TSALLIS_NEED_TEMPLATES(generator)                                                                              \
  for (const auto & input : tsallis::CorpusPhantomInputs(generator, DataDirectory(generator)))                         \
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
        tsallis::SynthesiseCorpusPhantom(generator, DataDirectory(generator), 3, false));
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
 * for a truth shifted by shift mm along the given axis (x: 0). */
double
HeadAgreement(const tsallis::PhantomImageType * mr, double mrThreshold, const tsallis::PhantomImageType * moving,
              double movingThreshold, const tsallis::PhantomTransformType * truth, double shift, unsigned int axis = 0)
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
        q[axis] += shift;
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
/** Fractions of a CT's voxels above boneHu and below -990 HU (air), and its highest value. */
struct CtCensus
{
  double bone;
  double air;
  float  highest;
};

CtCensus
CountCt(const tsallis::PhantomImageType * image, float boneHu)
{
  const auto * ct = image->GetBufferPointer();
  const auto   n = image->GetPixelContainer()->Size();
  std::size_t  bone = 0;
  std::size_t  air = 0;
  float        highest = -2000.0f;
  for (std::size_t i = 0; i < n; ++i)
  {
    bone += ct[i] > boneHu ? 1 : 0;
    air += ct[i] < -990.0f ? 1 : 0;
    highest = std::max(highest, ct[i]);
  }
  return { static_cast<double>(bone) / n, static_cast<double>(air) / n, highest };
}
} // namespace

TEST(TsallisCorpusPhantomNames, GeneratorsAndErrors)
{
  EXPECT_EQ(tsallis::PhantomGeneratorNames(),
            (std::vector<std::string>{ "colin-rire", "fuzzy", "modern", "inia", "itk-head" }));
  EXPECT_NO_THROW(tsallis::VerifyPhantomGeneratorName("modern"));
  EXPECT_THROW(tsallis::VerifyPhantomGeneratorName("Modern"), std::invalid_argument);
  EXPECT_THROW(tsallis::SynthesiseCorpusPhantom("colin-rire", TemplateDirectory(), 1, false), std::invalid_argument);
  EXPECT_THROW(tsallis::SynthesiseCorpusPhantom("fuzzy", "/nonexistent-templates", 1, false), tsallis::InputError);
  const auto inputs = tsallis::CorpusPhantomInputs("fuzzy", "/t");
  ASSERT_EQ(inputs.size(), 3u);
  EXPECT_EQ(inputs[2], "/t/ch2better.nii.gz");
  EXPECT_EQ(tsallis::CorpusPhantomInputs("modern", "/t")[2], "/t/aal.nii.gz");
  EXPECT_EQ(tsallis::CorpusPhantomInputs("inia", "/t"),
            (std::vector<std::string>{ "/t/inia19-t1-brain.nii.gz", "/t/inia19-NeuroMaps.nii.gz" }));
  EXPECT_THROW(tsallis::SynthesiseCorpusPhantom("inia", "/nonexistent-templates", 1, false), tsallis::InputError);
  EXPECT_EQ(tsallis::CorpusPhantomInputs("itk-head", "/d"),
            (std::vector<std::string>{ "/d/KmeansTest_T1UCharRaw.nii.gz", "/d/KmeansTest_T1RawSkullStrip.nii.gz" }));
  EXPECT_THROW(tsallis::SynthesiseCorpusPhantom("itk-head", "/nonexistent-data", 1, false), tsallis::InputError);
  EXPECT_EQ(tsallis::CorpusPhantomHeader("itk-head"), "tsallisItkHeadPhantom.h");
  EXPECT_EQ(tsallis::CorpusPhantomHeader("inia"), "tsallisIniaPhantom.h");
  EXPECT_EQ(tsallis::CorpusPhantomHeader("fuzzy"), "tsallisCorpusPhantoms.h");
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
  for (const std::string generator : { "fuzzy", "modern", "inia", "itk-head" })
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
  for (const std::string generator : { "fuzzy", "modern", "inia", "itk-head" })
  {
    TSALLIS_NEED_TEMPLATES(generator);
    const auto & phantom = Get(generator);
    // The head's soft tissue and brain: MR above 40 % of its white-matter level (inia's T2-weighted MR: above 25, 70 %
    // of its scalp: everything but compact bone and air; itk-head's proton-density MR: above 25, half its soft
    // tissue), CT above -500 HU. The truth makes them agree nearly everywhere; 4 mm off it, the head's border
    // disagrees (itk-head: off along y, anterior-posterior; its sagittal MR leaves out the sides of the head, which a
    // shift along x would move).
    const double       mrThreshold = generator == "inia" || generator == "itk-head" ? 25.0 : 40.0;
    const unsigned int axis = generator == "itk-head" ? 1 : 0;
    const double       right =
      HeadAgreement(phantom.mr.image, mrThreshold, phantom.ct.image, -500.0, phantom.ctTruth, 0.0, axis);
    const double wrong =
      HeadAgreement(phantom.mr.image, mrThreshold, phantom.ct.image, -500.0, phantom.ctTruth, 4.0, axis);
    std::cout << generator << ": CT head agreement " << right << " (4 mm off: " << wrong << ")\n";
    EXPECT_GT(right, 0.99) << generator << ": " << right << " (4 mm off: " << wrong << ")";
    EXPECT_LT(wrong, right - 0.01) << generator;
    // The PET: activity above 0.3 where the MR shows the head.
    const double pet =
      HeadAgreement(phantom.mr.image, mrThreshold, phantom.pet.image, 0.3, phantom.petTruth, 0.0, axis);
    const double petWrong =
      HeadAgreement(phantom.mr.image, mrThreshold, phantom.pet.image, 0.3, phantom.petTruth, 8.0, axis);
    std::cout << generator << ": PET head agreement " << pet << " (8 mm off: " << petWrong << ")\n";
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

namespace
{
/** Means of the moving image's values (through the truth) over the MR voxels whose own value and the CT's value at
 * the truth-mapped point lie in the given ranges: a check of one tissue's intensities across the images. */
struct TissueMeans
{
  double      mr{ 0 };
  double      pet{ 0 };
  std::size_t count{ 0 };
};

TissueMeans
MeansWhere(const tsallis::CorpusPhantom & phantom, double mrLow, double mrHigh, double ctLow, double ctHigh,
           const itk::Point<double, 3> * ballCentre = nullptr, double ballRadius = 0.0)
{
  auto ct = itk::LinearInterpolateImageFunction<tsallis::PhantomImageType, double>::New();
  ct->SetInputImage(phantom.ct.image);
  auto pet = itk::LinearInterpolateImageFunction<tsallis::PhantomImageType, double>::New();
  pet->SetInputImage(phantom.pet.image);
  TissueMeans                          means;
  const auto *                         mr = phantom.mr.image.GetPointer();
  const auto                           size = mr->GetLargestPossibleRegion().GetSize();
  tsallis::PhantomImageType::IndexType index;
  for (index[2] = 0; index[2] < static_cast<long>(size[2]); index[2] += 1)
  {
    for (index[1] = 0; index[1] < static_cast<long>(size[1]); index[1] += 2)
    {
      for (index[0] = 0; index[0] < static_cast<long>(size[0]); index[0] += 2)
      {
        const double value = mr->GetPixel(index);
        if (value < mrLow || value > mrHigh)
        {
          continue;
        }
        itk::Point<double, 3> p;
        mr->TransformIndexToPhysicalPoint(index, p);
        if (ballCentre != nullptr && p.EuclideanDistanceTo(*ballCentre) > ballRadius)
        {
          continue;
        }
        const auto q = phantom.ctTruth->TransformPoint(p);
        const auto r = phantom.petTruth->TransformPoint(p);
        if (!ct->IsInsideBuffer(q) || !pet->IsInsideBuffer(r))
        {
          continue;
        }
        const double hu = ct->Evaluate(q);
        if (hu < ctLow || hu > ctHigh)
        {
          continue;
        }
        means.mr += value;
        means.pet += pet->Evaluate(r);
        ++means.count;
      }
    }
  }
  if (means.count > 0)
  {
    means.mr /= static_cast<double>(means.count);
    means.pet /= static_cast<double>(means.count);
  }
  return means;
}
} // namespace

namespace
{
/** A generator given a data directory that holds its first input file but not the second: an InputError naming the
 * missing file and the Debian package that has it. */
void
ExpectMissingInputNamesThePackage(const std::string & generator, const fs::path & present, const std::string & missing,
                                  const std::string & package)
{
  if (!fs::exists(present))
  {
    if (CorpusDataRequired())
    {
      FAIL() << "missing test data " << present << " (TSALLIS_REQUIRE_DATA=1)";
    }
    GTEST_SKIP() << "missing test data " << present;
  }
  const fs::path dir = fs::temp_directory_path() / ("tsallis-" + generator + "-missing-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  fs::copy_file(present, dir / present.filename(), fs::copy_options::overwrite_existing);
  try
  {
    tsallis::SynthesiseCorpusPhantom(generator, dir.string(), 1, false);
    ADD_FAILURE() << "no InputError without " << missing;
  }
  catch (const tsallis::InputError & e)
  {
    const std::string message = e.what();
    EXPECT_NE(message.find(missing), std::string::npos) << message;
    EXPECT_NE(message.find(package), std::string::npos) << message;
  }
  fs::remove_all(dir);
}
} // namespace

// A template directory with the T1 but without the NeuroMaps labels.
TEST(TsallisCorpusPhantomNames, IniaMissingLabelTemplateNamesThePackage)
{
  ExpectMissingInputNamesThePackage(
    "inia", fs::path(TemplateDirectory()) / "inia19-t1-brain.nii.gz", "inia19-NeuroMaps.nii.gz", "mricron-data");
}

TEST_F(TsallisCorpusPhantoms, IniaGrids)
{
  TSALLIS_NEED_TEMPLATES("inia");
  const auto & inia = Get("inia");
  EXPECT_EQ(inia.extension, ".nii.gz");
  EXPECT_EQ(inia.rireMr, "MR_T2");
  EXPECT_EQ(tsallis::CorpusPhantom().rireMr, "MR_T1"); // fuzzy's and modern's T1-like MR
  for (const auto * m : { &inia.mr, &inia.ct, &inia.pet })
  {
    // The images carry the geometry the poses were drawn for.
    EXPECT_EQ(m->image->GetLargestPossibleRegion().GetSize(), m->geometry.size) << m->name;
    EXPECT_LT(m->image->GetOrigin().EuclideanDistanceTo(m->geometry.origin), 1e-9) << m->name;
    for (unsigned int d = 0; d < 3; ++d)
    {
      EXPECT_EQ(m->image->GetSpacing()[d], m->geometry.spacing[d]) << m->name;
    }
  }
  // A clinical T2 slab: 256 x 256 x 24 of 0.9 x 0.9 mm every 5 mm, oblique by 5 to 20 degrees about x.
  EXPECT_EQ(inia.mr.geometry.size, (itk::Size<3>{ { 256, 256, 24 } }));
  EXPECT_EQ(inia.mr.image->GetSpacing()[0], 0.9);
  EXPECT_EQ(inia.mr.image->GetSpacing()[2], 5.0);
  const auto & mrDirection = inia.mr.image->GetDirection();
  EXPECT_EQ(mrDirection(0, 0), 1.0);
  EXPECT_NEAR(mrDirection(1, 1), mrDirection(2, 2), 1e-12);
  EXPECT_NEAR(mrDirection(1, 2), -mrDirection(2, 1), 1e-12);
  const double tilt = std::atan2(mrDirection(2, 1), mrDirection(1, 1)) * 180.0 / 3.14159265358979323846;
  EXPECT_GE(tilt, 5.0);
  EXPECT_LE(tilt, 20.0);
  EXPECT_LT(inia.mr.geometry.Centre().EuclideanDistanceTo(itk::Point<double, 3>()), 1e-9);
  // A head CT of 512 x 512 x 52 at 0.5 x 0.5 x 3 mm at a couch position; a PET of 80 x 80 x 48 voxels of 3.3 mm.
  EXPECT_EQ(inia.ct.geometry.size, (itk::Size<3>{ { 512, 512, 52 } }));
  EXPECT_EQ(inia.ct.image->GetSpacing()[0], 0.5);
  EXPECT_EQ(inia.ct.image->GetSpacing()[2], 3.0);
  EXPECT_EQ(inia.ct.image->GetDirection(), inia.ct.image->GetDirection().GetIdentity());
  EXPECT_GE(-inia.ct.geometry.Centre()[2], 350.0);
  EXPECT_LE(-inia.ct.geometry.Centre()[2], 500.0);
  EXPECT_EQ(inia.pet.geometry.size, (itk::Size<3>{ { 80, 80, 48 } }));
  EXPECT_EQ(inia.pet.image->GetSpacing()[2], 3.3);
  EXPECT_GE(-inia.pet.geometry.Centre()[2], 80.0);
  EXPECT_LE(-inia.pet.geometry.Centre()[2], 140.0);
  const auto json = tsallis::DescribeCorpusPhantom(inia).Dump(0);
  EXPECT_NE(json.find("\"file\":\"mr.nii.gz\""), std::string::npos) << json.substr(0, 400);
  // NIfTI files keep the oblique MR's and the off-centre PET's geometry (single precision: within 1e-4).
  const fs::path dir = fs::temp_directory_path() / ("tsallis-inia-grids-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  for (const auto * m : { &inia.mr, &inia.pet })
  {
    const std::string path = (dir / (m->name + inia.extension)).string();
    tsallis::WriteImage<3>(m->image, path);
    const auto read = tsallis::ReadImage<3>(path);
    EXPECT_EQ(read->GetLargestPossibleRegion().GetSize(), m->geometry.size) << m->name;
    EXPECT_LT(read->GetOrigin().EuclideanDistanceTo(m->geometry.origin), 1e-4) << m->name;
    for (unsigned int r = 0; r < 3; ++r)
    {
      EXPECT_NEAR(read->GetSpacing()[r], m->geometry.spacing[r], 1e-5) << m->name;
      for (unsigned int c = 0; c < 3; ++c)
      {
        EXPECT_NEAR(read->GetDirection()(r, c), m->geometry.direction(r, c), 1e-5) << m->name;
      }
    }
  }
  fs::remove_all(dir);
}

TEST_F(TsallisCorpusPhantoms, IniaDeterministicPerSeedAndPosesInRange)
{
  TSALLIS_NEED_TEMPLATES("inia");
  const auto & phantom = Get("inia");
  const auto   again = tsallis::SynthesiseCorpusPhantom("inia", TemplateDirectory(), 3, false);
  EXPECT_EQ(again.ctTruth->GetParameters(), phantom.ctTruth->GetParameters());
  EXPECT_EQ(again.petTruth->GetParameters(), phantom.petTruth->GetParameters());
  for (const auto & [a, b] : { std::make_pair(again.mr.image, phantom.mr.image),
                               std::make_pair(again.ct.image, phantom.ct.image),
                               std::make_pair(again.pet.image, phantom.pet.image) })
  {
    const auto * p = a->GetBufferPointer();
    EXPECT_TRUE(std::equal(p, p + a->GetPixelContainer()->Size(), b->GetBufferPointer()));
  }
  const auto other = tsallis::SynthesiseCorpusPhantom("inia", TemplateDirectory(), 4, true);
  EXPECT_NE(other.ctTruth->GetParameters(), phantom.ctTruth->GetParameters());
  for (const auto * m : { &other.mr, &other.ct, &other.pet, &phantom.mr, &phantom.ct, &phantom.pet })
  {
    for (unsigned int k = 0; k < 3; ++k)
    {
      EXPECT_LE(std::abs(m->rotationDegrees[k]), 10.0) << m->name;
      // 15 mm per axis, and the MR's slab up to 15 mm more along z.
      EXPECT_LE(std::abs(m->translationMm[k]), k == 2 && m->name == "mr" ? 30.0 : 15.0) << m->name;
    }
  }
  // Poisson counts: with noise every PET value is a whole number of counts (5 per unit of activity); the CT is in
  // whole HU.
  const auto * p = other.pet.image->GetBufferPointer();
  for (std::size_t i = 0; i < other.pet.image->GetPixelContainer()->Size(); i += 97)
  {
    EXPECT_NEAR(p[i] * 5.0, std::round(p[i] * 5.0), 1e-3);
  }
  const auto * c = other.ct.image->GetBufferPointer();
  for (std::size_t i = 0; i < other.ct.image->GetPixelContainer()->Size(); i += 9973)
  {
    EXPECT_EQ(c[i], std::round(c[i]));
  }
}

TEST_F(TsallisCorpusPhantoms, IniaIntensityModel)
{
  TSALLIS_NEED_TEMPLATES("inia");
  const auto & phantom = Get("inia");
  // CT: air, bone of 1500-1900 HU tables, and the headrest and table outside the head.
  const CtCensus ct = CountCt(phantom.ct.image, 1000.0f);
  EXPECT_GT(ct.bone, 0.005);
  EXPECT_GT(ct.air, 0.2);
  EXPECT_GE(ct.highest, 1450.0f);
  EXPECT_LE(ct.highest, 1950.0f);
  const auto json = tsallis::DescribeCorpusPhantom(phantom).Dump(0);
  EXPECT_NE(json.find("\"headrest\""), std::string::npos);

  // Across the images through the truth (noise-free, bias field kept): T2-weighted MR, the CSF (CT 0-14 HU) brighter
  // than the white matter (CT 24-31 HU), the compact bone (CT above 1200 HU) dark. Amyloid-like PET: the white matter
  // above the grey matter (CT 35-39 HU).
  const auto csf = MeansWhere(phantom, 15.0, 1000.0, 0.0, 14.0);
  const auto white = MeansWhere(phantom, 15.0, 1000.0, 24.0, 31.0);
  const auto grey = MeansWhere(phantom, 15.0, 1000.0, 35.0, 39.0);
  const auto skull = MeansWhere(phantom, -1.0, 1000.0, 1200.0, 5000.0);
  std::cout << "inia seed 3 means (MR, PET, count): CSF " << csf.mr << " " << csf.pet << " " << csf.count << ", white "
            << white.mr << " " << white.pet << " " << white.count << ", grey " << grey.mr << " " << grey.pet << " "
            << grey.count << ", skull " << skull.mr << " " << skull.count << "\n";
  for (const auto * m : { &csf, &white, &grey, &skull })
  {
    EXPECT_GT(m->count, 200u);
  }
  EXPECT_GT(csf.mr, 1.3 * white.mr) << "CSF " << csf.mr << ", white " << white.mr;
  EXPECT_LT(skull.mr, 0.5 * white.mr) << "bone " << skull.mr;
  EXPECT_GT(white.pet, 1.2 * grey.pet) << "white " << white.pet << ", grey " << grey.pet;
}

namespace
{
std::string
ReadText(const fs::path & path)
{
  std::ifstream      in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

/** The mean and standard deviation of the values in a box of voxels, and the correlation of neighbours along x. */
struct BoxStatistics
{
  double mean{ 0 };
  double sd{ 0 };
  double neighbourCorrelation{ 0 };
};

BoxStatistics
StatisticsOfBox(const tsallis::PhantomImageType * image, const itk::Index<3> & first, const itk::Size<3> & size)
{
  double      sum = 0.0;
  double      sum2 = 0.0;
  double      sumProduct = 0.0;
  std::size_t count = 0;
  std::size_t pairs = 0;
  for (itk::IndexValueType z = first[2]; z < first[2] + static_cast<itk::IndexValueType>(size[2]); ++z)
  {
    for (itk::IndexValueType y = first[1]; y < first[1] + static_cast<itk::IndexValueType>(size[1]); ++y)
    {
      for (itk::IndexValueType x = first[0]; x < first[0] + static_cast<itk::IndexValueType>(size[0]); ++x)
      {
        const double v = image->GetPixel({ { x, y, z } });
        sum += v;
        sum2 += v * v;
        ++count;
      }
    }
  }
  BoxStatistics s;
  s.mean = sum / static_cast<double>(count);
  s.sd = std::sqrt(std::max(0.0, sum2 / static_cast<double>(count) - s.mean * s.mean));
  for (itk::IndexValueType z = first[2]; z < first[2] + static_cast<itk::IndexValueType>(size[2]); ++z)
  {
    for (itk::IndexValueType y = first[1]; y < first[1] + static_cast<itk::IndexValueType>(size[1]); ++y)
    {
      for (itk::IndexValueType x = first[0]; x + 1 < first[0] + static_cast<itk::IndexValueType>(size[0]); ++x)
      {
        sumProduct += (image->GetPixel({ { x, y, z } }) - s.mean) * (image->GetPixel({ { x + 1, y, z } }) - s.mean);
        ++pairs;
      }
    }
  }
  s.neighbourCorrelation = sumProduct / static_cast<double>(pairs) / std::max(1e-12, s.sd * s.sd);
  return s;
}
} // namespace

// A data directory with the T1 but without the brain mask.
TEST(TsallisCorpusPhantomNames, ItkHeadMissingMaskNamesThePackage)
{
  ExpectMissingInputNamesThePackage("itk-head",
                                    fs::path(TSALLIS_ITK_EXAMPLES_DATA) / "KmeansTest_T1UCharRaw.nii.gz",
                                    "KmeansTest_T1RawSkullStrip.nii.gz",
                                    "insighttoolkit5-examples");
}

TEST_F(TsallisCorpusPhantoms, ItkHeadGrids)
{
  TSALLIS_NEED_TEMPLATES("itk-head");
  const auto & head = Get("itk-head");
  EXPECT_EQ(head.extension, ".mhd");
  EXPECT_EQ(head.rireMr, "MR_PD");
  for (const auto * m : { &head.mr, &head.ct, &head.pet })
  {
    EXPECT_EQ(m->image->GetLargestPossibleRegion().GetSize(), m->geometry.size) << m->name;
    EXPECT_LT(m->image->GetOrigin().EuclideanDistanceTo(m->geometry.origin), 1e-9) << m->name;
    // Every grid is centred on the scanner's origin; the poses place the head.
    EXPECT_LT(m->geometry.Centre().EuclideanDistanceTo(itk::Point<double, 3>()), 1e-9) << m->name;
    for (unsigned int d = 0; d < 3; ++d)
    {
      EXPECT_EQ(m->image->GetSpacing()[d], m->geometry.spacing[d]) << m->name;
    }
  }
  // A sagittal 2D MR: 256 x 256 x 34 of 0.94 x 0.94 mm every 4 mm; rows along +y, columns along -z, slices along +x
  // (the slab's axis is the head's left-right axis, not its foot-head axis).
  EXPECT_EQ(head.mr.geometry.size, (itk::Size<3>{ { 256, 256, 34 } }));
  EXPECT_EQ(head.mr.image->GetSpacing()[0], 0.94);
  EXPECT_EQ(head.mr.image->GetSpacing()[2], 4.0);
  itk::Matrix<double, 3, 3> sagittal;
  sagittal.Fill(0.0);
  sagittal(1, 0) = 1.0;
  sagittal(2, 1) = -1.0;
  sagittal(0, 2) = 1.0;
  EXPECT_EQ(head.mr.image->GetDirection().GetVnlMatrix(), sagittal.GetVnlMatrix());
  // A thin-pixel CT of 512 x 512 x 56 at 0.45 x 0.45 x 2 mm: 112 mm of the head; the older scanner's brain PET.
  EXPECT_EQ(head.ct.geometry.size, (itk::Size<3>{ { 512, 512, 56 } }));
  EXPECT_EQ(head.ct.image->GetSpacing()[0], 0.45);
  EXPECT_EQ(head.ct.image->GetSpacing()[2], 2.0);
  EXPECT_EQ(head.pet.geometry.size, (itk::Size<3>{ { 128, 128, 63 } }));
  EXPECT_EQ(head.pet.image->GetSpacing()[1], 2.06);
  EXPECT_EQ(head.pet.image->GetSpacing()[2], 2.425);
  for (const auto * m : { &head.ct, &head.pet })
  {
    EXPECT_EQ(m->image->GetDirection(), m->image->GetDirection().GetIdentity()) << m->name;
  }
  // Partial coverage: the CT covers 112 mm of a head taller than that, the MR 136 mm of its width.
  const auto json = tsallis::DescribeCorpusPhantom(head).Dump(0);
  EXPECT_NE(json.find("\"file\":\"mr.mhd\""), std::string::npos) << json.substr(0, 400);
  EXPECT_NE(json.find("\"tissue_model\":\"soft posteriors"), std::string::npos);
  EXPECT_NE(json.find("tsallisItkHeadPhantom.h"), std::string::npos);
}

TEST_F(TsallisCorpusPhantoms, ItkHeadToolWritesDetachedMetaImagesThatItkReadsBack)
{
  TSALLIS_NEED_TEMPLATES("itk-head");
  const auto &   head = Get("itk-head");
  const fs::path dir = fs::temp_directory_path() / ("tsallis-itk-head-tool-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::string command = std::string("'") + TSALLIS_TOOL + "' phantom --generator itk-head --seed 3 --no-noise " +
                              "--itk-data '" + TSALLIS_ITK_EXAMPLES_DATA + "' --out '" + dir.string() + "' > '" +
                              dir.string() + ".log' 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << ReadText(dir.string() + ".log");
  // Exactly the files the tool names, no temporary one left.
  std::vector<std::string> names;
  for (const auto & entry : fs::directory_iterator(dir))
  {
    names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names,
            (std::vector<std::string>{ "README.md",
                                       "ct.mhd",
                                       "ct.zraw",
                                       "ct_truth.tfm",
                                       "ct_truth_rire.txt",
                                       "mr.mhd",
                                       "mr.zraw",
                                       "pet.mhd",
                                       "pet.zraw",
                                       "pet_truth.tfm",
                                       "pet_truth_rire.txt",
                                       "phantom.json" }));
  for (const auto * m : { &head.mr, &head.ct, &head.pet })
  {
    const fs::path    header = dir / (m->name + ".mhd");
    const std::string text = ReadText(header);
    EXPECT_NE(text.find("ElementDataFile = " + m->name + ".zraw"), std::string::npos) << text;
    EXPECT_NE(text.find("CompressedData = True"), std::string::npos) << text;
    // ITK reads the same grid and, the seed and noise being the same, the same values (float data, lossless).
    const auto read = tsallis::ReadImage<3>(header.string());
    EXPECT_EQ(read->GetLargestPossibleRegion().GetSize(), m->geometry.size) << m->name;
    EXPECT_LT(read->GetOrigin().EuclideanDistanceTo(m->geometry.origin), 1e-6) << m->name;
    for (unsigned int r = 0; r < 3; ++r)
    {
      EXPECT_NEAR(read->GetSpacing()[r], m->geometry.spacing[r], 1e-9) << m->name;
      for (unsigned int c = 0; c < 3; ++c)
      {
        EXPECT_NEAR(read->GetDirection()(r, c), m->geometry.direction(r, c), 1e-9) << m->name;
      }
    }
    const auto * a = read->GetBufferPointer();
    EXPECT_TRUE(std::equal(a, a + read->GetPixelContainer()->Size(), m->image->GetBufferPointer())) << m->name;
  }
  // The truths read back (ITK's transform reader) as the same maps; the RIRE files hold the moving image's corners
  // (read back from the .mhd) and their positions in MR space, the inverse truth's images of them.
  for (const auto * moving : { &head.ct, &head.pet })
  {
    const auto & truth = moving == &head.ct ? head.ctTruth : head.petTruth;
    const auto   read = tsallis::ReadTransform((dir / (moving->name + "_truth.tfm")).string());
    const auto * transform = dynamic_cast<const itk::Transform<double, 3, 3> *>(read.GetPointer());
    ASSERT_NE(transform, nullptr) << moving->name;
    const auto rire = tsallis::ReadRireTransformation((dir / (moving->name + "_truth_rire.txt")).string());
    EXPECT_EQ(rire.to, "MR_PD");
    const auto image = tsallis::ReadImage<3>((dir / (moving->name + ".mhd")).string());
    const auto corners = tsallis::RireCornerPoints(image);
    for (unsigned int c = 0; c < 8; ++c)
    {
      EXPECT_LT(rire.points[c].EuclideanDistanceTo(corners[c]), 1e-3) << moving->name << " corner " << c;
      // newPoints in MR space: the truth maps them back onto the corners.
      EXPECT_LT(truth->TransformPoint(rire.newPoints[c]).EuclideanDistanceTo(corners[c]), 1e-3) << moving->name;
      EXPECT_LT(transform->TransformPoint(rire.newPoints[c]).EuclideanDistanceTo(corners[c]), 1e-3) << moving->name;
    }
  }
  EXPECT_NE(ReadText(dir / "README.md").find("mr.zraw"), std::string::npos);
  fs::remove_all(dir);
  fs::remove(dir.string() + ".log");
  // --itk-data is the generator itk-head's only; --colin is not its.
  for (const std::string wrong :
       { " --generator inia --itk-data /tmp", " --generator itk-head --colin /tmp/ch2.nii.gz" })
  {
    const std::string usage =
      std::string("'") + TSALLIS_TOOL + "' phantom --out '" + dir.string() + "'" + wrong + " > /dev/null 2>&1";
    const int status = std::system(usage.c_str());
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 2) << usage;
  }
  EXPECT_FALSE(fs::exists(dir));
}

TEST_F(TsallisCorpusPhantoms, ItkHeadDeterministicPerSeedAndPosesInRange)
{
  TSALLIS_NEED_TEMPLATES("itk-head");
  const auto & phantom = Get("itk-head");
  const auto   again = tsallis::SynthesiseCorpusPhantom("itk-head", DataDirectory("itk-head"), 3, false);
  EXPECT_EQ(again.ctTruth->GetParameters(), phantom.ctTruth->GetParameters());
  EXPECT_EQ(again.petTruth->GetParameters(), phantom.petTruth->GetParameters());
  for (const auto & [a, b] : { std::make_pair(again.mr.image, phantom.mr.image),
                               std::make_pair(again.ct.image, phantom.ct.image),
                               std::make_pair(again.pet.image, phantom.pet.image) })
  {
    const auto * p = a->GetBufferPointer();
    EXPECT_TRUE(std::equal(p, p + a->GetPixelContainer()->Size(), b->GetBufferPointer()));
  }
  const auto other = tsallis::SynthesiseCorpusPhantom("itk-head", DataDirectory("itk-head"), 4, true);
  EXPECT_NE(other.ctTruth->GetParameters(), phantom.ctTruth->GetParameters());
  EXPECT_NE(other.petTruth->GetParameters(), phantom.petTruth->GetParameters());
  for (const auto * m : { &other.mr, &other.ct, &other.pet, &phantom.mr, &phantom.ct, &phantom.pet })
  {
    for (unsigned int k = 0; k < 3; ++k)
    {
      EXPECT_LE(std::abs(m->rotationDegrees[k]), 12.0) << m->name;
      // 12 mm per axis; the MR's sagittal slab up to 10 mm more along x, the CT's coverage up to 25 mm along z.
      const double limit = (k == 0 && m->name == "mr") ? 22.0 : (k == 2 && m->name == "ct") ? 37.0 : 12.0;
      EXPECT_LE(std::abs(m->translationMm[k]), limit) << m->name << " " << k;
    }
  }
  // Poisson counts with the randoms floor subtracted: (value + 0.2) x 8 is a whole number of counts, and the
  // background (the floor's counts only) goes below zero.
  const auto * p = other.pet.image->GetBufferPointer();
  const auto   n = other.pet.image->GetPixelContainer()->Size();
  std::size_t  negative = 0;
  float        lowest = 1e9f;
  for (std::size_t i = 0; i < n; ++i)
  {
    negative += p[i] < 0.0f ? 1 : 0;
    lowest = std::min(lowest, p[i]);
    if (i % 97 == 0)
    {
      EXPECT_NEAR((p[i] + 0.2) * 8.0, std::round((p[i] + 0.2) * 8.0), 1e-3) << p[i];
    }
  }
  EXPECT_NEAR(lowest, -0.2f, 1e-6);
  EXPECT_GT(static_cast<double>(negative) / n, 0.05);
  // The noise-free PET has no negative value.
  const auto * q = phantom.pet.image->GetBufferPointer();
  EXPECT_GE(*std::min_element(q, q + phantom.pet.image->GetPixelContainer()->Size()), 0.0f);
  // Low-dose CT noise in the air of a corner (40 x 40 voxels, every slice): sigma 30-40 HU, correlated between
  // neighbours in the slice (a Gaussian filter of sigma 0.7 mm on 0.45 mm pixels: about 0.85); the noise-free CT is
  // exactly -1000 HU there.
  const auto noisy = StatisticsOfBox(other.ct.image, { { 2, 2, 0 } }, { { 40, 40, 56 } });
  const auto clean = StatisticsOfBox(phantom.ct.image, { { 2, 2, 0 } }, { { 40, 40, 56 } });
  std::cout << "itk-head CT air: mean " << noisy.mean << " sd " << noisy.sd << " neighbour correlation "
            << noisy.neighbourCorrelation << "\n";
  EXPECT_NEAR(clean.mean, -1000.0, 1e-3);
  EXPECT_NEAR(clean.sd, 0.0, 1e-3);
  EXPECT_NEAR(noisy.mean, -1000.0, 3.0);
  EXPECT_GT(noisy.sd, 27.0);
  EXPECT_LT(noisy.sd, 43.0);
  EXPECT_GT(noisy.neighbourCorrelation, 0.7);
  EXPECT_LT(noisy.neighbourCorrelation, 0.95);
  // Rician MR noise: never negative.
  const auto * m = other.mr.image->GetBufferPointer();
  EXPECT_GE(*std::min_element(m, m + other.mr.image->GetPixelContainer()->Size()), 0.0f);
}

TEST_F(TsallisCorpusPhantoms, ItkHeadIntensityModel)
{
  TSALLIS_NEED_TEMPLATES("itk-head");
  const auto & phantom = Get("itk-head");
  // CT: air, the subject's skull (bone 1200-1600 HU, never above), some of it nearly pure.
  const CtCensus ct = CountCt(phantom.ct.image, 600.0f);
  std::cout << "itk-head seed 3 CT: bone > 600 HU " << ct.bone << ", air " << ct.air << ", highest " << ct.highest
            << "\n";
  EXPECT_GT(ct.bone, 0.01);
  EXPECT_GT(ct.air, 0.3);
  EXPECT_GE(ct.highest, 1000.0f);
  EXPECT_LE(ct.highest, 1600.0f);

  // Across the images through the truth (noise-free, coil profile kept), within 45 mm of the brain's centre (no
  // scalp there) and by the CT's values of this seed's tissues (grey and white +-1.5 HU): proton-density MR, the CSF
  // brighter than the white matter, the grey matter between them; FDG-like PET: the grey matter well above the white
  // matter and the CSF. The partial volumes of the posteriors blur the classes: a grey-CSF mixture can have white's
  // HU.
  const auto json = tsallis::DescribeCorpusPhantom(phantom).Dump(0);
  const auto number = [&json](const std::string & key, std::size_t from = 0) {
    const auto at = json.find(key, from);
    EXPECT_NE(at, std::string::npos) << key;
    return at == std::string::npos ? 0.0 : std::stod(json.substr(at + key.size(), 40));
  };
  const auto   hu = json.find("\"ct_hu\":{");
  const double ctCsf = number("\"csf\":", hu);
  const double ctGrey = number("\"grey\":", hu);
  const double ctWhite = number("\"white\":", hu);
  const auto   centreAt = json.find("\"brain_centre_mm\":[");
  ASSERT_NE(centreAt, std::string::npos);
  itk::Point<double, 3> brainCentre;
  {
    std::istringstream in(json.substr(centreAt + 19, 120));
    char               separator = 0;
    in >> brainCentre[0] >> separator >> brainCentre[1] >> separator >> brainCentre[2];
  }
  const auto inMr = phantom.mr.imageToModel->GetInverseTransform()->TransformPoint(brainCentre);
  // Nearly pure CSF is rare at the source's 2 x 2 x 3 mm: mostly CSF, up to 40 % of another tissue.
  const auto csf = MeansWhere(phantom, 15.0, 1000.0, ctCsf - 1.5, ctCsf + 0.4 * (ctWhite - ctCsf), &inMr, 45.0);
  const auto white = MeansWhere(phantom, 15.0, 1000.0, ctWhite - 1.5, ctWhite + 1.5, &inMr, 45.0);
  const auto grey = MeansWhere(phantom, 15.0, 1000.0, ctGrey - 1.5, ctGrey + 1.5, &inMr, 45.0);
  const auto skull = MeansWhere(phantom, -1.0, 1000.0, 800.0, 5000.0);
  std::cout << "itk-head seed 3 CT of CSF, grey, white " << ctCsf << " " << ctGrey << " " << ctWhite
            << "; means (MR, PET, count): CSF " << csf.mr << " " << csf.pet << " " << csf.count << ", white "
            << white.mr << " " << white.pet << " " << white.count << ", grey " << grey.mr << " " << grey.pet << " "
            << grey.count << ", bone " << skull.mr << " " << skull.count << "\n";
  for (const auto * m : { &csf, &white, &grey, &skull })
  {
    EXPECT_GT(m->count, 200u);
  }
  EXPECT_GT(csf.mr, 1.15 * white.mr) << "CSF " << csf.mr << ", white " << white.mr;
  EXPECT_GT(grey.mr, 1.08 * white.mr) << "grey " << grey.mr << ", white " << white.mr;
  EXPECT_LT(grey.mr, csf.mr) << "grey " << grey.mr << ", CSF " << csf.mr;
  EXPECT_LT(skull.mr, 0.5 * white.mr) << "bone " << skull.mr;
  EXPECT_GT(grey.pet, 1.4 * white.pet) << "grey " << grey.pet << ", white " << white.pet;
  // The CSF of the sulci lies next to the cortex: the PSF fills it with the grey matter's activity, to about the
  // white matter's level, but it stays below the grey matter.
  EXPECT_LT(csf.pet, 0.8 * grey.pet) << "CSF " << csf.pet << ", grey " << grey.pet;
  // The posterior loop coil: the white matter 40 mm behind the brain's centre (+y of the MR's frame, towards the
  // coil) brighter than 40 mm in front of it, by 1.2 to 1.3 at the drawn radius, distance and amplitude.
  auto behind = inMr;
  auto ahead = inMr;
  behind[1] += 40.0;
  ahead[1] -= 40.0;
  const auto whiteBehind = MeansWhere(phantom, 15.0, 1000.0, ctWhite - 1.5, ctWhite + 1.5, &behind, 25.0);
  const auto whiteAhead = MeansWhere(phantom, 15.0, 1000.0, ctWhite - 1.5, ctWhite + 1.5, &ahead, 25.0);
  std::cout << "itk-head seed 3 white matter MR 40 mm behind / ahead of the centre: " << whiteBehind.mr << " ("
            << whiteBehind.count << ") / " << whiteAhead.mr << " (" << whiteAhead.count << ")\n";
  EXPECT_GT(whiteBehind.count, 100u);
  EXPECT_GT(whiteAhead.count, 100u);
  EXPECT_GT(whiteBehind.mr, 1.1 * whiteAhead.mr);
  EXPECT_NE(json.find("\"grey_to_white\":3."), std::string::npos) << "grey:white 3-4";
  EXPECT_NE(json.find("\"psf\":\"0.8 G(core) + 0.2 G(2.5 core)"), std::string::npos);
}
