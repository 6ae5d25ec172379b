/*=========================================================================
 *  The figures of the studies as descriptions (see tsallisFigureLayouts.h),
 *  and the geometry of the figure types of tsallisFigures.h. No VTK.
 *=========================================================================*/
#include "tsallisFigureLayouts.h"

#include "tsallisCaptureRange.h"
#include "tsallisCommon.h"
#include "tsallisOverlapStudy.h"
#include "tsallisText.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numeric>
#include <regex>
#include <set>
#include <sstream>

namespace tsallis
{
namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------------------
// Geometry of the figure types

namespace
{
/** A rough width of a line of text in pixels (Arial averages about 0.55 em), to keep titles inside the figure. */
int
EstimatedTextWidth(const std::string & text, int fontSize)
{
  return static_cast<int>(0.5 * fontSize * static_cast<double>(text.size())) + 8;
}
} // namespace

int
PanelLeft(const PanelFigure & figure, std::size_t column)
{
  int x = PanelFigureMetrics::Margin;
  for (std::size_t c = 0; c < column && c < figure.ColumnWidths.size(); ++c)
  {
    x += static_cast<int>(figure.ColumnWidths[c]) + PanelFigureMetrics::Gap;
  }
  return x;
}

int
PanelTop(const PanelFigure & figure, std::size_t row)
{
  using M = PanelFigureMetrics;
  const int gridTop =
    M::Margin + M::TitleHeight + (figure.Subtitle.empty() ? 0 : M::SubtitleHeight) + M::ColumnTitleHeight;
  return gridTop + static_cast<int>(row) * (M::RowTitleHeight + static_cast<int>(figure.PanelHeight) + M::Gap) +
         M::RowTitleHeight;
}

void
LayOutPanelFigure(PanelFigure & figure)
{
  using M = PanelFigureMetrics;
  if (figure.Panels.empty() || figure.ColumnWidths.empty() || figure.PanelHeight == 0)
  {
    throw FigureError("the panel figure '" + figure.Title + "' has no panels");
  }
  if (figure.RowTitles.size() != figure.Panels.size() || figure.ColumnTitles.size() != figure.ColumnWidths.size())
  {
    throw FigureError("the panel figure '" + figure.Title + "' has " + std::to_string(figure.RowTitles.size()) +
                      " row titles for " + std::to_string(figure.Panels.size()) + " rows and " +
                      std::to_string(figure.ColumnTitles.size()) + " column titles for " +
                      std::to_string(figure.ColumnWidths.size()) + " columns");
  }
  for (const auto & row : figure.Panels)
  {
    if (row.size() != figure.ColumnWidths.size())
    {
      throw FigureError("a row of the panel figure '" + figure.Title + "' has " + std::to_string(row.size()) +
                        " panels for " + std::to_string(figure.ColumnWidths.size()) + " columns");
    }
    for (std::size_t c = 0; c < row.size(); ++c)
    {
      if (row[c].Width != figure.ColumnWidths[c] || row[c].Height != figure.PanelHeight ||
          row[c].Pixels.size() != 3u * row[c].Width * row[c].Height)
      {
        throw FigureError("a panel of the figure '" + figure.Title + "' is " + std::to_string(row[c].Width) + " x " +
                          std::to_string(row[c].Height) + " pixels; its cell is " +
                          std::to_string(figure.ColumnWidths[c]) + " x " + std::to_string(figure.PanelHeight));
      }
    }
  }
  int width = PanelLeft(figure, figure.ColumnWidths.size()) - M::Gap + M::Margin;
  width = std::max(width, EstimatedTextWidth(figure.Title, M::TitleFont) + 2 * M::Margin);
  width = std::max(width, EstimatedTextWidth(figure.Subtitle, M::TextFont) + 2 * M::Margin);
  int keyWidth = 2 * M::Margin;
  for (const auto & entry : figure.Key)
  {
    keyWidth += 56 + EstimatedTextWidth(entry.Label, M::TextFont);
  }
  figure.Width = std::max(width, keyWidth);
  figure.Height = PanelTop(figure, figure.Panels.size()) - M::RowTitleHeight + M::KeyHeight + M::Margin;
}

void
LayOutHeatMap(HeatMap & map)
{
  using M = HeatMapMetrics;
  const std::size_t nc = map.ColumnLabels.size();
  if (map.RowLabels.empty() || nc == 0 || map.Cells.size() != map.RowLabels.size())
  {
    throw FigureError("the heat map '" + map.Title + "' has " + std::to_string(map.Cells.size()) +
                      " rows of cells for " + std::to_string(map.RowLabels.size()) + " row labels and " +
                      std::to_string(nc) + " columns");
  }
  for (const auto & row : map.Cells)
  {
    if (row.size() != nc)
    {
      throw FigureError("a row of the heat map '" + map.Title + "' has " + std::to_string(row.size()) + " cells for " +
                        std::to_string(nc) + " columns");
    }
  }
  if (!map.ColumnGroups.empty() && nc % map.ColumnGroups.size() != 0)
  {
    throw FigureError("the heat map '" + map.Title + "' has " + std::to_string(nc) + " columns in " +
                      std::to_string(map.ColumnGroups.size()) + " groups");
  }
  if (!(map.ValueMax > map.ValueMin))
  {
    throw FigureError("the heat map '" + map.Title + "' has an empty value range");
  }
  const std::size_t groups = std::max<std::size_t>(1, map.ColumnGroups.size());
  const int         gridWidth =
    map.LabelWidth + static_cast<int>(nc) * map.CellWidth + static_cast<int>(groups - 1) * M::GroupGap;
  map.Width = std::max({ gridWidth + 2 * M::Margin,
                         EstimatedTextWidth(map.Title, M::TitleFont) + 2 * M::Margin,
                         EstimatedTextWidth(map.Subtitle, M::TextFont) + 2 * M::Margin });
  map.Height = M::Margin + M::TitleHeight + (map.Subtitle.empty() ? 0 : M::SubtitleHeight) +
               (map.ColumnGroups.empty() ? 0 : M::HeaderHeight) + M::HeaderHeight +
               static_cast<int>(map.RowLabels.size()) * map.CellHeight + M::KeyHeight + M::Margin;
}

void
HeatMapColour(const HeatMap & map, double value, double rgb[3])
{
  if (!std::isfinite(value))
  {
    rgb[0] = rgb[1] = rgb[2] = 0.86;
    return;
  }
  const double t = std::clamp((value - map.ValueMin) / (map.ValueMax - map.ValueMin), 0.0, 1.0);
  const auto   mix = [&](const double a[3], const double b[3], double u) {
    for (int c = 0; c < 3; ++c)
    {
      rgb[c] = a[c] + (b[c] - a[c]) * u;
    }
  };
  static const double white[3] = { 0.97, 0.97, 0.97 };
  static const double blue[3] = { 0.03, 0.19, 0.42 };
  static const double red[3] = { 0.70, 0.09, 0.17 };
  if (map.Palette == HeatMapPalette::Sequential)
  {
    mix(white, blue, t);
    return;
  }
  // Diverging about 0 (or the middle of the range when 0 is outside it).
  const double zero = (map.ValueMin < 0.0 && map.ValueMax > 0.0) ? -map.ValueMin / (map.ValueMax - map.ValueMin) : 0.5;
  if (t < zero)
  {
    mix(red, white, t / zero);
  }
  else
  {
    mix(white, blue, zero < 1.0 ? (t - zero) / (1.0 - zero) : 0.0);
  }
}

bool
ReadPngSize(const std::string & fileName, int & width, int & height)
{
  std::ifstream in(fileName, std::ios::binary);
  unsigned char header[24];
  if (!in.read(reinterpret_cast<char *>(header), sizeof(header)))
  {
    return false;
  }
  static const unsigned char signature[8] = { 0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n' };
  if (!std::equal(signature, signature + 8, header) || std::string(header + 12, header + 16) != "IHDR")
  {
    return false;
  }
  const auto big = [&](int at) {
    return static_cast<int>((static_cast<unsigned int>(header[at]) << 24) | (header[at + 1] << 16) |
                            (header[at + 2] << 8) | header[at + 3]);
  };
  width = big(16);
  height = big(20);
  return true;
}

// ---------------------------------------------------------------------------------------------------------
// Capture range

namespace
{
/** A field that must be a finite number (white space around it aside); throws InputError naming it otherwise. */
double
ParseNumberField(const std::string & text, const std::string & what, const std::string & where)
{
  double v = 0.0;
  if (!ParseNumber(text, v))
  {
    throw InputError(where + ": the " + what + " '" + text + "' is not a number");
  }
  return v;
}

/** A field that must be a whole number from 0 to maximum (an index, a start, a count); throws InputError otherwise (a
 * negative start cast to unsigned was found by the study fuzz harness). */
double
ParseWholeNumberField(const std::string & text, const std::string & what, const std::string & where, double maximum)
{
  double v = 0.0;
  if (!ParseWholeNumber(text, maximum, v))
  {
    throw InputError(where + ": the " + what + " '" + text + "' is not a whole number from 0 to " +
                     FormatNumber(maximum));
  }
  return v;
}

/** The header's columns by name. */
std::map<std::string, std::size_t>
ColumnsByName(const std::string & header)
{
  std::map<std::string, std::size_t> columns;
  const auto                         names = SplitCsvLine(header);
  for (std::size_t i = 0; i < names.size(); ++i)
  {
    columns.emplace(Trim(names[i]), i);
  }
  return columns;
}
} // namespace

std::vector<CaptureFigureRow>
ParseCaptureFigureRows(const std::string & text, const std::string & sourceName)
{
  const auto lines = Split(text, '\n');
  if (lines.empty() || Trim(lines[0]).empty())
  {
    return {};
  }
  const auto columns = ColumnsByName(lines[0]);
  for (const char * required : { "measure", "fov", "level", "success" })
  {
    if (!columns.count(required))
    {
      throw InputError(sourceName + ": no column '" + required + "' in the header");
    }
  }
  const auto column = [&](const std::vector<std::string> & f, const char * name) -> std::string {
    const auto it = columns.find(name);
    return (it == columns.end() || it->second >= f.size()) ? std::string() : Trim(f[it->second]);
  };
  std::vector<CaptureFigureRow> rows;
  for (std::size_t i = 1; i + 1 < lines.size(); ++i) // the last piece has no newline: incomplete
  {
    if (Trim(lines[i]).empty())
    {
      continue;
    }
    const auto        f = SplitCsvLine(lines[i]);
    const std::string where = sourceName + " line " + std::to_string(i + 1);
    if (f.size() < columns.size())
    {
      continue; // a row cut short (an interrupted run); capture-range repairs such files when it resumes
    }
    CaptureFigureRow row;
    row.index =
      columns.count("index")
        ? static_cast<std::size_t>(ParseWholeNumberField(column(f, "index"), "index", where, 9007199254740992.0))
        : i - 1;
    row.measure = column(f, "measure");
    row.fov = column(f, "fov");
    row.fovSpec = column(f, "fov_spec");
    row.level = ParseNumberField(column(f, "level"), "level", where);
    row.start = columns.count("start")
                  ? static_cast<unsigned int>(ParseWholeNumberField(column(f, "start"), "start", where, 4294967295.0))
                  : 0u;
    // A field of view's spec: a fraction of the image, or a width "Wmm" (the figure labels read it).
    if (!row.fovSpec.empty() && row.fovSpec.find("mm") == std::string::npos)
    {
      ParseNumberField(row.fovSpec, "fov_spec", where);
    }
    const std::string success = column(f, "success");
    if (success != "0" && success != "1")
    {
      throw InputError(where + ": the success '" + success + "' is neither 0 nor 1");
    }
    row.success = success == "1";
    rows.push_back(row);
  }
  return rows;
}

std::vector<CaptureFigureRow>
ReadCaptureFigureRows(const std::string & directory)
{
  std::vector<fs::path> files;
  if (fs::is_directory(directory))
  {
    for (const auto & entry : fs::directory_iterator(directory))
    {
      const std::string name = entry.path().filename().string();
      if (entry.is_regular_file() && name.rfind("capture", 0) == 0 && entry.path().extension() == ".csv")
      {
        files.push_back(entry.path());
      }
    }
  }
  std::sort(files.begin(), files.end());
  std::map<std::size_t, CaptureFigureRow> byIndex;
  for (const auto & file : files)
  {
    for (const auto & row : ParseCaptureFigureRows(ReadTextFile(file.string()), file.string()))
    {
      byIndex.emplace(row.index, row);
    }
  }
  std::vector<CaptureFigureRow> rows;
  for (const auto & kv : byIndex)
  {
    rows.push_back(kv.second);
  }
  return rows;
}

CaptureGrid
MakeCaptureGrid(const std::vector<CaptureFigureRow> & input, unsigned int starts)
{
  auto rows = input;
  std::sort(rows.begin(), rows.end(), [](const auto & a, const auto & b) { return a.index < b.index; });
  CaptureGrid grid;
  const auto  position = [](const std::vector<std::string> & list, const std::string & item) {
    return static_cast<std::size_t>(std::find(list.begin(), list.end(), item) - list.begin());
  };
  std::set<double> levels;
  unsigned int     largestStart = 0;
  for (const auto & r : rows)
  {
    if (position(grid.measures, r.measure) == grid.measures.size())
    {
      grid.measures.push_back(r.measure);
    }
    if (position(grid.fovs, r.fov) == grid.fovs.size())
    {
      grid.fovs.push_back(r.fov);
      grid.fovSpecs.push_back(r.fovSpec);
    }
    levels.insert(r.level);
    largestStart = std::max(largestStart, r.start);
  }
  grid.levels.assign(levels.begin(), levels.end());
  grid.starts = starts > 0 ? starts : (rows.empty() ? 0u : largestStart + 1);
  const auto zeros = std::vector<std::vector<std::vector<unsigned int>>>(
    grid.measures.size(),
    std::vector<std::vector<unsigned int>>(grid.levels.size(), std::vector<unsigned int>(grid.fovs.size(), 0u)));
  grid.successes = zeros;
  grid.finished = zeros;
  for (const auto & r : rows)
  {
    const std::size_t m = position(grid.measures, r.measure);
    const std::size_t l =
      static_cast<std::size_t>(std::find(grid.levels.begin(), grid.levels.end(), r.level) - grid.levels.begin());
    const std::size_t f = position(grid.fovs, r.fov);
    grid.finished[m][l][f] += 1;
    grid.successes[m][l][f] += r.success ? 1 : 0;
  }
  return grid;
}

std::string
ModalityTitle(const std::string & modality)
{
  if (modality == "ct")
  {
    return "CT";
  }
  if (modality == "pet")
  {
    return "PET";
  }
  return modality;
}

std::string
CaptureModalityFromPath(const std::string & movingPath)
{
  std::string name = fs::path(movingPath).filename().string();
  std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return std::tolower(c); });
  if (name.find("pet") != std::string::npos)
  {
    return "pet";
  }
  return name.find("ct") != std::string::npos ? "ct" : std::string();
}

namespace
{
/** The labels of the paper's layout: a group per level, a column per field of view. */
void
CaptureHeatMapAxes(const CaptureGrid & grid, HeatMap & map)
{
  map.RowHeader = "Measure";
  for (const auto & m : grid.measures)
  {
    map.RowLabels.push_back(CaptureMeasureLabel(m));
  }
  for (const double level : grid.levels)
  {
    map.ColumnGroups.push_back(FormatNumber(level) + " mm, " + FormatNumber(level) + "°");
    for (std::size_t f = 0; f < grid.fovs.size(); ++f)
    {
      std::string spec = grid.fovSpecs[f];
      if (!spec.empty() && spec.find("mm") == std::string::npos)
      {
        spec = FormatNumber(std::round(100.0 * std::stod(spec))) + "%";
      }
      map.ColumnLabels.push_back(grid.fovs[f] + (spec.empty() ? "" : " " + spec));
    }
  }
}
} // namespace

HeatMap
MakeCaptureSuccessHeatMap(const CaptureGrid & grid, const std::string & modality, double successMm)
{
  HeatMap map;
  map.Title = "Capture range, " + ModalityTitle(modality) + " to MR: recoveries out of " + std::to_string(grid.starts) +
              " random starts";
  map.Subtitle = "Darker = more starts recovered (mean corner error below " + FormatNumber(successMm) +
                 " mm). Columns: misalignment level, then field of view (TF1 smallest).";
  CaptureHeatMapAxes(grid, map);
  map.ValueMin = 0.0;
  map.ValueMax = std::max(1u, grid.starts);
  map.KeyTitle = "starts recovered";
  map.KeyMinLabel = "0";
  map.KeyMaxLabel = std::to_string(grid.starts);
  for (std::size_t m = 0; m < grid.measures.size(); ++m)
  {
    std::vector<HeatMapCell> row;
    for (std::size_t l = 0; l < grid.levels.size(); ++l)
    {
      for (std::size_t f = 0; f < grid.fovs.size(); ++f)
      {
        const unsigned int done = grid.finished[m][l][f];
        const unsigned int ok = grid.successes[m][l][f];
        HeatMapCell        cell;
        if (done > 0)
        {
          cell.Value = ok;
          cell.Text = std::to_string(ok) + (done < grid.starts ? "/" + std::to_string(done) : "");
        }
        else
        {
          cell.Text = "-";
        }
        row.push_back(cell);
      }
    }
    map.Cells.push_back(row);
  }
  return map;
}

std::vector<PaperCaptureCell>
ParsePaperCaptureCells(const std::string & text, const std::string & sourceName)
{
  std::vector<PaperCaptureCell>      cells;
  std::map<std::string, std::size_t> columns;
  const auto                         lines = Split(text, '\n');
  for (std::size_t i = 0; i < lines.size(); ++i)
  {
    const std::string line = Trim(lines[i]);
    if (line.empty() || line[0] == '#')
    {
      continue;
    }
    if (columns.empty())
    {
      columns = ColumnsByName(line);
      for (const char * required : { "modality", "measure", "level_mm", "fov", "successes", "starts" })
      {
        if (!columns.count(required))
        {
          throw InputError(sourceName + ": no column '" + required + "' in the header");
        }
      }
      continue;
    }
    const auto        f = SplitCsvLine(line);
    const std::string where = sourceName + " line " + std::to_string(i + 1);
    if (f.size() != columns.size())
    {
      throw InputError(where + ": " + std::to_string(f.size()) + " fields for " + std::to_string(columns.size()) +
                       " columns");
    }
    PaperCaptureCell cell;
    cell.modality = Trim(f[columns["modality"]]);
    cell.measure = Trim(f[columns["measure"]]);
    cell.level = ParseNumberField(Trim(f[columns["level_mm"]]), "level", where);
    cell.fov = Trim(f[columns["fov"]]);
    cell.successes =
      static_cast<unsigned int>(ParseWholeNumberField(Trim(f[columns["successes"]]), "count", where, 4294967295.0));
    cell.starts =
      static_cast<unsigned int>(ParseWholeNumberField(Trim(f[columns["starts"]]), "count", where, 4294967295.0));
    cells.push_back(cell);
  }
  return cells;
}

bool
SameMeasure(const std::string & a, const std::string & b)
{
  const auto name = [](const std::string & m) { return m.substr(0, m.find(':')); };
  const auto q = [](const std::string & m) {
    const auto colon = m.find(':');
    return colon == std::string::npos ? 1.0 : std::stod(m.substr(colon + 1));
  };
  try
  {
    return name(a) == name(b) && std::abs(q(a) - q(b)) < 1e-9;
  }
  catch (const std::exception &)
  {
    return a == b;
  }
}

namespace
{
/** The paper's label of a field of view: TF1, TF2, TF3 are 60%, 80% and 100% of the extent (the tool's 'auto'), so
 * a fraction is matched by value whatever our label; a width in mm or another fraction has no paper cell; without
 * a specification the label is taken as it is. */
std::string
PaperFieldOfView(const std::string & label, const std::string & spec)
{
  if (spec.empty())
  {
    return label;
  }
  if (spec.find("mm") != std::string::npos)
  {
    return std::string();
  }
  const double fraction = std::atof(spec.c_str());
  for (const auto & [value, name] : { std::pair<double, const char *>{ 0.6, "TF1" }, { 0.8, "TF2" }, { 1.0, "TF3" } })
  {
    if (std::abs(fraction - value) < 1e-9)
    {
      return name;
    }
  }
  return std::string();
}
} // namespace

HeatMap
MakeCaptureComparisonHeatMap(const CaptureGrid & grid, const std::vector<PaperCaptureCell> & paper,
                             const std::string & modality)
{
  HeatMap           map;
  const std::string table = modality == "pet" ? "table 2" : "table 1";
  map.Title = "Capture range, " + ModalityTitle(modality) + " to MR: ours against the paper's " + table;
  map.Subtitle = "Each cell: our success rate / the paper's (%, of " + std::to_string(grid.starts) +
                 " and of 50 "
                 "starts). Blue: we recover more; red: fewer; grey: not in the paper.";
  CaptureHeatMapAxes(grid, map);
  map.Palette = HeatMapPalette::Diverging;
  map.ValueMin = -100.0;
  map.ValueMax = 100.0;
  map.KeyTitle = "ours - paper (points)";
  map.KeyMinLabel = "-100";
  map.KeyMaxLabel = "+100";
  map.CellWidth = 96;
  for (std::size_t m = 0; m < grid.measures.size(); ++m)
  {
    std::vector<HeatMapCell> row;
    for (std::size_t l = 0; l < grid.levels.size(); ++l)
    {
      for (std::size_t f = 0; f < grid.fovs.size(); ++f)
      {
        const PaperCaptureCell * theirs = nullptr;
        const std::string        paperFov = PaperFieldOfView(grid.fovs[f], grid.fovSpecs[f]);
        for (const auto & p : paper)
        {
          if (p.modality == modality && SameMeasure(p.measure, grid.measures[m]) &&
              std::abs(p.level - grid.levels[l]) < 1e-9 && p.fov == paperFov && p.starts > 0)
          {
            theirs = &p;
          }
        }
        const unsigned int done = grid.finished[m][l][f];
        HeatMapCell        cell;
        const double       ours = done > 0 ? 100.0 * grid.successes[m][l][f] / done : std::nan("");
        const double       them = theirs ? 100.0 * theirs->successes / theirs->starts : std::nan("");
        const auto         percent = [](double v) { return std::isfinite(v) ? FormatNumber(std::round(v)) : "-"; };
        cell.Text = percent(ours) + " / " + percent(them);
        cell.Value = ours - them; // NaN unless both are known
        row.push_back(cell);
      }
    }
    map.Cells.push_back(row);
  }
  return map;
}

std::vector<NamedHeatMap>
MakeCaptureRangeFigures(const std::string & directory, const std::string & modality, double successMm)
{
  const auto rows = ReadCaptureFigureRows(directory);
  if (rows.empty())
  {
    return {};
  }
  unsigned int   starts = 0;
  const fs::path options = fs::path(directory) / "capture_options.json";
  if (fs::is_regular_file(options))
  {
    static const std::regex re("\"starts\"\\s*:\\s*([0-9]+)");
    std::smatch             m;
    const std::string       text = ReadTextFile(options.string());
    if (std::regex_search(text, m, re))
    {
      starts = static_cast<unsigned int>(
        ParseWholeNumberField(m[1].str(), "number of starts", options.string(), 4294967295.0));
    }
  }
  const CaptureGrid         grid = MakeCaptureGrid(rows, starts);
  std::vector<NamedHeatMap> figures;
  figures.push_back({ "capture_successes.png", MakeCaptureSuccessHeatMap(grid, modality, successMm) });
  if (modality == "ct" || modality == "pet")
  {
    const auto paper = ParsePaperCaptureCells(PaperCaptureRangeCsv());
    figures.push_back({ "capture_vs_paper.png", MakeCaptureComparisonHeatMap(grid, paper, modality) });
  }
  for (auto & f : figures)
  {
    LayOutHeatMap(f.Map);
  }
  return figures;
}

// ---------------------------------------------------------------------------------------------------------
// Clinical

LineChart
MakeTrackingChart(const std::string & title, const std::vector<MeasureTrack> & tracks,
                  const std::vector<double> & levelsMm)
{
  // The longest run of each level over the measures: level L starts after the longest level L - 1.
  std::vector<std::size_t> longest;
  for (const auto & t : tracks)
  {
    for (std::size_t i = 0; i < t.levels.size(); ++i)
    {
      if (t.levels[i] >= longest.size())
      {
        longest.resize(t.levels[i] + 1, 0);
      }
      longest[t.levels[i]] = std::max(longest[t.levels[i]], t.iterations[i]);
    }
  }
  std::vector<double> offset(longest.size() + 1, 0.0);
  for (std::size_t l = 0; l < longest.size(); ++l)
  {
    offset[l + 1] = offset[l] + static_cast<double>(longest[l]);
  }
  LineChart chart;
  chart.Title = title;
  chart.XTitle = "optimiser iteration (pyramid levels in sequence)";
  chart.YTitle = "similarity (- metric value; higher is better)";
  chart.Width = 1000;
  chart.Height = 560;
  chart.Legend = LegendCorner::BottomRight;
  for (std::size_t l = 0; l < longest.size(); ++l)
  {
    ChartMarker marker;
    marker.X = offset[l] + 0.5;
    marker.Label = "level " + std::to_string(l + 1) +
                   (l < levelsMm.size() ? ": " + FormatNumber(levelsMm[l]) + " mm" : std::string());
    chart.Markers.push_back(marker);
  }
  // A curve per measure, broken where a level ends (the value jumps there because the measure is recomputed on
  // the next level's grid): a segment per level, in the measure's colour, listed once in the legend.
  static const double palette[][3] = { { 0.122, 0.467, 0.706 }, { 1.000, 0.498, 0.055 }, { 0.173, 0.627, 0.173 },
                                       { 0.839, 0.153, 0.157 }, { 0.580, 0.404, 0.741 }, { 0.549, 0.337, 0.294 },
                                       { 0.890, 0.467, 0.761 }, { 0.498, 0.498, 0.498 }, { 0.737, 0.741, 0.133 },
                                       { 0.090, 0.745, 0.812 } };
  std::size_t         colour = 0;
  for (const auto & t : tracks)
  {
    if (t.values.size() < 2)
    {
      continue;
    }
    bool listed = false;
    for (std::size_t i = 0; i < t.values.size();)
    {
      ChartSeries s;
      s.Name = t.measure;
      const unsigned int level = t.levels[i];
      for (; i < t.values.size() && t.levels[i] == level; ++i)
      {
        s.X.push_back(offset[level] + static_cast<double>(t.iterations[i]));
        s.Y.push_back(-t.values[i]);
      }
      if (s.X.size() == 1) // a level of one iteration: a short flat stroke, so that it shows
      {
        s.X.push_back(s.X[0] + 0.5);
        s.Y.push_back(s.Y[0]);
      }
      std::copy(palette[colour % 10], palette[colour % 10] + 3, s.Colour);
      s.Width = 2.5;
      s.InLegend = !listed;
      listed = true;
      chart.Series.push_back(s);
    }
    ++colour;
  }
  return chart;
}

const double OverlayEdgeColour[3] = { 1.0, 0.85, 0.0 };

namespace
{
/** The value at the given fraction (0..1) of the sorted values. */
double
Percentile(std::vector<float> values, double fraction)
{
  if (values.empty())
  {
    return 0.0;
  }
  const auto k = static_cast<std::size_t>(std::clamp(fraction, 0.0, 1.0) * static_cast<double>(values.size() - 1));
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k];
}

/** The slice resampled to width x height (bilinear, pixel centres mapped onto pixel centres). */
std::vector<float>
Resize(const Slice2D & slice, unsigned int width, unsigned int height)
{
  std::vector<float> out(static_cast<std::size_t>(width) * height);
  const auto         at = [&](int x, int y) {
    x = std::clamp(x, 0, static_cast<int>(slice.Width) - 1);
    y = std::clamp(y, 0, static_cast<int>(slice.Height) - 1);
    return slice.Values[static_cast<std::size_t>(x) + static_cast<std::size_t>(y) * slice.Width];
  };
  for (unsigned int y = 0; y < height; ++y)
  {
    const double sy = (y + 0.5) * slice.Height / height - 0.5;
    const int    y0 = static_cast<int>(std::floor(sy));
    const double fy = sy - y0;
    for (unsigned int x = 0; x < width; ++x)
    {
      const double sx = (x + 0.5) * slice.Width / width - 0.5;
      const int    x0 = static_cast<int>(std::floor(sx));
      const double fx = sx - x0;
      out[x + static_cast<std::size_t>(y) * width] =
        static_cast<float>((1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x0 + 1, y0)) +
                           fy * ((1 - fx) * at(x0, y0 + 1) + fx * at(x0 + 1, y0 + 1)));
    }
  }
  return out;
}

/** A Gaussian blur of standard deviation sigma pixels (separable, edges clamped). */
std::vector<float>
Smoothed(const std::vector<float> & v, unsigned int width, unsigned int height, double sigma)
{
  const int           radius = static_cast<int>(std::ceil(3.0 * sigma));
  std::vector<double> kernel(2 * radius + 1);
  double              sum = 0.0;
  for (int k = -radius; k <= radius; ++k)
  {
    kernel[k + radius] = std::exp(-0.5 * k * k / (sigma * sigma));
    sum += kernel[k + radius];
  }
  for (double & k : kernel)
  {
    k /= sum;
  }
  std::vector<float> tmp(v.size()), out(v.size());
  const int          w = static_cast<int>(width), h = static_cast<int>(height);
  for (int y = 0; y < h; ++y)
  {
    for (int x = 0; x < w; ++x)
    {
      double a = 0.0;
      for (int k = -radius; k <= radius; ++k)
      {
        a += kernel[k + radius] * v[std::clamp(x + k, 0, w - 1) + static_cast<std::size_t>(y) * w];
      }
      tmp[x + static_cast<std::size_t>(y) * w] = static_cast<float>(a);
    }
  }
  for (int y = 0; y < h; ++y)
  {
    for (int x = 0; x < w; ++x)
    {
      double a = 0.0;
      for (int k = -radius; k <= radius; ++k)
      {
        a += kernel[k + radius] * tmp[x + static_cast<std::size_t>(std::clamp(y + k, 0, h - 1)) * w];
      }
      out[x + static_cast<std::size_t>(y) * w] = static_cast<float>(a);
    }
  }
  return out;
}

/** Thin edges: pixels whose Sobel gradient magnitude is above a threshold and a maximum along the gradient. */
std::vector<bool>
Edges(const std::vector<float> & v, unsigned int width, unsigned int height)
{
  const auto at = [&](int x, int y) {
    x = std::clamp(x, 0, static_cast<int>(width) - 1);
    y = std::clamp(y, 0, static_cast<int>(height) - 1);
    return static_cast<double>(v[static_cast<std::size_t>(x) + static_cast<std::size_t>(y) * width]);
  };
  std::vector<float> gx(v.size()), gy(v.size()), g(v.size());
  for (int y = 0; y < static_cast<int>(height); ++y)
  {
    for (int x = 0; x < static_cast<int>(width); ++x)
    {
      const std::size_t i = static_cast<std::size_t>(x) + static_cast<std::size_t>(y) * width;
      gx[i] = static_cast<float>(at(x + 1, y - 1) + 2 * at(x + 1, y) + at(x + 1, y + 1) - at(x - 1, y - 1) -
                                 2 * at(x - 1, y) - at(x - 1, y + 1));
      gy[i] = static_cast<float>(at(x - 1, y + 1) + 2 * at(x, y + 1) + at(x + 1, y + 1) - at(x - 1, y - 1) -
                                 2 * at(x, y - 1) - at(x + 1, y - 1));
      g[i] = std::hypot(gx[i], gy[i]);
    }
  }
  const double      threshold = 0.35 * Percentile(g, 0.995);
  std::vector<bool> edges(v.size(), false);
  const auto        magnitude = [&](int x, int y) {
    if (x < 0 || y < 0 || x >= static_cast<int>(width) || y >= static_cast<int>(height))
    {
      return 0.0f;
    }
    return g[static_cast<std::size_t>(x) + static_cast<std::size_t>(y) * width];
  };
  for (int y = 0; y < static_cast<int>(height); ++y)
  {
    for (int x = 0; x < static_cast<int>(width); ++x)
    {
      const std::size_t i = static_cast<std::size_t>(x) + static_cast<std::size_t>(y) * width;
      if (!(g[i] > threshold))
      {
        continue;
      }
      // The neighbours along the gradient, its direction rounded to a multiple of 45 degrees.
      const int dx = std::abs(gx[i]) > 0.4142 * std::abs(gy[i]) ? (gx[i] > 0 ? 1 : -1) : 0;
      const int dy = std::abs(gy[i]) > 0.4142 * std::abs(gx[i]) ? (gy[i] > 0 ? 1 : -1) : 0;
      edges[i] = g[i] >= magnitude(x + dx, y + dy) && g[i] >= magnitude(x - dx, y - dy);
    }
  }
  return edges;
}
struct CropBox
{
  unsigned int x0{ 0 }, y0{ 0 }, width{ 0 }, height{ 0 };
};

/** The box of the slice's foreground (above 15% of its 1st to 99.5th percentile range) with a margin of 5% of the
 * slice's size on each side; the whole slice when it has no foreground. */
CropBox
ForegroundBox(const Slice2D & slice)
{
  const double lo = Percentile(slice.Values, 0.01);
  const double hi = Percentile(slice.Values, 0.995);
  const double threshold = lo + 0.15 * (hi - lo);
  unsigned int x0 = slice.Width, x1 = 0, y0 = slice.Height, y1 = 0;
  for (unsigned int y = 0; y < slice.Height; ++y)
  {
    for (unsigned int x = 0; x < slice.Width; ++x)
    {
      if (slice.Values[x + static_cast<std::size_t>(y) * slice.Width] > threshold)
      {
        x0 = std::min(x0, x);
        x1 = std::max(x1, x);
        y0 = std::min(y0, y);
        y1 = std::max(y1, y);
      }
    }
  }
  CropBox box{ 0, 0, slice.Width, slice.Height };
  if (!(hi > lo) || x1 < x0 || y1 < y0)
  {
    return box;
  }
  const unsigned int mx = slice.Width / 20 + 1, my = slice.Height / 20 + 1;
  box.x0 = x0 > mx ? x0 - mx : 0;
  box.y0 = y0 > my ? y0 - my : 0;
  box.width = std::min(slice.Width, x1 + mx + 1) - box.x0;
  box.height = std::min(slice.Height, y1 + my + 1) - box.y0;
  return box;
}

Slice2D
Cropped(const Slice2D & slice, const CropBox & box)
{
  Slice2D out;
  out.Width = box.width;
  out.Height = box.height;
  out.Values.resize(static_cast<std::size_t>(box.width) * box.height);
  for (unsigned int y = 0; y < box.height; ++y)
  {
    for (unsigned int x = 0; x < box.width; ++x)
    {
      out.Values[x + static_cast<std::size_t>(y) * box.width] =
        slice.Values[(box.x0 + x) + static_cast<std::size_t>(box.y0 + y) * slice.Width];
    }
  }
  return out;
}
} // namespace

RgbImage
ComposeEdgeOverlay(const Slice2D & fixed, const Slice2D & moving, unsigned int width, unsigned int height,
                   const double edgeColour[3])
{
  if (fixed.Values.empty() || moving.Values.empty() || width == 0 || height == 0)
  {
    throw FigureError("an overlay panel needs two non-empty slices and a size");
  }
  const auto   f = Resize(fixed, width, height);
  const auto   m = Resize(moving, width, height);
  const double lo = Percentile(fixed.Values, 0.01);
  double       hi = Percentile(fixed.Values, 0.995);
  hi = hi > lo ? hi : lo + 1.0;
  // Smoothed over about 1.5 pixels of the moving slice first, so that noise and interpolation steps give no edges.
  const auto edges = Edges(Smoothed(m, width, height, std::max(1.0, 1.5 * width / moving.Width)), width, height);
  RgbImage   image;
  image.Width = width;
  image.Height = height;
  image.Pixels.resize(3 * f.size());
  for (std::size_t i = 0; i < f.size(); ++i)
  {
    const double grey = std::clamp((f[i] - lo) / (hi - lo), 0.0, 1.0);
    for (int c = 0; c < 3; ++c)
    {
      const double v = edges[i] ? edgeColour[c] : grey;
      image.Pixels[3 * i + c] = static_cast<unsigned char>(std::lround(255.0 * v));
    }
  }
  return image;
}

PanelFigure
MakeOverlayFigure(const std::string & title, const std::string & fixedName, const std::string & movingName,
                  const OrthogonalViews & fixed, const std::vector<OverlayFigureRow> & rows, int maxWidth)
{
  PanelFigure figure;
  figure.Title = title;
  figure.Subtitle = "Rows: before registration, then after each measure; the views cross at the centre of the " +
                    fixedName + " volume.";
  figure.ColumnTitles = { "axial", "coronal", "sagittal" };
  // Every view cropped to the fixed image's foreground (the same box in every row).
  std::array<CropBox, 3> boxes;
  OrthogonalViews        fixedCropped;
  for (std::size_t v = 0; v < 3; ++v)
  {
    boxes[v] = ForegroundBox(fixed[v]);
    fixedCropped[v] = Cropped(fixed[v], boxes[v]);
  }
  // One row height for every view, each column as wide as its view's aspect asks: every panel fills its cell.
  double aspects = 0.0;
  for (const auto & view : fixedCropped)
  {
    aspects += view.Height > 0 ? static_cast<double>(view.Width) / view.Height : 1.0;
  }
  const int available = maxWidth - 2 * PanelFigureMetrics::Margin - 2 * PanelFigureMetrics::Gap;
  figure.PanelHeight = static_cast<unsigned int>(std::clamp(available / std::max(aspects, 1e-3), 140.0, 400.0));
  for (const auto & view : fixedCropped)
  {
    const double aspect = view.Height > 0 ? static_cast<double>(view.Width) / view.Height : 1.0;
    figure.ColumnWidths.push_back(std::max(1u, static_cast<unsigned int>(std::lround(aspect * figure.PanelHeight))));
  }
  for (const auto & row : rows)
  {
    figure.RowTitles.push_back(row.title);
    std::vector<RgbImage> panels;
    for (std::size_t v = 0; v < 3; ++v)
    {
      if (row.moving[v].Width != fixed[v].Width || row.moving[v].Height != fixed[v].Height)
      {
        throw FigureError("the views of the row '" + row.title + "' differ in size from the fixed image's");
      }
      panels.push_back(ComposeEdgeOverlay(fixedCropped[v],
                                          Cropped(row.moving[v], boxes[v]),
                                          figure.ColumnWidths[v],
                                          figure.PanelHeight,
                                          OverlayEdgeColour));
    }
    figure.Panels.push_back(panels);
  }
  ColourKeyEntry grey;
  grey.Colour[0] = grey.Colour[1] = grey.Colour[2] = 0.6;
  grey.Label = fixedName + " (fixed), grey";
  ColourKeyEntry edges;
  std::copy(OverlayEdgeColour, OverlayEdgeColour + 3, edges.Colour);
  edges.Label = "edges of " + movingName + " (moving) through the row's transform";
  figure.Key = { grey, edges };
  LayOutPanelFigure(figure);
  return figure;
}

} // namespace tsallis
