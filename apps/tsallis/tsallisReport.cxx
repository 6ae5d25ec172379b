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
#include "tsallisReport.h"

#include "tsallisCommon.h"
#include "tsallisQualityValidation.h"
#include "tsallisText.h"

#include <algorithm>
#include <ctime>
#include <functional>
#include <filesystem>
#include <regex>
#include <set>
#include <sstream>

namespace tsallis
{
namespace fs = std::filesystem;

namespace
{
std::string
Cell(std::string s)
{
  std::string out;
  for (char c : s)
  {
    out += (c == '|') ? std::string("\\|") : std::string(1, c);
  }
  return out;
}

/** Rewrite relative Markdown links and images "](path)" of a file in subdirectory prefix to be relative to DIR. */
std::string
RebaseLinks(const std::string & markdown, const std::string & prefix)
{
  if (prefix.empty() || prefix == ".")
  {
    return markdown;
  }
  static const std::regex link(R"(\]\(([^)\s]+)\))");
  std::string             out;
  auto                    begin = markdown.cbegin();
  std::smatch             m;
  while (std::regex_search(begin, markdown.cend(), m, link))
  {
    out.append(begin, m[0].first);
    const std::string target = m[1].str();
    const bool        absolute = target.find("://") != std::string::npos || target[0] == '/' || target[0] == '#';
    out += "](" + (absolute ? target : (fs::path(prefix) / target).generic_string()) + ")";
    begin = m[0].second;
  }
  out.append(begin, markdown.cend());
  return out;
}

bool
Contains(const std::string & s, const std::string & part)
{
  return s.find(part) != std::string::npos;
}

std::string
Images(const std::vector<std::string> & pngs)
{
  std::ostringstream os;
  for (const auto & p : pngs)
  {
    const std::string name = fs::path(p).stem().string();
    os << "![" << name << "](" << p << ")\n\n";
  }
  return os.str();
}
} // namespace

std::string
CsvToMarkdownTable(const std::string & csv, std::size_t maxRows)
{
  std::istringstream in(csv);
  std::string        line;
  std::ostringstream os;
  std::size_t        columns = 0;
  std::size_t        rows = 0;
  std::size_t        skipped = 0;
  while (std::getline(in, line))
  {
    if (line.empty() || line == "\r")
    {
      continue;
    }
    auto fields = SplitCsvLine(line);
    if (columns == 0)
    {
      columns = fields.size();
      os << "|";
      for (const auto & f : fields)
      {
        os << " " << Cell(f) << " |";
      }
      os << "\n|";
      for (std::size_t c = 0; c < columns; ++c)
      {
        os << "---|";
      }
      os << "\n";
      continue;
    }
    if (rows >= maxRows)
    {
      ++skipped;
      continue;
    }
    fields.resize(columns);
    os << "|";
    for (const auto & f : fields)
    {
      os << " " << Cell(f) << " |";
    }
    os << "\n";
    ++rows;
  }
  if (skipped > 0)
  {
    os << "\n(" << skipped << " more rows in the CSV file.)\n";
  }
  return os.str();
}

std::string
DemoteHeadings(const std::string & markdown, unsigned int levels)
{
  std::istringstream in(markdown);
  std::string        line;
  std::string        out;
  while (std::getline(in, line))
  {
    if (!line.empty() && line[0] == '#')
    {
      line = std::string(levels, '#') + line;
    }
    out += line + "\n";
  }
  return out;
}

namespace
{
/** The files of a study directory sorted into the report's sections (relative, generic paths, sorted). */
struct StudyFiles
{
  std::vector<std::string> json, overlapCsv, overlapPeaks, capture, clinical, clinicalCsv;
  std::vector<std::string> overlapPng, capturePng, trackingPng, overlayPng, qaPng, otherPng;

  bool
  Empty() const
  {
    return json.empty() && overlapCsv.empty() && overlapPeaks.empty() && capture.empty() && clinical.empty() &&
           overlapPng.empty() && capturePng.empty() && trackingPng.empty() && overlayPng.empty() && qaPng.empty() &&
           otherPng.empty();
  }
  bool
  HasOverlap() const
  {
    return !overlapCsv.empty() || !overlapPeaks.empty() || !overlapPng.empty();
  }
  bool
  HasCapture() const
  {
    return !capture.empty() || !capturePng.empty();
  }
  bool
  HasClinical() const
  {
    return !clinical.empty() || !trackingPng.empty() || !overlayPng.empty();
  }
};

bool
EndsWith(const std::string & s, const std::string & e)
{
  return s.size() >= e.size() && s.compare(s.size() - e.size(), e.size(), e) == 0;
}

std::string
BaseName(const std::string & rel)
{
  return fs::path(rel).filename().string();
}

std::string
ParentOf(const std::string & rel)
{
  return fs::path(rel).parent_path().generic_string();
}

void
SortFile(const std::string & f, StudyFiles & out)
{
  const std::string b = BaseName(f);
  if (EndsWith(f, ".json"))
  {
    out.json.push_back(f);
  }
  else if (b == "overlap_peaks.csv")
  {
    out.overlapPeaks.push_back(f);
  }
  else if (b == "overlap.csv")
  {
    out.overlapCsv.push_back(f);
  }
  else if (EndsWith(f, ".md") && Contains(b, "capture"))
  {
    out.capture.push_back(f);
  }
  else if (b == "clinical.md")
  {
    out.clinical.push_back(f);
  }
  else if (b == "clinical.csv" || b == "clinical_summary.csv")
  {
    out.clinicalCsv.push_back(f);
  }
  else if (EndsWith(f, ".png"))
  {
    if (f == ReportQualityRocPng)
    {
      out.qaPng.push_back(f);
    }
    else if (b.rfind("tracking_", 0) == 0)
    {
      out.trackingPng.push_back(f);
    }
    else if (b.rfind("overlay_", 0) == 0 && !Contains(f, "overlap"))
    {
      out.overlayPng.push_back(f);
    }
    else if (Contains(f, "overlap"))
    {
      out.overlapPng.push_back(f);
    }
    else if (Contains(f, "capture"))
    {
      out.capturePng.push_back(f);
    }
    else
    {
      out.otherPng.push_back(f);
    }
  }
}

StudyFiles
FindStudyFiles(const fs::path & root)
{
  std::vector<std::string> files;
  ForEachVisibleEntry(root, [&](const fs::directory_entry & entry) {
    if (entry.is_regular_file())
    {
      const std::string rel = fs::relative(entry.path(), root).generic_string();
      if (rel != "report.md")
      {
        files.push_back(rel);
      }
    }
  });
  std::sort(files.begin(), files.end());
  StudyFiles sorted;
  for (const auto & f : files)
  {
    SortFile(f, sorted);
  }
  return sorted;
}

/** The figures among pngs whose file name starts with prefix (all when empty), with a caption each, in the order
 * given; the ones placed are removed from pngs. */
std::string
PlaceFigures(std::vector<std::string> & pngs, const std::function<std::string(const std::string &)> & caption,
             const std::string & directory = std::string())
{
  std::ostringstream       os;
  std::vector<std::string> rest;
  for (const auto & p : pngs)
  {
    if (!directory.empty() && ParentOf(p) != directory)
    {
      rest.push_back(p);
      continue;
    }
    const std::string text = caption(BaseName(p));
    if (text.empty())
    {
      rest.push_back(p);
      continue;
    }
    os << "![" << fs::path(p).stem().string() << "](" << p << ")\n\n*" << text << "*\n\n";
  }
  pngs = rest;
  return os.str();
}

std::string
OverlapCaption(const std::string & name)
{
  if (name == "overlap_peak_vs_fov.png")
  {
    return "Where each measure peaks against the field of view: a line that leaves 0 is a measure that the "
           "changing overlap pulls away from the true alignment.";
  }
  if (name.rfind("overlap_fov", 0) == 0)
  {
    return "Every measure rescaled to 0..1 for one field of view: compare where the curves peak (0 is aligned).";
  }
  if (name.rfind("overlap_", 0) == 0)
  {
    return "One measure against the rotation, a curve per field of view: its peak should stay at 0 for every one.";
  }
  return "Figure of the overlap study.";
}

std::string
CaptureCaption(const std::string & name)
{
  if (name == "capture_successes.png")
  {
    return "The table above as a heat map: darker cells recovered more starts; look for the light cells, where a "
           "measure lost the truth at a large misalignment or a small field of view.";
  }
  if (name == "capture_vs_paper.png")
  {
    return "Ours against the paper cell by cell: white is agreement, blue cells recover more starts than the "
           "paper, red cells fewer.";
  }
  return "Figure of the capture-range study.";
}

void
WriteOverlapSection(std::ostringstream & os, const fs::path & root, StudyFiles & files)
{
  os << "## Experiment 1: overlap simulation\n\n";
  os << "The half-circle model of Studholme et al. (1999): each measure against the rotation angle theta for "
        "several fields of view, computed from exact overlap areas (`tsallis overlap`). A measure suited to "
        "registration peaks at theta = 0 for every field of view.\n\n";
  for (const auto & f : files.overlapPeaks)
  {
    os << "Where each measure peaks ([" << f << "](" << f << ")):\n\n"
       << CsvToMarkdownTable(ReadTextFile((root / f).string())) << "\n";
    // The peak table's figure right after it, then the curves.
    os << PlaceFigures(files.overlapPng, [](const std::string & n) {
      return n == "overlap_peak_vs_fov.png" ? OverlapCaption(n) : std::string();
    });
  }
  for (const auto & f : files.overlapCsv)
  {
    os << "All values: [" << f << "](" << f << ").\n\n";
  }
  os << PlaceFigures(files.overlapPng, OverlapCaption);
}

void
WriteCaptureSection(std::ostringstream & os, const fs::path & root, StudyFiles & files)
{
  os << "## Experiment 2: capture range\n\n";
  os << "Registrations from random starting misalignments at several levels, for truncated fields of view; "
        "a start counts as recovered when the result is close to the truth (tables 1 and 2 of the paper).\n\n";
  for (const auto & f : files.capture)
  {
    os << "From [" << f << "](" << f << "):\n\n"
       << DemoteHeadings(RebaseLinks(ReadTextFile((root / f).string()), ParentOf(f))) << "\n";
    // The figures drawn from this table's rows sit in its directory.
    os << PlaceFigures(files.capturePng, CaptureCaption, ParentOf(f));
  }
  os << PlaceFigures(files.capturePng, CaptureCaption);
}

void
WriteClinicalSection(std::ostringstream & os, const fs::path & root, StudyFiles & files)
{
  os << "## Experiment 3: clinical accuracy\n\n";
  os << "Every pair registered from the image centres aligned with no rotation, with every measure; errors "
        "follow the RIRE protocol (distances at the 8 corners of the moving volume, `tsallis clinical`).\n\n";
  for (const auto & f : files.clinical)
  {
    os << "From [" << f << "](" << f << "):\n\n"
       << DemoteHeadings(RebaseLinks(ReadTextFile((root / f).string()), ParentOf(f))) << "\n";
  }
  for (const auto & f : files.clinicalCsv)
  {
    os << "Table: [" << f << "](" << f << ").\n\n";
  }
  if (!files.overlayPng.empty())
  {
    os << "### Fused overlays\n\n"
          "One figure per pair (figures 11 to 13 of the paper): a row per registration (before, then each measure, "
          "with its mean corner error from the table above), a column per view.\n\n"
       << PlaceFigures(files.overlayPng, [](const std::string &) {
            return std::string("The MR in grey with the moving image's edges in yellow: before registration the "
                               "edges are offset from the grey outlines; after a good registration they trace them.");
          });
  }
  if (!files.trackingPng.empty())
  {
    os << "### Information measure tracking\n\n"
          "The similarity after every optimiser iteration, one line per measure, the pyramid levels marked "
          "(figures 2 and 3 of the paper).\n\n"
       << PlaceFigures(files.trackingPng, [](const std::string &) {
            return std::string("Each line climbs within a level and jumps where the sampling changes (dashed lines): "
                               "the measure is recomputed on a finer grid, so compare the climbs, not the levels.");
          });
  }
}

void
WriteContents(std::ostringstream & os, const StudyFiles & files, bool hasQuality)
{
  os << "## Contents\n\n";
  if (!files.json.empty())
  {
    os << "- [Studies run](#studies-run)\n";
  }
  if (files.HasOverlap())
  {
    os << "- [Experiment 1: overlap simulation](#experiment-1-overlap-simulation)\n";
  }
  if (files.HasCapture())
  {
    os << "- [Experiment 2: capture range](#experiment-2-capture-range)\n";
  }
  if (files.HasClinical())
  {
    os << "- [Experiment 3: clinical accuracy](#experiment-3-clinical-accuracy)\n";
  }
  if (hasQuality)
  {
    os << "- [QA verdict validation](#qa-verdict-validation)\n";
  }
  if (!files.otherPng.empty())
  {
    os << "- [Other figures](#other-figures)\n";
  }
  os << "\n";
}

void
WriteStudiesRun(std::ostringstream & os, const fs::path & root, const StudyFiles & files)
{
  os << "## Studies run\n\n";
  os << "Metadata files written by the studies (what was run, when, with which settings).\n\n";
  for (const auto & j : files.json)
  {
    const std::string text = ReadTextFile((root / j).string());
    os << "- [" << j << "](" << j << ")";
    for (const char * key : { "experiment", "command", "date", "description" })
    {
      const std::string v = JsonStringMember(text, key);
      if (!v.empty())
      {
        os << "; " << key << ": " << v;
      }
    }
    os << "\n";
  }
  os << "\n";
}
} // namespace

std::string
GenerateReport(const std::string & directory, const std::string & title, const QualityRule & rule)
{
  if (!fs::is_directory(directory))
  {
    throw InputError("cannot read the study directory '" + directory + "': not a directory");
  }
  const fs::path root(directory);
  StudyFiles     files = FindStudyFiles(root);
  const auto     studies = FindQualityStudies(directory);
  if (files.Empty())
  {
    throw InputError("the study directory '" + directory + "' holds no table, metadata or figure to report");
  }
  std::ostringstream os;
  char               date[32];
  const std::time_t  now = std::time(nullptr);
  std::tm            tm{};
  localtime_r(&now, &tm);
  std::strftime(date, sizeof(date), "%Y-%m-%d %H:%M", &tm);
  os << "# " << title << "\n\n";
  os << "Generated by `tsallis report` on " << date << " from the directory `" << directory
     << "`. Experiments follow Amaral-Silva et al., \"Validation of Tsallis Entropy In Inter-Modality Neuroimage "
        "Registration\": (1) the half-circle overlap simulation, (2) the capture range, (3) the clinical "
        "(RIRE) accuracy experiment. Every figure sits under the table it draws; links are relative to this "
        "file.\n\n";
  WriteContents(os, files, !studies.empty());
  if (!files.json.empty())
  {
    WriteStudiesRun(os, root, files);
  }
  if (files.HasOverlap())
  {
    WriteOverlapSection(os, root, files);
  }
  if (files.HasCapture())
  {
    WriteCaptureSection(os, root, files);
  }
  if (files.HasClinical())
  {
    WriteClinicalSection(os, root, files);
  }
  if (!studies.empty())
  {
    os << "## QA verdict validation\n\n" << FormatQualityValidation(studies, rule);
    if (fs::is_regular_file(root / ReportQualityRocCsv))
    {
      os << "ROC points: [" << ReportQualityRocCsv << "](" << ReportQualityRocCsv << ").\n\n";
    }
    os << PlaceFigures(files.qaPng, [](const std::string &) {
      return std::string("Failures flagged against successes flagged as the distance threshold sweeps, one line "
                         "per modality and number of disagreeing restarts; the upper left corner is the ideal.");
    });
  }
  if (!files.otherPng.empty())
  {
    os << "## Other figures\n\n" << Images(files.otherPng);
  }
  return os.str();
}

std::string
WriteReport(const std::string & directory, const std::string & title, const QualityRule & rule)
{
  const std::string text = GenerateReport(directory, title, rule);
  const std::string path = (fs::path(directory) / "report.md").string();
  WriteTextFile(path, text);
  return path;
}

} // namespace tsallis
