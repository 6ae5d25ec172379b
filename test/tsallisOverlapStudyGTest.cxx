/*=========================================================================
 *  Tests of the overlap study (experiment 1) and of the figure code of the
 *  tsallis tool.
 *=========================================================================*/
#include "tsallisFigureLayouts.h"
#include "tsallisFigures.h"
#include "tsallisOverlapStudy.h"

#include "itkHalfCircleOverlapModel.h"
#include "itkImageFileReader.h"
#include "itkMath.h"
#include "itkRGBPixel.h"
#include "itksys/SystemTools.hxx"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

namespace
{
std::vector<std::string>
SplitCsvLine(const std::string & line)
{
  std::vector<std::string> fields;
  std::string              field;
  std::istringstream       in(line);
  while (std::getline(in, field, ','))
  {
    fields.push_back(field);
  }
  return fields;
}

tsallis::OverlapStudySettings
SmallSettings()
{
  tsallis::OverlapStudySettings s;
  s.FieldsOfView = { 2.5, 5.0, 20.0 };
  s.ThetaMinDegrees = -90.0;
  s.ThetaMaxDegrees = 90.0;
  s.ThetaStepDegrees = 2.0;
  return s;
}

std::string
TemporaryDirectory(const std::string & name)
{
  // Under the temporary directory, as the other tool tests do: a run from the source tree leaves nothing there.
  const std::filesystem::path dir =
    std::filesystem::temp_directory_path() / ("tsallisOverlapStudyGTest-" + std::to_string(::getpid())) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}
} // namespace

TEST(OverlapStudy, AnglesIncludeZeroAndBothEnds)
{
  const tsallis::OverlapStudySettings defaults;
  const auto                          angles = tsallis::OverlapStudyAngles(defaults);
  ASSERT_EQ(angles.size(), 361u);
  EXPECT_EQ(angles.front(), -180.0);
  EXPECT_EQ(angles.back(), 180.0);
  EXPECT_EQ(angles[180], 0.0);

  tsallis::OverlapStudySettings s;
  s.ThetaMinDegrees = -1.0;
  s.ThetaMaxDegrees = 1.0;
  s.ThetaStepDegrees = 0.1; // not exactly representable: the end point must still be reached
  const auto fine = tsallis::OverlapStudyAngles(s);
  ASSERT_EQ(fine.size(), 21u);
  EXPECT_EQ(fine[10], 0.0);
  EXPECT_NEAR(fine.back(), 1.0, 1e-12);
}

TEST(OverlapStudy, BadSettingsThrow)
{
  const auto bad = [](const std::function<void(tsallis::OverlapStudySettings &)> & change) {
    tsallis::OverlapStudySettings s;
    change(s);
    EXPECT_THROW(tsallis::RunOverlapStudy(s), std::invalid_argument);
  };
  bad([](tsallis::OverlapStudySettings & s) { s.Qs = { 1.0, 0.0 }; });
  bad([](tsallis::OverlapStudySettings & s) { s.Qs = { -0.5 }; });
  bad([](tsallis::OverlapStudySettings & s) { s.Qs.clear(); });
  bad([](tsallis::OverlapStudySettings & s) { s.FieldsOfView = { 3.0, -1.0 }; });
  bad([](tsallis::OverlapStudySettings & s) { s.FieldsOfView.clear(); });
  bad([](tsallis::OverlapStudySettings & s) { s.ThetaStepDegrees = 0.0; });
  bad([](tsallis::OverlapStudySettings & s) { s.ThetaMinDegrees = 10.0, s.ThetaMaxDegrees = -10.0; });
  bad([](tsallis::OverlapStudySettings & s) { s.ThetaMaxDegrees = std::nan(""); });
  bad([](tsallis::OverlapStudySettings & s) { s.Radius = 0.0; });
  bad([](tsallis::OverlapStudySettings & s) { s.HalfHeight = -2.0; });
  bad([](tsallis::OverlapStudySettings & s) { s.ThetaStepDegrees = 1e-6; }); // far too many angles
}

TEST(OverlapStudy, CsvHasTheMeasuresOfTheModel)
{
  const auto         settings = SmallSettings();
  const auto         table = tsallis::RunOverlapStudy(settings);
  std::ostringstream csv;
  tsallis::WriteOverlapStudyCsv(table, csv);

  std::istringstream in(csv.str());
  std::string        line;
  ASSERT_TRUE(std::getline(in, line));
  const auto header = SplitCsvLine(line);
  ASSERT_EQ(header.size(), 10u + 2u * settings.Qs.size());
  EXPECT_EQ(header[0], "fov");
  EXPECT_EQ(header[1], "theta_deg");
  EXPECT_EQ(header[8], "NMI");
  EXPECT_EQ(header[10], "MIT_q0.9");
  EXPECT_EQ(header[11], "MIT_q1");
  EXPECT_EQ(header[14 + 2], "NMIT_q1.1");
  std::map<std::string, std::size_t> column;
  for (std::size_t i = 0; i < header.size(); ++i)
  {
    column[header[i]] = i;
  }

  auto model = itk::HalfCircleOverlapModel::New();
  model->SetRadius(settings.Radius);
  model->SetHalfHeight(settings.HalfHeight);
  std::size_t rows = 0;
  // Per FOV: the row of the NMI maximum, and the value of each column at theta = 0.
  std::map<double, std::pair<double, double>> nmiMax; // fov -> (max NMI, theta)
  while (std::getline(in, line))
  {
    const auto fields = SplitCsvLine(line);
    ASSERT_EQ(fields.size(), header.size()) << line;
    std::vector<double> v;
    for (const auto & f : fields)
    {
      v.push_back(std::stod(f));
    }
    ++rows;
    const double fov = v[0];
    const double theta = v[1];
    // Probabilities sum to one; MIT at q = 1 is MI and NMIT at q = 1 is NMI.
    EXPECT_NEAR(v[3] + v[4] + v[5] + v[6], 1.0, 1e-12);
    EXPECT_NEAR(v[column["MIT_q1"]], v[column["MI"]], 1e-12);
    EXPECT_NEAR(v[column["NMIT_q1"]], v[column["NMI"]], 1e-12);
    // The values are the model's, for the angle in degrees.
    if (static_cast<long>(theta) % 30 == 0)
    {
      const auto m = model->ComputeMeasures(theta * itk::Math::pi / 180.0, fov, 1.2);
      EXPECT_NEAR(v[column["NMI"]], m.NormalizedMutualInformation, 1e-13);
      EXPECT_NEAR(v[column["ECC"]], m.EntropyCorrelationCoefficient, 1e-13);
      EXPECT_NEAR(v[column["MIT_q1.2"]], m.TsallisMutualInformation, 1e-13);
      EXPECT_NEAR(v[column["NMIT_q1.2"]], m.NormalizedTsallisMutualInformation, 1e-13);
      EXPECT_NEAR(v[2], model->ComputeOverlapArea(theta * itk::Math::pi / 180.0, fov), 1e-12);
    }
    auto & best = nmiMax[fov];
    if (v[column["NMI"]] > best.first)
    {
      best = { v[column["NMI"]], theta };
    }
  }
  EXPECT_EQ(rows, settings.FieldsOfView.size() * 91u);
  ASSERT_EQ(nmiMax.size(), settings.FieldsOfView.size());
  for (const auto & entry : nmiMax)
  {
    EXPECT_EQ(entry.second.second, 0.0) << "NMI maximum of FOV " << entry.first;
    EXPECT_NEAR(entry.second.first, 2.0, 1e-12);
  }
}

TEST(OverlapStudy, PeaksShowTheOverlapEffect)
{
  const auto table = tsallis::RunOverlapStudy(SmallSettings());
  const auto peaks = tsallis::FindOverlapStudyPeaks(table);
  ASSERT_EQ(peaks.size(), 3u * (3u + 2u * 4u));
  std::map<std::pair<double, std::string>, tsallis::OverlapStudyPeak> byKey;
  for (const auto & p : peaks)
  {
    byKey[{ p.FieldOfView, p.Measure }] = p;
  }
  const auto peak = [&byKey](double fov, const std::string & measure) { return byKey[{ fov, measure }]; };
  for (const double fov : { 2.5, 5.0, 20.0 })
  {
    // The normalised measures peak at alignment for every FOV and q (Studholme 1999).
    for (const std::string m : { "NMI", "ECC", "NMIT_q0.9", "NMIT_q1", "NMIT_q1.1", "NMIT_q1.2" })
    {
      EXPECT_EQ(peak(fov, m).ThetaDegrees, 0.0) << m << " FOV " << fov;
      EXPECT_EQ(peak(fov, m).Maximum, peak(fov, m).ValueAtZero) << m << " FOV " << fov;
    }
  }
  // Small FOV: MI peaks at alignment too. Large FOV: the shrinking overlap of the rotated field of view raises MI
  // away from alignment, so its maximum is misplaced - the effect the normalised measure removes.
  EXPECT_EQ(peak(2.5, "MI").ThetaDegrees, 0.0);
  EXPECT_NE(peak(20.0, "MI").ThetaDegrees, 0.0);
  EXPECT_GT(peak(20.0, "MI").Maximum, peak(20.0, "MI").ValueAtZero + 0.01);
  EXPECT_NE(peak(20.0, "MIT_q1.2").ThetaDegrees, 0.0);
  // MI is symmetric in theta, so the misplaced maximum has a mirror image.
  std::ostringstream peaksCsv;
  tsallis::WriteOverlapStudyPeaksCsv(peaks, peaksCsv);
  EXPECT_NE(peaksCsv.str().find("20,NMI,0,2,2\n"), std::string::npos) << peaksCsv.str();
}

TEST(OverlapStudy, ChartsHaveOneCurvePerSeries)
{
  const auto settings = SmallSettings();
  const auto table = tsallis::RunOverlapStudy(settings);
  const auto charts = tsallis::MakeOverlapStudyCharts(table);
  ASSERT_EQ(charts.size(), 3u + 2u * settings.Qs.size() + settings.FieldsOfView.size() + 1u);
  std::map<std::string, const tsallis::LineChart *> byName;
  for (const auto & c : charts)
  {
    byName[c.FileName] = &c.Chart;
    EXPECT_FALSE(c.Chart.Title.empty());
    EXPECT_FALSE(c.Chart.XTitle.empty());
    EXPECT_FALSE(c.Chart.YTitle.empty());
    for (const auto & s : c.Chart.Series)
    {
      const std::size_t n =
        c.FileName == "overlap_peak_vs_fov.png" ? settings.FieldsOfView.size() : table.ThetaDegrees.size();
      EXPECT_EQ(s.X.size(), n);
      EXPECT_EQ(s.Y.size(), n);
    }
  }
  ASSERT_EQ(byName.count("overlap_NMI.png"), 1u);
  ASSERT_EQ(byName.count("overlap_NMIT_q1.1.png"), 1u);
  ASSERT_EQ(byName.count("overlap_fov20.png"), 1u);
  const auto & nmi = *byName["overlap_NMI.png"];
  ASSERT_EQ(nmi.Series.size(), settings.FieldsOfView.size());
  EXPECT_EQ(nmi.Series[1].Name, "FOV 5");
  EXPECT_NEAR(nmi.Series[1].Y[45], 2.0, 1e-12); // theta = 0 is the 46th angle of -90:2:90
  // The per-FOV comparison rescales every curve to [0, 1] with both ends reached.
  for (const auto & s : byName["overlap_fov20.png"]->Series)
  {
    const auto range = std::minmax_element(s.Y.begin(), s.Y.end());
    EXPECT_DOUBLE_EQ(*range.first, 0.0) << s.Name;
    EXPECT_DOUBLE_EQ(*range.second, 1.0) << s.Name;
  }
  EXPECT_EQ(tsallis::FormatNumber(1.1), "1.1");
  EXPECT_EQ(tsallis::FormatNumber(0.9), "0.9");
  EXPECT_EQ(tsallis::FormatNumber(20.0), "20");
  EXPECT_EQ(tsallis::FormatNumber(180.0), "180");
  EXPECT_EQ(tsallis::FormatNumber(-0.25), "-0.25");
  EXPECT_EQ(std::stod(tsallis::FormatNumber(0.1 + 0.2)), 0.1 + 0.2);
}

TEST(Figures, OverlayPngHasTheExpectedPixels)
{
  const std::string dir = TemporaryDirectory("overlay");
  tsallis::Slice2D  fixed, moving;
  fixed.Width = moving.Width = 4;
  fixed.Height = moving.Height = 2;
  // Fixed: a ramp along x, 0..3. Moving: bright only in the top-left pixel.
  for (unsigned y = 0; y < 2; ++y)
  {
    for (unsigned x = 0; x < 4; ++x)
    {
      fixed.Values.push_back(static_cast<float>(x));
      moving.Values.push_back(x == 0 && y == 0 ? 10.0f : 0.0f);
    }
  }
  using ImageType = itk::Image<itk::RGBPixel<unsigned char>, 2>;
  const auto read = [](const std::string & file) {
    auto reader = itk::ImageFileReader<ImageType>::New();
    reader->SetFileName(file);
    reader->Update();
    return ImageType::Pointer(reader->GetOutput());
  };
  const auto pixel = [](const ImageType::Pointer & image, int x, int y) { return image->GetPixel({ { x, y } }); };

  tsallis::OverlayOptions colour; // magenta, alpha 0.6
  tsallis::WriteOverlayPng(fixed, moving, dir + "/colour.png", colour);
  const auto c = read(dir + "/colour.png");
  ASSERT_EQ(c->GetLargestPossibleRegion().GetSize()[0], 4u);
  ASSERT_EQ(c->GetLargestPossibleRegion().GetSize()[1], 2u);
  // Row 0 of the slice is row 0 of the PNG (read back by ITK).
  EXPECT_EQ(pixel(c, 0, 0)[0], 153); // (1 - 0.6) * 0 + 0.6 * 1 * 1
  EXPECT_EQ(pixel(c, 0, 0)[1], 0);
  EXPECT_EQ(pixel(c, 0, 0)[2], 153);
  EXPECT_EQ(pixel(c, 0, 1)[0], 0);   // fixed 0, moving 0: black
  EXPECT_EQ(pixel(c, 3, 1)[0], 255); // fixed at its maximum, no moving: white grey
  EXPECT_EQ(pixel(c, 3, 1)[1], 255);
  EXPECT_EQ(pixel(c, 1, 1)[1], 85); // fixed 1/3

  tsallis::OverlayOptions checker;
  checker.Mode = tsallis::OverlayMode::Checkerboard;
  checker.CheckerSize = 1;
  tsallis::WriteOverlayPng(fixed, moving, dir + "/checker.png", checker);
  const auto k = read(dir + "/checker.png");
  EXPECT_EQ(pixel(k, 0, 0)[0], 0);   // fixed square (fixed 0)
  EXPECT_EQ(pixel(k, 1, 0)[0], 0);   // moving square (moving 0)
  EXPECT_EQ(pixel(k, 2, 0)[0], 170); // fixed square: 2/3
  EXPECT_EQ(pixel(k, 0, 1)[0], 0);   // moving square
  EXPECT_EQ(pixel(k, 1, 1)[0], 85);  // fixed square: 1/3

  tsallis::Slice2D wrong = moving;
  wrong.Width = 2;
  wrong.Height = 4;
  EXPECT_THROW(tsallis::WriteOverlayPng(fixed, wrong, dir + "/x.png"), tsallis::FigureError);
  tsallis::Slice2D empty;
  EXPECT_THROW(tsallis::WriteOverlayPng(empty, empty, dir + "/x.png"), tsallis::FigureError);
  EXPECT_THROW(tsallis::WriteOverlayPng(fixed, moving, dir + "/no/such/dir/x.png"), tsallis::FigureError);
}

TEST(OverlapStudy, PeakChartShowsWhereEveryMeasurePeaksPerFieldOfView)
{
  const auto settings = SmallSettings();
  const auto table = tsallis::RunOverlapStudy(settings);
  const auto peaks = tsallis::FindOverlapStudyPeaks(table);
  const auto named = tsallis::MakeOverlapPeakChart(table);
  EXPECT_EQ(named.FileName, "overlap_peak_vs_fov.png");
  EXPECT_NE(named.Chart.YTitle.find("at the maximum"), std::string::npos);
  EXPECT_NE(named.Chart.XTitle.find("field of view"), std::string::npos);
  const std::size_t nf = settings.FieldsOfView.size();
  ASSERT_EQ(named.Chart.Series.size(), peaks.size() / nf); // one line per measure
  for (std::size_t m = 0; m < named.Chart.Series.size(); ++m)
  {
    const auto & s = named.Chart.Series[m];
    EXPECT_EQ(s.Name, peaks[m].Measure);
    EXPECT_EQ(s.X, settings.FieldsOfView);
    for (std::size_t f = 0; f < nf; ++f)
    {
      // The numbers drawn are the peak table's, FOV by FOV.
      EXPECT_EQ(peaks[f * (peaks.size() / nf) + m].Measure, s.Name);
      EXPECT_DOUBLE_EQ(s.Y[f], std::abs(peaks[f * (peaks.size() / nf) + m].ThetaDegrees));
    }
  }
  // NMI stays at the true alignment for every field of view (Studholme's result).
  EXPECT_EQ(named.Chart.Series[0].Name, "MI");
  for (const auto & s : named.Chart.Series)
  {
    if (s.Name == "NMI")
    {
      EXPECT_EQ(s.Y, std::vector<double>(nf, 0.0));
    }
  }
}

TEST(Figures, ChartMarkersAndHeatMapsAreWrittenAtTheirStatedSize)
{
  const std::string dir = TemporaryDirectory("sized");
  tsallis::HeatMap  map;
  map.Title = "map";
  map.RowLabels = { "a", "b" };
  map.ColumnGroups = { "g" };
  map.ColumnLabels = { "x", "y" };
  map.Cells = { { { 1.0, "1" }, { 2.0, "2" } }, { {}, { 0.0, "0" } } };
  map.ValueMax = 2.0;
  tsallis::WriteHeatMapPng(map, dir + "/map.png");
  tsallis::LayOutHeatMap(map);
  int width = 0, height = 0;
  ASSERT_TRUE(tsallis::ReadPngSize(dir + "/map.png", width, height));
  EXPECT_EQ(width, map.Width);
  EXPECT_EQ(height, map.Height);
  auto bad = map;
  bad.Cells[1].pop_back();
  EXPECT_THROW(tsallis::WriteHeatMapPng(bad, dir + "/bad.png"), tsallis::FigureError);
  bad = map;
  bad.ColumnGroups = { "g", "h", "i" };
  EXPECT_THROW(tsallis::LayOutHeatMap(bad), tsallis::FigureError);

  if (tsallis::CanRenderCharts())
  {
    tsallis::LineChart chart;
    chart.Title = "with markers";
    chart.Width = 700;
    chart.Height = 400;
    chart.Series.push_back({ "s", { 1.0, 2.0, 3.0 }, { 1.0, 3.0, 2.0 } });
    chart.Markers = { { 1.5, "level 1: 6 mm" }, { 2.5, "level 2: 3 mm" } };
    tsallis::WriteLineChartPng(chart, dir + "/markers.png");
    ASSERT_TRUE(tsallis::ReadPngSize(dir + "/markers.png", width, height));
    EXPECT_EQ(width, 700);
    EXPECT_EQ(height, 400);
  }
}

TEST(Figures, LineChartFailsCleanlyWithoutDisplay)
{
  tsallis::LineChart chart;
  chart.Title = "t";
  tsallis::ChartSeries s;
  s.Name = "s";
  s.X = { 0.0, 1.0 };
  s.Y = { 1.0, 2.0 };
  chart.Series.push_back(s);
  const std::string dir = TemporaryDirectory("chart");

  const char *      display = std::getenv("DISPLAY");
  const std::string saved = display ? display : "";
  unsetenv("DISPLAY");
  std::string reason;
  EXPECT_FALSE(tsallis::CanRenderCharts(&reason));
  EXPECT_NE(reason.find("xvfb-run"), std::string::npos) << reason;
  try
  {
    tsallis::WriteLineChartPng(chart, dir + "/chart.png");
    ADD_FAILURE() << "no exception without a display";
  }
  catch (const tsallis::FigureError & e)
  {
    EXPECT_NE(std::string(e.what()).find("DISPLAY"), std::string::npos) << e.what();
  }
  // A display that names no X server is detected too (VTK itself would abort).
  setenv("DISPLAY", ":987", 1);
  EXPECT_FALSE(tsallis::CanRenderCharts(&reason));
  EXPECT_THROW(tsallis::WriteLineChartPng(chart, dir + "/chart.png"), tsallis::FigureError);
  if (saved.empty())
  {
    unsetenv("DISPLAY");
  }
  else
  {
    setenv("DISPLAY", saved.c_str(), 1);
  }
  EXPECT_FALSE(itksys::SystemTools::FileExists(dir + "/chart.png"));

  // Bad charts are refused before any rendering.
  tsallis::LineChart bad = chart;
  bad.Series[0].Y.pop_back();
  EXPECT_THROW(tsallis::WriteLineChartPng(bad, dir + "/bad.png"), tsallis::FigureError);
  bad = chart;
  bad.Series.clear();
  EXPECT_THROW(tsallis::WriteLineChartPng(bad, dir + "/bad.png"), tsallis::FigureError);
  bad = chart;
  bad.Series[0].Y[0] = std::nan("");
  EXPECT_THROW(tsallis::WriteLineChartPng(bad, dir + "/bad.png"), tsallis::FigureError);

  // With a display (for example under xvfb-run -a) the chart is written.
  if (tsallis::CanRenderCharts())
  {
    tsallis::WriteLineChartPng(chart, dir + "/chart.png");
    EXPECT_TRUE(itksys::SystemTools::FileExists(dir + "/chart.png"));
  }
}
