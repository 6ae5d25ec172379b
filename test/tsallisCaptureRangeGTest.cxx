/*=========================================================================
 *  Tests of the capture-range study (experiment 2) on a small synthetic 3D
 *  pair with a known rigid truth: output structure, resume, shards, the
 *  starts' geometry, truncation, and q = 1 measures equal to Shannon bit for bit.
 *  They do not test the paper's empirical findings.
 *=========================================================================*/
#include "tsallisCaptureRange.h"
#include "tsallisCommon.h"
#include "tsallisFigureLayouts.h"
#include "tsallisFigures.h"
#include "tsallisQualityValidation.h"
#include "tsallisReport.h"

#include "itkEuler3DTransform.h"
#include "itkImageRegionIteratorWithIndex.h"

#include "gtest/gtest.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <tuple>
#include <unistd.h>

namespace fs = std::filesystem;
using tsallis::CaptureImageType;

namespace
{
fs::path
ScratchDirectory(const std::string & name)
{
  const fs::path dir = fs::temp_directory_path() / ("tsallisCaptureRangeGTest-" + std::to_string(::getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

/** The model: head ellipsoid with a "skull" shell, a brain and two blobs; label 0..4. */
int
ModelLabel(const itk::Point<double, 3> & p)
{
  auto e = [&](double cx, double cy, double cz, double ax, double ay, double az) {
    const double x = (p[0] - cx) / ax;
    const double y = (p[1] - cy) / ay;
    const double z = (p[2] - cz) / az;
    return x * x + y * y + z * z;
  };
  if (e(0, 0, 0, 38, 44, 26) > 1.0)
  {
    return 0;
  }
  if (e(0, 0, 0, 32, 38, 21) > 1.0)
  {
    return 1;
  }
  if (e(-12, 10, 4, 9, 12, 7) <= 1.0)
  {
    return 3;
  }
  if (e(14, -8, -3, 7, 9, 8) <= 1.0)
  {
    return 4;
  }
  return 2;
}

CaptureImageType::Pointer
MakeImage(const std::array<double, 5> & values, const itk::Euler3DTransform<double> * imageToModel)
{
  auto                         image = CaptureImageType::New();
  CaptureImageType::SizeType   size{ { 48, 52, 20 } };
  CaptureImageType::RegionType region;
  region.SetSize(size);
  image->SetRegions(region);
  const double spacing[3] = { 2.0, 2.0, 3.0 };
  image->SetSpacing(spacing);
  CaptureImageType::PointType origin;
  for (unsigned int d = 0; d < 3; ++d)
  {
    origin[d] = -0.5 * (size[d] - 1) * spacing[d] + 1.5 * d;
  }
  image->SetOrigin(origin);
  image->Allocate();
  for (itk::ImageRegionIteratorWithIndex<CaptureImageType> it(image, region); !it.IsAtEnd(); ++it)
  {
    itk::Point<double, 3> p;
    image->TransformIndexToPhysicalPoint(it.GetIndex(), p);
    // Smooth the labels a little by averaging 8 sub-samples, so the pyramid has gradients to climb.
    double sum = 0.0;
    for (int s = 0; s < 8; ++s)
    {
      itk::Point<double, 3> q = p;
      q[0] += (s & 1 ? 0.5 : -0.5);
      q[1] += (s & 2 ? 0.5 : -0.5);
      q[2] += (s & 4 ? 0.75 : -0.75);
      sum += values[ModelLabel(imageToModel->TransformPoint(q))];
    }
    it.Set(static_cast<float>(sum / 8.0));
  }
  return image;
}

struct Pair
{
  CaptureImageType::Pointer              fixed;
  CaptureImageType::Pointer              moving;
  itk::Euler3DTransform<double>::Pointer truth; // fixed -> moving
};

const Pair &
GetPair()
{
  static Pair pair = [] {
    Pair p;
    auto identity = itk::Euler3DTransform<double>::New();
    p.fixed = MakeImage({ 0.0, 30.0, 80.0, 120.0, 55.0 }, identity);
    // Moving physical y shows model point W(y); truth = W^{-1} (fixed = model frame).
    auto w = itk::Euler3DTransform<double>::New();
    w->SetRotation(0.05, -0.03, 0.08);
    itk::Euler3DTransform<double>::OutputVectorType t;
    t[0] = 3.0;
    t[1] = -2.0;
    t[2] = 1.5;
    w->SetTranslation(t);
    p.moving = MakeImage({ 0.0, 200.0, 40.0, 20.0, 90.0 }, w); // non-monotone intensity map
    p.truth = itk::Euler3DTransform<double>::New();
    w->GetInverse(p.truth);
    return p;
  }();
  return pair;
}

tsallis::CaptureRangeOptions
SmallOptions(const fs::path & dir)
{
  tsallis::CaptureRangeOptions o;
  o.outputDirectory = dir.string();
  o.starts = 3;
  o.levels = { 6.0 };
  o.fieldsOfView = tsallis::ParseCaptureFieldsOfView("0.75,1");
  o.measures = { "mi", "mit:1.0", "nmi", "nmit:1.0" };
  o.seed = 7;
  o.successMm = 2.0;
  o.registration.levels = { 8.0, 4.0 };
  o.registration.finalStepDivisor = 16.0;
  o.quiet = true;
  return o;
}

std::vector<std::string>
Lines(const std::string & path)
{
  std::vector<std::string> lines;
  std::ifstream            in(path);
  for (std::string line; std::getline(in, line);)
  {
    lines.push_back(line);
  }
  return lines;
}

std::size_t
Count(const std::string & text, char c)
{
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), c));
}

/** The lines of a Markdown text that belong to a table (start with '|'). */
std::vector<std::string>
TableLines(const std::string & markdown)
{
  std::vector<std::string> lines;
  std::istringstream       in(markdown);
  for (std::string line; std::getline(in, line);)
  {
    if (!line.empty() && line[0] == '|')
    {
      lines.push_back(line);
    }
  }
  return lines;
}

/** The cells of a Markdown table line, without the empty text before the first '|'. */
std::vector<std::string>
Cells(const std::string & line)
{
  std::vector<std::string> cells;
  std::stringstream        in(line);
  for (std::string cell; std::getline(in, cell, '|');)
  {
    cells.push_back(cell);
  }
  if (!cells.empty())
  {
    cells.erase(cells.begin());
  }
  return cells;
}

/** The main small study, run once. */
struct MainRun
{
  fs::path                              dir;
  tsallis::CaptureRangeSummary          first;
  std::vector<tsallis::CaptureRangeRow> rows;
  std::string                           table;
  std::string                           csv;
};

const MainRun &
GetMainRun()
{
  static MainRun run = [] {
    MainRun r;
    r.dir = ScratchDirectory("main");
    const auto & p = GetPair();
    r.first = tsallis::RunCaptureRangeStudy(p.fixed, p.moving, p.truth, SmallOptions(r.dir), nullptr);
    r.rows = tsallis::ReadCaptureRangeRows(r.dir.string());
    r.table = tsallis::ReadTextFile((r.dir / "capture_table.md").string());
    r.csv = tsallis::ReadTextFile((r.dir / "capture.csv").string());
    return r;
  }();
  return run;
}
} // namespace

TEST(TsallisCaptureRange, StartIsTruthComposedWithRotationAndTranslationOfTheLevel)
{
  const auto & p = GetPair();
  const auto   centre = tsallis::CaptureImageCentre(p.fixed);
  for (double level : { 10.0, 30.0 })
  {
    for (unsigned int s = 0; s < 4; ++s)
    {
      const auto start = tsallis::DrawCaptureStart(p.truth, centre, level, s, 3);
      // P = truth^{-1} o start must be a rotation by `level` degrees about the centre plus a translation of
      // `level` mm.
      auto inverse = itk::Euler3DTransform<double>::New();
      p.truth->GetInverse(inverse);
      const auto * st =
        dynamic_cast<const itk::MatrixOffsetTransformBase<double, 3, 3> *>(start.transform.GetPointer());
      ASSERT_NE(st, nullptr);
      const auto   m = inverse->GetMatrix() * st->GetMatrix();
      const double trace = m[0][0] + m[1][1] + m[2][2];
      EXPECT_NEAR(std::acos(std::max(-1.0, std::min(1.0, (trace - 1.0) / 2.0))) * 180.0 / M_PI, level, 1e-9);
      const auto pc = inverse->TransformPoint(start.transform->TransformPoint(centre));
      EXPECT_NEAR((pc - centre).GetNorm(), level, 1e-9);
      // Rotation axis = the drawn axis (R u = u).
      itk::Vector<double, 3> u;
      for (unsigned int d = 0; d < 3; ++d)
      {
        u[d] = start.axis[d];
      }
      EXPECT_NEAR((m * u - u).GetNorm(), 0.0, 1e-9);
      // Reproducible, and independent of other draws.
      const auto again = tsallis::DrawCaptureStart(p.truth, centre, level, s, 3);
      EXPECT_EQ(again.parameters, start.parameters);
      const auto other = tsallis::DrawCaptureStart(p.truth, centre, level, s + 1, 3);
      EXPECT_NE(other.parameters, start.parameters);
    }
  }
}

TEST(TsallisCaptureRange, TruncationKeepsPhysicalCoordinatesAndSlices)
{
  const auto &                p = GetPair();
  tsallis::CaptureFieldOfView fov;
  fov.fraction = 0.5;
  const auto t = tsallis::TruncateInPlane(p.fixed, fov);
  EXPECT_EQ(t->GetLargestPossibleRegion().GetSize()[0], 24u);
  EXPECT_EQ(t->GetLargestPossibleRegion().GetSize()[1], 26u);
  EXPECT_EQ(t->GetLargestPossibleRegion().GetSize()[2], 20u);
  CaptureImageType::IndexType i{ { 3, 5, 7 } };
  itk::Point<double, 3>       point;
  t->TransformIndexToPhysicalPoint(i, point);
  CaptureImageType::IndexType j;
  ASSERT_TRUE(p.fixed->TransformPhysicalPointToIndex(point, j));
  EXPECT_EQ(j[0], 15);
  EXPECT_EQ(j[1], 18);
  EXPECT_EQ(t->GetPixel(i), p.fixed->GetPixel(j));
  tsallis::CaptureFieldOfView mm;
  mm.widthMm = 41.0; // 20.5 columns of 2 mm, rounded half away from zero
  const auto w = tsallis::TruncateInPlane(p.fixed, mm);
  EXPECT_EQ(w->GetLargestPossibleRegion().GetSize()[0], 21u);
  EXPECT_EQ(w->GetLargestPossibleRegion().GetSize()[1], 21u);
}

TEST(TsallisCaptureRange, AutoThresholdAndLabels)
{
  auto         image = CaptureImageType::New();
  const double ct[3] = { 0.65, 0.65, 4.0 };
  image->SetSpacing(ct);
  EXPECT_EQ(tsallis::AutoCaptureSuccessThreshold(image), 2.0);
  const double pet[3] = { 2.59, 2.59, 8.0 };
  image->SetSpacing(pet);
  EXPECT_EQ(tsallis::AutoCaptureSuccessThreshold(image), 4.0);
  EXPECT_EQ(tsallis::CaptureMeasureLabel("mit:0.9"), "MIT 0.9");
  EXPECT_EQ(tsallis::CaptureMeasureLabel("nmi"), "NMI");
  // The paper's "Correlation" row is shown as both of its readings, each under its own name.
  EXPECT_EQ(tsallis::CaptureMeasureLabel("ecc"), "ECC");
  EXPECT_EQ(tsallis::CaptureMeasureLabel("ncc"), "NCC");
}

TEST(TsallisCaptureRange, DefaultMeasuresAndPresetAreRecorded)
{
  tsallis::CaptureRangeOptions options;
  ASSERT_TRUE(tsallis::ParseCaptureRangeArguments(
    { "--fixed", "f.nii", "--moving", "m.nii", "--truth", "t.tfm", "--out", "o" }, options, nullptr));
  EXPECT_EQ(options.measures,
            std::vector<std::string>(
              { "ecc", "ncc", "mi", "mit:0.9", "mit:1.0", "mit:1.1", "nmi", "nmit:0.9", "nmit:1.0", "nmit:1.1" }));
  EXPECT_EQ(tsallis::ScheduleName(options.registration), "paper");
  tsallis::CaptureRangeOptions fast;
  ASSERT_TRUE(tsallis::ParseCaptureRangeArguments(
    { "--fixed", "f.nii", "--moving", "m.nii", "--truth", "t.tfm", "--out", "o", "--preset", "fast" }, fast, nullptr));
  EXPECT_EQ(fast.registration.levels, std::vector<double>({ 4.0, 3.0 }));
  EXPECT_EQ(fast.registration.finalStepDivisor, 32.0);
  EXPECT_EQ(fast.registration.finalRefinementDivisor, 4.0);
  EXPECT_EQ(fast.registration.matchedBorderExclusion, 0.0);
  EXPECT_FALSE(fast.registration.blurToMatch);
  EXPECT_TRUE(fast.registration.quadratureResolution);
  EXPECT_EQ(tsallis::ScheduleName(fast.registration), "fast");
  EXPECT_EQ(options.registration.finalRefinementDivisor, 0.0);
  EXPECT_EQ(options.registration.matchedBorderExclusion, 0.0);
  EXPECT_FALSE(options.registration.quadratureResolution);
  // A fast study with the refinement switched off is no longer the fast preset.
  auto noRefinement = fast.registration;
  noRefinement.finalRefinementDivisor = 0.0;
  EXPECT_EQ(tsallis::ScheduleName(noRefinement), "custom");
  // Every row carries its schedule: the CSV round trip keeps it.
  tsallis::CaptureRangeRow row;
  row.measure = "nmi";
  row.fov = "TF1";
  row.fovSpec = "0.6";
  row.startParameters.assign(6, 0.0);
  row.preset = "fast";
  tsallis::CaptureRangeRow parsed;
  ASSERT_TRUE(tsallis::ParseCaptureRangeRow(tsallis::FormatCaptureRangeRow(row), parsed));
  EXPECT_EQ(parsed.preset, "fast");
  EXPECT_NE(tsallis::CaptureRangeCsvHeader().find(",preset"), std::string::npos);
}

// --qa: the QA columns follow the others; rows with and without them read back as written; the table counts the
// flagged failures and successes against the truth's labels; bad QA options are usage errors.
TEST(TsallisCaptureRange, QaColumnsRoundTripAndTheTableCountsFlaggedRows)
{
  const std::vector<std::string> base{ "--fixed", "f.nii", "--moving", "m.nii", "--truth", "t.tfm", "--out", "d" };
  auto                           arguments = base;
  for (const char * a : { "--qa",
                          "--qa-restarts",
                          "6",
                          "--qa-distance",
                          "7.5",
                          "--starts",
                          "2",
                          "--levels",
                          "30",
                          "--fov",
                          "1",
                          "--measures",
                          "mi" })
  {
    arguments.push_back(a);
  }
  tsallis::CaptureRangeOptions options;
  ASSERT_TRUE(tsallis::ParseCaptureRangeArguments(arguments, options));
  EXPECT_TRUE(options.quality.enabled);
  EXPECT_EQ(options.quality.restarts, 6u);
  EXPECT_EQ(options.quality.distanceMm, 7.5);
  EXPECT_EQ(options.quality.maximumDisagreements, 2u);
  const std::string header = tsallis::CaptureRangeCsvHeader(true);
  EXPECT_EQ(header.rfind(tsallis::CaptureRangeCsvHeader(false), 0), 0u);
  EXPECT_NE(header.find(",qa_verdict,"), std::string::npos);

  tsallis::CaptureRangeRow failure;
  failure.index = 0;
  failure.measure = "mi";
  failure.fov = "TF1";
  failure.fovSpec = "1";
  failure.level = 30.0;
  failure.startParameters.assign(6, 0.25);
  failure.finalParameters.assign(6, 0.5);
  failure.errorMean = 62.5;
  failure.hasQa = true;
  failure.qaVerdict = "suspect";
  failure.qaSpreadMm = 109.25;
  failure.qaGap = 0.0435;
  failure.qaDriftMm = 3.5;
  failure.qaDisagreements = 4;
  failure.qaBetter = 3;
  failure.qaSeconds = 4.75;
  failure.qaDistancesMm = { 70.5, std::nan(""), 50.25, 109.25 };
  failure.qaGaps = { 0.01, std::nan(""), -0.5, 0.0435 };
  tsallis::CaptureRangeRow parsed;
  ASSERT_TRUE(tsallis::ParseCaptureRangeRow(tsallis::FormatCaptureRangeRow(failure), parsed));
  EXPECT_TRUE(parsed.hasQa);
  EXPECT_EQ(parsed.qaVerdict, "suspect");
  EXPECT_EQ(parsed.qaSpreadMm, 109.25);
  EXPECT_EQ(parsed.qaDisagreements, 4u);
  EXPECT_EQ(parsed.qaBetter, 3u);
  ASSERT_EQ(parsed.qaDistancesMm.size(), 4u);
  EXPECT_EQ(parsed.qaDistancesMm[0], 70.5);
  EXPECT_TRUE(std::isnan(parsed.qaDistancesMm[1]));
  EXPECT_EQ(parsed.qaGaps[2], -0.5);
  EXPECT_EQ(tsallis::FormatCaptureRangeRow(parsed), tsallis::FormatCaptureRangeRow(failure));
  // A verdict that is not one is not a row.
  std::string bad = tsallis::FormatCaptureRangeRow(failure);
  bad.replace(bad.find(",suspect,"), 9, ",maybe,");
  EXPECT_FALSE(tsallis::ParseCaptureRangeRow(bad, parsed));

  auto success = failure;
  success.index = 1;
  success.start = 1;
  success.success = true;
  success.errorMean = 0.3;
  success.qaVerdict = "pass";
  const std::string table = tsallis::FormatCaptureRangeTable(options, { failure, success }, 2.0, "t");
  EXPECT_NE(table.find("1 of 1 failures flagged, 0 of 1 successes flagged"), std::string::npos) << table;
  EXPECT_NE(table.find("| 1/1, 0/1 |"), std::string::npos) << table;
  // Without --qa no QA table.
  failure.hasQa = success.hasQa = false;
  EXPECT_EQ(tsallis::FormatCaptureRangeTable(options, { failure, success }, 2.0, "t").find("QA verdict"),
            std::string::npos);

  for (const std::vector<std::string> & extra : std::vector<std::vector<std::string>>{ { "--qa-restarts", "0" },
                                                                                       { "--qa-perturbation", "0" },
                                                                                       { "--qa-perturbation", "91" },
                                                                                       { "--qa-distance", "-1" },
                                                                                       { "--qa-gap", "nan" },
                                                                                       { "--qa-disagreements", "65" } })
  {
    auto a = base;
    a.insert(a.end(), extra.begin(), extra.end());
    tsallis::CaptureRangeOptions o;
    EXPECT_THROW(tsallis::ParseCaptureRangeArguments(a, o), tsallis::UsageError) << extra[0] << " " << extra[1];
  }
}

// The QA validation of 'tsallis report': studies found under a directory, each row decided again from its recorded
// evidence, counted against the truth's labels per modality, and an ROC whose counts fall as the threshold grows.
TEST(TsallisCaptureRange, QaValidationDecidesTheRecordedEvidenceAgain)
{
  const fs::path root = ScratchDirectory("qa-validation");
  const double   nan = std::nan("");
  // rows: label (success), recorded verdict, drift, distances, gaps.
  struct Evidence
  {
    bool                success;
    const char *        verdict;
    double              drift;
    std::vector<double> distances;
    std::vector<double> gaps;
  };
  const auto writeStudy =
    [&](const std::string & name, const std::string & moving, const std::vector<Evidence> & e, bool qa) {
      const fs::path dir = root / name;
      fs::create_directories(dir);
      tsallis::WriteTextFile((dir / "capture_options.json").string(),
                             "{\n  \"study\": \"tsallis capture-range 2\",\n  \"moving\": \"/data/" + moving +
                               "\"\n}\n");
      std::string csv = tsallis::CaptureRangeCsvHeader(qa) + "\n";
      for (std::size_t i = 0; i < e.size(); ++i)
      {
        tsallis::CaptureRangeRow row;
        row.index = i;
        row.measure = i % 2 ? "nmi" : "mit:0.9";
        row.fov = "TF1";
        row.fovSpec = "1";
        row.level = 30.0;
        row.start = static_cast<unsigned int>(i);
        row.startParameters.assign(6, 0.0);
        row.finalParameters.assign(6, 0.0);
        row.success = e[i].success;
        row.errorMean = e[i].success ? 0.5 : 60.0;
        row.hasQa = qa;
        row.qaVerdict = e[i].verdict;
        row.qaDriftMm = e[i].drift;
        row.qaDistancesMm = e[i].distances;
        row.qaGaps = e[i].gaps;
        csv += tsallis::FormatCaptureRangeRow(row) + "\n";
      }
      tsallis::WriteTextFile((dir / "capture.csv").string(), csv);
    };
  const std::vector<Evidence> ct{
    { false, "suspect", 0.1, { 40.0, 50.0, 1.0, 2.0 }, { -0.1, -0.1, 0.0, 0.0 } }, // 2 disagree at <= 40 mm
    { false, "suspect", 0.1, { 1.0, 30.0, 1.0, 1.0 }, { 0.0, 0.05, 0.0, 0.0 } },   // beats the result at < 30 mm
    { false, "pass", 0.1, { 1.0, 1.0, 1.0, 1.0 }, { 0.0, 0.0, 0.0, 0.0 } },        // a consistent wrong optimum
    { true, "pass", 0.1, { 1.0, 12.0, 2.0, 3.0 }, { 0.0, -0.2, 0.0, 0.0 } },       // one disagrees below 12 mm
    { true, "pass", -1.0, { nan, nan, nan, nan }, { nan, nan, nan, nan } },        // the reference failed
  };
  const std::vector<Evidence> pet{
    { true, "pass", 0.2, { 0.5, 0.5, 20.0, 0.5 }, { 0.0, 0.0, -0.01, 0.0 } },
    { false, "suspect", 20.0, { 0.5, 0.5, 0.5, 0.5 }, { 0.0, 0.0, 0.0, 0.0 } }, // the reference drifted
  };
  writeStudy("ct-study", "ct.nii.gz", ct, true);
  writeStudy("sub/pet-study", "pet.mha", pet, true);
  writeStudy("no-qa", "ct.nii.gz", ct, false);
  writeStudy(".hidden", "ct.nii.gz", ct, true);

  const auto studies = tsallis::FindQualityStudies(root.string());
  ASSERT_EQ(studies.size(), 2u);
  EXPECT_EQ(studies[0].directory, "ct-study");
  EXPECT_EQ(studies[0].modality, "ct");
  EXPECT_EQ(studies[1].directory, "sub/pet-study");
  EXPECT_EQ(studies[1].modality, "pet");
  ASSERT_EQ(studies[0].rows.size(), 5u);

  const tsallis::QualityRule rule; // 15 mm, 0.001, 2
  auto                       c = tsallis::CountQuality(studies[0].rows, rule);
  EXPECT_EQ(c.failures, 3u);
  EXPECT_EQ(c.failuresFlagged, 2u);
  EXPECT_EQ(c.successes, 2u);
  EXPECT_EQ(c.successesFlagged, 1u); // the failed reference
  EXPECT_EQ(c.verdictsChanged, 1u);  // ... recorded as pass
  c = tsallis::CountQuality(studies[0].rows, tsallis::QualityRule{ 45.0, 0.001, 2 });
  EXPECT_EQ(c.failuresFlagged, 0u); // one restart beyond 45 mm, none better beyond it
  c = tsallis::CountQuality(studies[0].rows, tsallis::QualityRule{ 10.0, 0.001, 1 });
  EXPECT_EQ(c.failuresFlagged, 2u);
  EXPECT_EQ(c.successesFlagged, 2u);
  c = tsallis::CountQuality(studies[1].rows, rule);
  EXPECT_EQ(c.failuresFlagged, 1u);
  EXPECT_EQ(c.successesFlagged, 0u);
  EXPECT_EQ(c.verdictsChanged, 0u);

  const auto        points = tsallis::QualityRocCurves(studies, rule, { 1, 2 });
  const std::size_t sweep = tsallis::QualityRocDistances().size() + 1; // and the rule's 15 mm
  ASSERT_EQ(points.size(), 2 * 2 * sweep);
  for (std::size_t i = 1; i < points.size(); ++i)
  {
    if (i % sweep == 0)
    {
      continue; // the next curve
    }
    EXPECT_GT(points[i].rule.distanceMm, points[i - 1].rule.distanceMm);
    EXPECT_LE(points[i].counts.failuresFlagged, points[i - 1].counts.failuresFlagged);
    EXPECT_LE(points[i].counts.successesFlagged, points[i - 1].counts.successesFlagged);
  }
  bool sawRule = false;
  for (const auto & p : points)
  {
    if (p.modality == "ct" && p.rule.disagreements == 2 && p.rule.distanceMm == 15.0)
    {
      sawRule = true;
      EXPECT_EQ(p.counts.failuresFlagged, 2u);
      EXPECT_EQ(p.counts.successesFlagged, 1u);
    }
  }
  EXPECT_TRUE(sawRule);
  const std::string rocCsv = tsallis::FormatQualityRocCsv(points);
  EXPECT_EQ(static_cast<std::size_t>(std::count(rocCsv.begin(), rocCsv.end(), '\n')), points.size() + 1);
  EXPECT_NE(rocCsv.find("\nct,15,0.001,2,3,2,2,1,0.6666666666666666,0.5\n"), std::string::npos) << rocCsv;
  const auto  chart = tsallis::MakeQualityRocChart(points, rule);
  std::size_t legend = 0;
  for (const auto & s : chart.Series)
  {
    legend += s.InLegend ? 1 : 0;
  }
  EXPECT_EQ(legend, 2u * 2u + 1u); // a curve per modality and count, and the rule's crosses once

  const std::string section = tsallis::FormatQualityValidation(studies, rule);
  EXPECT_NE(section.find("| CT | all | 2/3 (0.667) | 1/2 (0.500) |"), std::string::npos) << section;
  EXPECT_NE(section.find("| PET | sub/pet-study | 1/1 (1.000) | 0/1 (0.000) |"), std::string::npos) << section;
  EXPECT_NE(section.find("| CT | NMI |"), std::string::npos) << section;
  EXPECT_NE(section.find("1 rows have a recorded verdict other than the rule's"), std::string::npos) << section;
  EXPECT_TRUE(tsallis::FormatQualityValidation({}, rule).empty());
  const std::string report = tsallis::GenerateReport(root.string(), "t", rule);
  EXPECT_NE(report.find("## QA verdict validation"), std::string::npos);
  EXPECT_NE(report.find("(#qa-verdict-validation)"), std::string::npos);
}

TEST(TsallisCaptureRange, BadArgumentsAreUsageErrors)
{
  const std::vector<std::string> base{ "--fixed", "f.nii", "--moving", "m.nii", "--truth", "t.tfm", "--out", "d" };
  auto                           parse = [&](std::vector<std::string> extra) {
    auto a = base;
    a.insert(a.end(), extra.begin(), extra.end());
    tsallis::CaptureRangeOptions o;
    return tsallis::ParseCaptureRangeArguments(a, o);
  };
  EXPECT_TRUE(parse({}));
  EXPECT_THROW(parse({ "--starts", "0" }), tsallis::UsageError);
  EXPECT_THROW(parse({ "--measures", "mi,bogus" }), tsallis::UsageError);
  EXPECT_THROW(parse({ "--measures", "mi,mi" }), tsallis::UsageError);
  EXPECT_THROW(parse({ "--levels", "10,x" }), tsallis::UsageError);
  EXPECT_THROW(parse({ "--levels", "10,-5" }), tsallis::UsageError);
  EXPECT_THROW(parse({ "--fov", "0.5,1.5" }), tsallis::UsageError);
  EXPECT_THROW(parse({ "--fov", "abcmm" }), tsallis::UsageError);
  EXPECT_THROW(parse({ "--shard", "2/2" }), tsallis::UsageError);
  EXPECT_THROW(parse({ "--success-mm", "-1" }), tsallis::UsageError);
  tsallis::CaptureRangeOptions o;
  auto                         a = base;
  a.insert(a.end(), { "--fov", "0.5,120mm", "--shard", "1/3" });
  ASSERT_TRUE(tsallis::ParseCaptureRangeArguments(a, o));
  ASSERT_EQ(o.fieldsOfView.size(), 2u);
  EXPECT_EQ(o.fieldsOfView[1].widthMm, 120.0);
  EXPECT_EQ(o.fieldsOfView[1].label, "TF2");
  EXPECT_EQ(o.shardIndex, 1u);
  EXPECT_EQ(o.shardCount, 3u);
  EXPECT_EQ(o.threads, 0u); // ITK's global default
  a.insert(a.end(), { "--threads", "3" });
  ASSERT_TRUE(tsallis::ParseCaptureRangeArguments(a, o));
  EXPECT_EQ(o.threads, 3u);
  EXPECT_THROW(parse({ "--threads", "0" }), tsallis::UsageError);
}

TEST(TsallisCaptureRange, SlurmArrayTasksCoverEveryShardOnce)
{
  // A fake environment: unset and empty variables read as nullptr, as std::getenv gives for unset ones.
  auto lookup = [](const std::map<std::string, std::string> & env) {
    return [&env](const char * name) -> const char * {
      const auto it = env.find(name);
      return it == env.end() || it->second.empty() ? nullptr : it->second.c_str();
    };
  };
  // What Slurm sets for each task of sbatch --array=A-B:S (count = (B - A) / S + 1).
  auto tasks = [&lookup](long a, long b, long s, bool setStep) {
    std::vector<std::pair<unsigned int, unsigned int>> shards;
    for (long id = a; id <= b; id += s)
    {
      const std::map<std::string, std::string> env{ { "SLURM_ARRAY_TASK_ID", std::to_string(id) },
                                                    { "SLURM_ARRAY_TASK_MIN", std::to_string(a) },
                                                    { "SLURM_ARRAY_TASK_MAX", std::to_string(b) },
                                                    { "SLURM_ARRAY_TASK_STEP", setStep ? std::to_string(s) : "" },
                                                    { "SLURM_ARRAY_TASK_COUNT", std::to_string((b - a) / s + 1) } };
      shards.push_back(tsallis::SlurmArrayShard(lookup(env)));
    }
    return shards;
  };
  for (const auto & [a, b, s] : std::vector<std::tuple<long, long, long>>{
         { 0, 99, 1 }, { 1, 100, 1 }, { 3, 7, 2 }, { 10, 40, 10 }, { 5, 5, 1 } })
  {
    const auto shards = tasks(a, b, s, true);
    ASSERT_EQ(shards.size(), static_cast<std::size_t>((b - a) / s + 1));
    for (std::size_t k = 0; k < shards.size(); ++k)
    {
      EXPECT_EQ(shards[k].first, k) << a << "-" << b << ":" << s;
      EXPECT_EQ(shards[k].second, shards.size());
    }
  }
  // Without SLURM_ARRAY_TASK_STEP (older Slurm) the step is 1.
  EXPECT_EQ(tasks(2, 4, 1, false).back(), std::make_pair(2u, 3u));

  auto failure = [&lookup](const std::map<std::string, std::string> & env) {
    try
    {
      tsallis::SlurmArrayShard(lookup(env));
    }
    catch (const std::invalid_argument & e)
    {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(failure({}).find("SLURM_ARRAY_TASK_ID is not set"), std::string::npos);
  const std::map<std::string, std::string> list{ { "SLURM_ARRAY_TASK_ID", "5" },
                                                 { "SLURM_ARRAY_TASK_MIN", "1" },
                                                 { "SLURM_ARRAY_TASK_MAX", "9" },
                                                 { "SLURM_ARRAY_TASK_STEP", "1" },
                                                 { "SLURM_ARRAY_TASK_COUNT", "3" } }; // --array=1,5,9
  EXPECT_NE(failure(list).find("not a regular range"), std::string::npos);
  auto outside = list;
  outside["SLURM_ARRAY_TASK_COUNT"] = "9";
  outside["SLURM_ARRAY_TASK_ID"] = "12";
  EXPECT_NE(failure(outside).find("is not a task of the array 1-9:1"), std::string::npos);
  auto bad = outside;
  bad["SLURM_ARRAY_TASK_ID"] = "x";
  EXPECT_NE(failure(bad).find("SLURM_ARRAY_TASK_ID is 'x'"), std::string::npos);

  // On the command line, outside a job array (the test does not run in one) --shard slurm is a usage error.
  if (std::getenv("SLURM_ARRAY_TASK_ID") == nullptr)
  {
    tsallis::CaptureRangeOptions   o;
    const std::vector<std::string> a{ "--fixed", "f.nii", "--moving", "m.nii",   "--truth",
                                      "t.tfm",   "--out", "d",        "--shard", "slurm" };
    EXPECT_THROW(tsallis::ParseCaptureRangeArguments(a, o), tsallis::UsageError);
  }
}

TEST(TsallisCaptureRange, OutputsHaveThePaperLayout)
{
  const auto &      run = GetMainRun();
  const std::size_t expected = 1 * 3 * 2 * 4; // levels x starts x FOV x measures
  EXPECT_EQ(run.first.total, expected);
  EXPECT_EQ(run.first.performed, expected);
  EXPECT_EQ(run.first.alreadyDone, 0u);
  const auto lines = Lines((run.dir / "capture.csv").string());
  ASSERT_EQ(lines.size(), expected + 1);
  EXPECT_EQ(lines[0], tsallis::CaptureRangeCsvHeader());
  for (const auto & line : lines)
  {
    EXPECT_EQ(Count(line, ','), 26u) << line; // 27 columns: the last is the schedule (preset)
  }
  ASSERT_EQ(run.rows.size(), expected);
  for (std::size_t i = 0; i < expected; ++i)
  {
    EXPECT_EQ(run.rows[i].index, i);
    EXPECT_EQ(run.rows[i].status, "ok");
    EXPECT_EQ(run.rows[i].finalParameters.size(), 6u);
    EXPECT_EQ(run.rows[i].success, run.rows[i].errorMean < 2.0);
  }
  // Markdown: two tables (successes, then accuracy), each a header, a separator and one row per measure, each
  // with 1 + levels x FOV cells, the same header in both.
  const auto accuracy = run.table.find("\n## Accuracy of the successful registrations\n");
  ASSERT_NE(accuracy, std::string::npos);
  const auto tableLines = TableLines(run.table.substr(0, accuracy));
  const auto accuracyLines = TableLines(run.table.substr(accuracy));
  ASSERT_EQ(tableLines.size(), 2u + 4u);
  ASSERT_EQ(accuracyLines.size(), 2u + 4u);
  EXPECT_EQ(accuracyLines[0], tableLines[0]);
  for (const auto & line : tableLines)
  {
    EXPECT_EQ(Count(line, '|'), 1u + 1u + 2u) << line;
  }
  for (const auto & line : accuracyLines)
  {
    EXPECT_EQ(Count(line, '|'), 1u + 1u + 2u) << line;
  }
  EXPECT_NE(tableLines[0].find("6mm 6° TF1"), std::string::npos);
  EXPECT_EQ(tableLines[2].rfind("| MI |", 0), 0u);
  EXPECT_EQ(tableLines[5].rfind("| NMIT 1.0 |", 0), 0u);
  // Each cell's count equals the number of successful rows for it.
  unsigned int nmiTF2 = 0;
  for (const auto & r : run.rows)
  {
    nmiTF2 += (r.measure == "nmi" && r.fov == "TF2" && r.success) ? 1 : 0;
  }
  const auto cells = Cells(tableLines[4]);
  ASSERT_EQ(cells.size(), 3u);
  EXPECT_EQ(cells[0], " NMI ");
  EXPECT_EQ(cells[2], " " + std::to_string(nmiTF2) + " ");
}

TEST(TsallisCaptureRange, AccuracyTableGivesTheMedianErrorOfTheSuccessfulRows)
{
  // The rows of the small study, with errors and outcomes set by hand: 3 starts per cell.
  const auto &                                                      run = GetMainRun();
  auto                                                              rows = run.rows;
  const std::map<std::string, std::vector<std::pair<double, bool>>> set{
    { "mi/TF1", { { 0.5, true }, { 1.5, true }, { 1.0, true } } },     // median of 3: 1.00
    { "mi/TF2", { { 0.2, true }, { 9.0, false }, { 0.6, true } } },    // the failure is left out: 0.40
    { "nmi/TF1", { { 7.0, false }, { 8.0, false }, { 9.0, false } } }, // none succeeded: -
    { "nmi/TF2", { { 0.35, true }, { 0.25, true }, { 0.0, false } } }, // the third row is removed below: 0.30
  };
  std::vector<tsallis::CaptureRangeRow> kept;
  for (auto r : rows)
  {
    const auto it = set.find(r.measure + "/" + r.fov);
    if (it != set.end())
    {
      ASSERT_LT(r.start, 3u);
      if (r.measure == "nmi" && r.fov == "TF2" && r.start == 2)
      {
        continue;
      }
      r.errorMean = it->second[r.start].first;
      r.success = it->second[r.start].second;
    }
    kept.push_back(r);
  }
  const auto text = tsallis::FormatCaptureRangeTable(SmallOptions(run.dir), kept, 2.0, "t");
  const auto accuracy = text.find("\n## Accuracy of the successful registrations\n");
  ASSERT_NE(accuracy, std::string::npos);
  const auto counts = TableLines(text.substr(0, accuracy));
  const auto medians = TableLines(text.substr(accuracy));
  ASSERT_EQ(counts.size(), 6u);
  ASSERT_EQ(medians.size(), 6u);
  EXPECT_EQ(Cells(counts[2]), (std::vector<std::string>{ " MI ", " 3 ", " 2 " }));
  EXPECT_EQ(Cells(medians[2]), (std::vector<std::string>{ " MI ", " 1.00 ", " 0.40 " }));
  EXPECT_EQ(Cells(counts[4]), (std::vector<std::string>{ " NMI ", " 0 ", " 2 (2 run) " }));
  EXPECT_EQ(Cells(medians[4]), (std::vector<std::string>{ " NMI ", " - ", " 0.30 " }));

  // On the study's own rows the cell is the median computed here, independently, to two decimals.
  std::vector<double> nmitTF1;
  for (const auto & r : run.rows)
  {
    if (r.measure == "nmit:1.0" && r.fov == "TF1" && r.success)
    {
      nmitTF1.push_back(r.errorMean);
    }
  }
  const auto own = TableLines(run.table.substr(run.table.find("\n## Accuracy")));
  ASSERT_EQ(own.size(), 6u);
  const auto ownCells = Cells(own[5]);
  ASSERT_EQ(ownCells.size(), 3u);
  if (nmitTF1.empty())
  {
    EXPECT_EQ(ownCells[1], " - ");
  }
  else
  {
    std::sort(nmitTF1.begin(), nmitTF1.end());
    const std::size_t n = nmitTF1.size();
    const double      median = n % 2 == 1 ? nmitTF1[n / 2] : 0.5 * (nmitTF1[n / 2 - 1] + nmitTF1[n / 2]);
    char              expected[32];
    std::snprintf(expected, sizeof(expected), " %.2f ", median);
    EXPECT_EQ(ownCells[1], expected);
  }
}

TEST(TsallisCaptureRange, QEqualOneRowsEqualShannonRowsBitForBit)
{
  const auto &                                            run = GetMainRun();
  std::map<std::string, const tsallis::CaptureRangeRow *> byKey;
  for (const auto & r : run.rows)
  {
    byKey[r.measure + "/" + r.fov + "/" + std::to_string(r.start)] = &r;
  }
  std::size_t compared = 0;
  bool        moved = false;
  for (const auto & r : run.rows)
  {
    if (r.measure != "mi" && r.measure != "nmi")
    {
      continue;
    }
    const std::string other = r.measure == "mi" ? "mit:1.0" : "nmit:1.0";
    const auto *      t = byKey.at(other + "/" + r.fov + "/" + std::to_string(r.start));
    ASSERT_EQ(t->finalParameters.size(), 6u);
    for (int i = 0; i < 6; ++i)
    {
      EXPECT_EQ(t->finalParameters[i], r.finalParameters[i]) << r.measure << " vs " << other << " parameter " << i;
      moved = moved || r.finalParameters[i] != r.startParameters[i];
    }
    EXPECT_EQ(t->metricEvaluations, r.metricEvaluations);
    EXPECT_EQ(t->errorMean, r.errorMean);
    ++compared;
  }
  EXPECT_EQ(compared, 12u);
  EXPECT_TRUE(moved) << "the registrations did not move from their starts";
}

TEST(TsallisCaptureRange, ResumeDoesNotRedoRowsAndRepairsAPartialLine)
{
  const auto & main = GetMainRun();
  const auto & p = GetPair();
  // A copy of the finished study: a second run performs nothing and gives the same table.
  const fs::path dir = ScratchDirectory("resume");
  fs::copy(main.dir, dir, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  auto       options = SmallOptions(dir);
  const auto again = tsallis::RunCaptureRangeStudy(p.fixed, p.moving, p.truth, options, nullptr);
  EXPECT_EQ(again.performed, 0u);
  EXPECT_EQ(again.alreadyDone, main.first.total);
  EXPECT_EQ(tsallis::ReadTextFile((dir / "capture_table.md").string()), main.table);
  EXPECT_EQ(tsallis::ReadTextFile((dir / "capture.csv").string()), main.csv);

  // Interrupted while writing the last row: drop it and leave half of it. The resumed run redoes exactly it,
  // with the same result.
  const auto  lines = Lines((dir / "capture.csv").string());
  std::string text;
  for (std::size_t i = 0; i + 1 < lines.size(); ++i)
  {
    text += lines[i] + "\n";
  }
  text += lines.back().substr(0, lines.back().size() / 2);
  tsallis::WriteTextFile((dir / "capture.csv").string(), text);
  const auto resumed = tsallis::RunCaptureRangeStudy(p.fixed, p.moving, p.truth, options, nullptr);
  EXPECT_EQ(resumed.performed, 1u);
  const auto rows = tsallis::ReadCaptureRangeRows(dir.string());
  ASSERT_EQ(rows.size(), main.rows.size());
  EXPECT_EQ(rows.back().finalParameters, main.rows.back().finalParameters);
  EXPECT_EQ(tsallis::ReadTextFile((dir / "capture_table.md").string()), main.table);
  EXPECT_EQ(Lines((dir / "capture.csv").string()).size(), main.rows.size() + 1);

  // Other options in the same directory are refused.
  auto changed = options;
  changed.seed = 8;
  EXPECT_THROW(tsallis::RunCaptureRangeStudy(p.fixed, p.moving, p.truth, changed, nullptr), tsallis::UsageError);
  changed = options;
  changed.registration.levels = { 8.0 };
  EXPECT_THROW(tsallis::RunCaptureRangeStudy(p.fixed, p.moving, p.truth, changed, nullptr), tsallis::UsageError);
  // The fast preset's refinement, quadrature rule and border exclusion are part of the record too.
  changed = options;
  changed.registration.finalRefinementDivisor = 4.0;
  EXPECT_THROW(tsallis::RunCaptureRangeStudy(p.fixed, p.moving, p.truth, changed, nullptr), tsallis::UsageError);
  changed = options;
  changed.registration.quadratureResolution = true;
  EXPECT_THROW(tsallis::RunCaptureRangeStudy(p.fixed, p.moving, p.truth, changed, nullptr), tsallis::UsageError);
  changed = options;
  changed.registration.matchedBorderExclusion = 5.0;
  EXPECT_THROW(tsallis::RunCaptureRangeStudy(p.fixed, p.moving, p.truth, changed, nullptr), tsallis::UsageError);
}

TEST(TsallisCaptureRange, ShardsInParallelMergeToTheSameRows)
{
  const auto &   main = GetMainRun();
  const auto &   p = GetPair();
  const fs::path dir = ScratchDirectory("shards");
  for (unsigned int shard = 0; shard < 2; ++shard)
  {
    auto options = SmallOptions(dir);
    options.shardIndex = shard;
    options.shardCount = 2;
    options.jobs = 2;
    const auto s = tsallis::RunCaptureRangeStudy(p.fixed, p.moving, p.truth, options, nullptr);
    EXPECT_EQ(s.performed, main.first.total / 2);
    EXPECT_TRUE(fs::exists(dir / ("capture_shard_" + std::to_string(shard) + ".csv")));
  }
  auto merge = SmallOptions(dir);
  merge.mergeOnly = true;
  tsallis::RunCaptureRangeStudy(p.fixed, p.moving, p.truth, merge, nullptr);
  EXPECT_EQ(tsallis::ReadTextFile((dir / "capture_table.md").string()), main.table);
  const auto rows = tsallis::ReadCaptureRangeRows(dir.string());
  ASSERT_EQ(rows.size(), main.rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i)
  {
    // Single-threaded registrations in parallel give the same results as the multi-threaded ones.
    EXPECT_EQ(rows[i].finalParameters, main.rows[i].finalParameters) << "row " << i;
    EXPECT_EQ(rows[i].startParameters, main.rows[i].startParameters) << "row " << i;
  }
}

// ---------------------------------------------------------------------------------------------------------
// Figures of the capture-range study (descriptions from the CSV; PNGs checked for signature and size only)

namespace
{
/** A capture CSV with the columns in another order than the tool writes them and an added column "preset": the
 * figures must find their columns by name. Levels 10 and 30, TF1 and TF2, measures nmi and ecc, 2 starts; for nmi
 * at level 30 and TF1 one of the two starts succeeds. The last line has no newline (a row being written). */
std::string
ShuffledCaptureCsv()
{
  std::ostringstream os;
  os << "preset,success,measure,level,fov_spec,fov,start,index,status\n";
  std::size_t index = 0;
  for (const double level : { 10.0, 30.0 })
  {
    for (unsigned int start = 0; start < 2; ++start)
    {
      for (const char * fov : { "TF1", "TF2" })
      {
        for (const char * measure : { "nmi", "ecc" })
        {
          const bool fails =
            (level == 30.0 && std::string(fov) == "TF1" && start == 1) || std::string(measure) == "ecc";
          os << "fast," << (fails ? 0 : 1) << ',' << measure << ',' << level << ','
             << (std::string(fov) == "TF1" ? "0.6" : "1") << ',' << fov << ',' << start << ',' << index++ << ",ok\n";
        }
      }
    }
  }
  os << "fast,1,nmi,30,0.6,TF1,2,99,o"; // incomplete
  return os.str();
}

const tsallis::HeatMapCell &
CellOf(const tsallis::HeatMap & map, const tsallis::CaptureGrid & grid, const std::string & measure, double level,
       const std::string & fov)
{
  const auto m = std::find(grid.measures.begin(), grid.measures.end(), measure) - grid.measures.begin();
  const auto l = std::find(grid.levels.begin(), grid.levels.end(), level) - grid.levels.begin();
  const auto f = std::find(grid.fovs.begin(), grid.fovs.end(), fov) - grid.fovs.begin();
  return map.Cells.at(m).at(l * grid.fovs.size() + f);
}
} // namespace

TEST(TsallisCaptureFigures, ReadsTheColumnsByNameAndCountsEveryCell)
{
  const auto rows = tsallis::ParseCaptureFigureRows(ShuffledCaptureCsv());
  ASSERT_EQ(rows.size(), 16u); // the incomplete line is left out
  EXPECT_EQ(rows[0].measure, "nmi");
  EXPECT_EQ(rows[0].fovSpec, "0.6");
  EXPECT_EQ(rows[15].index, 15u);
  const auto grid = tsallis::MakeCaptureGrid(rows);
  EXPECT_EQ(grid.measures, (std::vector<std::string>{ "nmi", "ecc" }));
  EXPECT_EQ(grid.levels, (std::vector<double>{ 10.0, 30.0 }));
  EXPECT_EQ(grid.fovs, (std::vector<std::string>{ "TF1", "TF2" }));
  EXPECT_EQ(grid.starts, 2u);
  EXPECT_EQ(grid.successes[0][1][0], 1u); // nmi, 30, TF1
  EXPECT_EQ(grid.successes[0][1][1], 2u);
  EXPECT_EQ(grid.successes[1][0][0], 0u); // ecc fails everywhere
  EXPECT_EQ(grid.finished[1][0][0], 2u);

  EXPECT_THROW(tsallis::ParseCaptureFigureRows("index,measure,fov\n1,nmi,TF1\n"), tsallis::InputError);
  EXPECT_THROW(tsallis::ParseCaptureFigureRows("measure,fov,level,success\nnmi,TF1,ten,1\n"), tsallis::InputError);
}

TEST(TsallisCaptureFigures, SuccessHeatMapHasThePaperLayoutAndTheCountsOfTheRows)
{
  const auto grid = tsallis::MakeCaptureGrid(tsallis::ParseCaptureFigureRows(ShuffledCaptureCsv()));
  auto       map = tsallis::MakeCaptureSuccessHeatMap(grid, "ct", 2.0);
  EXPECT_NE(map.Title.find("CT to MR"), std::string::npos);
  EXPECT_NE(map.Title.find("out of 2 random starts"), std::string::npos);
  EXPECT_EQ(map.RowLabels, (std::vector<std::string>{ "NMI", "ECC" })); // measures down
  EXPECT_EQ(map.ColumnGroups, (std::vector<std::string>{ "10 mm, 10°", "30 mm, 30°" }));
  EXPECT_EQ(map.ColumnLabels, (std::vector<std::string>{ "TF1 60%", "TF2 100%", "TF1 60%", "TF2 100%" }));
  EXPECT_EQ(CellOf(map, grid, "nmi", 30, "TF1").Text, "1");
  EXPECT_DOUBLE_EQ(CellOf(map, grid, "nmi", 30, "TF1").Value, 1.0);
  EXPECT_EQ(CellOf(map, grid, "nmi", 10, "TF2").Text, "2");
  EXPECT_EQ(CellOf(map, grid, "ecc", 30, "TF2").Text, "0");
  EXPECT_DOUBLE_EQ(map.ValueMax, 2.0);
  EXPECT_EQ(map.KeyMaxLabel, "2");
  // With 3 starts planned, every cell has 2 of 3 finished: "successes/finished".
  const auto partial = tsallis::MakeCaptureSuccessHeatMap(
    tsallis::MakeCaptureGrid(tsallis::ParseCaptureFigureRows(ShuffledCaptureCsv()), 3), "ct", 2.0);
  EXPECT_EQ(CellOf(partial, grid, "nmi", 30, "TF1").Text, "1/2");
  tsallis::LayOutHeatMap(map);
  EXPECT_GT(map.Width, 0);
  EXPECT_GT(map.Height, 0);
}

TEST(TsallisCaptureFigures, PaperTablesAreKeptAsDataCellByCell)
{
  const auto cells = tsallis::ParsePaperCaptureCells(tsallis::PaperCaptureRangeCsv());
  ASSERT_EQ(cells.size(), 2u * 9u * 3u * 3u); // two tables of 9 measures x 3 levels x 3 fields of view
  const auto find =
    [&](const std::string & modality, const std::string & measure, double level, const std::string & fov) {
      for (const auto & c : cells)
      {
        if (c.modality == modality && c.measure == measure && c.level == level && c.fov == fov)
        {
          EXPECT_EQ(c.starts, 50u);
          return static_cast<int>(c.successes);
        }
      }
      return -1;
    };
  EXPECT_EQ(find("ct", "ncc", 30, "TF1"), 39);      // table 1, Correlation
  EXPECT_EQ(find("ct", "mi", 20, "TF1"), 42);       // table 1, MI
  EXPECT_EQ(find("ct", "mit:1.1", 10, "TF1"), 34);  // table 1, MIT 1.1
  EXPECT_EQ(find("ct", "nmit:0.9", 30, "TF1"), 47); // table 1, NMIT 0.9
  EXPECT_EQ(find("pet", "ncc", 10, "TF1"), 39);     // table 2, Correlation
  EXPECT_EQ(find("pet", "nmi", 30, "TF3"), 48);     // table 2, NMI
  EXPECT_EQ(find("pet", "nmit:1.1", 30, "TF1"), 3); // table 2, NMIT 1.1
  EXPECT_TRUE(tsallis::SameMeasure("mit:1", "mit:1.0"));
  EXPECT_FALSE(tsallis::SameMeasure("mit:1.1", "nmit:1.1"));
  EXPECT_THROW(tsallis::ParsePaperCaptureCells("modality,measure\nct,mi\n"), tsallis::InputError);
}

TEST(TsallisCaptureFigures, ComparisonPairsEachCellWithThePapers)
{
  const auto grid = tsallis::MakeCaptureGrid(tsallis::ParseCaptureFigureRows(ShuffledCaptureCsv()));
  const auto paper = tsallis::ParsePaperCaptureCells(tsallis::PaperCaptureRangeCsv());
  const auto ct = tsallis::MakeCaptureComparisonHeatMap(grid, paper, "ct");
  EXPECT_NE(ct.Title.find("table 1"), std::string::npos);
  EXPECT_EQ(ct.Palette, tsallis::HeatMapPalette::Diverging);
  // nmi, 30 mm, TF1: ours 1 of 2 = 50%, table 1 gives 50 of 50.
  EXPECT_EQ(CellOf(ct, grid, "nmi", 30, "TF1").Text, "50 / 100");
  EXPECT_DOUBLE_EQ(CellOf(ct, grid, "nmi", 30, "TF1").Value, -50.0);
  EXPECT_EQ(CellOf(ct, grid, "nmi", 10, "TF1").Text, "100 / 100");
  EXPECT_DOUBLE_EQ(CellOf(ct, grid, "nmi", 10, "TF1").Value, 0.0);
  // ECC is not in the paper's tables: no colour value, the paper's side shown as "-".
  EXPECT_EQ(CellOf(ct, grid, "ecc", 10, "TF1").Text, "0 / -");
  EXPECT_TRUE(std::isnan(CellOf(ct, grid, "ecc", 10, "TF1").Value));
  // Fields of view are matched by fraction: our second one (labelled TF2) is 100%, the paper's TF3.
  const auto mit = tsallis::MakeCaptureGrid(tsallis::ParseCaptureFigureRows(
    "measure,level,fov,fov_spec,success\nmit:1.1,10,TF2,1,1\nmit:1.1,10,TF9,150mm,1\n"));
  const auto mitMap = tsallis::MakeCaptureComparisonHeatMap(mit, paper, "ct");
  EXPECT_EQ(mitMap.Cells[0][0].Text, "100 / 80"); // table 1, MIT 1.1, 10 mm, TF3 = 40 of 50
  EXPECT_EQ(mitMap.Cells[0][1].Text, "100 / -");  // a width in mm has no paper cell
  const auto pet = tsallis::MakeCaptureComparisonHeatMap(grid, paper, "pet");
  EXPECT_NE(pet.Title.find("table 2"), std::string::npos);
  EXPECT_NE(pet.Title.find("PET to MR"), std::string::npos);
  double rgb[3];
  tsallis::HeatMapColour(ct, 0.0, rgb); // agreement is white
  EXPECT_GT(std::min({ rgb[0], rgb[1], rgb[2] }), 0.9);
  tsallis::HeatMapColour(ct, -50.0, rgb); // fewer than the paper: red
  EXPECT_GT(rgb[0], rgb[2]);
}

TEST(TsallisCaptureFigures, AFigureForEveryModalityWrittenAsPngsOfTheStatedSize)
{
  const fs::path dir = ScratchDirectory("figures");
  tsallis::WriteTextFile((dir / "capture.csv").string(), ShuffledCaptureCsv());
  tsallis::WriteTextFile((dir / "capture_options.json").string(),
                         "{\n  \"starts\": 2,\n  \"moving\": \"/x/ct.nii.gz\"\n}\n");
  EXPECT_EQ(tsallis::CaptureModalityFromPath("/data/p5/ct.nii.gz"), "ct");
  EXPECT_EQ(tsallis::CaptureModalityFromPath("/data/p5/PET_rectified.mha"), "pet");
  EXPECT_EQ(tsallis::CaptureModalityFromPath("/data/p5/t2.mha"), "");
  for (const char * modality : { "ct", "pet" })
  {
    const auto figures = tsallis::MakeCaptureRangeFigures(dir.string(), modality, 2.0);
    ASSERT_EQ(figures.size(), 2u) << modality;
    EXPECT_EQ(figures[0].FileName, "capture_successes.png");
    EXPECT_EQ(figures[1].FileName, "capture_vs_paper.png");
    for (const auto & f : figures)
    {
      const std::string path = (dir / (std::string(modality) + "_" + f.FileName)).string();
      tsallis::WriteHeatMapPng(f.Map, path);
      int width = 0, height = 0;
      ASSERT_TRUE(tsallis::ReadPngSize(path, width, height)) << path;
      EXPECT_EQ(width, f.Map.Width);
      EXPECT_EQ(height, f.Map.Height);
      EXPECT_GE(width, 600); // legible: cells of 84 pixels and more, fonts of 16 pixels
    }
  }
  EXPECT_EQ(tsallis::MakeCaptureRangeFigures(dir.string(), "", 2.0).size(), 1u); // no paper table to compare with
  tsallis::WriteTextFile((dir / "not.png").string(), "GIF89a and more bytes to read");
  int w = 0, h = 0;
  EXPECT_FALSE(tsallis::ReadPngSize((dir / "not.png").string(), w, h));
  fs::remove_all(dir);
}
