/*=========================================================================
 *  tsallis overlap: experiment 1 of Amaral-Silva et al., the half-circle
 *  overlap simulation of Studholme, Hill and Hawkes (1999). Writes the sweep
 *  table (overlap.csv), the peak of every measure per field of view
 *  (overlap_peaks.csv) and the figures (PNG, drawn with VTK).
 *=========================================================================*/
#include "tsallisCommands.h"
#include "tsallisCommon.h"
#include "tsallisFigures.h"
#include "tsallisOverlapStudy.h"

#include "itkMacro.h"
#include "itksys/SystemTools.hxx"

#include <filesystem>
#include <functional>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace
{
const char * const CommandName = "tsallis overlap";

std::string
JoinList(const std::vector<double> & values)
{
  std::string text;
  for (std::size_t i = 0; i < values.size(); ++i)
  {
    text += (i ? "," : "") + tsallis::FormatNumber(values[i]);
  }
  return text;
}

struct Arguments
{
  bool                          Figures{ true };
  std::string                   OutputDirectory;
  tsallis::OverlapStudySettings Settings;
};

/** Parses the command line; returns false when --help was printed. */
bool
ParseArguments(int argc, char * argv[], Arguments & args)
{
  const tsallis::OverlapStudySettings d;
  tsallis::ArgumentParser             parser(
    CommandName,
    "Experiment 1 (Studholme 1999 half-circle model): two binary images of the upper half disc of radius R, image A "
                "on the strip |y| <= H, image B on the field of view |x| <= FOV/2, |y| <= H rotated by theta about the disc "
                "centre. The joint histogram is computed from exact areas of the overlap (no sampling). Writes "
                "DIR/overlap.csv (every measure per FOV and theta), DIR/overlap_peaks.csv (where each measure peaks) and, "
                "unless --no-figures, one PNG per measure (curves per FOV) and one per FOV (measures rescaled to [0,1]). "
                "Figures need an X display: run under 'xvfb-run -a' on a machine without one.");
  parser.AddOption("out", "DIR", "output directory (created if needed)", "", true);
  parser.AddOption("q", "LIST", "entropic indices of MIT and NMIT, comma separated, each > 0", JoinList(d.Qs));
  parser.AddOption("fov", "LIST", "fields of view, in units of R, comma separated, each > 0", JoinList(d.FieldsOfView));
  parser.AddOption("theta-min", "DEG", "first angle", tsallis::FormatNumber(d.ThetaMinDegrees));
  parser.AddOption("theta-max", "DEG", "last angle", tsallis::FormatNumber(d.ThetaMaxDegrees));
  parser.AddOption("theta-step", "DEG", "angle step (> 0)", tsallis::FormatNumber(d.ThetaStepDegrees));
  parser.AddOption("radius", "R", "disc radius (> 0)", tsallis::FormatNumber(d.Radius));
  parser.AddOption("half-height", "H", "half height of both fields of view (> 0)", tsallis::FormatNumber(d.HalfHeight));
  parser.AddFlag("no-figures", "write the tables only");
  if (!parser.Parse(argc, argv))
  {
    return false;
  }
  args.Figures = !parser.GetFlag("no-figures");
  args.OutputDirectory = parser.GetString("out");
  if (args.OutputDirectory.empty())
  {
    throw tsallis::UsageError("--out needs a directory");
  }
  tsallis::OverlapStudySettings & s = args.Settings;
  s.Qs = parser.GetDoubleList("q", 0, 0.0, true);
  s.FieldsOfView = parser.GetDoubleList("fov", 0, 0.0, true);
  s.ThetaMinDegrees = parser.GetDouble("theta-min");
  s.ThetaMaxDegrees = parser.GetDouble("theta-max");
  s.ThetaStepDegrees = parser.GetPositiveDouble("theta-step");
  s.Radius = parser.GetPositiveDouble("radius");
  s.HalfHeight = parser.GetPositiveDouble("half-height");
  try
  {
    tsallis::VerifyOverlapStudySettings(s);
  }
  catch (const std::invalid_argument & e)
  {
    throw tsallis::UsageError(e.what());
  }
  return true;
}

std::string
ToText(const std::function<void(std::ostream &)> & write)
{
  std::ostringstream os;
  write(os);
  return os.str();
}

int
Run(const Arguments & args)
{
  const std::string & dir = args.OutputDirectory;
  if (itksys::SystemTools::FileExists(dir) && !itksys::SystemTools::FileIsDirectory(dir))
  {
    throw tsallis::UsageError("--out '" + dir + "' exists and is not a directory");
  }
  tsallis::CreateDirectories(dir);

  const tsallis::OverlapStudyTable table = tsallis::RunOverlapStudy(args.Settings);
  const auto                       peaks = tsallis::FindOverlapStudyPeaks(table);
  const std::string                csv = (std::filesystem::path(dir) / "overlap.csv").string();
  // Atomic writes: an interrupted run never leaves a truncated table.
  tsallis::WriteTextFile(csv, ToText([&](std::ostream & os) { tsallis::WriteOverlapStudyCsv(table, os); }));
  tsallis::WriteTextFile((std::filesystem::path(dir) / "overlap_peaks.csv").string(),
                         ToText([&](std::ostream & os) { tsallis::WriteOverlapStudyPeaksCsv(peaks, os); }));

  std::cout << "tsallis overlap: " << table.Rows.size() << " rows (" << table.Settings.FieldsOfView.size() << " FOV x "
            << table.ThetaDegrees.size() << " angles) in " << csv << '\n';
  std::cout << "Angle (degrees) of the maximum of each measure:\n";
  std::cout << std::left << std::setw(10) << "FOV";
  const std::size_t nMeasures = peaks.size() / table.Settings.FieldsOfView.size();
  for (std::size_t m = 0; m < nMeasures; ++m)
  {
    std::cout << std::setw(11) << peaks[m].Measure;
  }
  std::cout << '\n';
  for (std::size_t f = 0; f < table.Settings.FieldsOfView.size(); ++f)
  {
    std::cout << std::setw(10) << tsallis::FormatNumber(table.Settings.FieldsOfView[f]);
    for (std::size_t m = 0; m < nMeasures; ++m)
    {
      std::cout << std::setw(11) << tsallis::FormatNumber(peaks[f * nMeasures + m].ThetaDegrees);
    }
    std::cout << '\n';
  }

  if (!args.Figures)
  {
    return 0;
  }
  std::string reason;
  if (!tsallis::CanRenderCharts(&reason))
  {
    std::cerr << CommandName << ": cannot draw the figures: " << reason << " (the tables are written; "
              << "--no-figures skips the figures)\n";
    return 1;
  }
  const auto charts = tsallis::MakeOverlapStudyCharts(table);
  for (const auto & named : charts)
  {
    tsallis::WriteLineChartPng(named.Chart, (std::filesystem::path(dir) / named.FileName).string());
  }
  std::cout << "tsallis overlap: " << charts.size() << " figures in " << dir << '\n';
  return 0;
}
} // namespace

int
tsallis::RunOverlapCommand(int argc, char * argv[])
{
  return tsallis::RunCommand(CommandName, [&]() {
    Arguments args;
    if (!ParseArguments(argc, argv, args))
    {
      return 0;
    }
    return Run(args);
  });
}
