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
// The validation of the QA verdict on labelled data: the capture-range studies run with --qa under a directory,
// pooled per modality. Every row carries the ground-truth label (success by the study's threshold) and the check's
// evidence (the reference's drift, each perturbed restart's distance and gap), so the verdict can be decided again
// from the evidence under any thresholds (itk::RegistrationQualityCheck::Decide) without running a registration:
// the counts at one rule and the ROC curve of the distance threshold. 'tsallis report' writes them (qa_roc.csv,
// qa_roc.png and a section of report.md).
#ifndef tsallisQualityValidation_h
#define tsallisQualityValidation_h

#include "tsallisCaptureRange.h"
#include "tsallisFigures.h"

#include <string>
#include <vector>

namespace tsallis
{

/** The thresholds of the verdict (itk::RegistrationQualityCheck's DistanceThreshold, GapThreshold and
 * MaximumDisagreements; the defaults are the tool's). */
struct QualityRule
{
  double       distanceMm{ 15.0 };
  double       gap{ 0.001 };
  unsigned int disagreements{ 2 };
};

/** A capture-range study with QA rows. */
struct QualityStudy
{
  std::string                  directory; ///< relative to the root searched
  std::string                  modality;  ///< "ct", "pet" (from the moving image's file name), or "other"
  std::vector<CaptureRangeRow> rows;      ///< only the rows with QA columns
};

/** Every directory at or under root (hidden ones skipped, symbolic links not followed) holding a capture-range
 * study (capture_options.json) whose CSV rows have the QA columns, sorted by path. */
std::vector<QualityStudy>
FindQualityStudies(const std::string & root);

/** Whether the rule flags the row, decided from its recorded evidence alone. A row whose registration threw, and a
 * row whose reference restart failed (drift recorded as -1), are flagged. */
bool
QualityRuleFlags(const CaptureRangeRow & row, const QualityRule & rule);

/** Labelled counts: failures (by the truth) and how many were flagged, successes and how many were flagged. */
struct QualityCounts
{
  std::size_t failures{ 0 };
  std::size_t failuresFlagged{ 0 };
  std::size_t successes{ 0 };
  std::size_t successesFlagged{ 0 };
  /** Rows whose recorded verdict differs from the one the rule decides (0 when the study ran with the rule). */
  std::size_t verdictsChanged{ 0 };
};

/** The counts of the rows under the rule (QualityRuleFlags decides each one), of a study's rows or of rows pooled
 * from several studies (the pointers' rows, not copied). */
QualityCounts
CountQuality(const std::vector<CaptureRangeRow> & rows, const QualityRule & rule);
QualityCounts
CountQuality(const std::vector<const CaptureRangeRow *> & rows, const QualityRule & rule);

/** One point of an ROC curve: the counts of one modality's rows for a rule. */
struct QualityRocPoint
{
  std::string   modality;
  QualityRule   rule;
  QualityCounts counts;
};

/** The distance thresholds of the sweep: 0.25 mm to 256 mm, 8 per octave. */
std::vector<double>
QualityRocDistances();

/** Per modality and per disagreement count in disagreementCounts, the counts at every distance threshold of
 * QualityRocDistances() and at the rule's own (the gap threshold of rule), in increasing distance. */
std::vector<QualityRocPoint>
QualityRocCurves(const std::vector<QualityStudy> & studies, const QualityRule & rule,
                 const std::vector<unsigned int> & disagreementCounts);

/** The points as CSV (header: modality,distance_mm,gap,disagreements,failures,failures_flagged,successes,
 * successes_flagged,true_positive_rate,false_positive_rate), one line each. */
std::string
FormatQualityRocCsv(const std::vector<QualityRocPoint> & points);

/** The ROC chart: true-positive rate (failures flagged) against false-positive rate (successes flagged), one line per
 * modality and disagreement count as the distance threshold sweeps; the rule's operating point is marked. */
LineChart
MakeQualityRocChart(const std::vector<QualityRocPoint> & points, const QualityRule & rule);

/** The Markdown section of the report: the rule, then the counts per modality, per modality and study, per modality
 * and measure, per modality and field of view, and the rule's neighbours. Empty when there is no study. */
std::string
FormatQualityValidation(const std::vector<QualityStudy> & studies, const QualityRule & rule);

} // namespace tsallis

#endif
