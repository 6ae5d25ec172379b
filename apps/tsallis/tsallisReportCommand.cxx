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
#include "tsallisReport.h"

#include <filesystem>
#include <iostream>

int
tsallis::RunReportCommand(int argc, char * argv[])
{
  return tsallis::RunCommand("tsallis report", [&]() -> int {
    ArgumentParser parser("tsallis report",
                          "Gather the tables (capture-range *capture*.md, clinical.md, overlap_peaks.csv), the "
                          "metadata (*.json) and the figures (*.png) of a study directory into one Markdown page, "
                          "DIR/report.md, with relative links.");
    parser.AddOption("out", "DIR", "the study directory", "", true);
    parser.AddOption("title", "TEXT", "title of the page", "TsallisRegistration study report");
    if (!parser.Parse(argc, argv))
    {
      return 0;
    }
    // The page is written into the study directory: checked before the tables are read (a missing directory is
    // refused by WriteReport, naming it as the study to read).
    if (std::filesystem::is_directory(parser.GetString("out")))
    {
      CheckOutputFile(
        "tsallis report", "out", (std::filesystem::path(parser.GetString("out")) / "report.md").string(), {});
    }
    const std::string path = WriteReport(parser.GetString("out"), parser.GetString("title"));
    std::cout << "tsallis report: wrote " << path << std::endl;
    return 0;
  });
}
