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
// Tests of the clinical experiment (manifest, corner errors on a pair with a known transform, resumability) and of
// the study report.
#include "tsallisClinical.h"
#include "tsallisText.h"
#include "tsallisErrors.h"
#include "tsallisFigureLayouts.h"
#include "tsallisReport.h"

#include "itkEuler3DTransform.h"
#include "itkIdentityTransform.h"
#include "itkImageRegionIteratorWithIndex.h"
#include "itkLinearInterpolateImageFunction.h"
#include "itkMultiThreaderBase.h"
#include "itkResampleImageFilter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iomanip>
#include <sstream>
#include <filesystem>
#include <fstream>
#include <mutex>

namespace
{
namespace fs = std::filesystem;
using ImageType = itk::Image<float, 3>;

fs::path
FreshDirectory(const std::string & name)
{
  const fs::path dir = fs::temp_directory_path() / ("tsallisClinicalGTest_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// A smooth, asymmetric 3D image: a few Gaussian blobs, anisotropic voxels, non-zero origin.
ImageType::Pointer
MakeBlobs()
{
  auto                image = ImageType::New();
  ImageType::SizeType size = { { 40, 36, 16 } };
  image->SetRegions(ImageType::RegionType(size));
  const double spacing[3] = { 2.0, 2.0, 4.0 };
  image->SetSpacing(spacing);
  const double origin[3] = { -40.0, -30.0, -25.0 };
  image->SetOrigin(origin);
  image->Allocate();
  const double centres[4][3] = { { -12, -6, -4 }, { 14, 8, 6 }, { 0, 12, -10 }, { -6, -14, 12 } };
  const double sigmas[4] = { 9, 7, 6, 8 };
  const double weights[4] = { 100, 70, 50, 80 };
  for (itk::ImageRegionIteratorWithIndex<ImageType> it(image, image->GetLargestPossibleRegion()); !it.IsAtEnd(); ++it)
  {
    ImageType::PointType p;
    image->TransformIndexToPhysicalPoint(it.GetIndex(), p);
    double v = 0.0;
    for (int b = 0; b < 4; ++b)
    {
      double r2 = 0.0;
      for (int d = 0; d < 3; ++d)
      {
        r2 += (p[d] - centres[b][d]) * (p[d] - centres[b][d]);
      }
      v += weights[b] * std::exp(-r2 / (2.0 * sigmas[b] * sigmas[b]));
    }
    it.Set(static_cast<float>(v));
  }
  return image;
}

// The truth T (fixed physical -> moving physical), centred on the image centre.
itk::Euler3DTransform<double>::Pointer
Truth()
{
  auto                  t = itk::Euler3DTransform<double>::New();
  itk::Point<double, 3> c;
  c[0] = -1.0;
  c[1] = 5.0;
  c[2] = 5.0;
  t->SetCenter(c);
  t->SetRotation(0.04, -0.03, 0.05);
  itk::Vector<double, 3> tr;
  tr[0] = 4.0;
  tr[1] = -3.0;
  tr[2] = 2.5;
  t->SetTranslation(tr);
  return t;
}

// moving(y) = fixed(T^{-1}(y)) on the fixed grid, so that resampling moving through T gives fixed back.
ImageType::Pointer
MoveBy(const ImageType * fixed, const itk::Euler3DTransform<double> * t)
{
  auto inverse = itk::Euler3DTransform<double>::New();
  t->GetInverse(inverse);
  auto resample = itk::ResampleImageFilter<ImageType, ImageType>::New();
  resample->SetInput(fixed);
  resample->SetTransform(inverse);
  resample->SetOutputParametersFromImage(fixed);
  resample->SetDefaultPixelValue(0.0f);
  resample->Update();
  return resample->GetOutput();
}

// The RIRE error computed here, independently of tsallisRire: corners of the moving grid mapped by A^{-1} and B^{-1}.
double
MeanCornerDistance(const itk::Transform<double, 3, 3> * a, const itk::Transform<double, 3, 3> * b,
                   const ImageType * moving)
{
  auto       ia = a->GetInverseTransform();
  auto       ib = b->GetInverseTransform();
  double     sum = 0.0;
  const auto size = moving->GetLargestPossibleRegion().GetSize();
  for (unsigned int c = 0; c < 8; ++c)
  {
    ImageType::IndexType index;
    index[0] = (c & 1) ? size[0] - 1 : 0;
    index[1] = (c & 2) ? size[1] - 1 : 0;
    index[2] = (c & 4) ? size[2] - 1 : 0;
    ImageType::PointType p;
    moving->TransformIndexToPhysicalPoint(index, p);
    sum += ia->TransformPoint(p).EuclideanDistanceTo(ib->TransformPoint(p));
  }
  return sum / 8.0;
}

tsallis::ClinicalSettings
FastSettings(const fs::path & out, std::vector<std::string> measures)
{
  tsallis::ClinicalSettings s;
  s.outputDirectory = out.string();
  s.measures = std::move(measures);
  s.registration.levels = { 8.0, 4.0 };
  s.registration.finalStepDivisor = 32.0;
  s.registration.bins = 32;
  s.figures = false;
  s.overlays = false;
  return s;
}

// Writes fixed, moving, the truth as .tfm and as a RIRE file, and a manifest with both gold kinds.
std::vector<tsallis::ClinicalPair>
WriteSyntheticPatient(const fs::path & dir, ImageType::Pointer & fixed, ImageType::Pointer & moving)
{
  fixed = MakeBlobs();
  const auto truth = Truth();
  moving = MoveBy(fixed, truth);
  tsallis::WriteImage<3>(fixed, (dir / "fixed.mha").string(), false);
  tsallis::WriteImage<3>(moving, (dir / "moving.mha").string(), false);
  tsallis::WriteTransform(truth, (dir / "truth.tfm").string());
  tsallis::WriteRireTransformation(tsallis::MakeRireTransformation(truth, moving), (dir / "truth_rire.txt").string());
  const std::string manifest = "# synthetic pair\npatient,fixed,moving,gold,modality\n"
                               "p1,fixed.mha,moving.mha,truth.tfm,ct_mr\n"
                               "p1,fixed.mha,moving.mha,truth_rire.txt,ct_mr_rire\n";
  tsallis::WriteTextFile((dir / "pairs.csv").string(), manifest);
  return tsallis::ReadClinicalManifest((dir / "pairs.csv").string());
}
} // namespace

TEST(TsallisClinical, ManifestParsesRowsAndResolvesRelativePaths)
{
  const auto pairs = tsallis::ParseClinicalManifest("patient,fixed,moving,gold\n"
                                                    "# comment\n"
                                                    "p1, mr.nii.gz ,ct.nii.gz,ct_truth.tfm\n"
                                                    "p1,mr.nii.gz,/abs/pet.nii.gz,\n",
                                                    "m.csv",
                                                    "/data/study");
  ASSERT_EQ(pairs.size(), 2u);
  EXPECT_EQ(pairs[0].patient, "p1");
  EXPECT_EQ(pairs[0].fixed, "/data/study/mr.nii.gz");
  EXPECT_EQ(pairs[0].gold, "/data/study/ct_truth.tfm");
  EXPECT_EQ(pairs[0].modality, "ct"); // the moving file's stem
  EXPECT_EQ(pairs[0].line, 3u);
  EXPECT_EQ(pairs[1].moving, "/abs/pet.nii.gz");
  EXPECT_EQ(pairs[1].gold, "");
  EXPECT_EQ(pairs[1].modality, "pet");
  // Round trip through the writer.
  const auto again = tsallis::ParseClinicalManifest(tsallis::FormatClinicalManifest(pairs));
  ASSERT_EQ(again.size(), 2u);
  EXPECT_EQ(again[1].moving, pairs[1].moving);
  EXPECT_EQ(again[0].modality, "ct");
}

// --qa: clinical.csv gets four QA columns after the others, read back as written; the Markdown gets a QA table.
TEST(TsallisClinical, QaColumnsRoundTripAndTheQaTable)
{
  tsallis::ClinicalRow row;
  row.patient = "p1";
  row.pair = "ct";
  row.measure = "nmi";
  row.hasGold = true;
  row.errors.mean = 0.5;
  row.hasQa = true;
  row.qaVerdict = "suspect";
  row.qaSpreadMm = 12.5;
  row.qaGap = 0.25;
  row.qaSeconds = 3.5;
  const std::string text = tsallis::ClinicalCsvHeader(true) + "\n" + tsallis::FormatClinicalCsvRow(row) + "\n";
  const auto        rows = tsallis::ParseClinicalCsv(text);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_TRUE(rows[0].hasQa);
  EXPECT_EQ(rows[0].qaVerdict, "suspect");
  EXPECT_EQ(rows[0].qaSpreadMm, 12.5);
  EXPECT_EQ(rows[0].qaGap, 0.25);
  EXPECT_EQ(rows[0].qaSeconds, 3.5);
  EXPECT_EQ(tsallis::FormatClinicalCsvRow(rows[0]), tsallis::FormatClinicalCsvRow(row));
  const std::string md = tsallis::FormatClinicalMarkdown(rows, "");
  EXPECT_NE(md.find("## QA verdict (--qa)"), std::string::npos);
  EXPECT_NE(md.find("| p1 | ct | nmi | 0.50 | suspect | 12.50 |"), std::string::npos) << md;
  // A row without the QA columns under the QA header, or a verdict that is not one, is refused.
  row.hasQa = false;
  EXPECT_THROW(tsallis::ParseClinicalCsv(tsallis::ClinicalCsvHeader(true) + "\n" + tsallis::FormatClinicalCsvRow(row)),
               tsallis::InputError);
  row.hasQa = true;
  row.qaVerdict = "maybe";
  EXPECT_THROW(tsallis::ParseClinicalCsv(tsallis::ClinicalCsvHeader(true) + "\n" + tsallis::FormatClinicalCsvRow(row)),
               tsallis::InputError);
  // Without --qa the file is as before: no QA table.
  row.hasQa = false;
  const auto plain =
    tsallis::ParseClinicalCsv(tsallis::ClinicalCsvHeader() + "\n" + tsallis::FormatClinicalCsvRow(row));
  EXPECT_EQ(tsallis::FormatClinicalMarkdown(plain, "").find("QA verdict"), std::string::npos);
}

// The counts of a row read back on resume must be whole numbers in range: a NaN or negative count cast to std::size_t
// is undefined (a NaN metric_evaluations was found by the study fuzz harness). The row is rebuilt from the writer's
// fields with one field replaced.
TEST(TsallisClinical, CountsReadBackMustBeWholeNumbers)
{
  tsallis::ClinicalRow row;
  row.patient = "p1";
  row.pair = "ct";
  row.measure = "nmi";
  row.metricEvaluations = 640;
  row.iterations = 12;
  const std::string header = tsallis::ClinicalCsvHeader();
  const auto        columns = tsallis::SplitCsvLine(header);
  const auto        withField = [&](const std::string & column, const std::string & value) {
    auto fields = tsallis::SplitCsvLine(tsallis::FormatClinicalCsvRow(row));
    for (std::size_t i = 0; i < columns.size(); ++i)
    {
      if (columns[i] == column)
      {
        fields[i] = value;
      }
    }
    std::string line;
    for (const auto & f : fields)
    {
      line += (line.empty() ? "" : ",") + tsallis::CsvField(f);
    }
    return header + "\n" + line + "\n";
  };
  const auto rows = tsallis::ParseClinicalCsv(withField("iterations", "12"));
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].metricEvaluations, 640u);
  EXPECT_EQ(rows[0].iterations, 12u);
  for (const char * column : { "metric_evaluations", "iterations" })
  {
    for (const char * bad : { "nan", "-3", "2.5", "1e300", "" })
    {
      try
      {
        tsallis::ParseClinicalCsv(withField(column, bad));
        ADD_FAILURE() << column << " = '" << bad << "' was read";
      }
      catch (const tsallis::InputError & e)
      {
        EXPECT_NE(std::string(e.what()).find(std::string("the ") + column + " '" + bad + "' is not a whole number"),
                  std::string::npos)
          << e.what();
      }
    }
  }
}

TEST(TsallisClinical, BadManifestsAreRefusedWithTheLine)
{
  const auto message = [](const std::string & text) {
    try
    {
      tsallis::ParseClinicalManifest(text, "m.csv");
    }
    catch (const tsallis::InputError & e)
    {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("").find("empty manifest"), std::string::npos);
  EXPECT_NE(message("fixed,moving\na,b\n").find("line 1: the header"), std::string::npos);
  EXPECT_NE(message("patient,fixed,moving,gold\np,a,b\n").find("line 2: expected 4 columns, found 3"),
            std::string::npos);
  EXPECT_NE(message("patient,fixed,moving,gold\np,,b,\n").find("must not be empty"), std::string::npos);
  EXPECT_NE(message("patient,fixed,moving,gold\np,a,ct.nii,\np,a,ct.nii,\n").find("line 3"), std::string::npos);
  EXPECT_NE(message("patient,fixed,moving,gold\n").find("no pair"), std::string::npos);
  EXPECT_THROW(tsallis::ReadClinicalManifest("/nonexistent/pairs.csv"), tsallis::InputError);
}

TEST(TsallisClinical, MeasureListsAreValidated)
{
  const auto m = tsallis::ParseMeasureList("nmi,mi,nmit:1.1,nmi");
  ASSERT_EQ(m.size(), 3u);
  EXPECT_EQ(m[2], "nmit:1.1");
  EXPECT_THROW(tsallis::ParseMeasureList("nmi,bogus"), std::invalid_argument);
  EXPECT_THROW(tsallis::ParseMeasureList("nmi,,mi"), std::invalid_argument);
  EXPECT_THROW(tsallis::ParseMeasureList("mi:0.5"), std::invalid_argument); // q belongs to mit and nmit only
}

TEST(TsallisClinical, CentresAlignedStartMapsFixedCentreToMovingCentre)
{
  const auto fixed = MakeBlobs();
  auto       moving = ImageType::New();
  moving->CopyInformation(fixed);
  moving->SetRegions(ImageType::RegionType(ImageType::SizeType{ { 20, 30, 10 } }));
  const double origin[3] = { 5.0, -7.0, 11.0 };
  moving->SetOrigin(origin);
  const auto t = tsallis::CentresAlignedTransform(fixed, moving);
  // Centre of the voxel-centre box, computed by hand.
  itk::Point<double, 3> cf, cm;
  for (unsigned int d = 0; d < 3; ++d)
  {
    cf[d] = fixed->GetOrigin()[d] + 0.5 * (fixed->GetLargestPossibleRegion().GetSize()[d] - 1) * fixed->GetSpacing()[d];
    cm[d] = origin[d] + 0.5 * (moving->GetLargestPossibleRegion().GetSize()[d] - 1) * moving->GetSpacing()[d];
  }
  EXPECT_LT(t->TransformPoint(cf).EuclideanDistanceTo(cm), 1e-9);
  // No rotation: a displacement is preserved.
  itk::Point<double, 3> q = cf;
  q[0] += 10.0;
  EXPECT_NEAR(t->TransformPoint(q)[0] - cm[0], 10.0, 1e-9);
}

TEST(TsallisClinical, OrthogonalViewsAlignThroughTheTruthWithThePhysicalAspect)
{
  const auto fixed = MakeBlobs(); // 80 x 72 x 64 mm
  const auto truth = Truth();
  const auto moving = MoveBy(fixed, truth);
  const auto difference = [&](const itk::TransformBase * t) {
    tsallis::OrthogonalViews f, m;
    tsallis::MakeOrthogonalViews(fixed, moving, t, f, m, 64);
    double      sum = 0.0;
    std::size_t n = 0;
    for (std::size_t v = 0; v < 3; ++v)
    {
      EXPECT_EQ(f[v].Width, m[v].Width);
      EXPECT_EQ(f[v].Height, m[v].Height);
      EXPECT_EQ(f[v].Values.size(), static_cast<std::size_t>(f[v].Width) * f[v].Height);
      for (std::size_t i = 0; i < f[v].Values.size(); ++i)
      {
        sum += std::abs(f[v].Values[i] - m[v].Values[i]);
      }
      n += f[v].Values.size();
    }
    // One spacing in every direction: axial x by y, coronal x by z, sagittal y by z, in voxel centres' extents
    // 78, 70 and 60 mm.
    EXPECT_NEAR(static_cast<double>(f[0].Width) / f[0].Height, 78.0 / 70.0, 0.05);
    EXPECT_NEAR(static_cast<double>(f[1].Width) / f[1].Height, 78.0 / 60.0, 0.05);
    EXPECT_NEAR(static_cast<double>(f[2].Width) / f[2].Height, 70.0 / 60.0, 0.05);
    return sum / static_cast<double>(n);
  };
  const double aligned = difference(truth);
  const double misaligned = difference(itk::IdentityTransform<double, 3>::New());
  EXPECT_LT(aligned, 0.2 * misaligned);
}

TEST(TsallisClinical, OverlayFigureHasARowPerRegistrationAndFilledCells)
{
  const auto               fixed = MakeBlobs();
  const auto               truth = Truth();
  const auto               moving = MoveBy(fixed, truth);
  tsallis::OrthogonalViews f, before, after;
  tsallis::MakeOrthogonalViews(fixed, moving, itk::IdentityTransform<double, 3>::New(), f, before, 64);
  tsallis::MakeOrthogonalViews(fixed, moving, truth, f, after, 64);
  const auto figure =
    tsallis::MakeOverlayFigure("Fused overlay: p1 ct_mr",
                               "MR",
                               "CT",
                               f,
                               { { "before: image centres aligned: mean corner error 7.00 mm", before },
                                 { "after nmi: mean corner error 0.50 mm", after } },
                               900);
  EXPECT_EQ(figure.ColumnTitles, (std::vector<std::string>{ "axial", "coronal", "sagittal" }));
  ASSERT_EQ(figure.RowTitles.size(), 2u);
  EXPECT_EQ(figure.RowTitles[1], "after nmi: mean corner error 0.50 mm");
  ASSERT_EQ(figure.Panels.size(), 2u);
  int panelsWidth = 0;
  for (std::size_t c = 0; c < 3; ++c)
  {
    panelsWidth += static_cast<int>(figure.ColumnWidths[c]);
    for (std::size_t r = 0; r < 2; ++r)
    {
      // Every panel fills its cell.
      EXPECT_EQ(figure.Panels[r][c].Width, figure.ColumnWidths[c]);
      EXPECT_EQ(figure.Panels[r][c].Height, figure.PanelHeight);
    }
  }
  EXPECT_NEAR(panelsWidth, 900 - 2 * tsallis::PanelFigureMetrics::Margin - 2 * tsallis::PanelFigureMetrics::Gap, 3);
  ASSERT_EQ(figure.Key.size(), 2u);
  EXPECT_NE(figure.Key[0].Label.find("MR (fixed)"), std::string::npos);
  EXPECT_NE(figure.Key[1].Label.find("edges of CT (moving)"), std::string::npos);
  EXPECT_DOUBLE_EQ(figure.Key[1].Colour[0], tsallis::OverlayEdgeColour[0]);
  // Edges are drawn in the key's colour, and where the transform is the truth they lie closer to the fixed
  // image's own edges: the two rows differ.
  const auto count = [&](const tsallis::RgbImage & panel) {
    std::size_t n = 0;
    for (std::size_t i = 0; i < panel.Pixels.size(); i += 3)
    {
      n += panel.Pixels[i] == 255 && panel.Pixels[i + 2] == 0 ? 1 : 0;
    }
    return n;
  };
  EXPECT_GT(count(figure.Panels[0][0]), 0u);
  EXPECT_GT(count(figure.Panels[1][0]), 0u);
  EXPECT_NE(figure.Panels[0][0].Pixels, figure.Panels[1][0].Pixels);

  const fs::path dir = FreshDirectory("overlay_figure");
  tsallis::WritePanelFigurePng(figure, (dir / "overlay.png").string());
  int width = 0, height = 0;
  ASSERT_TRUE(tsallis::ReadPngSize((dir / "overlay.png").string(), width, height));
  EXPECT_EQ(width, figure.Width);
  EXPECT_EQ(height, figure.Height);
  auto bad = figure;
  bad.Panels[1].pop_back();
  EXPECT_THROW(tsallis::WritePanelFigurePng(bad, (dir / "bad.png").string()), tsallis::FigureError);
  fs::remove_all(dir);
}

TEST(TsallisClinical, TrackingChartMarksEveryLevelAndDrawsSimilarity)
{
  tsallis::MeasureTrack nmi{
    "nmi", { 0, 0, 0, 1, 1, 2, 2 }, { 1, 2, 3, 1, 2, 1, 2 }, { -1.1, -1.2, -1.3, -1.25, -1.27, -1.2, -1.21 }
  };
  tsallis::MeasureTrack mit{
    "mit:0.9", { 0, 0, 1, 1, 1, 1, 2 }, { 1, 2, 1, 2, 3, 4, 1 }, { -0.5, -0.6, -0.55, -0.56, -0.57, -0.58, -0.5 }
  };
  tsallis::MeasureTrack empty{ "ncc", {}, {}, {} };
  const auto            chart = tsallis::MakeTrackingChart("Tracking", { nmi, mit, empty }, { 6, 3, 1.5 });
  EXPECT_NE(chart.YTitle.find("similarity"), std::string::npos);
  EXPECT_NE(chart.YTitle.find("higher is better"), std::string::npos);
  // Level 1 is 3 iterations long at most, level 2 4: level 2 starts after 3, level 3 after 7.
  ASSERT_EQ(chart.Markers.size(), 3u);
  EXPECT_EQ(chart.Markers[0].Label, "level 1: 6 mm");
  EXPECT_EQ(chart.Markers[1].Label, "level 2: 3 mm");
  EXPECT_EQ(chart.Markers[2].Label, "level 3: 1.5 mm");
  EXPECT_DOUBLE_EQ(chart.Markers[1].X, 3.5);
  EXPECT_DOUBLE_EQ(chart.Markers[2].X, 7.5);
  // A segment per level and measure (a level of one point gets a short flat stroke), the measure once in the
  // legend, values as similarity (- metric value).
  ASSERT_EQ(chart.Series.size(), 6u);
  EXPECT_EQ(chart.Series[0].Name, "nmi");
  EXPECT_TRUE(chart.Series[0].InLegend);
  EXPECT_FALSE(chart.Series[1].InLegend);
  EXPECT_EQ(chart.Series[0].Y, (std::vector<double>{ 1.1, 1.2, 1.3 }));
  EXPECT_EQ(chart.Series[1].X, (std::vector<double>{ 4.0, 5.0 }));
  EXPECT_EQ(chart.Series[5].Name, "mit:0.9");
  EXPECT_EQ(chart.Series[5].X, (std::vector<double>{ 8.0, 8.5 }));
  EXPECT_EQ(chart.Series[3].Colour[0], chart.Series[4].Colour[0]); // one colour per measure
  EXPECT_NE(chart.Series[0].Colour[0], chart.Series[3].Colour[0]);
}

TEST(TsallisClinical, RecoversAKnownTransformAndReportsCornerErrors)
{
  const fs::path     dir = FreshDirectory("known");
  ImageType::Pointer fixed, moving;
  const auto         pairs = WriteSyntheticPatient(dir, fixed, moving);
  ASSERT_EQ(pairs.size(), 2u);
  auto        settings = FastSettings(dir / "out", { "nmi", "mi" });
  std::size_t overlays = 0;
  settings.overlays = true;
  std::vector<tsallis::PanelFigure> figures;
  std::vector<std::string>          paths;
  settings.drawOverlay = [&](const tsallis::PanelFigure & f, const std::string & path) {
    figures.push_back(f);
    paths.push_back(fs::path(path).filename().string());
    ++overlays;
  };
  const auto rows = tsallis::RunClinicalStudy(pairs, settings);
  ASSERT_EQ(rows.size(), 4u);
  ASSERT_EQ(overlays, 2u); // one figure per pair
  std::sort(paths.begin(), paths.end());
  EXPECT_EQ(paths, (std::vector<std::string>{ "overlay_p1_ct_mr.png", "overlay_p1_ct_mr_rire.png" }))
    << paths[0] << " " << paths[1];
  for (const auto & f : figures)
  {
    // A row per registration: before, then each measure with its mean corner error from the rows.
    ASSERT_EQ(f.RowTitles.size(), 3u);
    EXPECT_EQ(f.RowTitles[0].rfind("before: image centres aligned: mean corner error ", 0), 0u) << f.RowTitles[0];
    EXPECT_EQ(f.RowTitles[1].rfind("after nmi: mean corner error ", 0), 0u) << f.RowTitles[1];
    EXPECT_EQ(f.RowTitles[2].rfind("after mi: mean corner error ", 0), 0u) << f.RowTitles[2];
    EXPECT_EQ(f.Panels.size(), 3u);
  }
  for (const auto & r : rows)
  {
    bool found = false;
    for (const auto & f : figures)
    {
      for (const auto & t : f.RowTitles)
      {
        std::ostringstream expected;
        expected << "after " << r.measure << ": mean corner error " << std::fixed << std::setprecision(2)
                 << r.errors.mean << " mm";
        found = found || t == expected.str();
      }
    }
    EXPECT_TRUE(found) << r.pair << " " << r.measure;
  }

  const auto truth = Truth();
  // The truth moves the corners by several mm; the start (identity here) is that far off.
  const double startError = MeanCornerDistance(truth, itk::IdentityTransform<double, 3>::New(), moving);
  ASSERT_GT(startError, 4.0);
  for (const auto & r : rows)
  {
    SCOPED_TRACE(r.pair + " " + r.measure);
    ASSERT_EQ(r.status, "ok") << r.message;
    EXPECT_TRUE(r.hasGold);
    EXPECT_NEAR(r.startErrors.mean, startError, 1e-3);
    EXPECT_LT(r.errors.mean, 1.0);
    EXPECT_LE(r.errors.median, r.errors.max);
    // The errors agree with an independent computation from the written transform.
    auto read = tsallis::ReadTransform((dir / "out" / r.transform).string());
    auto result = dynamic_cast<itk::Transform<double, 3, 3> *>(read.GetPointer());
    ASSERT_NE(result, nullptr);
    EXPECT_NEAR(r.errors.mean, MeanCornerDistance(result, truth, moving), 1e-3);
    // The RIRE file maps the moving corners like the written transform's inverse.
    const auto rire = tsallis::ReadRireTransformation((dir / "out" / r.rireFile).string());
    EXPECT_LT(rire.newPoints[7].EuclideanDistanceTo(result->GetInverseTransform()->TransformPoint(rire.points[7])),
              1e-3);
    EXPECT_TRUE(fs::is_regular_file(dir / "out" / "tracking" / ("p1_" + r.pair + "_" + r.measure + ".csv")));
  }
  // A RIRE-file gold standard gives the same errors as the .tfm one (same deterministic registration).
  EXPECT_NEAR(rows[0].errors.mean, rows[2].errors.mean, 1e-3);
  EXPECT_NEAR(rows[1].errors.max, rows[3].errors.max, 1e-3);

  // Summary per measure and pair: one patient, so the summary is the row.
  const auto summaries = tsallis::SummariseClinicalRows(rows);
  ASSERT_EQ(summaries.size(), 4u);
  EXPECT_EQ(summaries[0].measure, "nmi");
  EXPECT_EQ(summaries[0].count, 1u);
  EXPECT_NEAR(summaries[0].meanOfMeans, rows[0].errors.mean, 1e-4);
  EXPECT_NEAR(summaries[0].maxOfMax, rows[0].errors.max, 1e-4);

  const std::string md = tsallis::ReadTextFile((dir / "out" / "clinical.md").string());
  EXPECT_NE(md.find("| p1 | ct_mr | nmi |"), std::string::npos);
  EXPECT_NE(md.find("## Summary per measure"), std::string::npos);
  // The tracking recorded one value per iteration, ending at the level's final value and improving overall.
  std::vector<tsallis::TrackPoint> track;
  auto                             options = settings.registration;
  options.metric = "nmi";
  const auto result = tsallis::RegisterImagesTracked(fixed, moving, options, &track);
  ASSERT_GE(track.size(), 2u);
  EXPECT_EQ(track.back().level, 1u);
  EXPECT_NEAR(track.back().value, result.levels.back().value, 1e-9);
  EXPECT_LT(track.back().value, track.front().value);
  // The study's tracking file reads back as the same points, value for value (the shortest round-trip text).
  const auto readBack = tsallis::ReadTrackingCsv((dir / "out" / "tracking" / "p1_ct_mr_nmi.csv").string(),
                                                 settings.registration.levels.size());
  ASSERT_EQ(readBack.size(), track.size());
  for (std::size_t i = 0; i < track.size(); ++i)
  {
    EXPECT_EQ(readBack[i].level, track[i].level) << i;
    EXPECT_EQ(readBack[i].iteration, track[i].iteration) << i;
    EXPECT_EQ(readBack[i].value, track[i].value) << i;
  }
  fs::remove_all(dir);
}

// A tracking file read back for the chart (an edited or damaged one) is refused with its line, never used: a level
// of -1 read with std::stoul indexed the chart's level table at 2^32 - 1.
TEST(TsallisClinical, TrackingFilesAreReadBackOrRefusedWithTheLine)
{
  const fs::path    dir = FreshDirectory("tracking_read");
  const std::string path = (dir / "t.csv").string();
  const std::string header = "level,iteration,value,similarity\n";
  EXPECT_TRUE(tsallis::ReadTrackingCsv(path, 3).empty()); // no file: no track

  tsallis::WriteTextFile(path, header + "0,1,-1.25,1.25\n\n2,17,null,null\n");
  const auto points = tsallis::ReadTrackingCsv(path, 3);
  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(points[0].level, 0u);
  EXPECT_EQ(points[0].iteration, 1u);
  EXPECT_EQ(points[0].value, -1.25);
  EXPECT_EQ(points[1].level, 2u);
  EXPECT_EQ(points[1].iteration, 17u);
  EXPECT_TRUE(std::isnan(points[1].value));

  const std::pair<std::string, std::string> bad[] = {
    { header + "-1,1,0.5,-0.5\n", "the level '-1' is not a whole number from 0 to 3 - 1" },
    { header + "3,1,0.5,-0.5\n", "the level '3' is not a whole number from 0 to 3 - 1" },
    { header + "4294967295,1,0.5,-0.5\n", "the level '4294967295'" },
    { header + "x,1,0.5,-0.5\n", "the level 'x'" },
    { header + "0,0,0.5,-0.5\n", "the iteration '0' is not a whole number from 1 to 2^53" },
    { header + "0,2.5,0.5,-0.5\n", "the iteration '2.5'" },
    { header + "0,-4,0.5,-0.5\n", "the iteration '-4'" },
    { header + "0,1,abc,-0.5\n", "the value 'abc' is not a number" },
    { header + "0,1,inf,-0.5\n", "the value 'inf' is not a number" },
    { header + "0,1\n", "2 fields, not the 4" },
    { "level,iteration,value\n0,1,0.5\n", "not a tracking file" },
  };
  for (const auto & [text, message] : bad)
  {
    tsallis::WriteTextFile(path, text);
    try
    {
      tsallis::ReadTrackingCsv(path, 3);
      ADD_FAILURE() << "read: " << text;
    }
    catch (const tsallis::InputError & e)
    {
      const std::string what = e.what();
      EXPECT_NE(what.find(message), std::string::npos) << what;
      EXPECT_EQ(what.rfind(path, 0), 0u) << what; // the message starts with the file
      if (text.rfind(header, 0) == 0)
      {
        EXPECT_NE(what.find(" line 2: "), std::string::npos) << what;
      }
    }
  }
  fs::remove_all(dir);
}

TEST(TsallisClinical, ResumesWithoutRedoingFinishedRows)
{
  const fs::path     dir = FreshDirectory("resume");
  ImageType::Pointer fixed, moving;
  auto               pairs = WriteSyntheticPatient(dir, fixed, moving);
  pairs.resize(1);
  const auto first = tsallis::RunClinicalStudy(pairs, FastSettings(dir / "out", { "nmi" }));
  ASSERT_EQ(first.size(), 1u);
  // Mark the finished row so that a re-run that recomputed it would be noticed.
  const fs::path csv = dir / "out" / "clinical.csv";
  std::string    text = tsallis::ReadTextFile(csv.string());
  auto           rows = tsallis::ParseClinicalCsv(text);
  rows[0].seconds = 12345.0;
  tsallis::WriteTextFile(csv.string(),
                         tsallis::ClinicalCsvHeader() + "\n" + tsallis::FormatClinicalCsvRow(rows[0]) + "\n");

  std::vector<std::string> log;
  auto                     settings = FastSettings(dir / "out", { "nmi", "ecc" });
  settings.log = [&log](const std::string & line) { log.push_back(line); };
  const auto second = tsallis::RunClinicalStudy(pairs, settings);
  ASSERT_EQ(second.size(), 2u);
  EXPECT_EQ(second[0].measure, "nmi");
  EXPECT_DOUBLE_EQ(second[0].seconds, 12345.0); // kept, not recomputed
  EXPECT_EQ(second[1].measure, "ecc");
  EXPECT_EQ(second[1].status, "ok");
  ASSERT_FALSE(log.empty());
  EXPECT_NE(log[0].find("1 already in"), std::string::npos);
  EXPECT_NE(log[0].find("1 to run"), std::string::npos);
  EXPECT_EQ(tsallis::ParseClinicalCsv(tsallis::ReadTextFile(csv.string())).size(), 2u);

  // Other registration settings in the same directory are refused, and nothing is changed: rows of one schedule
  // are never resumed with another.
  const std::string before = tsallis::ReadTextFile(csv.string());
  const std::string record = tsallis::ReadTextFile((dir / "out" / "clinical_options.json").string());
  EXPECT_NE(record.find("\"pyramid\": \"8,4\""), std::string::npos) << record;
  auto otherLevels = FastSettings(dir / "out", { "nmi", "ecc" });
  otherLevels.registration.levels = { 8.0 };
  try
  {
    tsallis::RunClinicalStudy(pairs, otherLevels);
    ADD_FAILURE() << "other levels were accepted";
  }
  catch (const tsallis::UsageError & e)
  {
    EXPECT_NE(std::string(e.what()).find("holds a study with other options (recorded \"pyramid\": \"8,4\", but now "
                                         "\"pyramid\": \"8\","),
              std::string::npos)
      << e.what();
  }
  auto refined = FastSettings(dir / "out", { "nmi" });
  refined.registration.finalRefinementDivisor = 4.0;
  EXPECT_THROW(tsallis::RunClinicalStudy(pairs, refined), tsallis::UsageError);
  EXPECT_EQ(tsallis::ReadTextFile(csv.string()), before);
  EXPECT_EQ(tsallis::ReadTextFile((dir / "out" / "clinical_options.json").string()), record);
  fs::remove_all(dir);
}

namespace
{
// Runs the study with overlays on; during receives ITK's global thread count each time a pair's overlay is drawn
// (inside the pair's job).
std::vector<tsallis::ClinicalRow>
RunRecordingOverlayThreads(const std::vector<tsallis::ClinicalPair> & pairs, tsallis::ClinicalSettings settings,
                           std::vector<itk::ThreadIdType> & during)
{
  std::mutex mutex;
  settings.overlays = true;
  settings.drawOverlay = [&](const tsallis::PanelFigure &, const std::string &) {
    const std::lock_guard<std::mutex> lock(mutex);
    during.push_back(itk::MultiThreaderBase::GetGlobalDefaultNumberOfThreads());
  };
  return tsallis::RunClinicalStudy(pairs, settings);
}
} // namespace

// Parallel pairs share the threads --threads set (ITK's global default) and leave it as it was: the study used
// to set the global count from the number of cores and never restore it.
TEST(TsallisClinical, ParallelPairsShareTheThreadsAndRestoreThem)
{
  const fs::path     dir = FreshDirectory("threads");
  ImageType::Pointer fixed, moving;
  const auto         pairs = WriteSyntheticPatient(dir, fixed, moving);
  ASSERT_EQ(pairs.size(), 2u);
  const auto before = itk::MultiThreaderBase::GetGlobalDefaultNumberOfThreads();
  itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(4);
  auto settings = FastSettings(dir / "out", { "nmi" });
  settings.jobs = 2;
  std::vector<itk::ThreadIdType> during;
  const auto                     rows = RunRecordingOverlayThreads(pairs, settings, during);
  const auto                     after = itk::MultiThreaderBase::GetGlobalDefaultNumberOfThreads();
  itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(before);
  ASSERT_EQ(rows.size(), 2u);
  ASSERT_FALSE(during.empty());
  for (const auto threads : during)
  {
    EXPECT_EQ(threads, 2u); // 4 threads shared by 2 jobs
  }
  EXPECT_EQ(after, 4u);
  fs::remove_all(dir);
}

// settings.threads (--threads) is the number shared out, whatever ITK's global count is; the global count comes back.
TEST(TsallisClinical, TheThreadsSettingIsSharedOutAndTheGlobalCountRestored)
{
  const fs::path     dir = FreshDirectory("threads-setting");
  ImageType::Pointer fixed, moving;
  const auto         pairs = WriteSyntheticPatient(dir, fixed, moving);
  ASSERT_EQ(pairs.size(), 2u);
  const auto before = itk::MultiThreaderBase::GetGlobalDefaultNumberOfThreads();
  itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(5);
  for (const unsigned int jobs : { 1u, 2u })
  {
    auto settings = FastSettings(dir / ("out" + std::to_string(jobs)), { "nmi" });
    settings.jobs = jobs;
    settings.threads = 2;
    std::vector<itk::ThreadIdType> during;
    const auto                     rows = RunRecordingOverlayThreads(pairs, settings, during);
    ASSERT_EQ(rows.size(), 2u);
    EXPECT_EQ(during, std::vector<itk::ThreadIdType>(2, jobs == 1 ? 2u : 1u)) << jobs << " jobs";
    EXPECT_EQ(itk::MultiThreaderBase::GetGlobalDefaultNumberOfThreads(), 5u);
  }
  itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(before);
  fs::remove_all(dir);
}

TEST(TsallisClinical, BadInputsFailBeforeAnyRegistration)
{
  const fs::path     dir = FreshDirectory("bad");
  ImageType::Pointer fixed, moving;
  auto               pairs = WriteSyntheticPatient(dir, fixed, moving);
  auto               broken = pairs;
  broken[1].moving = (dir / "missing.mha").string();
  EXPECT_THROW(tsallis::RunClinicalStudy(broken, FastSettings(dir / "out1", { "nmi" })), tsallis::InputError);
  EXPECT_FALSE(fs::exists(dir / "out1" / "clinical.csv"));
  broken = pairs;
  broken[0].gold = (dir / "nothing.tfm").string();
  EXPECT_THROW(tsallis::RunClinicalStudy(broken, FastSettings(dir / "out2", { "nmi" })), tsallis::InputError);
  EXPECT_THROW(tsallis::RunClinicalStudy(pairs, FastSettings(dir / "out3", { "nope" })), tsallis::UsageError);
  fs::remove_all(dir);
}

TEST(TsallisClinical, CsvRowsRoundTrip)
{
  tsallis::ClinicalRow r;
  r.patient = "patient_005";
  r.pair = "ct_mr_T1";
  r.measure = "nmit:1.1";
  r.hasGold = true;
  for (unsigned int c = 0; c < 8; ++c)
  {
    r.errors.perCorner[c] = 0.5 + c;
  }
  r.errors = tsallis::SummariseCornerErrors(r.errors.perCorner);
  r.message = "a, \"quoted\" note";
  const auto back = tsallis::ParseClinicalCsv(tsallis::ClinicalCsvHeader() + "\n" + tsallis::FormatClinicalCsvRow(r));
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].measure, "nmit:1.1");
  EXPECT_EQ(back[0].message, r.message);
  EXPECT_NEAR(back[0].errors.mean, 4.0, 1e-4);
  EXPECT_NEAR(back[0].errors.median, 4.0, 1e-4);
  EXPECT_NEAR(back[0].errors.max, 7.5, 1e-4);
  EXPECT_THROW(tsallis::ParseClinicalCsv("a,b\n1,2\n"), tsallis::InputError);
}

TEST(TsallisClinical, ScansARireStyleDirectory)
{
  const fs::path dir = FreshDirectory("rire");
  for (const char * d : { "patient_001/ct", "patient_001/mr_T1", "patient_001/pet", "patient_002/mr_T1", "notes" })
  {
    fs::create_directories(dir / d);
  }
  tsallis::WriteTextFile((dir / "patient_001/ct/patient_001_ct.mhd").string(), "x");
  tsallis::WriteTextFile((dir / "patient_001/mr_T1/patient_001_mr_T1.mhd").string(), "x");
  tsallis::WriteTextFile((dir / "patient_001/ct_mr_T1.standard").string(), "x");
  const auto pairs = tsallis::ScanRireDirectory(dir.string());
  ASSERT_EQ(pairs.size(), 2u); // ct and pet of patient_001; patient_002 has no moving image
  EXPECT_EQ(pairs[0].patient, "patient_001");
  EXPECT_EQ(pairs[0].modality, "ct_mr_T1");
  EXPECT_EQ(fs::path(pairs[0].moving).filename(), "patient_001_ct.mhd");
  EXPECT_EQ(fs::path(pairs[0].gold).filename(), "ct_mr_T1.standard");
  EXPECT_EQ(pairs[1].modality, "pet_mr_T1");
  EXPECT_EQ(pairs[1].moving, (dir / "patient_001/pet").string()); // no file: a DICOM directory
  EXPECT_EQ(pairs[1].gold, "");
  EXPECT_THROW(tsallis::ScanRireDirectory((dir / "notes").string()), tsallis::InputError);
  fs::remove_all(dir);
}

TEST(TsallisReport, GathersSectionsTablesAndRelativeLinks)
{
  const fs::path dir = FreshDirectory("report");
  fs::create_directories(dir / "clinical" / "figures");
  fs::create_directories(dir / "capture");
  fs::create_directories(dir / "overlap");
  tsallis::ClinicalRow r;
  r.patient = "p1";
  r.pair = "ct_mr";
  r.measure = "nmi";
  r.hasGold = true;
  r.rireFile = "transforms/p1_ct_mr_nmi_rire.txt";
  tsallis::WriteTextFile((dir / "clinical" / "clinical.md").string(),
                         tsallis::FormatClinicalMarkdown({ r }, "Ran one pair."));
  tsallis::WriteTextFile((dir / "clinical" / "clinical.json").string(),
                         "{\n  \"experiment\": \"clinical\",\n  \"description\": \"Ran one pair.\"\n}\n");
  tsallis::WriteTextFile((dir / "clinical" / "figures" / "tracking_p1_ct_mr.png").string(), "png");
  tsallis::WriteTextFile((dir / "clinical" / "figures" / "overlay_p1_ct_mr.png").string(), "png");
  tsallis::WriteTextFile((dir / "capture" / "capture_successes.png").string(), "png");
  tsallis::WriteTextFile((dir / "capture" / "capture_vs_paper.png").string(), "png");
  tsallis::WriteTextFile((dir / "overlap" / "overlap_peak_vs_fov.png").string(), "png");
  tsallis::WriteTextFile((dir / "capture" / "capture_range.md").string(),
                         "# Capture range\n\n| a | b |\n|---|---|\n| 1 | 2 |\n");
  tsallis::WriteTextFile((dir / "overlap" / "overlap_peaks.csv").string(), "measure,fov,peak_theta\nnmi,1,0\n");
  tsallis::WriteTextFile((dir / "overlap" / "nmi.png").string(), "png");

  const std::string path = tsallis::WriteReport(dir.string());
  EXPECT_EQ(fs::path(path), dir / "report.md");
  const std::string md = tsallis::ReadTextFile(path);
  for (const char * expected : { "## Studies run",
                                 "clinical/clinical.json",
                                 "experiment: clinical",
                                 "## Experiment 1: overlap simulation",
                                 "| measure | fov | peak_theta |",
                                 "| nmi | 1 | 0 |",
                                 "](overlap/nmi.png)",
                                 "## Experiment 2: capture range",
                                 "### Capture range",
                                 "## Experiment 3: clinical accuracy",
                                 "### Corner errors per pair and measure",
                                 "](clinical/transforms/p1_ct_mr_nmi_rire.txt)",
                                 "![tracking_p1_ct_mr](clinical/figures/tracking_p1_ct_mr.png)",
                                 "](clinical/figures/overlay_p1_ct_mr.png)\n\n*The MR in grey with the moving",
                                 "](capture/capture_successes.png)\n\n*The table above as a heat map",
                                 "](capture/capture_vs_paper.png)\n\n*Ours against the paper cell by cell",
                                 "](overlap/overlap_peak_vs_fov.png)\n\n*Where each measure peaks" })
  {
    EXPECT_NE(md.find(expected), std::string::npos) << expected << "\n" << md;
  }
  EXPECT_EQ(md.find("Other figures"), std::string::npos);
  // Every figure sits next to its table: the capture heat maps after the capture table, the peak chart right
  // after the peak table (before the other overlap curves), the overlays and tracking charts after clinical.md.
  EXPECT_LT(md.find("| 1 | 2 |"), md.find("](capture/capture_successes.png)"));
  EXPECT_LT(md.find("](capture/capture_successes.png)"), md.find("## Experiment 3"));
  EXPECT_LT(md.find("| nmi | 1 | 0 |"), md.find("](overlap/overlap_peak_vs_fov.png)"));
  EXPECT_LT(md.find("](overlap/overlap_peak_vs_fov.png)"), md.find("](overlap/nmi.png)"));
  EXPECT_LT(md.find("### Corner errors per pair and measure"), md.find("](clinical/figures/overlay_p1_ct_mr.png)"));
  // Regenerating does not include the report in itself.
  EXPECT_EQ(tsallis::GenerateReport(dir.string()).find("report.md"), std::string::npos);

  const fs::path empty = FreshDirectory("report_empty");
  EXPECT_THROW(tsallis::GenerateReport(empty.string()), tsallis::InputError);
  EXPECT_THROW(tsallis::GenerateReport((dir / "missing").string()), tsallis::InputError);
  fs::remove_all(dir);
  fs::remove_all(empty);
}
