/*=========================================================================
 *  Experiment 1: the half-circle overlap simulation. See tsallisOverlapStudy.h.
 *=========================================================================*/
#include "tsallisOverlapStudy.h"

#include "itkHalfCircleOverlapModel.h"
#include "itkMath.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <limits>
#include <locale>
#include <ostream>
#include <sstream>
#include <stdexcept>

namespace tsallis
{
namespace
{
bool
IsPositive(double v)
{
  return std::isfinite(v) && v > 0.0;
}

/** Rescale to [0, 1] over the sweep (a constant curve becomes 0). */
std::vector<double>
Rescaled(const std::vector<double> & v)
{
  const auto          range = std::minmax_element(v.begin(), v.end());
  const double        lo = *range.first;
  const double        span = *range.second - lo;
  std::vector<double> out(v.size(), 0.0);
  if (span > 0.0)
  {
    for (std::size_t i = 0; i < v.size(); ++i)
    {
      out[i] = (v[i] - lo) / span;
    }
  }
  return out;
}

LineStyle
StyleForQ(std::size_t qIndex)
{
  const LineStyle styles[] = { LineStyle::Dash, LineStyle::Solid, LineStyle::DashDot, LineStyle::Dot };
  return styles[qIndex % 4];
}
} // namespace

std::string
FormatNumber(double value)
{
  char buffer[64];
  for (int precision = 1; precision <= 17; ++precision)
  {
    std::snprintf(buffer, sizeof(buffer), "%.*g", precision, value);
    // Plain notation for ordinary magnitudes ("20", not "2e+01"): %g switches to it once the precision covers
    // the integer digits.
    const double magnitude = std::abs(value);
    const bool   exponent = std::strchr(buffer, 'e') != nullptr;
    if (std::strtod(buffer, nullptr) == value && !(exponent && magnitude >= 1e-4 && magnitude < 1e15))
    {
      break;
    }
  }
  return buffer;
}

void
VerifyOverlapStudySettings(const OverlapStudySettings & s)
{
  if (!IsPositive(s.Radius))
  {
    throw std::invalid_argument("the radius must be a number greater than 0, got " + FormatNumber(s.Radius));
  }
  if (!IsPositive(s.HalfHeight))
  {
    throw std::invalid_argument("the half height must be a number greater than 0, got " + FormatNumber(s.HalfHeight));
  }
  if (s.FieldsOfView.empty())
  {
    throw std::invalid_argument("at least one field of view is needed");
  }
  for (const double f : s.FieldsOfView)
  {
    if (!IsPositive(f))
    {
      throw std::invalid_argument("every field of view must be a number greater than 0, got " + FormatNumber(f));
    }
  }
  if (s.Qs.empty())
  {
    throw std::invalid_argument("at least one entropic index q is needed");
  }
  for (const double q : s.Qs)
  {
    if (!IsPositive(q))
    {
      throw std::invalid_argument("every entropic index q must be a number greater than 0, got " + FormatNumber(q));
    }
  }
  if (!std::isfinite(s.ThetaMinDegrees) || !std::isfinite(s.ThetaMaxDegrees) || s.ThetaMinDegrees > s.ThetaMaxDegrees)
  {
    throw std::invalid_argument("the angle range must be finite with min <= max, got " +
                                FormatNumber(s.ThetaMinDegrees) + " .. " + FormatNumber(s.ThetaMaxDegrees));
  }
  if (!IsPositive(s.ThetaStepDegrees))
  {
    throw std::invalid_argument("the angle step must be a number greater than 0, got " +
                                FormatNumber(s.ThetaStepDegrees));
  }
  if ((s.ThetaMaxDegrees - s.ThetaMinDegrees) / s.ThetaStepDegrees > 100000.0)
  {
    throw std::invalid_argument("the angle range holds more than 100001 steps");
  }
}

std::vector<double>
OverlapStudyAngles(const OverlapStudySettings & s)
{
  VerifyOverlapStudySettings(s);
  const double        steps = (s.ThetaMaxDegrees - s.ThetaMinDegrees) / s.ThetaStepDegrees;
  const auto          n = static_cast<std::size_t>(std::floor(steps + 1e-9)) + 1;
  std::vector<double> angles(n);
  for (std::size_t i = 0; i < n; ++i)
  {
    // Computed from the index (no accumulated round-off); snap values within 1e-9 of a step to an integer
    // multiple so that theta = 0 is exactly 0.
    double a = s.ThetaMinDegrees + static_cast<double>(i) * s.ThetaStepDegrees;
    if (std::abs(a - std::round(a)) < 1e-9)
    {
      a = std::round(a);
    }
    angles[i] = a;
  }
  return angles;
}

OverlapStudyTable
RunOverlapStudy(const OverlapStudySettings & settings)
{
  VerifyOverlapStudySettings(settings);
  auto model = itk::HalfCircleOverlapModel::New();
  model->SetRadius(settings.Radius);
  model->SetHalfHeight(settings.HalfHeight);

  OverlapStudyTable table;
  table.Settings = settings;
  table.ThetaDegrees = OverlapStudyAngles(settings);
  table.Rows.reserve(settings.FieldsOfView.size() * table.ThetaDegrees.size());
  for (const double fov : settings.FieldsOfView)
  {
    for (const double degrees : table.ThetaDegrees)
    {
      const double theta = degrees * itk::Math::pi / 180.0;
      const auto   areas = model->ComputeJointAreas(theta, fov);
      const double total = areas.GetTotal();

      OverlapStudyRow row;
      row.FieldOfView = fov;
      row.ThetaDegrees = degrees;
      row.OverlapArea = total;
      row.P[0] = areas.ObjectObject / total;
      row.P[1] = areas.ObjectBackground / total;
      row.P[2] = areas.BackgroundObject / total;
      row.P[3] = areas.BackgroundBackground / total;
      for (std::size_t k = 0; k < settings.Qs.size(); ++k)
      {
        const auto m = itk::HalfCircleOverlapModel::ComputeMeasuresFromAreas(areas, settings.Qs[k]);
        if (k == 0)
        {
          row.MI = m.MutualInformation;
          row.NMI = m.NormalizedMutualInformation;
          row.ECC = m.EntropyCorrelationCoefficient;
        }
        row.MIT.push_back(m.TsallisMutualInformation);
        row.NMIT.push_back(m.NormalizedTsallisMutualInformation);
      }
      table.Rows.push_back(std::move(row));
    }
  }
  return table;
}

std::string
OverlapStudyColumnName(const std::string & measure, double q)
{
  return measure + "_q" + FormatNumber(q);
}

void
WriteOverlapStudyCsv(const OverlapStudyTable & table, std::ostream & os)
{
  const std::locale previous = os.imbue(std::locale::classic());
  const auto        precision = os.precision(std::numeric_limits<double>::max_digits10);
  os << "fov,theta_deg,overlap_area,p_oo,p_ob,p_bo,p_bb,MI,NMI,ECC";
  for (const double q : table.Settings.Qs)
  {
    os << ',' << OverlapStudyColumnName("MIT", q);
  }
  for (const double q : table.Settings.Qs)
  {
    os << ',' << OverlapStudyColumnName("NMIT", q);
  }
  os << '\n';
  for (const OverlapStudyRow & r : table.Rows)
  {
    os << r.FieldOfView << ',' << r.ThetaDegrees << ',' << r.OverlapArea;
    for (const double p : r.P)
    {
      os << ',' << p;
    }
    os << ',' << r.MI << ',' << r.NMI << ',' << r.ECC;
    for (const double v : r.MIT)
    {
      os << ',' << v;
    }
    for (const double v : r.NMIT)
    {
      os << ',' << v;
    }
    os << '\n';
  }
  os.precision(precision);
  os.imbue(previous);
}

std::vector<OverlapStudyPeak>
FindOverlapStudyPeaks(const OverlapStudyTable & table)
{
  const OverlapStudySettings &  s = table.Settings;
  std::vector<OverlapStudyPeak> peaks;
  const std::size_t             nMeasures = 3 + 2 * s.Qs.size();
  for (std::size_t f = 0; f < s.FieldsOfView.size(); ++f)
  {
    for (std::size_t m = 0; m < nMeasures; ++m)
    {
      const auto value = [&](const OverlapStudyRow & r) {
        if (m == 0)
        {
          return r.MI;
        }
        if (m == 1)
        {
          return r.NMI;
        }
        if (m == 2)
        {
          return r.ECC;
        }
        return m < 3 + s.Qs.size() ? r.MIT[m - 3] : r.NMIT[m - 3 - s.Qs.size()];
      };
      OverlapStudyPeak peak;
      peak.FieldOfView = s.FieldsOfView[f];
      if (m < 3)
      {
        const char * names[] = { "MI", "NMI", "ECC" };
        peak.Measure = names[m];
      }
      else if (m < 3 + s.Qs.size())
      {
        peak.Measure = OverlapStudyColumnName("MIT", s.Qs[m - 3]);
      }
      else
      {
        peak.Measure = OverlapStudyColumnName("NMIT", s.Qs[m - 3 - s.Qs.size()]);
      }
      peak.Maximum = -std::numeric_limits<double>::infinity();
      peak.ValueAtZero = std::numeric_limits<double>::quiet_NaN();
      for (std::size_t t = 0; t < table.ThetaDegrees.size(); ++t)
      {
        const double v = value(table.At(f, t));
        const double theta = table.ThetaDegrees[t];
        if (v > peak.Maximum || (v == peak.Maximum && std::abs(theta) < std::abs(peak.ThetaDegrees)))
        {
          peak.Maximum = v;
          peak.ThetaDegrees = theta;
        }
        if (theta == 0.0)
        {
          peak.ValueAtZero = v;
        }
      }
      peaks.push_back(peak);
    }
  }
  return peaks;
}

void
WriteOverlapStudyPeaksCsv(const std::vector<OverlapStudyPeak> & peaks, std::ostream & os)
{
  const std::locale previous = os.imbue(std::locale::classic());
  const auto        precision = os.precision(std::numeric_limits<double>::max_digits10);
  os << "fov,measure,theta_at_max_deg,max,value_at_0\n";
  for (const OverlapStudyPeak & p : peaks)
  {
    os << p.FieldOfView << ',' << p.Measure << ',' << p.ThetaDegrees << ',' << p.Maximum << ',' << p.ValueAtZero
       << '\n';
  }
  os.precision(precision);
  os.imbue(previous);
}

std::vector<NamedChart>
MakeOverlapStudyCharts(const OverlapStudyTable & table)
{
  const OverlapStudySettings & s = table.Settings;
  const std::size_t            nTheta = table.ThetaDegrees.size();
  const std::string            xTitle = "rotation theta (degrees)";
  const std::string geometry = " (R = " + FormatNumber(s.Radius) + ", H = " + FormatNumber(s.HalfHeight) + ")";

  // Column accessors: the value of one measure at (fov index, theta index).
  struct Measure
  {
    std::string                                    Name;     // file and column name
    std::string                                    LongName; // axis title
    std::function<double(const OverlapStudyRow &)> Value;
  };
  std::vector<Measure> measures;
  measures.push_back({ "NMI", "NMI = (H_A + H_B) / H_AB", [](const OverlapStudyRow & r) { return r.NMI; } });
  measures.push_back({ "MI", "MI = H_A + H_B - H_AB (nats)", [](const OverlapStudyRow & r) { return r.MI; } });
  measures.push_back({ "ECC", "ECC = 2 MI / (H_A + H_B)", [](const OverlapStudyRow & r) { return r.ECC; } });
  for (std::size_t k = 0; k < s.Qs.size(); ++k)
  {
    const std::string q = FormatNumber(s.Qs[k]);
    measures.push_back({ OverlapStudyColumnName("NMIT", s.Qs[k]),
                         "NMIT = (S_A + S_B) / S_AB, q = " + q,
                         [k](const OverlapStudyRow & r) { return r.NMIT[k]; } });
  }
  for (std::size_t k = 0; k < s.Qs.size(); ++k)
  {
    const std::string q = FormatNumber(s.Qs[k]);
    measures.push_back({ OverlapStudyColumnName("MIT", s.Qs[k]),
                         "MIT = S_A + S_B + (1-q) S_A S_B - S_AB, q = " + q,
                         [k](const OverlapStudyRow & r) { return r.MIT[k]; } });
  }

  std::vector<NamedChart> charts;
  // One chart per measure: a curve per FOV.
  for (const Measure & m : measures)
  {
    NamedChart named;
    named.FileName = "overlap_" + m.Name + ".png";
    named.Chart.Title = "Half-circle model: " + m.Name + " against rotation, per field of view" + geometry;
    named.Chart.XTitle = xTitle;
    named.Chart.YTitle = m.LongName;
    for (std::size_t f = 0; f < s.FieldsOfView.size(); ++f)
    {
      ChartSeries series;
      series.Name = "FOV " + FormatNumber(s.FieldsOfView[f]);
      series.X = table.ThetaDegrees;
      for (std::size_t t = 0; t < nTheta; ++t)
      {
        series.Y.push_back(m.Value(table.At(f, t)));
      }
      named.Chart.Series.push_back(std::move(series));
    }
    charts.push_back(std::move(named));
  }
  // One chart per FOV: every measure rescaled to [0, 1]. Shannon measures solid and thick, Tsallis ones in a
  // line style per q.
  for (std::size_t f = 0; f < s.FieldsOfView.size(); ++f)
  {
    NamedChart named;
    named.FileName = "overlap_fov" + FormatNumber(s.FieldsOfView[f]) + ".png";
    named.Chart.Title =
      "Half-circle model, FOV " + FormatNumber(s.FieldsOfView[f]) + geometry + ": every measure rescaled to 0..1";
    named.Chart.XTitle = xTitle;
    named.Chart.YTitle = "(value - min) / (max - min) over the sweep";
    named.Chart.YMin = -0.02;
    named.Chart.YMax = 1.02;
    for (std::size_t i = 0; i < measures.size(); ++i)
    {
      if (measures[i].Name == "ECC")
      {
        continue; // ECC = 2 - 2/NMI: after rescaling its curve has the same peak as NMI; it would hide it
      }
      ChartSeries series;
      series.Name = measures[i].Name;
      series.X = table.ThetaDegrees;
      std::vector<double> v;
      for (std::size_t t = 0; t < nTheta; ++t)
      {
        v.push_back(measures[i].Value(table.At(f, t)));
      }
      series.Y = Rescaled(v);
      const bool     nmiFamily = measures[i].Name.rfind("NMI", 0) == 0;
      const double   blue[3] = { 0.122, 0.467, 0.706 };
      const double   red[3] = { 0.839, 0.153, 0.157 };
      const double * colour = nmiFamily ? blue : red;
      std::copy(colour, colour + 3, series.Colour);
      if (i < 3)
      {
        series.Width = 3.0;
      }
      else
      {
        const std::size_t k = (i - 3) % s.Qs.size();
        series.Style = StyleForQ(k);
        series.Width = 1.5;
        // Lighten with q so the curves of one family can be told apart.
        const double t = s.Qs.size() > 1 ? 0.55 * static_cast<double>(k) / static_cast<double>(s.Qs.size() - 1) : 0.0;
        for (double & c : series.Colour)
        {
          c = c + (1.0 - c) * t;
        }
      }
      named.Chart.Series.push_back(std::move(series));
    }
    charts.push_back(std::move(named));
  }
  charts.push_back(MakeOverlapPeakChart(table));
  return charts;
}

NamedChart
MakeOverlapPeakChart(const OverlapStudyTable & table)
{
  const OverlapStudySettings & s = table.Settings;
  const auto                   peaks = FindOverlapStudyPeaks(table);
  NamedChart                   named;
  named.FileName = "overlap_peak_vs_fov.png";
  named.Chart.Title = "Half-circle model: where each measure peaks, per field of view (0 = aligned)";
  named.Chart.XTitle = "field of view (units of the radius R)";
  named.Chart.YTitle = "|rotation| at the maximum (degrees)";
  named.Chart.Width = 1000;
  named.Chart.Height = 600;
  named.Chart.Legend = LegendCorner::TopLeft; // the curves that leave 0 do so at the wide fields of view
  // FindOverlapStudyPeaks is FOV-major with the measures in one order: a series per measure, in that order.
  const std::size_t nf = s.FieldsOfView.size();
  const std::size_t nm = nf > 0 ? peaks.size() / nf : 0;
  const double      blue[3] = { 0.122, 0.467, 0.706 };
  const double      red[3] = { 0.839, 0.153, 0.157 };
  const double      green[3] = { 0.173, 0.627, 0.173 };
  for (std::size_t m = 0; m < nm && nf >= 2; ++m)
  {
    ChartSeries series;
    series.Name = peaks[m].Measure;
    for (std::size_t f = 0; f < nf; ++f)
    {
      series.X.push_back(peaks[f * nm + m].FieldOfView);
      series.Y.push_back(std::abs(peaks[f * nm + m].ThetaDegrees));
    }
    const std::string & name = series.Name;
    const double *      colour = name == "ECC" ? green : (name.rfind("NMI", 0) == 0 ? blue : red);
    std::copy(colour, colour + 3, series.Colour);
    const auto q = name.find("_q");
    if (q == std::string::npos)
    {
      series.Width = 3.5; // the Shannon measures
    }
    else
    {
      const auto        it = std::find(s.Qs.begin(), s.Qs.end(), std::stod(name.substr(q + 2)));
      const std::size_t k = static_cast<std::size_t>(it - s.Qs.begin()) % std::max<std::size_t>(1, s.Qs.size());
      series.Style = StyleForQ(k);
      series.Width = 2.0;
    }
    named.Chart.Series.push_back(std::move(series));
  }
  return named;
}

} // namespace tsallis
