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
// Ground-truth 3D validation of the paper's pipeline (issue 3): the RIRE-like Colin27 phantom (tsallis phantom,
// seed 1) with its known poses, CT -> MR and PET -> MR registered with nmi exactly as `tsallis register` does, and
// the RIRE error at the 8 corners of the moving volume compared with the truth the phantom applied. Also: the
// Tsallis measures at q = 1 reproduce the Shannon ones bit for bit on the same 3D pair.
#include "tsallisArguments.h"
#include "tsallisCaptureRange.h"
#include "tsallisFiles.h"
#include "tsallisImageIO.h"
#include "tsallisPhantom.h"
#include "tsallisQualityCheck.h"
#include "tsallisRegistration.h"
#include "tsallisRire.h"

#include "itkMultiThreaderBase.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <sys/wait.h>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>

namespace
{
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

#define TSALLIS_NEED_PHANTOM()                                                                                         \
  if (s_Phantom == nullptr)                                                                                            \
  {                                                                                                                    \
    if (DataRequired())                                                                                                \
    {                                                                                                                  \
      FAIL() << "missing test data " << s_Missing;                                                                     \
    }                                                                                                                  \
    GTEST_SKIP() << "missing test data " << s_Missing;                                                                 \
  }

constexpr unsigned int phantomSeed = 1; // the pair of `tsallis phantom --seed 1` and utilities/compare-peers.sh

tsallis::RegistrationOptions
PaperOptions(const std::string & metric)
{
  tsallis::RegistrationOptions options; // 64 bins, Euler, levels 6, 3, 1.5 mm, final step 1.5/256 mm, cubic voxels
  options.metric = metric;
  return options;
}

tsallis::CornerErrors
MovingCornerErrors(const tsallis::RegistrationResult & result, const tsallis::PhantomTransformType * truth,
                   const tsallis::PhantomImageType * moving)
{
  const auto * found = dynamic_cast<const tsallis::RireTransformType *>(result.transform.GetPointer());
  if (found == nullptr)
  {
    throw std::runtime_error("the result is not a 3D transform");
  }
  return tsallis::CornerErrorsBetweenTransforms(truth, found, moving);
}

itk::Point<double, 3>
Centre(const tsallis::PhantomImageType * image)
{
  itk::ContinuousIndex<double, 3> index;
  for (unsigned int d = 0; d < 3; ++d)
  {
    index[d] =
      image->GetLargestPossibleRegion().GetIndex()[d] + 0.5 * (image->GetLargestPossibleRegion().GetSize()[d] - 1.0);
  }
  itk::Point<double, 3> centre;
  image->TransformContinuousIndexToPhysicalPoint(index, centre);
  return centre;
}

/** The pipeline's start without an initial transform: centres aligned, no rotation. */
tsallis::PhantomTransformType::Pointer
CentresAligned(const tsallis::PhantomImageType * fixed, const tsallis::PhantomImageType * moving)
{
  auto transform = tsallis::PhantomTransformType::New();
  transform->SetCenter(Centre(fixed));
  transform->SetTranslation(Centre(moving) - Centre(fixed));
  return transform;
}

void
Report(const std::string & what, const tsallis::RegistrationResult & result, const tsallis::CornerErrors * errors)
{
  std::cout << "[validation] " << what << ": " << result.seconds << " s, " << result.metricEvaluations
            << " evaluations";
  if (errors != nullptr)
  {
    std::cout << ", corner error mean " << errors->mean << " mm, max " << errors->max << " mm";
  }
  std::cout << ", parameters";
  for (double p : result.parameters)
  {
    std::cout << ' ' << p;
  }
  std::cout << std::endl;
  ::testing::Test::RecordProperty(what + "_seconds", std::to_string(result.seconds));
}
} // namespace

class TsallisValidation : public ::testing::Test
{
protected:
  static void
  SetUpTestSuite()
  {
    const std::string colin = TSALLIS_COLIN27;
    const std::string brain = tsallis::BrainMaskPathFor(colin);
    s_Missing = !Exists(colin) ? colin : !Exists(brain) ? brain : std::string();
    if (s_Missing.empty())
    {
      const tsallis::TissueModel model = tsallis::BuildTissueModel(colin);
      tsallis::PhantomOptions    options;
      options.seed = phantomSeed;
      options.makeLabels = false; // as `tsallis phantom` without --labels
      s_Phantom = std::make_unique<tsallis::Phantom>(tsallis::SynthesisePhantom(model, options));
    }
  }
  static void
  TearDownTestSuite()
  {
    s_Phantom.reset();
  }

  static tsallis::RegistrationResult
  RegisterCt(const std::string & metric)
  {
    return tsallis::RegisterImages<3>(s_Phantom->mr.image, s_Phantom->ct.image, PaperOptions(metric));
  }

  static std::unique_ptr<tsallis::Phantom> s_Phantom;
  static std::string                       s_Missing;
};
std::unique_ptr<tsallis::Phantom> TsallisValidation::s_Phantom;
std::string                       TsallisValidation::s_Missing;

// CT -> MR with nmi: the moving (CT) corners within 1 mm of where the phantom's truth puts them.
TEST_F(TsallisValidation, CtToMrNmiWithinOneMillimetreAtTheMovingCorners)
{
  TSALLIS_NEED_PHANTOM();
  const auto result = RegisterCt("nmi");
  const auto errors = MovingCornerErrors(result, s_Phantom->ctTruth, s_Phantom->ct.image);
  Report("ct_nmi", result, &errors);
  EXPECT_LT(errors.mean, 1.0);
  EXPECT_EQ(result.transformClass, "Euler3DTransform");
  // The start (centres aligned, no rotation) is far off: the test measures the registration, not the start.
  const auto start = CentresAligned(s_Phantom->mr.image, s_Phantom->ct.image);
  EXPECT_GT(tsallis::CornerErrorsBetweenTransforms(s_Phantom->ctTruth, start, s_Phantom->ct.image).mean, 5.0);
}

// PET -> MR with nmi and resolution matching (MR blurred to the PET's 8.5 mm, as `tsallis register --fixed-fwhm mr
// --moving-fwhm pet`): the PET corners within 2 mm.
TEST_F(TsallisValidation, PetToMrNmiWithResolutionMatchingWithinTwoMillimetres)
{
  TSALLIS_NEED_PHANTOM();
  auto options = PaperOptions("nmi");
  options.fixedFWHM = 1.0;  // mr
  options.movingFWHM = 8.5; // pet
  const auto result = tsallis::RegisterImages<3>(s_Phantom->mr.image, s_Phantom->pet.image, options);
  const auto errors = MovingCornerErrors(result, s_Phantom->petTruth, s_Phantom->pet.image);
  Report("pet_nmi_matched", result, &errors);
  EXPECT_LT(errors.mean, 2.0);
}

// q = 1 is Shannon: mit:1.0 and mi, nmit:1.0 and nmi give the same final parameters bit for bit on the 3D CT pair
// (the whole run, every metric evaluation and every hill-climbing decision, must coincide).
namespace
{
void
ExpectSameRegistration(const tsallis::RegistrationResult & shannon, const tsallis::RegistrationResult & tsallis1)
{
  ASSERT_EQ(shannon.parameters.size(), 6u);
  ASSERT_EQ(tsallis1.parameters.size(), shannon.parameters.size());
  for (std::size_t i = 0; i < shannon.parameters.size(); ++i)
  {
    EXPECT_EQ(tsallis1.parameters[i], shannon.parameters[i]) << "parameter " << i;
  }
  EXPECT_EQ(tsallis1.fixedParameters, shannon.fixedParameters);
  EXPECT_EQ(tsallis1.finalValue, shannon.finalValue);
  EXPECT_EQ(tsallis1.metricEvaluations, shannon.metricEvaluations);
}
} // namespace

TEST_F(TsallisValidation, MitAtQOneIsMiBitForBit)
{
  TSALLIS_NEED_PHANTOM();
  const auto shannon = RegisterCt("mi");
  const auto tsallis1 = RegisterCt("mit:1.0");
  Report("ct_mi", shannon, nullptr);
  Report("ct_mit1", tsallis1, nullptr);
  ExpectSameRegistration(shannon, tsallis1);
}

TEST_F(TsallisValidation, NmitAtQOneIsNmiBitForBit)
{
  TSALLIS_NEED_PHANTOM();
  const auto shannon = RegisterCt("nmi");
  const auto tsallis1 = RegisterCt("nmit:1.0");
  Report("ct_nmi", shannon, nullptr);
  Report("ct_nmit1", tsallis1, nullptr);
  ExpectSameRegistration(shannon, tsallis1);
}

// The QA verdict (issue 28) on results the truth labels. The start is the capture-range study's start 0 of level
// 30 (30 mm and 30 degrees off the truth, seed 1) at full field of view, registered with the fast preset as
// `tsallis capture-range --preset fast --qa` does: MI fails from it (the truth says so), NMI succeeds.
namespace
{
struct QaCase
{
  tsallis::RegistrationResult registration;
  tsallis::QualityCheckResult qa;
  double                      error{ 0.0 };
};

tsallis::CaptureStart
FarStart(const tsallis::Phantom & phantom)
{
  return tsallis::DrawCaptureStart(phantom.ctTruth, tsallis::CaptureImageCentre(phantom.mr.image), 30.0, 0, 1);
}

tsallis::RegistrationOptions
FastOptions(const std::string & metric)
{
  // The preset as the tool reads it.
  tsallis::ArgumentParser parser("test", "");
  tsallis::AddScheduleOptions(parser, "levels");
  parser.Parse(std::vector<std::string>{ "--preset", "fast" });
  tsallis::RegistrationOptions options;
  tsallis::ReadScheduleOptions(parser, "levels", options);
  options.metric = metric;
  EXPECT_EQ(tsallis::ScheduleName(options), "fast");
  return options;
}

QaCase
RegisterAndCheck(const tsallis::Phantom & phantom, const std::string & metric)
{
  QaCase     c;
  const auto start = FarStart(phantom);
  const auto options = FastOptions(metric);
  c.registration =
    tsallis::RegisterImages<3>(phantom.mr.image, phantom.ct.image, options, start.transform.GetPointer());
  c.error = MovingCornerErrors(c.registration, phantom.ctTruth, phantom.ct.image).mean;
  tsallis::QualityCheckOptions check;
  check.enabled = true;
  c.qa = tsallis::CheckRegistration<3>(phantom.mr.image, options, c.registration, check);
  std::cout << "[qa] " << metric << ": corner error " << c.error << " mm, verdict " << c.qa.verdict << " ("
            << c.qa.reason << "), spread " << c.qa.spreadMm << " mm, gap " << c.qa.similarityGap << ", "
            << c.qa.disagreements << " disagreeing, check " << c.qa.seconds << " s against " << c.registration.seconds
            << " s" << std::endl;
  return c;
}

std::string
Quoted(const std::string & text)
{
  return "'" + text + "'";
}
} // namespace

TEST_F(TsallisValidation, QaFlagsMiFromAFarStartAndPassesNmi)
{
  TSALLIS_NEED_PHANTOM();
  const auto mi = RegisterAndCheck(*s_Phantom, "mi");
  EXPECT_GT(mi.error, 10.0) << "the known failure is no longer one: choose another";
  EXPECT_EQ(mi.qa.verdict, "suspect");
  EXPECT_FALSE(mi.qa.reason.empty());
  EXPECT_GT(mi.qa.spreadMm, 10.0);
  EXPECT_EQ(mi.qa.distancesMm.size(), 4u);

  const auto nmi = RegisterAndCheck(*s_Phantom, "nmi");
  EXPECT_LT(nmi.error, 2.0) << "the known success is no longer one";
  EXPECT_EQ(nmi.qa.verdict, "pass");
  EXPECT_TRUE(nmi.qa.reason.empty());
  EXPECT_LT(nmi.qa.spreadMm, 10.0);
  EXPECT_EQ(nmi.qa.disagreements, 0u);
  EXPECT_LT(nmi.qa.referenceDriftMm, 10.0);
}

// The verdict and its evidence do not depend on the number of threads (the histograms are integer counts).
TEST_F(TsallisValidation, QaEvidenceIsTheSameForOneAndTwoThreads)
{
  TSALLIS_NEED_PHANTOM();
  const int threads = itk::MultiThreaderBase::GetGlobalDefaultNumberOfThreads();
  itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(1);
  const auto one = RegisterAndCheck(*s_Phantom, "mi");
  itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(2);
  const auto two = RegisterAndCheck(*s_Phantom, "mi");
  itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(threads);
  EXPECT_EQ(one.registration.parameters, two.registration.parameters);
  EXPECT_EQ(one.qa.verdict, two.qa.verdict);
  EXPECT_EQ(one.qa.reason, two.qa.reason);
  EXPECT_EQ(one.qa.spreadMm, two.qa.spreadMm);
  EXPECT_EQ(one.qa.similarityGap, two.qa.similarityGap);
  EXPECT_EQ(one.qa.referenceDriftMm, two.qa.referenceDriftMm);
  EXPECT_EQ(one.qa.disagreements, two.qa.disagreements);
  EXPECT_EQ(one.qa.betterRestarts, two.qa.betterRestarts);
  EXPECT_EQ(one.qa.distancesMm, two.qa.distancesMm);
  EXPECT_EQ(one.qa.gaps, two.qa.gaps);
  EXPECT_EQ(one.qa.metricEvaluations, two.qa.metricEvaluations);
  // Without the times, the restarts' records are the same text.
  auto withoutTimes = [](tsallis::Json details) {
    std::string text = details.Dump(0);
    std::string out;
    for (std::size_t i = 0; i < text.size();)
    {
      const auto at = text.find("\"seconds\":", i);
      if (at == std::string::npos)
      {
        out += text.substr(i);
        break;
      }
      out += text.substr(i, at - i);
      i = text.find_first_of(",}", at);
    }
    return out;
  };
  EXPECT_EQ(withoutTimes(one.qa.details), withoutTimes(two.qa.details));
}

// --fail-on-suspect: exit status 3 for the failure, 0 for the success; the transform and the JSON are written in
// both cases, the JSON with the verdict.
TEST_F(TsallisValidation, FailOnSuspectExitsThreeOnTheFailureAndZeroOnTheSuccess)
{
  TSALLIS_NEED_PHANTOM();
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(testing::TempDir()) / "tsallis-qa-exit";
  fs::remove_all(dir);
  fs::create_directories(dir);
  tsallis::WriteImage<3>(s_Phantom->mr.image, (dir / "mr.nii.gz").string());
  tsallis::WriteImage<3>(s_Phantom->ct.image, (dir / "ct.nii.gz").string());
  tsallis::WriteTransform(FarStart(*s_Phantom).transform.GetPointer(), (dir / "start.tfm").string());
  for (const auto & [metric, expected] : { std::pair<std::string, int>{ "mi", 3 }, { "nmi", 0 } })
  {
    const fs::path    json = dir / (metric + ".json");
    const std::string command = Quoted(TSALLIS_TOOL) + " register --fixed " + Quoted((dir / "mr.nii.gz").string()) +
                                " --moving " + Quoted((dir / "ct.nii.gz").string()) + " --initial-transform " +
                                Quoted((dir / "start.tfm").string()) + " --metric " + metric +
                                " --preset fast --fail-on-suspect --output-transform " +
                                Quoted((dir / (metric + ".tfm")).string()) + " --output-json " + Quoted(json.string()) +
                                " > " + Quoted((dir / (metric + ".out")).string()) + " 2>&1";
    const int status = std::system(command.c_str());
    ASSERT_TRUE(WIFEXITED(status)) << command;
    EXPECT_EQ(WEXITSTATUS(status), expected) << command;
    EXPECT_TRUE(fs::exists(dir / (metric + ".tfm")));
    const std::string text = tsallis::ReadTextFile(json.string());
    EXPECT_NE(text.find(expected == 3 ? "\"verdict\": \"suspect\"" : "\"verdict\": \"pass\""), std::string::npos)
      << text;
    const std::string out = tsallis::ReadTextFile((dir / (metric + ".out")).string());
    EXPECT_NE(out.find(expected == 3 ? "QA verdict: suspect" : "QA verdict: pass"), std::string::npos) << out;
  }
}
