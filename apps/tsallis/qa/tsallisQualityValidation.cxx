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
#include "tsallisQualityValidation.h"

#include "itkRegistrationQualityCheck.h"
#include "tsallisFigureLayouts.h"
#include "tsallisFiles.h"
#include "tsallisJson.h"
#include "tsallisText.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <sstream>

namespace tsallis
{
namespace fs = std::filesystem;

namespace
{
using CheckType = itk::RegistrationQualityCheck<3>;

std::string
ModalityLabel(const std::string & modality)
{
  return modality == "other" ? std::string("other") : ModalityTitle(modality);
}

std::string
Fraction(std::size_t k, std::size_t n)
{
  if (n == 0)
  {
    return "-";
  }
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(3);
  os << k << "/" << n << " (" << static_cast<double>(k) / static_cast<double>(n) << ")";
  return os.str();
}

std::string
RuleText(const QualityRule & rule)
{
  std::ostringstream os;
  os << "distance " << rule.distanceMm << " mm, gap " << rule.gap << ", "
     << (rule.disagreements == 0 ? std::string("no disagreement count")
                                 : std::to_string(rule.disagreements) + " disagreeing restarts");
  return os.str();
}

void
WriteCountsTable(std::ostringstream & os, const std::string & groupTitle,
                 const std::vector<std::pair<std::string, QualityCounts>> & groups)
{
  os << "| modality | " << groupTitle << " | failures flagged | successes flagged |\n|---|---|---:|---:|\n";
  for (const auto & g : groups)
  {
    const auto tab = g.first.find('\t');
    os << "| " << g.first.substr(0, tab) << " | " << g.first.substr(tab + 1) << " | "
       << Fraction(g.second.failuresFlagged, g.second.failures) << " | "
       << Fraction(g.second.successesFlagged, g.second.successes) << " |\n";
  }
  os << "\n";
}
} // namespace

std::vector<QualityStudy>
FindQualityStudies(const std::string & root)
{
  std::vector<fs::path> directories;
  if (fs::is_regular_file(fs::path(root) / "capture_options.json"))
  {
    directories.emplace_back(root);
  }
  if (fs::is_directory(root))
  {
    ForEachVisibleEntry(root, [&](const fs::directory_entry & entry) {
      if (entry.is_directory() && !entry.is_symlink() && fs::is_regular_file(entry.path() / "capture_options.json"))
      {
        directories.push_back(entry.path());
      }
    });
  }
  std::sort(directories.begin(), directories.end());
  std::vector<QualityStudy> studies;
  for (const auto & d : directories)
  {
    QualityStudy study;
    study.directory = fs::relative(d, root).generic_string();
    const std::string options = ReadTextFile((d / "capture_options.json").string());
    study.modality = CaptureModalityFromPath(JsonStringMember(options, "moving"));
    if (study.modality.empty())
    {
      study.modality = "other";
    }
    for (auto & row : ReadCaptureRangeRows(d.string()))
    {
      if (row.hasQa)
      {
        study.rows.push_back(std::move(row));
      }
    }
    if (!study.rows.empty())
    {
      studies.push_back(std::move(study));
    }
  }
  return studies;
}

bool
QualityRuleFlags(const CaptureRangeRow & row, const QualityRule & rule)
{
  if (row.status != "ok" || row.qaVerdict == "error")
  {
    return true;
  }
  const double drift = row.qaDriftMm < 0.0 ? std::numeric_limits<double>::quiet_NaN() : row.qaDriftMm;
  const auto   decision =
    CheckType::Decide(drift, row.qaDistancesMm, row.qaGaps, rule.distanceMm, rule.gap, rule.disagreements);
  return decision.verdict == CheckType::Verdict::Suspect;
}

namespace
{
void
AddToCounts(QualityCounts & c, const CaptureRangeRow & row, const QualityRule & rule)
{
  const bool flagged = QualityRuleFlags(row, rule);
  if (row.success)
  {
    c.successes += 1;
    c.successesFlagged += flagged ? 1 : 0;
  }
  else
  {
    c.failures += 1;
    c.failuresFlagged += flagged ? 1 : 0;
  }
  c.verdictsChanged += flagged != (row.qaVerdict != "pass") ? 1 : 0;
}
} // namespace

QualityCounts
CountQuality(const std::vector<CaptureRangeRow> & rows, const QualityRule & rule)
{
  QualityCounts c;
  for (const auto & row : rows)
  {
    AddToCounts(c, row, rule);
  }
  return c;
}

QualityCounts
CountQuality(const std::vector<const CaptureRangeRow *> & rows, const QualityRule & rule)
{
  QualityCounts c;
  for (const auto * row : rows)
  {
    AddToCounts(c, *row, rule);
  }
  return c;
}

std::vector<double>
QualityRocDistances()
{
  std::vector<double> d;
  for (int i = 0; i <= 80; ++i)
  {
    d.push_back(0.25 * std::exp2(i / 8.0));
  }
  return d;
}

std::vector<QualityRocPoint>
QualityRocCurves(const std::vector<QualityStudy> & studies, const QualityRule & rule,
                 const std::vector<unsigned int> & disagreementCounts)
{
  std::map<std::string, std::vector<const CaptureRangeRow *>> byModality;
  for (const auto & s : studies)
  {
    auto & rows = byModality[s.modality];
    for (const auto & row : s.rows)
    {
      rows.push_back(&row);
    }
  }
  // The sweep, with the rule's own distance on it.
  std::vector<double> distances = QualityRocDistances();
  distances.push_back(rule.distanceMm);
  std::sort(distances.begin(), distances.end());
  distances.erase(std::unique(distances.begin(), distances.end()), distances.end());
  std::vector<QualityRocPoint> points;
  for (const auto & m : byModality)
  {
    for (const unsigned int k : disagreementCounts)
    {
      for (const double d : distances)
      {
        QualityRocPoint p;
        p.modality = m.first;
        p.rule = QualityRule{ d, rule.gap, k };
        p.counts = CountQuality(m.second, p.rule);
        points.push_back(p);
      }
    }
  }
  return points;
}

std::string
FormatQualityRocCsv(const std::vector<QualityRocPoint> & points)
{
  std::ostringstream os;
  os << "modality,distance_mm,gap,disagreements,failures,failures_flagged,successes,successes_flagged,"
        "true_positive_rate,false_positive_rate\n";
  const auto rate = [](std::size_t k, std::size_t n) {
    return n == 0 ? std::string("nan") : Json::FormatNumber(static_cast<double>(k) / static_cast<double>(n));
  };
  for (const auto & p : points)
  {
    os << p.modality << ',' << Json::FormatNumber(p.rule.distanceMm) << ',' << Json::FormatNumber(p.rule.gap) << ','
       << p.rule.disagreements << ',' << p.counts.failures << ',' << p.counts.failuresFlagged << ','
       << p.counts.successes << ',' << p.counts.successesFlagged << ','
       << rate(p.counts.failuresFlagged, p.counts.failures) << ','
       << rate(p.counts.successesFlagged, p.counts.successes) << '\n';
  }
  return os.str();
}

LineChart
MakeQualityRocChart(const std::vector<QualityRocPoint> & points, const QualityRule & rule)
{
  LineChart chart;
  chart.Title = "QA verdict ROC: distance threshold from 0.25 to 256 mm";
  chart.XTitle = "successes flagged (false-positive rate; 0 to 0.25 shown)";
  chart.YTitle = "failures flagged (true-positive rate)";
  // A little room beyond 0 and 1, so that curves along the axes (no success flagged, every failure flagged) show.
  chart.XMin = -0.01;
  chart.XMax = 0.25;
  chart.YMin = 0.0;
  chart.YMax = 1.02;
  chart.Legend = LegendCorner::BottomRight;
  // One colour per modality; the rule's disagreement count solid, the others dashed or dotted.
  const double    palette[3][3] = { { 0.12, 0.47, 0.71 }, { 0.84, 0.15, 0.16 }, { 0.17, 0.63, 0.17 } };
  const LineStyle others[3] = { LineStyle::Dash, LineStyle::Dot, LineStyle::DashDot };
  std::map<std::string, std::size_t>                          modalities;
  std::map<unsigned int, std::size_t>                         counts;
  std::map<std::pair<std::string, unsigned int>, ChartSeries> series;
  std::map<std::string, std::pair<double, double>>            operating;
  const auto rate = [](std::size_t k, std::size_t n) { return static_cast<double>(k) / static_cast<double>(n); };
  for (const auto & p : points)
  {
    if (p.counts.failures == 0 || p.counts.successes == 0)
    {
      continue;
    }
    const auto key = std::make_pair(p.modality, p.rule.disagreements);
    auto       it = series.find(key);
    if (it == series.end())
    {
      const std::size_t m = modalities.emplace(p.modality, modalities.size()).first->second;
      ChartSeries       s;
      s.Name = ModalityLabel(p.modality) + ", " +
               (p.rule.disagreements == 0 ? std::string("no disagreement count")
                                          : std::to_string(p.rule.disagreements) + " disagreeing");
      std::copy(palette[m % 3], palette[m % 3] + 3, s.Colour);
      if (p.rule.disagreements != rule.disagreements)
      {
        const std::size_t k = counts.emplace(p.rule.disagreements, counts.size()).first->second;
        s.Style = others[k % 3];
      }
      it = series.emplace(key, s).first;
    }
    it->second.X.push_back(rate(p.counts.successesFlagged, p.counts.successes));
    it->second.Y.push_back(rate(p.counts.failuresFlagged, p.counts.failures));
    if (p.rule.disagreements == rule.disagreements && std::abs(p.rule.distanceMm - rule.distanceMm) <= 1e-9)
    {
      operating[p.modality] = { it->second.X.back(), it->second.Y.back() };
    }
  }
  for (auto & s : series)
  {
    if (s.second.X.size() >= 2)
    {
      chart.Series.push_back(s.second);
    }
  }
  // The rule's operating point, when its distance is on the sweep: a black cross per modality.
  std::ostringstream name;
  name << "the rule (" << rule.distanceMm << " mm, " << rule.disagreements << " disagreeing)";
  bool first = true;
  for (const auto & o : operating)
  {
    for (int arm = 0; arm < 2; ++arm)
    {
      ChartSeries s;
      s.Name = name.str();
      s.InLegend = first && arm == 0;
      s.Colour[0] = s.Colour[1] = s.Colour[2] = 0.0;
      s.Width = 3.0;
      s.X = arm == 0 ? std::vector<double>{ o.second.first - 0.006, o.second.first + 0.006 }
                     : std::vector<double>{ o.second.first, o.second.first };
      s.Y = arm == 0 ? std::vector<double>{ o.second.second, o.second.second }
                     : std::vector<double>{ o.second.second - 0.025, o.second.second + 0.025 };
      chart.Series.push_back(s);
    }
    first = false;
  }
  chart.Markers.push_back(ChartMarker{ 0.05, "0.05" });
  return chart;
}

std::string
FormatQualityValidation(const std::vector<QualityStudy> & studies, const QualityRule & rule)
{
  if (studies.empty())
  {
    return std::string();
  }
  std::ostringstream os;
  os << "The capture-range studies run with `--qa`, pooled per modality: every registration is labelled a success "
        "or a failure by the truth, and the verdict is decided again from its recorded evidence (the reference's "
        "drift, each perturbed restart's distance and value gap) under the rule "
     << RuleText(rule)
     << ". A good verdict flags the failures (true positives) and not the successes (false positives).\n\n";
  using Key = std::string; // "modality\tgroup"
  std::map<Key, std::vector<const CaptureRangeRow *>> byModality;
  std::map<Key, std::vector<const CaptureRangeRow *>> byStudy;
  std::map<Key, std::vector<const CaptureRangeRow *>> byMeasure;
  std::map<Key, std::vector<const CaptureRangeRow *>> byFov;
  std::size_t                                         changed = 0;
  for (const auto & s : studies)
  {
    const std::string m = ModalityLabel(s.modality);
    for (const auto & r : s.rows)
    {
      byModality[m + "\tall"].push_back(&r);
      byStudy[m + "\t" + (s.directory == "." ? std::string("(this directory)") : s.directory)].push_back(&r);
      byMeasure[m + "\t" + CaptureMeasureLabel(r.measure)].push_back(&r);
      byFov[m + "\t" + r.fov + " (" + r.fovSpec + ")"].push_back(&r);
    }
    changed += CountQuality(s.rows, rule).verdictsChanged;
  }
  const auto table = [&](const std::string & title, const std::map<Key, std::vector<const CaptureRangeRow *>> & g) {
    std::vector<std::pair<std::string, QualityCounts>> rows;
    for (const auto & e : g)
    {
      rows.emplace_back(e.first, CountQuality(e.second, rule));
    }
    WriteCountsTable(os, title, rows);
  };
  table("rows", byModality);
  os << "Per study:\n\n";
  table("study", byStudy);
  os << "Per measure:\n\n";
  table("measure", byMeasure);
  os << "Per field of view:\n\n";
  table("field of view", byFov);
  os << changed
     << " rows have a recorded verdict other than the rule's (0 when every study ran with these thresholds; "
        "otherwise the study's own `--qa-*` settings differ).\n\n";
  // The rule's neighbours, per modality.
  std::map<std::string, std::vector<const CaptureRangeRow *>> pooled;
  for (const auto & s : studies)
  {
    auto & v = pooled[ModalityLabel(s.modality)];
    for (const auto & row : s.rows)
    {
      v.push_back(&row);
    }
  }
  os << "Neighbouring rules (failures flagged, successes flagged):\n\n| distance (mm) | disagreeing restarts |";
  for (const auto & p : pooled)
  {
    os << " " << p.first << " failures | " << p.first << " successes |";
  }
  os << "\n|---:|---:|";
  for (std::size_t i = 0; i < pooled.size(); ++i)
  {
    os << "---:|---:|";
  }
  os << "\n";
  std::vector<QualityRule> neighbours;
  for (const double f : { 0.5, 0.75, 1.0, 1.5, 2.0 })
  {
    neighbours.push_back(QualityRule{ rule.distanceMm * f, rule.gap, rule.disagreements });
  }
  for (unsigned int k = 0; k <= rule.disagreements + 2; ++k)
  {
    if (k != rule.disagreements)
    {
      neighbours.push_back(QualityRule{ rule.distanceMm, rule.gap, k });
    }
  }
  for (const auto & n : neighbours)
  {
    os << "| " << n.distanceMm << " | " << (n.disagreements == 0 ? std::string("off") : std::to_string(n.disagreements))
       << " |";
    for (const auto & p : pooled)
    {
      const auto c = CountQuality(p.second, n);
      os << " " << Fraction(c.failuresFlagged, c.failures) << " | " << Fraction(c.successesFlagged, c.successes)
         << " |";
    }
    os << "\n";
  }
  os << "\n";
  return os.str();
}

} // namespace tsallis
