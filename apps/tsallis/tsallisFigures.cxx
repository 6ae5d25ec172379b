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

void
WriteLineChartPng(const LineChart & chart, const std::string & fileName)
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
  xy->SetTitle(chart.Title);
  xy->GetTitleProperties()->SetFontSize(18);
  xy->GetTitleProperties()->SetBold(true);
  xy->GetAxis(vtkAxis::BOTTOM)->SetTitle(chart.XTitle);
  xy->GetAxis(vtkAxis::LEFT)->SetTitle(chart.YTitle);
  for (const int a : { vtkAxis::BOTTOM, vtkAxis::LEFT })
  {
    xy->GetAxis(a)->GetTitleProperties()->SetFontSize(15);
    xy->GetAxis(a)->GetLabelProperties()->SetFontSize(13);
  }
  if (std::isfinite(chart.XMin) && std::isfinite(chart.XMax) && chart.XMin < chart.XMax)
  {
    xy->GetAxis(vtkAxis::BOTTOM)->SetBehavior(vtkAxis::FIXED);
    xy->GetAxis(vtkAxis::BOTTOM)->SetRange(chart.XMin, chart.XMax);
  }
  if (std::isfinite(chart.YMin) && std::isfinite(chart.YMax) && chart.YMin < chart.YMax)
  {
    xy->GetAxis(vtkAxis::LEFT)->SetBehavior(vtkAxis::FIXED);
    xy->GetAxis(vtkAxis::LEFT)->SetRange(chart.YMin, chart.YMax);
  }
  xy->SetShowLegend(chart.ShowLegend);
  xy->GetLegend()->GetLabelProperties()->SetFontSize(13);
  xy->GetLegend()->SetHorizontalAlignment(vtkChartLegend::RIGHT);
  xy->GetLegend()->SetVerticalAlignment(vtkChartLegend::TOP);

  std::vector<vtkSmartPointer<vtkTable>> tables; // keep the data alive until rendered
  std::size_t                            nextColour = 0;
  for (const ChartSeries & s : chart.Series)
  {
    auto                   table = vtkSmartPointer<vtkTable>::New();
    vtkNew<vtkDoubleArray> x;
    x->SetName((chart.XTitle.empty() ? std::string("x") : chart.XTitle).c_str());
    vtkNew<vtkDoubleArray> y;
    y->SetName(s.Name.c_str());
    table->AddColumn(x);
    table->AddColumn(y);
    table->SetNumberOfRows(static_cast<vtkIdType>(s.X.size()));
    for (std::size_t i = 0; i < s.X.size(); ++i)
    {
      table->SetValue(static_cast<vtkIdType>(i), 0, s.X[i]);
      table->SetValue(static_cast<vtkIdType>(i), 1, s.Y[i]);
    }
    tables.push_back(table);

    vtkPlot * line = xy->AddPlot(vtkChart::LINE);
    line->SetInputData(table, 0, 1);
    line->SetLabel(s.Name);
    const double * rgb = s.Colour;
    if (rgb[0] < 0.0)
    {
      rgb = Palette[nextColour++ % PaletteSize];
    }
    line->SetColor(rgb[0], rgb[1], rgb[2]);
    line->SetWidth(static_cast<float>(s.Width));
    switch (s.Style)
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

  window->Render();
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(window);
  grab->SetInputBufferTypeToRGB();
  grab->ReadFrontBufferOff();
  grab->Update();
  WritePng(grab->GetOutputPort(), fileName);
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
