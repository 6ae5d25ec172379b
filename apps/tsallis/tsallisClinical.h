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
// Experiment 3 of Amaral-Silva et al. (the "Clinical Experiment", RIRE protocol): every listed pair (fixed MR,
// moving CT or PET) is registered from the paper's starting estimate (image centres aligned, no rotation: what
// RegisterImages does without an initial transform) with every measure; the result is reported as RIRE corner
// errors (per corner, mean, median, max) against a gold standard (an ITK transform fixed->moving or a RIRE
// corner file), or, without one, as a RIRE transformation file to submit.
//
// Sources of pairs:
//  - a manifest CSV with the header "patient,fixed,moving,gold[,modality]" (gold may be empty; relative paths are
//    relative to the manifest's directory; '#' starts a comment line);
//  - a RIRE-style directory (ScanRireDirectory);
//  - phantoms made by 'tsallis phantom' (ManifestForPhantomDirectory).
//
// No VTK here: figures are drawn through the callbacks of ClinicalSettings (the command passes the functions of
// tsallisFigures.h).
#ifndef tsallisClinical_h
#define tsallisClinical_h

#include "tsallisCommon.h"
#include "tsallisFigureLayouts.h"
#include "tsallisFigures.h"
#include "tsallisQualityCheck.h"
#include "tsallisRegistration.h"
#include "tsallisRire.h"

#include <functional>
#include <ostream>
#include <string>
#include <vector>

namespace tsallis
{

/** One row of a manifest: a pair to register. */
struct ClinicalPair
{
  std::string patient;
  std::string fixed;     ///< image path (any ITK format, or a DICOM directory)
  std::string moving;    ///< image path
  std::string gold;      ///< empty, an ITK transform file (fixed -> moving) or a RIRE corner file (.txt/.standard)
  std::string modality;  ///< label of the pair, e.g. "ct" or "pet_mr_T1"; default: the moving file's stem
  std::size_t line{ 0 }; ///< line in the manifest (1-based; 0 when not from a manifest)
};

/** Parse manifest text. Relative paths are resolved against baseDirectory (unless it is empty). Throws InputError
 * ("<sourceName> line N: ...") on a missing or wrong header, a wrong number of columns, an empty patient / fixed /
 * moving, or a duplicated (patient, modality). */
std::vector<ClinicalPair>
ParseClinicalManifest(const std::string & text, const std::string & sourceName = "manifest",
                      const std::string & baseDirectory = "");

/** Read and parse a manifest file; throws InputError. */
std::vector<ClinicalPair>
ReadClinicalManifest(const std::string & path);

/** The manifest text of pairs (header and rows, with the modality column). */
std::string
FormatClinicalManifest(const std::vector<ClinicalPair> & pairs);

/** A RIRE-style directory: DIR/<patient>/ for every sub-directory whose name starts with "patient" or "training"
 * (e.g. patient_001, training_001), holding one sub-directory per modality (ct, pet, mr_T1, mr_T2, mr_PD, mr_*_
 * rectified, mr_MP-RAGE) with a MetaImage (.mhd), another single ITK image file, or a DICOM series. For every fixed
 * modality present and every moving modality present, a pair "<moving>_<fixed>" is listed. The gold standard is
 * searched in the patient directory as <moving>_<fixed>.standard, <moving>_<fixed>.txt or
 * <moving>_<fixed>_rire.txt (the same names in a "gold" sub-directory are accepted); none is fine. Throws
 * InputError when the directory has no patient with a fixed and a moving image. */
std::vector<ClinicalPair>
ScanRireDirectory(const std::string & directory, const std::vector<std::string> & fixedModalities = { "mr_T1" },
                  const std::vector<std::string> & movingModalities = { "ct", "pet" });

/** The pairs of a 'tsallis phantom' output directory (mr.nii.gz fixed; ct and pet moving, gold *_truth.tfm). */
std::vector<ClinicalPair>
PairsForPhantomDirectory(const std::string & directory, const std::string & patient);

/** Split and validate a comma-separated list of measures ("nmi,mi,mit:0.9"); throws std::invalid_argument with a
 * one-line message for an unknown measure, a bad q or an empty list. */
std::vector<std::string>
ParseMeasureList(const std::string & text);

/** One value of the information-measure tracking: the metric value after an optimiser iteration. */
struct TrackPoint
{
  unsigned int level{ 0 };
  std::size_t  iteration{ 0 }; ///< within the level (1-based, as HillClimbingOptimizerv4 counts)
  double       value{ 0.0 };   ///< metric value (minus the similarity)
};

/** The tracking of one registration as RunClinicalStudy writes it (tracking/PATIENT_MODALITY_MEASURE.csv, header
 * level,iteration,value,similarity; a value that is not finite written as null), read back for the tracking chart.
 * Empty when the file is not there; blank lines are skipped. Throws InputError, naming the file and the line, for
 * any other header, a row without 4 fields, a level that is not a whole number below numberOfLevels, an iteration
 * that is not a whole number from 1 to 2^53, or a value that is neither a finite number nor null: an edited or
 * damaged file (a level of -1 used to index the chart's level table). */
std::vector<TrackPoint>
ReadTrackingCsv(const std::string & path, std::size_t numberOfLevels);

/** RegisterImages<3> with the same pipeline (MultiResolutionHillClimbingRegistration, TsallisMetricFactory, the
 * options' schedule) plus an observer of the optimiser's IterationEvent that appends one TrackPoint per iteration
 * to *track (when not null). RegisterImages itself only reports levels. */
RegistrationResult
RegisterImagesTracked(const itk::Image<float, 3> * fixed, const itk::Image<float, 3> * moving,
                      const RegistrationOptions & options, std::vector<TrackPoint> * track);

/** The paper's starting estimate as a transform: an Euler3DTransform centred on the fixed image's geometric
 * centre with translation = moving centre - fixed centre (centres of the voxel-centre boxes). */
itk::Transform<double, 3, 3>::Pointer
CentresAlignedTransform(const itk::ImageBase<3> * fixed, const itk::ImageBase<3> * moving);

/** Three orthogonal views (axial, coronal, sagittal) through the centre of the fixed image's field of view, of
 * fixed and of moving (resampled through fixedToMoving), on a grid of one spacing in every direction and at most
 * maxSize voxels per axis (superior at the top of the coronal and sagittal views). */
void
MakeOrthogonalViews(const itk::Image<float, 3> * fixed, const itk::Image<float, 3> * moving,
                    const itk::TransformBase * fixedToMoving, OrthogonalViews & fixedViews,
                    OrthogonalViews & movingViews, unsigned int maxSize = 160);

/** One registration of the study: a row of clinical.csv. */
struct ClinicalRow
{
  std::string  patient;
  std::string  pair; ///< ClinicalPair::modality
  std::string  measure;
  std::string  status{ "ok" }; ///< ok | failed
  bool         hasGold{ false };
  CornerErrors errors;
  CornerErrors startErrors; ///< errors of the starting estimate (centres aligned), when hasGold
  double       finalValue{ 0.0 };
  std::size_t  metricEvaluations{ 0 };
  std::size_t  iterations{ 0 };
  double       seconds{ 0.0 };
  std::string  rireFile;          ///< written RIRE transformation (relative to the output directory)
  std::string  transform;         ///< written ITK transform (relative)
  std::string  message;           ///< the error, when failed
  std::string  preset{ "paper" }; ///< the registration schedule (paper | fast | custom)
  /** With --qa: the QA verdict without ground truth (tsallisQualityCheck.h) and its evidence. */
  bool        hasQa{ false };
  std::string qaVerdict; ///< pass | suspect | error (the registration failed)
  double      qaSpreadMm{ 0.0 };
  double      qaGap{ 0.0 };
  double      qaSeconds{ 0.0 };
};

/** The CSV header of clinical.csv (with the QA columns qa_verdict, qa_spread_mm, qa_gap, qa_seconds after the
 * others when qa). */
std::string
ClinicalCsvHeader(bool qa = false);
/** One CSV line (no newline). */
std::string
FormatClinicalCsvRow(const ClinicalRow & row);
/** Parse clinical.csv text (header and rows); throws InputError on a malformed file. */
std::vector<ClinicalRow>
ParseClinicalCsv(const std::string & text, const std::string & sourceName = "clinical.csv");

/** Per measure and pair label, over patients: the RIRE summary of the rows with a gold standard. */
struct ClinicalSummary
{
  std::string measure;
  std::string pair;
  std::size_t count{ 0 };           ///< registrations with a gold standard
  std::size_t failures{ 0 };        ///< failed registrations
  double      meanOfMeans{ 0 };     ///< mean over patients of the mean corner error
  double      medianOfMedians{ 0 }; ///< median over patients of the median corner error
  double      maxOfMax{ 0 };        ///< largest corner error over patients
};

/** Summaries in the order the measures and pairs first appear in rows. */
std::vector<ClinicalSummary>
SummariseClinicalRows(const std::vector<ClinicalRow> & rows);

/** The Markdown tables: per pair and measure, and the summary per measure. */
std::string
FormatClinicalMarkdown(const std::vector<ClinicalRow> & rows, const std::string & description);

struct ClinicalSettings
{
  std::string              outputDirectory;
  std::vector<std::string> measures{ "ncc", "ecc", "mi", "nmi", "mit:0.9", "nmit:1.1" };
  RegistrationOptions      registration;     ///< metric ignored (one run per measure); progress ignored
  QualityCheckOptions      quality;          ///< --qa: the QA verdict of every registration
  unsigned int             jobs{ 1 };        ///< pairs registered at once (the threads are shared out among them)
  unsigned int             threads{ 0 };     ///< ITK threads in all (--threads); 0: ITK's global default
  bool                     figures{ true };  ///< tracking charts (needs drawChart)
  bool                     overlays{ true }; ///< overlay figures (needs drawOverlay)
  /** When > 0: for pairs whose label starts with "pet", resolution matching with the fixed (MR) at 1 mm FWHM and
   * the moving (PET) at this FWHM (mm), as RegistrationOptions::fixedFWHM / movingFWHM. */
  double      petFWHM{ 0.0 };
  std::string description; ///< what was run (for clinical.md and clinical.json)
  Json        metadata;    ///< extra metadata written into clinical.json ("settings")
  /** Progress lines (one per event); may be null. Called from worker threads one at a time. */
  std::function<void(const std::string &)>                      log;
  std::function<void(const PanelFigure &, const std::string &)> drawOverlay;
  std::function<void(const LineChart &, const std::string &)>   drawChart;
};

/** Run (or resume) the study with a StudyRunner (tsallisStudyRunner.h), one job per pair: rows already in
 * DIR/clinical.csv (same patient, pair and measure) are skipped, a last line without a newline is redone.
 * DIR/clinical_options.json records the registration settings (schedule, bins, transform, PET FWHM); a directory
 * whose record differs is refused with UsageError before anything is written (CheckStudyRecord).
 * Writes DIR/clinical.csv (a row appended after every registration), DIR/clinical.md, DIR/clinical_summary.csv,
 * DIR/clinical.json, DIR/transforms/<patient>_<pair>_<measure>.tfm and _rire.txt,
 * DIR/tracking/<patient>_<pair>_<measure>.csv and, with the callbacks, DIR/figures/tracking_<patient>_<pair>.png
 * (MakeTrackingChart) and DIR/figures/overlay_<patient>_<pair>.png (MakeOverlayFigure: before, then each measure, from
 * the written transforms). Images that cannot be read, or a gold file that cannot be read, throw InputError before any
 * registration. Returns all rows (old and new). */
std::vector<ClinicalRow>
RunClinicalStudy(const std::vector<ClinicalPair> & pairs, const ClinicalSettings & settings);

/** A file-name-safe form of a label ("mit:0.9" -> "mit0.9", "/" and spaces -> "_"). */
std::string
SafeName(const std::string & label);

} // namespace tsallis

#endif
