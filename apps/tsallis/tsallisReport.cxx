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
#include "tsallisText.h"

#include <algorithm>
#include <ctime>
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

std::string
JsonString(const std::string & json, const std::string & key)
{
  const std::regex re("\"" + key + "\"\\s*:\\s*\"((?:[^\"\\\\]|\\\\.)*)\"");
  std::smatch      m;
  if (!std::regex_search(json, m, re))
  {
    return std::string();
  }
  std::string       out;
  const std::string raw = m[1].str();
  for (std::size_t i = 0; i < raw.size(); ++i)
  {
    if (raw[i] == '\\' && i + 1 < raw.size())
    {
      ++i;
      out += raw[i] == 'n' ? ' ' : raw[i];
    }
    else
    {
      out += raw[i];
    }
  }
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

std::string
GenerateReport(const std::string & directory, const std::string & title)
{
  if (!fs::is_directory(directory))
  {
    throw InputError("cannot read the study directory '" + directory + "': not a directory");
  }
  const fs::path           root(directory);
  std::vector<std::string> files; // relative, generic, sorted
  for (auto it = fs::recursive_directory_iterator(root); it != fs::recursive_directory_iterator(); ++it)
  {
    const std::string name = it->path().filename().string();
    if (!name.empty() && name[0] == '.')
    {
      if (it->is_directory())
      {
        it.disable_recursion_pending();
      }
      continue;
    }
    if (it->is_regular_file())
    {
      const std::string rel = fs::relative(it->path(), root).generic_string();
      if (rel != "report.md")
      {
        files.push_back(rel);
      }
    }
  }
  std::sort(files.begin(), files.end());
  const auto ends = [](const std::string & s, const std::string & e) {
    return s.size() >= e.size() && s.compare(s.size() - e.size(), e.size(), e) == 0;
  };
  const auto base = [](const std::string & rel) { return fs::path(rel).filename().string(); };
  const auto parent = [](const std::string & rel) { return fs::path(rel).parent_path().generic_string(); };

  std::vector<std::string> json, overlapCsv, overlapPeaks, capture, clinical, overlapPng, capturePng, trackingPng,
    overlayPng, otherPng, clinicalCsv;
  for (const auto & f : files)
  {
    const std::string b = base(f);
    if (ends(f, ".json"))
    {
      json.push_back(f);
    }
    else if (b == "overlap_peaks.csv")
    {
      overlapPeaks.push_back(f);
    }
    else if (b == "overlap.csv")
    {
      overlapCsv.push_back(f);
    }
    else if (ends(f, ".md") && Contains(b, "capture"))
    {
      capture.push_back(f);
    }
    else if (b == "clinical.md")
    {
      clinical.push_back(f);
    }
    else if (b == "clinical.csv" || b == "clinical_summary.csv")
    {
      clinicalCsv.push_back(f);
    }
    else if (ends(f, ".png"))
    {
      if (b.rfind("tracking_", 0) == 0)
      {
        trackingPng.push_back(f);
      }
      else if (b.rfind("overlay_", 0) == 0 && !Contains(f, "overlap"))
      {
        overlayPng.push_back(f);
      }
      else if (Contains(f, "overlap"))
      {
        overlapPng.push_back(f);
      }
      else if (Contains(f, "capture"))
      {
        capturePng.push_back(f);
      }
      else
      {
        otherPng.push_back(f);
      }
    }
  }
  const bool any = !json.empty() || !overlapCsv.empty() || !overlapPeaks.empty() || !capture.empty() ||
                   !clinical.empty() || !overlapPng.empty() || !capturePng.empty() || !trackingPng.empty() ||
                   !overlayPng.empty() || !otherPng.empty();
  if (!any)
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
        "(RIRE) accuracy experiment. Links are relative to this file.\n\n";

  os << "## Contents\n\n";
  if (!json.empty())
  {
    os << "- [Studies run](#studies-run)\n";
  }
  if (!overlapCsv.empty() || !overlapPeaks.empty() || !overlapPng.empty())
  {
    os << "- [Experiment 1: overlap simulation](#experiment-1-overlap-simulation)\n";
  }
  if (!capture.empty() || !capturePng.empty())
  {
    os << "- [Experiment 2: capture range](#experiment-2-capture-range)\n";
  }
  if (!clinical.empty() || !trackingPng.empty() || !overlayPng.empty())
  {
    os << "- [Experiment 3: clinical accuracy](#experiment-3-clinical-accuracy)\n";
  }
  if (!otherPng.empty())
  {
    os << "- [Other figures](#other-figures)\n";
  }
  os << "\n";

  if (!json.empty())
  {
    os << "## Studies run\n\n";
    os << "Metadata files written by the studies (what was run, when, with which settings).\n\n";
    for (const auto & j : json)
    {
      const std::string text = ReadTextFile((root / j).string());
      os << "- [" << j << "](" << j << ")";
      for (const char * key : { "experiment", "command", "date", "description" })
      {
        const std::string v = JsonString(text, key);
        if (!v.empty())
        {
          os << "; " << key << ": " << v;
        }
      }
      os << "\n";
    }
    os << "\n";
  }

  if (!overlapCsv.empty() || !overlapPeaks.empty() || !overlapPng.empty())
  {
    os << "## Experiment 1: overlap simulation\n\n";
    os << "The half-circle model of Studholme et al. (1999): each measure against the rotation angle theta for "
          "several fields of view, computed from exact overlap areas (`tsallis overlap`). A measure suited to "
          "registration peaks at theta = 0 for every field of view.\n\n";
    for (const auto & f : overlapPeaks)
    {
      os << "Where each measure peaks ([" << f << "](" << f << ")):\n\n"
         << CsvToMarkdownTable(ReadTextFile((root / f).string())) << "\n";
    }
    for (const auto & f : overlapCsv)
    {
      os << "All values: [" << f << "](" << f << ").\n\n";
    }
    os << Images(overlapPng);
  }

  if (!capture.empty() || !capturePng.empty())
  {
    os << "## Experiment 2: capture range\n\n";
    os << "Registrations from random starting misalignments at several levels, for truncated fields of view; "
          "a start counts as recovered when the result is close to the truth (tables 1 and 2 of the paper).\n\n";
    for (const auto & f : capture)
    {
      os << "From [" << f << "](" << f << "):\n\n"
         << DemoteHeadings(RebaseLinks(ReadTextFile((root / f).string()), parent(f))) << "\n";
    }
    os << Images(capturePng);
  }

  if (!clinical.empty() || !trackingPng.empty() || !overlayPng.empty())
  {
    os << "## Experiment 3: clinical accuracy\n\n";
    os << "Every pair registered from the image centres aligned with no rotation, with every measure; errors "
          "follow the RIRE protocol (distances at the 8 corners of the moving volume, `tsallis clinical`).\n\n";
    for (const auto & f : clinical)
    {
      os << "From [" << f << "](" << f << "):\n\n"
         << DemoteHeadings(RebaseLinks(ReadTextFile((root / f).string()), parent(f))) << "\n";
    }
    for (const auto & f : clinicalCsv)
    {
      os << "Table: [" << f << "](" << f << ").\n\n";
    }
    if (!trackingPng.empty())
    {
      os << "### Information measure tracking\n\n"
            "The similarity after every optimiser iteration (all pyramid levels in sequence), one curve per "
            "measure (figures 2 and 3 of the paper).\n\n"
         << Images(trackingPng);
    }
    if (!overlayPng.empty())
    {
      os << "### Fused overlays\n\n"
            "Fixed image in grey, moving image in colour; axial, coronal and sagittal slices through the centre of "
            "the fixed volume, before registration (centres aligned) and after each measure (figures 11 to 13).\n\n"
         << Images(overlayPng);
    }
  }

  if (!otherPng.empty())
  {
    os << "## Other figures\n\n" << Images(otherPng);
  }
  return os.str();
}

std::string
WriteReport(const std::string & directory, const std::string & title)
{
  const std::string text = GenerateReport(directory, title);
  const std::string path = (fs::path(directory) / "report.md").string();
  WriteTextFile(path, text);
  return path;
}

} // namespace tsallis
