/*=========================================================================
 *  Figures of the tsallis tool: the only VTK code in the project.
 *  See tsallisFigures.h for the API and the display requirements.
 *=========================================================================*/
#include "tsallisFigures.h"

#include <vtkAxis.h>
#include <vtkChartLegend.h>
#include <vtkChartXY.h>
#include <vtkContextActor.h>
#include <vtkContextScene.h>
#include <vtkDoubleArray.h>
#include <vtkErrorCode.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGWriter.h>
#include <vtkPen.h>
#include <vtkPlot.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkTable.h>
#include <vtkTextProperty.h>
#include <vtkTextRenderer.h>
#include <vtkUnsignedCharArray.h>
#include <vtkWindowToImageFilter.h>

#include <dlfcn.h>

#include <algorithm>
#include <chrono>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <thread>

namespace tsallis
{
namespace
{
/** A connection to the X display named by DISPLAY, through libX11 loaded at run time (the tool does not link X
 * itself), closed when the object goes.
 *
 * Two facts of X shape this. VTK 9.1 calls abort() when it cannot connect, so the connection is made here, where
 * a failure is an exception, and handed to VTK (vtkRenderWindow::SetDisplayId), which then opens none of its own.
 * And an X server without -noreset (Xvfb as xvfb-run starts it) resets when its last client leaves and refuses
 * connections while it does; with several processes drawing on one server (ctest -j2 under xvfb-run), a
 * connection can land in another process's reset. Connecting therefore retries for about a second. */
class XConnection
{
public:
  XConnection()
  {
    const char * display = std::getenv("DISPLAY");
    if (display == nullptr || display[0] == '\0')
    {
      m_Reason = "no X display (DISPLAY is not set); VTK 9.1 renders charts only through X: run under 'xvfb-run -a'";
      return;
    }
    m_Library = dlopen("libX11.so.6", RTLD_LAZY | RTLD_LOCAL);
    if (m_Library == nullptr)
    {
      m_Reason = "cannot load libX11.so.6, which VTK 9.1 needs to render charts";
      return;
    }
    auto open = reinterpret_cast<void * (*)(const char *)>(dlsym(m_Library, "XOpenDisplay"));
    m_Close = reinterpret_cast<int (*)(void *)>(dlsym(m_Library, "XCloseDisplay"));
    if (open == nullptr || m_Close == nullptr)
    {
      m_Reason = "libX11.so.6 has no XOpenDisplay or XCloseDisplay";
      return;
    }
    for (int attempt = 0; attempt < 10 && m_Display == nullptr; ++attempt)
    {
      if (attempt > 0)
      {
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
      m_Display = open(display);
    }
    if (m_Display == nullptr)
    {
      m_Reason = std::string("cannot connect to the X display '") + display +
                 "'; VTK 9.1 renders charts only through X: run under 'xvfb-run -a'";
    }
  }
  ~XConnection()
  {
    if (m_Display != nullptr)
    {
      m_Close(m_Display);
    }
    if (m_Library != nullptr)
    {
      dlclose(m_Library);
    }
  }
  XConnection(const XConnection &) = delete;
  XConnection &
  operator=(const XConnection &) = delete;

  /** The Display *, or nullptr with Reason() saying why. */
  void *
  Get() const
  {
    return m_Display;
  }
  const std::string &
  Reason() const
  {
    return m_Reason;
  }

private:
  void * m_Library{ nullptr };
  void * m_Display{ nullptr };
  int (*m_Close)(void *){ nullptr };
  std::string m_Reason;
};

const double Palette[][3] = {
  { 0.122, 0.467, 0.706 }, { 1.000, 0.498, 0.055 }, { 0.173, 0.627, 0.173 }, { 0.839, 0.153, 0.157 },
  { 0.580, 0.404, 0.741 }, { 0.549, 0.337, 0.294 }, { 0.890, 0.467, 0.761 }, { 0.498, 0.498, 0.498 },
  { 0.737, 0.741, 0.133 }, { 0.090, 0.745, 0.812 },
};
constexpr std::size_t PaletteSize = sizeof(Palette) / sizeof(Palette[0]);

void
CheckFinite(double v, const std::string & what)
{
  if (!std::isfinite(v))
  {
    throw FigureError(what + " is not a finite number");
  }
}

/** Check that the file can be created before VTK tries (VTK reports a failure on the console as well). */
void
CheckWritable(const std::string & fileName)
{
  std::ofstream probe(fileName, std::ios::binary | std::ios::app);
  if (!probe)
  {
    throw FigureError("cannot write '" + fileName + "': " + std::strerror(errno));
  }
}

void
WritePng(vtkAlgorithmOutput * image, const std::string & fileName)
{
  CheckWritable(fileName);
  vtkNew<vtkPNGWriter> writer;
  writer->SetFileName(fileName.c_str());
  writer->SetInputConnection(image);
  writer->Write();
  if (writer->GetErrorCode() != vtkErrorCode::NoError)
  {
    throw FigureError("cannot write '" + fileName +
                      "': " + vtkErrorCode::GetStringFromErrorCode(writer->GetErrorCode()));
  }
}

void
WritePng(vtkImageData * image, const std::string & fileName)
{
  CheckWritable(fileName);
  vtkNew<vtkPNGWriter> writer;
  writer->SetFileName(fileName.c_str());
  writer->SetInputData(image);
  writer->Write();
  if (writer->GetErrorCode() != vtkErrorCode::NoError)
  {
    throw FigureError("cannot write '" + fileName +
                      "': " + vtkErrorCode::GetStringFromErrorCode(writer->GetErrorCode()));
  }
}

/** Scale factors mapping [min, max] of the slice (or the given window) to [0, 1]. */
void
Window(const Slice2D & slice, double wMin, double wMax, double & offset, double & scale)
{
  if (!(wMin < wMax))
  {
    const auto range = std::minmax_element(slice.Values.begin(), slice.Values.end());
    wMin = *range.first;
    wMax = *range.second;
  }
  offset = wMin;
  scale = wMax > wMin ? 1.0 / (wMax - wMin) : 0.0;
}

void
CheckSlice(const Slice2D & slice, const char * name)
{
  if (slice.Width == 0 || slice.Height == 0)
  {
    throw FigureError(std::string("the ") + name + " slice is empty");
  }
  if (slice.Values.size() != static_cast<std::size_t>(slice.Width) * slice.Height)
  {
    throw FigureError(std::string("the ") + name + " slice has " + std::to_string(slice.Values.size()) +
                      " values for " + std::to_string(slice.Width) + " x " + std::to_string(slice.Height) + " pixels");
  }
  for (const float v : slice.Values)
  {
    if (!std::isfinite(v))
    {
      throw FigureError(std::string("the ") + name + " slice has a non-finite value");
    }
  }
}

enum class Align
{
  Start,
  Centre,
  End
};

/** An RGB picture in memory (row 0 at the top) on which figures are composed: filled rectangles, images and text
 * (rendered by VTK's FreeType text renderer, which needs no display). */
class Canvas
{
public:
  Canvas(int width, int height, const double background[3])
    : m_Width(width)
    , m_Height(height)
    , m_Pixels(static_cast<std::size_t>(3) * width * height)
  {
    Fill(0, 0, width, height, background);
  }

  /** The picture grabbed from a render window (VTK's row 0 is the bottom row). */
  explicit Canvas(vtkImageData * image)
  {
    int dims[3];
    image->GetDimensions(dims);
    m_Width = dims[0];
    m_Height = dims[1];
    m_Pixels.resize(static_cast<std::size_t>(3) * m_Width * m_Height);
    const int    components = image->GetNumberOfScalarComponents();
    const auto * in = static_cast<const unsigned char *>(image->GetScalarPointer());
    for (int y = 0; y < m_Height; ++y)
    {
      for (int x = 0; x < m_Width; ++x)
      {
        const std::size_t from = static_cast<std::size_t>(components) * (x + (m_Height - 1 - y) * m_Width);
        for (int c = 0; c < 3; ++c)
        {
          m_Pixels[3 * (x + static_cast<std::size_t>(y) * m_Width) + c] = in[from + c];
        }
      }
    }
  }

  void
  Fill(int x0, int y0, int w, int h, const double rgb[3])
  {
    for (int y = std::max(0, y0); y < std::min(m_Height, y0 + h); ++y)
    {
      for (int x = std::max(0, x0); x < std::min(m_Width, x0 + w); ++x)
      {
        for (int c = 0; c < 3; ++c)
        {
          m_Pixels[3 * (x + static_cast<std::size_t>(y) * m_Width) + c] = ToByte(rgb[c]);
        }
      }
    }
  }

  /** A one-pixel frame around the rectangle. */
  void
  Frame(int x0, int y0, int w, int h, const double rgb[3])
  {
    Fill(x0, y0, w, 1, rgb);
    Fill(x0, y0 + h - 1, w, 1, rgb);
    Fill(x0, y0, 1, h, rgb);
    Fill(x0 + w - 1, y0, 1, h, rgb);
  }

  void
  Blit(const RgbImage & image, int x0, int y0)
  {
    for (unsigned int y = 0; y < image.Height; ++y)
    {
      for (unsigned int x = 0; x < image.Width; ++x)
      {
        const int px = x0 + static_cast<int>(x);
        const int py = y0 + static_cast<int>(y);
        if (px < 0 || py < 0 || px >= m_Width || py >= m_Height)
        {
          continue;
        }
        for (int c = 0; c < 3; ++c)
        {
          m_Pixels[3 * (px + static_cast<std::size_t>(py) * m_Width) + c] = image.Pixels[3 * (x + y * image.Width) + c];
        }
      }
    }
  }

  /** Text whose tight box is aligned on (x, y): horizontally by its start, centre or end, vertically by its top,
   * centre or bottom. Returns the width drawn. */
  int
  Text(const std::string & text, int x, int y, int size, const double rgb[3], bool bold = false,
       Align horizontal = Align::Start, Align vertical = Align::Centre)
  {
    if (text.empty())
    {
      return 0;
    }
    vtkNew<vtkTextProperty> property;
    property->SetFontFamilyToArial();
    property->SetFontSize(size);
    property->SetBold(bold);
    property->SetColor(rgb[0], rgb[1], rgb[2]);
    property->SetBackgroundOpacity(0.0);
    property->SetJustificationToLeft();
    property->SetVerticalJustificationToBottom();
    vtkNew<vtkImageData> image;
    int                  dims[2] = { 0, 0 };
    vtkTextRenderer *    renderer = vtkTextRenderer::GetInstance();
    if (renderer == nullptr || !renderer->RenderString(property, text, image, dims, 72))
    {
      throw FigureError("cannot render the text '" + text + "' (VTK's FreeType text renderer is not available)");
    }
    int extent[6];
    image->GetExtent(extent);
    const int    w = extent[1] - extent[0] + 1;
    const int    h = extent[3] - extent[2] + 1;
    const int    components = image->GetNumberOfScalarComponents();
    const auto * in = static_cast<const unsigned char *>(image->GetScalarPointer());
    if (components != 4 || in == nullptr)
    {
      return 0;
    }
    // The tight box of the glyphs (VTK may pad the image).
    int left = w, right = -1, bottom = h, top = -1;
    for (int j = 0; j < h; ++j)
    {
      for (int i = 0; i < w; ++i)
      {
        if (in[4 * (i + static_cast<std::size_t>(j) * w) + 3] > 0)
        {
          left = std::min(left, i);
          right = std::max(right, i);
          bottom = std::min(bottom, j);
          top = std::max(top, j);
        }
      }
    }
    if (right < left)
    {
      return 0;
    }
    // Vertically, the box of "Ag|" at this size and weight, so that labels of one line share a baseline whether
    // or not they have capitals or descenders.
    LineBox(property, bottom, top);
    const int tw = right - left + 1;
    const int th = top - bottom + 1;
    const int x0 = horizontal == Align::Start ? x : horizontal == Align::Centre ? x - tw / 2 : x - tw;
    const int y0 = vertical == Align::Start ? y : vertical == Align::Centre ? y - th / 2 : y - th;
    for (int j = std::max(0, bottom); j <= std::min(top, h - 1); ++j)
    {
      const int py = y0 + (top - j); // VTK's row 0 is the bottom
      for (int i = left; i <= right; ++i)
      {
        const int px = x0 + (i - left);
        if (px < 0 || py < 0 || px >= m_Width || py >= m_Height)
        {
          continue;
        }
        const unsigned char * t = in + 4 * (i + static_cast<std::size_t>(j) * w);
        const double          a = t[3] / 255.0;
        unsigned char *       p = &m_Pixels[3 * (px + static_cast<std::size_t>(py) * m_Width)];
        for (int c = 0; c < 3; ++c)
        {
          p[c] = static_cast<unsigned char>(std::lround((1.0 - a) * p[c] + a * t[c]));
        }
      }
    }
    return tw;
  }

  /** The rows [bottom, top] (VTK's row 0 at the bottom) that "Ag|" covers when rendered with property; the text
   * renderer places every string on the same baseline within its image. */
  static void
  LineBox(vtkTextProperty * property, int & bottom, int & top)
  {
    vtkNew<vtkImageData> image;
    int                  dims[2] = { 0, 0 };
    if (!vtkTextRenderer::GetInstance()->RenderString(property, "Ag|", image, dims, 72))
    {
      return;
    }
    int extent[6];
    image->GetExtent(extent);
    const int    w = extent[1] - extent[0] + 1;
    const int    h = extent[3] - extent[2] + 1;
    const auto * in = static_cast<const unsigned char *>(image->GetScalarPointer());
    int          b = h, t = -1;
    for (int j = 0; j < h; ++j)
    {
      for (int i = 0; i < w; ++i)
      {
        if (in[4 * (i + static_cast<std::size_t>(j) * w) + 3] > 0)
        {
          b = std::min(b, j);
          t = std::max(t, j);
        }
      }
    }
    if (t >= b)
    {
      bottom = b;
      top = t;
    }
  }

  void
  Write(const std::string & fileName) const
  {
    vtkNew<vtkImageData> image;
    image->SetDimensions(m_Width, m_Height, 1);
    image->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
    auto * out = static_cast<unsigned char *>(image->GetScalarPointer());
    for (int y = 0; y < m_Height; ++y)
    {
      std::copy_n(&m_Pixels[3 * static_cast<std::size_t>(y) * m_Width],
                  3 * static_cast<std::size_t>(m_Width),
                  out + 3 * static_cast<std::size_t>(m_Height - 1 - y) * m_Width);
    }
    WritePng(image.Get(), fileName);
  }

private:
  static unsigned char
  ToByte(double v)
  {
    return static_cast<unsigned char>(std::lround(255.0 * std::clamp(v, 0.0, 1.0)));
  }

  int                        m_Width{ 0 };
  int                        m_Height{ 0 };
  std::vector<unsigned char> m_Pixels;
};

const double White[3] = { 1.0, 1.0, 1.0 };
const double Black[3] = { 0.0, 0.0, 0.0 };
const double DarkGrey[3] = { 0.25, 0.25, 0.25 };
const double MidGrey[3] = { 0.55, 0.55, 0.55 };
} // namespace

bool
CanRenderCharts(std::string * reason)
{
  const XConnection connection;
  if (reason != nullptr)
  {
    *reason = connection.Reason();
  }
  return connection.Get() != nullptr;
}

namespace
{
void
CheckChart(const LineChart & chart)
{
  if (chart.Series.empty())
  {
    throw FigureError("the chart '" + chart.Title + "' has no series");
  }
  if (chart.Width < 64 || chart.Width > 8192 || chart.Height < 64 || chart.Height > 8192)
  {
    throw FigureError("the chart size " + std::to_string(chart.Width) + " x " + std::to_string(chart.Height) +
                      " is outside [64, 8192]");
  }
  for (const ChartSeries & s : chart.Series)
  {
    if (s.X.size() != s.Y.size() || s.X.size() < 2)
    {
      throw FigureError("the series '" + s.Name + "' has " + std::to_string(s.X.size()) + " x and " +
                        std::to_string(s.Y.size()) + " y values (need the same number, at least 2)");
    }
    for (std::size_t i = 0; i < s.X.size(); ++i)
    {
      CheckFinite(s.X[i], "a value of the series '" + s.Name + "'");
      CheckFinite(s.Y[i], "a value of the series '" + s.Name + "'");
    }
  }
  for (const ChartMarker & m : chart.Markers)
  {
    CheckFinite(m.X, "the position of the marker '" + m.Label + "'");
  }
}

/** The axis range: the chart's fixed one, or the data's (with the markers) padded by 4% when markers are drawn
 * (their lines need a fixed range); false for VTK's automatic range. */
bool
AxisRange(const LineChart & chart, bool xAxis, double & lo, double & hi)
{
  lo = xAxis ? chart.XMin : chart.YMin;
  hi = xAxis ? chart.XMax : chart.YMax;
  if (std::isfinite(lo) && std::isfinite(hi) && lo < hi)
  {
    return true;
  }
  if (chart.Markers.empty())
  {
    return false;
  }
  lo = std::numeric_limits<double>::infinity();
  hi = -lo;
  for (const ChartSeries & s : chart.Series)
  {
    for (const double v : xAxis ? s.X : s.Y)
    {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  if (xAxis)
  {
    for (const ChartMarker & m : chart.Markers)
    {
      lo = std::min(lo, m.X);
      hi = std::max(hi, m.X);
    }
  }
  const double pad = hi > lo ? 0.04 * (hi - lo) : std::max(1e-6, 0.04 * std::abs(hi));
  lo -= xAxis ? 0.0 : pad;
  hi += pad;
  return true;
}

void
SetLineStyle(vtkPlot * line, LineStyle style)
{
  switch (style)
  {
    case LineStyle::Dash:
      line->GetPen()->SetLineType(vtkPen::DASH_LINE);
      break;
    case LineStyle::Dot:
      line->GetPen()->SetLineType(vtkPen::DOT_LINE);
      break;
    case LineStyle::DashDot:
      line->GetPen()->SetLineType(vtkPen::DASH_DOT_LINE);
      break;
    default:
      line->GetPen()->SetLineType(vtkPen::SOLID_LINE);
      break;
  }
}

/** One line plot of y against x; the table is kept in tables until the chart is rendered. */
vtkPlot *
AddLine(vtkChartXY * xy, const std::string & name, const std::vector<double> & xs, const std::vector<double> & ys,
        std::vector<vtkSmartPointer<vtkTable>> & tables)
{
  auto                   table = vtkSmartPointer<vtkTable>::New();
  vtkNew<vtkDoubleArray> x;
  x->SetName("x");
  vtkNew<vtkDoubleArray> y;
  y->SetName(name.c_str());
  table->AddColumn(x);
  table->AddColumn(y);
  table->SetNumberOfRows(static_cast<vtkIdType>(xs.size()));
  for (std::size_t i = 0; i < xs.size(); ++i)
  {
    table->SetValue(static_cast<vtkIdType>(i), 0, xs[i]);
    table->SetValue(static_cast<vtkIdType>(i), 1, ys[i]);
  }
  tables.push_back(table);
  vtkPlot * line = xy->AddPlot(vtkChart::LINE);
  line->SetInputData(table, 0, 1);
  line->SetLabel(name);
  return line;
}

void
ConfigureChart(vtkChartXY * xy, const LineChart & chart)
{
  xy->SetTitle(chart.Title);
  xy->GetTitleProperties()->SetFontSize(20);
  xy->GetTitleProperties()->SetBold(true);
  xy->GetAxis(vtkAxis::BOTTOM)->SetTitle(chart.XTitle);
  xy->GetAxis(vtkAxis::LEFT)->SetTitle(chart.YTitle);
  for (const int a : { vtkAxis::BOTTOM, vtkAxis::LEFT })
  {
    xy->GetAxis(a)->GetTitleProperties()->SetFontSize(17);
    xy->GetAxis(a)->GetLabelProperties()->SetFontSize(15);
    double lo = 0.0, hi = 0.0;
    if (AxisRange(chart, a == vtkAxis::BOTTOM, lo, hi))
    {
      xy->GetAxis(a)->SetBehavior(vtkAxis::FIXED);
      xy->GetAxis(a)->SetRange(lo, hi);
    }
  }
  xy->SetShowLegend(chart.ShowLegend);
  xy->GetLegend()->GetLabelProperties()->SetFontSize(15);
  xy->GetLegend()->SetHorizontalAlignment(chart.Legend == LegendCorner::TopLeft ? vtkChartLegend::LEFT
                                                                                : vtkChartLegend::RIGHT);
  xy->GetLegend()->SetVerticalAlignment(chart.Legend == LegendCorner::BottomRight ? vtkChartLegend::BOTTOM
                                                                                  : vtkChartLegend::TOP);
}

/** The markers' labels, drawn on the rendered chart next to the top of their lines. */
void
DrawMarkerLabels(Canvas & canvas, vtkChartXY * xy, const LineChart & chart)
{
  vtkAxis *    bottom = xy->GetAxis(vtkAxis::BOTTOM);
  vtkAxis *    left = xy->GetAxis(vtkAxis::LEFT);
  const double x0 = bottom->GetPoint1()[0];
  const double x1 = bottom->GetPoint2()[0];
  const double top = left->GetPoint2()[1];
  const double lo = bottom->GetMinimum();
  const double hi = bottom->GetMaximum();
  if (!(hi > lo))
  {
    return;
  }
  // A label that would run into the previous one goes one line lower.
  int previousEnd = -1000000, line = 0;
  for (const ChartMarker & m : chart.Markers)
  {
    const int px = static_cast<int>(std::lround(x0 + (m.X - lo) / (hi - lo) * (x1 - x0)));
    line = px + 5 < previousEnd + 8 ? (line + 1) % 3 : 0;
    const int width =
      canvas.Text(m.Label, px + 5, chart.Height - static_cast<int>(top) + 14 + 20 * line, 15, DarkGrey, true);
    previousEnd = std::max(line == 0 ? px + 5 + width : previousEnd, px + 5 + width);
  }
}
} // namespace

void
WriteLineChartPng(const LineChart & chart, const std::string & fileName)
{
  CheckChart(chart);
  // Declared before every VTK object, so that the connection outlives the window that uses it.
  const XConnection connection;
  if (connection.Get() == nullptr)
  {
    throw FigureError("cannot draw '" + fileName + "': " + connection.Reason());
  }

  // An off-screen window on our connection with the chart's scene in a context actor, and no interactor (a PNG
  // needs no interaction; vtkContextView's X interactor would open a connection of its own).
  vtkNew<vtkRenderWindow> window;
  window->SetDisplayId(connection.Get());
  window->SetOffScreenRendering(1);
  window->SetSize(chart.Width, chart.Height);
  vtkNew<vtkRenderer> renderer;
  renderer->SetBackground(1.0, 1.0, 1.0);
  window->AddRenderer(renderer);
  vtkNew<vtkContextActor> actor;
  actor->GetScene()->SetRenderer(renderer);
  renderer->AddActor(actor);

  vtkNew<vtkChartXY> xy;
  actor->GetScene()->AddItem(xy);
  ConfigureChart(xy, chart);
  std::vector<vtkSmartPointer<vtkTable>> tables; // keep the data alive until rendered
  double                                 yLo = 0.0, yHi = 0.0;
  if (AxisRange(chart, false, yLo, yHi))
  {
    for (const ChartMarker & m : chart.Markers)
    {
      vtkPlot * line = AddLine(xy, m.Label, { m.X, m.X }, { yLo, yHi }, tables);
      line->SetColor(MidGrey[0], MidGrey[1], MidGrey[2]);
      line->SetWidth(1.5f);
      line->GetPen()->SetLineType(vtkPen::DASH_LINE);
      line->SetLegendVisibility(false);
    }
  }
  std::size_t nextColour = 0;
  for (const ChartSeries & s : chart.Series)
  {
    vtkPlot *      line = AddLine(xy, s.Name, s.X, s.Y, tables);
    const double * rgb = s.Colour;
    if (rgb[0] < 0.0)
    {
      rgb = Palette[nextColour++ % PaletteSize];
    }
    line->SetColor(rgb[0], rgb[1], rgb[2]);
    line->SetWidth(static_cast<float>(s.Width));
    SetLineStyle(line, s.Style);
    line->SetLegendVisibility(s.InLegend);
  }

  window->Render();
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(window);
  grab->SetInputBufferTypeToRGB();
  grab->ReadFrontBufferOff();
  grab->Update();
  if (chart.Markers.empty())
  {
    WritePng(grab->GetOutputPort(), fileName);
    return;
  }
  Canvas canvas(grab->GetOutput());
  DrawMarkerLabels(canvas, xy, chart);
  canvas.Write(fileName);
}

void
WriteOverlayPng(const Slice2D & fixed, const Slice2D & moving, const std::string & fileName,
                const OverlayOptions & options)
{
  CheckSlice(fixed, "fixed");
  CheckSlice(moving, "moving");
  if (fixed.Width != moving.Width || fixed.Height != moving.Height)
  {
    throw FigureError("the fixed slice (" + std::to_string(fixed.Width) + " x " + std::to_string(fixed.Height) +
                      ") and the moving slice (" + std::to_string(moving.Width) + " x " +
                      std::to_string(moving.Height) + ") differ in size");
  }
  if (!(options.Alpha >= 0.0 && options.Alpha <= 1.0))
  {
    throw FigureError("the overlay weight alpha must be in [0, 1]");
  }
  if (options.Mode == OverlayMode::Checkerboard && options.CheckerSize == 0)
  {
    throw FigureError("the checkerboard square size must be greater than 0");
  }
  for (const double c : options.Colour)
  {
    if (!(c >= 0.0 && c <= 1.0))
    {
      throw FigureError("the overlay colour components must be in [0, 1]");
    }
  }
  double fOffset = 0, fScale = 0, mOffset = 0, mScale = 0;
  Window(fixed, options.FixedMin, options.FixedMax, fOffset, fScale);
  Window(moving, options.MovingMin, options.MovingMax, mOffset, mScale);

  vtkNew<vtkImageData> image;
  image->SetDimensions(static_cast<int>(fixed.Width), static_cast<int>(fixed.Height), 1);
  image->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
  auto *     out = static_cast<unsigned char *>(image->GetScalarPointer());
  const auto toByte = [](double v) { return static_cast<unsigned char>(std::lround(255.0 * std::clamp(v, 0.0, 1.0))); };
  const double alpha = options.Alpha;
  for (unsigned int y = 0; y < fixed.Height; ++y)
  {
    // VTK's image row 0 is the bottom row of the PNG.
    unsigned char * row = out + 3 * static_cast<std::size_t>(fixed.Height - 1 - y) * fixed.Width;
    for (unsigned int x = 0; x < fixed.Width; ++x)
    {
      const std::size_t i = x + static_cast<std::size_t>(y) * fixed.Width;
      const double      f = std::clamp((fixed.Values[i] - fOffset) * fScale, 0.0, 1.0);
      const double      m = std::clamp((moving.Values[i] - mOffset) * mScale, 0.0, 1.0);
      double            rgb[3];
      if (options.Mode == OverlayMode::Checkerboard)
      {
        const bool useMoving = ((x / options.CheckerSize) + (y / options.CheckerSize)) % 2 == 1;
        rgb[0] = rgb[1] = rgb[2] = useMoving ? m : f;
      }
      else
      {
        for (int c = 0; c < 3; ++c)
        {
          // The moving colour is laid over the grey fixed image with opacity alpha * m: where the moving image
          // is dark the fixed image shows at full brightness.
          rgb[c] = (1.0 - alpha * m) * f + alpha * m * options.Colour[c];
        }
      }
      for (int c = 0; c < 3; ++c)
      {
        row[3 * x + c] = toByte(rgb[c]);
      }
    }
  }
  WritePng(image.Get(), fileName);
}

} // namespace tsallis

namespace tsallis
{

void
WritePanelFigurePng(const PanelFigure & input, const std::string & fileName)
{
  PanelFigure figure = input;
  LayOutPanelFigure(figure); // checks the panels and sets the size
  using M = PanelFigureMetrics;
  Canvas canvas(figure.Width, figure.Height, White);
  int    y = M::Margin;
  canvas.Text(figure.Title, M::Margin, y + M::TitleHeight / 2, M::TitleFont, Black, true);
  y += M::TitleHeight;
  if (!figure.Subtitle.empty())
  {
    canvas.Text(figure.Subtitle, M::Margin, y + M::SubtitleHeight / 2, M::TextFont, DarkGrey);
  }
  const int gridTop = figure.Panels.empty() ? y : PanelTop(figure, 0) - M::RowTitleHeight;
  for (std::size_t c = 0; c < figure.ColumnTitles.size(); ++c)
  {
    canvas.Text(figure.ColumnTitles[c],
                PanelLeft(figure, c) + static_cast<int>(figure.ColumnWidths[c]) / 2,
                gridTop - M::ColumnTitleHeight / 2,
                M::TextFont + 1,
                Black,
                true,
                Align::Centre);
  }
  for (std::size_t r = 0; r < figure.Panels.size(); ++r)
  {
    const int top = PanelTop(figure, r);
    canvas.Text(figure.RowTitles[r], PanelLeft(figure, 0), top - M::RowTitleHeight / 2, M::TextFont, Black, true);
    for (std::size_t c = 0; c < figure.Panels[r].size(); ++c)
    {
      canvas.Blit(figure.Panels[r][c], PanelLeft(figure, c), top);
    }
  }
  // The colour key under the grid: a swatch and its meaning per entry.
  int       x = M::Margin;
  const int keyY = figure.Height - M::Margin - M::KeyHeight / 2;
  for (const ColourKeyEntry & entry : figure.Key)
  {
    canvas.Fill(x, keyY - 9, 18, 18, entry.Colour);
    canvas.Frame(x, keyY - 9, 18, 18, DarkGrey);
    x += 26;
    x += canvas.Text(entry.Label, x, keyY, M::TextFont, Black) + 30;
  }
  canvas.Write(fileName);
}

void
WriteHeatMapPng(const HeatMap & input, const std::string & fileName)
{
  HeatMap map = input;
  LayOutHeatMap(map); // checks the cells and sets the size
  using M = HeatMapMetrics;
  Canvas     canvas(map.Width, map.Height, White);
  const int  nc = static_cast<int>(map.ColumnLabels.size());
  const int  groups = std::max<int>(1, static_cast<int>(map.ColumnGroups.size()));
  const int  groupSize = std::max(1, nc / groups);
  const auto columnLeft = [&](int c) {
    return M::Margin + map.LabelWidth + c * map.CellWidth + (c / groupSize) * M::GroupGap;
  };
  int y = M::Margin;
  canvas.Text(map.Title, M::Margin, y + M::TitleHeight / 2, M::TitleFont, Black, true);
  y += M::TitleHeight;
  if (!map.Subtitle.empty())
  {
    canvas.Text(map.Subtitle, M::Margin, y + M::SubtitleHeight / 2, M::TextFont, DarkGrey);
    y += M::SubtitleHeight;
  }
  for (int g = 0; g < static_cast<int>(map.ColumnGroups.size()); ++g)
  {
    const int left = columnLeft(g * groupSize);
    const int width = groupSize * map.CellWidth;
    canvas.Text(
      map.ColumnGroups[g], left + width / 2, y + M::HeaderHeight / 2, M::TextFont + 1, Black, true, Align::Centre);
    canvas.Fill(left + 4, y + M::HeaderHeight - 3, width - 8, 1, DarkGrey);
  }
  y += map.ColumnGroups.empty() ? 0 : M::HeaderHeight;
  canvas.Text(map.RowHeader, M::Margin, y + M::HeaderHeight / 2, M::TextFont, Black, true);
  for (int c = 0; c < nc; ++c)
  {
    canvas.Text(map.ColumnLabels[c],
                columnLeft(c) + map.CellWidth / 2,
                y + M::HeaderHeight / 2,
                M::TextFont,
                Black,
                false,
                Align::Centre);
  }
  y += M::HeaderHeight;
  for (std::size_t r = 0; r < map.Cells.size(); ++r)
  {
    const int top = y + static_cast<int>(r) * map.CellHeight;
    canvas.Text(map.RowLabels[r], M::Margin, top + map.CellHeight / 2, M::TextFont, Black);
    for (int c = 0; c < nc; ++c)
    {
      const HeatMapCell & cell = map.Cells[r][c];
      double              rgb[3];
      HeatMapColour(map, cell.Value, rgb);
      canvas.Fill(columnLeft(c) + 1, top + 1, map.CellWidth - 2, map.CellHeight - 2, rgb);
      const double luminance = 0.299 * rgb[0] + 0.587 * rgb[1] + 0.114 * rgb[2];
      canvas.Text(cell.Text,
                  columnLeft(c) + map.CellWidth / 2,
                  top + map.CellHeight / 2,
                  M::TextFont,
                  luminance < 0.5 ? White : Black,
                  true,
                  Align::Centre);
    }
  }
  y += static_cast<int>(map.Cells.size()) * map.CellHeight + 18;
  // The colour bar: ValueMin on the left to ValueMax on the right.
  const int barLeft = M::Margin + map.LabelWidth;
  const int barWidth = std::min(360, columnLeft(nc - 1) + map.CellWidth - barLeft);
  for (int i = 0; i < barWidth; ++i)
  {
    double rgb[3];
    HeatMapColour(map, map.ValueMin + (map.ValueMax - map.ValueMin) * i / std::max(1, barWidth - 1), rgb);
    canvas.Fill(barLeft + i, y, 1, 16, rgb);
  }
  canvas.Frame(barLeft, y, barWidth, 16, DarkGrey);
  canvas.Text(map.KeyTitle, M::Margin, y + 8, M::TextFont, Black);
  canvas.Text(map.KeyMinLabel, barLeft, y + 30, M::TextFont - 1, DarkGrey, false, Align::Start);
  canvas.Text(map.KeyMaxLabel, barLeft + barWidth, y + 30, M::TextFont - 1, DarkGrey, false, Align::End);
  canvas.Write(fileName);
}

} // namespace tsallis
