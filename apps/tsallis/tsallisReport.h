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
// tsallis report: one Markdown page (DIR/report.md) gathering the tables and figures a study directory holds.
//
// What is gathered (files anywhere under DIR, found recursively, linked by relative paths):
//  - "Studies run": every *.json with an "experiment", "description", "command" or "date" string member;
//  - experiment 1 (overlap): overlap_peaks.csv as a table, overlap.csv linked, PNGs whose path contains "overlap";
//  - experiment 2 (capture range): every *capture*.md included (headings demoted), PNGs with "capture" in the path;
//  - experiment 3 (clinical): clinical.md included (headings demoted), tracking_*.png and overlay_*.png;
//  - the QA verdict's validation (tsallisQualityValidation.h) when capture-range studies ran with --qa: the counts
//    per modality, study, measure and field of view, decided from the rows' evidence under a rule, with the ROC
//    files the report command writes (qa_roc.csv, qa_roc.png);
//  - any other PNG under "Other figures".
// The report itself and hidden files are skipped.
#ifndef tsallisReport_h
#define tsallisReport_h

#include "tsallisQualityValidation.h"

#include <string>
#include <vector>

namespace tsallis
{

/** The Markdown page for a study directory. Throws InputError when the directory does not exist or holds nothing
 * to report. */
std::string
GenerateReport(const std::string & directory, const std::string & title = "TsallisRegistration study report",
               const QualityRule & rule = QualityRule());

/** GenerateReport and write it atomically as DIR/report.md; returns the path written. */
std::string
WriteReport(const std::string & directory, const std::string & title = "TsallisRegistration study report",
            const QualityRule & rule = QualityRule());

/** The QA ROC files the report command writes into the study directory. */
constexpr const char * ReportQualityRocCsv = "qa_roc.csv";
constexpr const char * ReportQualityRocPng = "qa_roc.png";

/** A CSV text as a Markdown table (at most maxRows data rows; a note says how many were left out). */
std::string
CsvToMarkdownTable(const std::string & csv, std::size_t maxRows = 50);

/** Markdown with every heading one level deeper ("# A" -> "### A" for levels = 2). */
std::string
DemoteHeadings(const std::string & markdown, unsigned int levels = 2);

} // namespace tsallis

#endif
