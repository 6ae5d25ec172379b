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
// tsallis report: gather a study directory's tables and figures into DIR/report.md.
#include "tsallisCommands.h"
#include "tsallisCommon.h"
#include "tsallisFigures.h"
#include "tsallisQualityCheck.h"
#include "tsallisReport.h"

#include <filesystem>
#include <iostream>

int
tsallis::RunReportCommand(int argc, char * argv[])
{
  return tsallis::RunCommand("tsallis report", [&]() -> int {
    ArgumentParser parser(
      "tsallis report",
      "Gather the tables (capture-range *capture*.md, clinical.md, overlap_peaks.csv), the "
      "metadata (*.json) and the figures (*.png) of a study directory into one Markdown page, "
      "DIR/report.md, with relative links. Capture-range studies run with --qa add the QA verdict's "
      "validation: counts by the truth, decided again from the recorded evidence under the "
      "thresholds below, and its ROC (qa_roc.csv, and qa_roc.png when a display is available).");
    parser.AddOption("out", "DIR", "the study directory", "", true);
    parser.AddOption("title", "TEXT", "title of the page", "TsallisRegistration study report");
    // The QA verdict's validation: capture-range studies run with --qa, decided again from their evidence.
    AddQualityRuleOptions(parser);
    if (!parser.Parse(argc, argv))
    {
      return 0;
    }
    QualityRule rule;
    rule.distanceMm = parser.GetDouble("qa-distance", 0.0, 1e6, true);
    rule.gap = parser.GetDouble("qa-gap", 0.0, 1e6);
    rule.disagreements = static_cast<unsigned int>(parser.GetInt("qa-disagreements", 0, 64));
    const std::string           directory = parser.GetString("out");
    const std::filesystem::path root(directory);
    std::vector<std::string>    written;
    // The page is written into the study directory: checked before the tables are read (a missing directory is
    // refused by WriteReport, naming it as the study to read).
    if (std::filesystem::is_directory(directory))
    {
      CheckOutputFile("tsallis report", "out", (root / "report.md").string(), {});
      const auto studies = FindQualityStudies(directory);
      if (!studies.empty())
      {
        // The ROC of the verdict's distance threshold, for 1 to 3 disagreeing restarts and the rule's count.
        std::vector<unsigned int> counts{ 1, 2, 3 };
        if (rule.disagreements > 3 || rule.disagreements == 0)
        {
          counts.push_back(rule.disagreements);
        }
        const std::string csv = (root / ReportQualityRocCsv).string();
        const std::string png = (root / ReportQualityRocPng).string();
        CheckOutputFile("tsallis report", "out", csv, {});
        CheckOutputFile("tsallis report", "out", png, {});
        const auto points = QualityRocCurves(studies, rule, counts);
        WriteTextFile(csv, FormatQualityRocCsv(points));
        written.push_back(csv);
        std::string reason;
        if (CanRenderCharts(&reason))
        {
          WriteLineChartPng(MakeQualityRocChart(points, rule), png);
          written.push_back(png);
        }
        else
        {
          std::cerr << "tsallis report: no " << png << " (" << reason << ")" << std::endl;
        }
      }
    }
    const std::string path = WriteReport(directory, parser.GetString("title"), rule);
    for (const auto & w : written)
    {
      std::cout << "tsallis report: wrote " << w << '\n';
    }
    std::cout << "tsallis report: wrote " << path << std::endl;
    return 0;
  });
}
