/*=========================================================================
 *  Figures of the tsallis tool: PNG line charts, RGB overlays of two 2D
 *  slices, labelled grids of image panels and heat maps. The implementation (tsallisFigures.cxx) is the only VTK code
 *in the project; this header has no VTK types, so any code may include it (link the static library TsallisFigures to
 *call the functions).
 *
 *  VTK 9.1 renders only through X. WriteLineChartPng() therefore needs an X
 *  display: run the program under `xvfb-run -a` on a machine without one.
 *  When DISPLAY is not set it throws tsallis::FigureError (it never lets VTK
 *  abort the process). WriteOverlayPng(), WritePanelFigurePng() and
 *  WriteHeatMapPng() compose their pixels in memory (text through VTK's
 *  FreeType text renderer) and need no display.
 *
 *  Each figure is described by a plain struct (LineChart, PanelFigure,
 *  HeatMap) that the study code fills from its data and the tests inspect;
 *  the functions here only draw a description.
 *
 *  Every function throws tsallis::FigureError (a std::runtime_error) with a
 *  one-line message on failure: bad input, no display, unwritable file.
 *=========================================================================*/
#ifndef tsallisFigures_h
#define tsallisFigures_h

#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace tsallis
{

class FigureError : public std::runtime_error
{
public:
  explicit FigureError(const std::string & message)
    : std::runtime_error(message)
  {}
};

enum class LineStyle
{
  Solid,
  Dash,
  Dot,
  DashDot
};

/** One curve: Y[i] against X[i] (same length, at least 2 points, finite values). */
struct ChartSeries
{
  std::string         Name; ///< shown in the legend
  std::vector<double> X;
  std::vector<double> Y;
  LineStyle           Style{ LineStyle::Solid };
  /** RGB in [0, 1]; a negative first component picks the next colour of the built-in palette. */
  double Colour[3]{ -1.0, 0.0, 0.0 };
  double Width{ 2.0 };
  bool   InLegend{ true }; ///< false: the series is drawn but not listed (e.g. a second segment of one curve)
};

/** A vertical line across a chart at X, labelled near the top of the plot (e.g. where a pyramid level starts). */
struct ChartMarker
{
  double      X{ 0.0 };
  std::string Label;
};

enum class LegendCorner
{
  TopLeft,
  TopRight,
  BottomRight
};

struct LineChart
{
  std::string              Title;
  std::string              XTitle;
  std::string              YTitle;
  std::vector<ChartSeries> Series;
  int                      Width{ 900 };
  int                      Height{ 600 };
  /** Fixed axis ranges; NaN (the default) lets the chart fit the data. */
  double                   XMin{ std::numeric_limits<double>::quiet_NaN() };
  double                   XMax{ std::numeric_limits<double>::quiet_NaN() };
  double                   YMin{ std::numeric_limits<double>::quiet_NaN() };
  double                   YMax{ std::numeric_limits<double>::quiet_NaN() };
  bool                     ShowLegend{ true };
  LegendCorner             Legend{ LegendCorner::TopRight };
  std::vector<ChartMarker> Markers; ///< grey dashed vertical lines with their labels
};

/** True when line charts can be rendered (an X display is named by DISPLAY); otherwise false and *reason (if
 * given) says why and what to do. */
bool
CanRenderCharts(std::string * reason = nullptr);

/** Render the chart with vtkChartXY (axes titled, one line per series, legend, title) and write it as a PNG.
 * Throws FigureError for an empty chart, a series with mismatched or too few points, a non-finite value, a size
 * outside [64, 8192], no X display, or a file that cannot be written. */
void
WriteLineChartPng(const LineChart & chart, const std::string & fileName);

/** A 2D float slice, row-major: Values[x + y * Width]; row y = 0 is the TOP row of the PNG, as when ITK writes
 * a 2D image. */
struct Slice2D
{
  unsigned int       Width{ 0 };
  unsigned int       Height{ 0 };
  std::vector<float> Values;
};

enum class OverlayMode
{
  Colour,      ///< fixed in grey, moving laid on top in OverlayOptions::Colour: (1 - a m) f + a m C
  Checkerboard ///< alternating squares of fixed and moving, both in grey
};

struct OverlayOptions
{
  OverlayMode  Mode{ OverlayMode::Colour };
  double       Colour[3]{ 1.0, 0.0, 1.0 }; ///< colour of the moving image (default magenta)
  double       Alpha{ 0.6 };               ///< opacity a of the moving image in Colour mode, in [0, 1]
  unsigned int CheckerSize{ 16 };          ///< square side in pixels in Checkerboard mode (> 0)
  /** Intensity windows; when Min >= Max (the default) each slice is scaled by its own [min, max]. Values outside
   * the window are clamped. */
  double FixedMin{ 0.0 };
  double FixedMax{ 0.0 };
  double MovingMin{ 0.0 };
  double MovingMax{ 0.0 };
};

/** Write an 8-bit RGB PNG overlay of two slices of the same size (no rendering, no display needed).
 * Throws FigureError for empty or mismatched slices, non-finite values, bad options, or a file that cannot be
 * written. */
void
WriteOverlayPng(const Slice2D & fixed, const Slice2D & moving, const std::string & fileName,
                const OverlayOptions & options = OverlayOptions());

/** An 8-bit RGB image: Pixels[3 * (x + y * Width) + c], row y = 0 at the top. */
struct RgbImage
{
  unsigned int               Width{ 0 };
  unsigned int               Height{ 0 };
  std::vector<unsigned char> Pixels;
};

/** One entry of a colour key: a swatch and what it stands for. */
struct ColourKeyEntry
{
  double      Colour[3]{ 0.0, 0.0, 0.0 };
  std::string Label;
};

/** A grid of image panels with a title, a title per column (above the grid), a title per row (in a strip above
 * the row) and a colour key under the grid. Panels[r][c] is ColumnWidths[c] x PanelHeight pixels, so that every
 * panel fills its cell. LayOutPanelFigure() sets Width and Height. */
struct PanelFigure
{
  std::string                        Title;
  std::string                        Subtitle;
  std::vector<std::string>           ColumnTitles;
  std::vector<std::string>           RowTitles;
  std::vector<unsigned int>          ColumnWidths;
  unsigned int                       PanelHeight{ 0 };
  std::vector<std::vector<RgbImage>> Panels;
  std::vector<ColourKeyEntry>        Key;
  int                                Width{ 0 };
  int                                Height{ 0 };
};

/** The geometry of a PanelFigure in pixels (shared by the layout and the renderer). */
struct PanelFigureMetrics
{
  static constexpr int Margin = 16;
  static constexpr int TitleHeight = 34;
  static constexpr int SubtitleHeight = 26;
  static constexpr int ColumnTitleHeight = 28;
  static constexpr int RowTitleHeight = 28;
  static constexpr int Gap = 6;
  static constexpr int KeyHeight = 40;
  static constexpr int TitleFont = 22;
  static constexpr int TextFont = 17;
};

/** Set figure.Width and Height from the panels; throws FigureError when a panel is not the size of its cell or
 * the titles do not match the rows and columns. */
void
LayOutPanelFigure(PanelFigure & figure);

/** Left and top pixel of panel (row, column) in the figure (after LayOutPanelFigure). */
int
PanelLeft(const PanelFigure & figure, std::size_t column);
int
PanelTop(const PanelFigure & figure, std::size_t row);

/** Draw the figure (no display needed) and write it as a PNG of figure.Width x figure.Height. */
void
WritePanelFigurePng(const PanelFigure & figure, const std::string & fileName);

enum class HeatMapPalette
{
  Sequential, ///< white (ValueMin) to dark blue (ValueMax)
  Diverging   ///< red (ValueMin) through white (0) to blue (ValueMax)
};

/** One cell of a heat map: its colour value (NaN: no data, drawn light grey) and the text drawn in it. */
struct HeatMapCell
{
  double      Value{ std::numeric_limits<double>::quiet_NaN() };
  std::string Text;
};

/** A table of coloured cells with the numbers written in them: RowLabels down, ColumnLabels across, columns
 * grouped under ColumnGroups (each spanning ColumnLabels.size() / ColumnGroups.size() columns), a colour bar
 * under the table from ValueMin (KeyMinLabel) to ValueMax (KeyMaxLabel). LayOutHeatMap() sets Width and Height. */
struct HeatMap
{
  std::string                           Title;
  std::string                           Subtitle;
  std::string                           RowHeader;
  std::vector<std::string>              RowLabels;
  std::vector<std::string>              ColumnGroups;
  std::vector<std::string>              ColumnLabels;
  std::vector<std::vector<HeatMapCell>> Cells; ///< [row][column]
  double                                ValueMin{ 0.0 };
  double                                ValueMax{ 1.0 };
  HeatMapPalette                        Palette{ HeatMapPalette::Sequential };
  std::string                           KeyTitle;
  std::string                           KeyMinLabel;
  std::string                           KeyMaxLabel;
  int                                   CellWidth{ 84 };
  int                                   CellHeight{ 40 };
  int                                   LabelWidth{ 190 };
  int                                   Width{ 0 };
  int                                   Height{ 0 };
};

/** The geometry of a HeatMap in pixels. */
struct HeatMapMetrics
{
  static constexpr int Margin = 16;
  static constexpr int TitleHeight = 34;
  static constexpr int SubtitleHeight = 24;
  static constexpr int HeaderHeight = 30; ///< one line of column groups, one of column labels
  static constexpr int GroupGap = 10;
  static constexpr int KeyHeight = 64;
  static constexpr int TitleFont = 22;
  static constexpr int TextFont = 16;
};

/** Set map.Width and Height; throws FigureError when the cells do not match the labels. */
void
LayOutHeatMap(HeatMap & map);

/** The colour of a value on the map's palette (RGB in [0, 1]); light grey for NaN. */
void
HeatMapColour(const HeatMap & map, double value, double rgb[3]);

/** Draw the map (no display needed) and write it as a PNG of map.Width x map.Height. */
void
WriteHeatMapPng(const HeatMap & map, const std::string & fileName);

/** The width and height of a PNG file from its IHDR chunk; false when the file is not a PNG. */
bool
ReadPngSize(const std::string & fileName, int & width, int & height);

} // namespace tsallis

#endif
