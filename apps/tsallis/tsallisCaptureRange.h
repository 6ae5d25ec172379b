/*=========================================================================
 *  Experiment 2 of Amaral-Silva et al. ("Capture Range Experiment", tables 1
 *  and 2 of the paper): how often the paper's registration recovers the
 *  truth from random starts, per measure, in-plane field of view and size of
 *  the initial misalignment.
 *
 *  FIELDS OF VIEW. Both images are truncated in-plane (image index axes 0 and
 *  1, the trans-axial plane of an axial acquisition; every slice is kept)
 *  about their own centres. A field of view is either a fraction f in (0, 1]
 *  (keep round(f * n) of the n columns and of the n rows) or a width "Wmm"
 *  (keep round(W / spacing) columns and rows, at most all). 'auto' is
 *  0.6,0.8,1 (TF1 = 60%, TF2 = 80%, TF3 = 100% = the full images). The
 *  truncated images keep their physical coordinates, so the truth is
 *  unchanged. The labels are TF1, TF2, ... in the order given (give the
 *  smallest first, like the paper).
 *
 *  STARTS. For misalignment level L (L mm and L degrees) and start index s,
 *  a generator std::mt19937_64 seeded with std::seed_seq{seed, round(1000 L), s}
 *  draws a unit rotation axis u and a unit translation direction v (uniform
 *  on the sphere: z = 2 a - 1, phi = 2 pi b with a, b in [0, 1) from the raw
 *  64-bit output, the same on every platform). With c the centre of the full
 *  fixed image, R the rotation by L degrees about u and t = L v (mm), the
 *  start (fixed physical -> moving physical) is
 *    start(x) = truth(c + R (x - c) + t),
 *  an Euler3DTransform centred on c. The same starts serve every measure and
 *  field of view, and a start does not depend on --starts or on the other
 *  levels (start s of level 20 is the same in every study with that seed).
 *
 *  SUCCESS. The errors of a result are the distances, at the 8 corner voxel
 *  centres of the FULL (untruncated) moving image, between the result's and
 *  the truth's positions in the fixed space (tsallis::CornerErrorsBetweenTransforms,
 *  RIRE's error). A registration succeeds when the mean corner error is below
 *  the threshold: --success-mm, or 'auto' = max(2 mm, cube root of the moving
 *  voxel volume rounded up to 0.5 mm), e.g. 2 mm for RIRE's CT (0.65 x 0.65 x 4)
 *  and 4 mm for RIRE's PET (2.59 x 2.59 x 8). A registration that throws is a
 *  failure (status column).
 *
 *  OUTPUT in the directory DIR:
 *  - capture_options.json: every option that changes the results. A run in a
 *    directory whose options differ is refused (exit 2).
 *  - capture.csv (or capture_shard_I.csv with --shard I/N): one row per
 *    registration, appended and flushed as soon as it ends. Rows already in
 *    any capture*.csv of DIR are not run again (resume).
 *  - capture_table.md: successes per measure (rows) and level x field of view
 *    (columns), then the median corner error of the successful registrations
 *    of each cell, from all capture*.csv in DIR (the merge of the shards).
 *  With --qa every registration is followed by the QA check (tsallisQualityCheck.h):
 *  the CSV gets the columns qa_verdict (pass, suspect, or error when the
 *  registration threw), qa_spread_mm, qa_gap, qa_drift_mm, qa_disagreements,
 *  qa_better, qa_seconds and the per-restart qa_distances_mm and qa_gaps
 *  (';'-separated), and the table a QA section: per cell the failures flagged
 *  and the successes flagged, against the truth's label.
 *  Rows are numbered level-major, then start, field of view, measure; a shard
 *  I/N runs the rows whose index % N == I.
 *=========================================================================*/
#ifndef tsallisCaptureRange_h
#define tsallisCaptureRange_h

#include "tsallisQualityCheck.h"
#include "tsallisRegistration.h"

#include "itkImage.h"
#include "itkTransform.h"

#include <array>
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

namespace tsallis
{

using CaptureImageType = itk::Image<float, 3>;
using CaptureTransformType = itk::Transform<double, 3, 3>;

/** An in-plane field of view: a fraction of the extent (widthMm == 0) or a width in mm. */
struct CaptureFieldOfView
{
  std::string label;           ///< TF1, TF2, ...
  double      fraction{ 1.0 }; ///< in (0, 1], used when widthMm == 0
  double      widthMm{ 0.0 };  ///< > 0: a width in mm
  std::string
  Text() const; ///< "0.6" or "150mm"
};

/** Parse "auto" or a comma-separated list of fractions in (0, 1] and widths "Wmm"; throws std::invalid_argument. */
std::vector<CaptureFieldOfView>
ParseCaptureFieldsOfView(const std::string & text);

struct CaptureRangeOptions
{
  std::string                     fixedPath;  ///< recorded in capture_options.json (may be empty in tests)
  std::string                     movingPath; ///< recorded
  std::string                     truthPath;  ///< recorded
  std::string                     outputDirectory;
  unsigned int                    starts{ 50 };
  std::vector<double>             levels{ 10.0, 20.0, 30.0 }; ///< mm and degrees
  std::vector<CaptureFieldOfView> fieldsOfView{ ParseCaptureFieldsOfView("auto") };
  std::vector<std::string>        measures{ "ncc", "mi",       "mit:0.9",  "mit:1.0", "mit:1.1",
                                     "nmi", "nmit:0.9", "nmit:1.0", "nmit:1.1" };
  unsigned int                    seed{ 1 };
  double                          successMm{ 0.0 }; ///< 0: auto from the moving voxel size
  RegistrationOptions             registration;     ///< metric and progress are set per row
  QualityCheckOptions             quality;          ///< --qa: the QA verdict of every registration
  unsigned int                    jobs{ 1 };        ///< registrations at once, each single-threaded when > 1
  unsigned int                    threads{ 0 };     ///< ITK threads in all (--threads); 0: ITK's global default
  unsigned int                    shardIndex{ 0 };
  unsigned int                    shardCount{ 1 };
  bool                            quiet{ false };
  bool                            mergeOnly{ false }; ///< run nothing, write the table from the CSV files
};

/** Throws std::invalid_argument with a one-line message (starts >= 1, levels > 0, measure names, ...). */
void
VerifyCaptureRangeOptions(const CaptureRangeOptions & options);

/** The shard (index, count) of a Slurm job array task, from the variables Slurm sets for it: index
 * (SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN) / SLURM_ARRAY_TASK_STEP of SLURM_ARRAY_TASK_COUNT, so that any
 * regular array (--array=0-99, 1-100, 3-7:2, with or without a %limit) covers every row exactly once. getVariable
 * returns a variable's value or nullptr (std::getenv in the tool). Throws std::invalid_argument naming the variable
 * outside a job array, and for an array that is not a regular range A-B[:S] (a list such as 1,5,9). */
std::pair<unsigned int, unsigned int>
SlurmArrayShard(const std::function<const char *(const char *)> & getVariable);

/** Parse the arguments of 'tsallis capture-range' (after the command name). Returns false when --help was
 * printed to helpStream. Throws UsageError. Does not read any file. */
bool
ParseCaptureRangeArguments(const std::vector<std::string> & arguments, CaptureRangeOptions & options,
                           std::ostream * helpStream = nullptr);

/** One random start (see the file comment). */
struct CaptureStart
{
  double                        level{ 0.0 };
  unsigned int                  index{ 0 };
  std::array<double, 3>         axis{};      ///< unit rotation axis
  std::array<double, 3>         direction{}; ///< unit translation direction
  CaptureTransformType::Pointer transform;   ///< an Euler3DTransform centred on the fixed centre
  std::vector<double>           parameters;  ///< its parameters: 3 angles (rad), 3 translations (mm)
};

/** The start of the given level and index for this truth (a MatrixOffsetTransformBase) and fixed centre. */
CaptureStart
DrawCaptureStart(const CaptureTransformType * truth, const itk::Point<double, 3> & fixedCentre, double level,
                 unsigned int index, unsigned int seed);

/** The geometric centre of an image (the middle of its corner voxel centres). */
itk::Point<double, 3>
CaptureImageCentre(const CaptureImageType * image);

/** A copy of the central part of image for the field of view (physical coordinates kept). Reads image only. */
CaptureImageType::Pointer
TruncateInPlane(const CaptureImageType * image, const CaptureFieldOfView & fov);

/** max(2, cbrt(sx sy sz) rounded up to 0.5) mm. */
double
AutoCaptureSuccessThreshold(const CaptureImageType * moving);

/** The label of a measure in the table: ncc -> "NCC", ecc -> "ECC", mit:0.9 -> "MIT 0.9", nmi -> "NMI". */
std::string
CaptureMeasureLabel(const std::string & measure);

/** One registration: a row of the CSV. Numbers are written so that they read back bit for bit. */
struct CaptureRangeRow
{
  std::size_t         index{ 0 };
  std::string         measure;
  std::string         q; ///< empty for measures without an entropic index
  std::string         fov;
  std::string         fovSpec;
  double              level{ 0.0 };
  unsigned int        start{ 0 };
  std::vector<double> startParameters;
  double              startErrorMean{ 0.0 };
  std::vector<double> finalParameters; ///< empty when the registration failed
  double              errorMean{ 0.0 };
  double              errorMax{ 0.0 };
  bool                success{ false };
  std::size_t         metricEvaluations{ 0 };
  double              seconds{ 0.0 };
  std::string         status{ "ok" };    ///< "ok" or "error: <message>"
  std::string         preset{ "paper" }; ///< the registration schedule (paper | fast | custom)
  /** With --qa: the QA verdict without ground truth (tsallisQualityCheck.h) and its evidence. */
  bool         hasQa{ false };
  std::string  qaVerdict;
  double       qaSpreadMm{ 0.0 };
  double       qaGap{ 0.0 };
  double       qaDriftMm{ 0.0 };
  unsigned int qaDisagreements{ 0 };
  unsigned int qaBetter{ 0 };
  double       qaSeconds{ 0.0 };
  /** Per perturbed restart: distance to the reference's end (mm) and relative gap; NaN for a failed restart. */
  std::vector<double> qaDistancesMm;
  std::vector<double> qaGaps;
};

/** The CSV header line (no newline; with the QA columns after the others when qa) and the text of a row (no
 * newline; with the QA columns when the row has them). */
std::string
CaptureRangeCsvHeader(bool qa = false);
std::string
FormatCaptureRangeRow(const CaptureRangeRow & row);
/** Parse one CSV line; returns false when it is not a complete row. */
bool
ParseCaptureRangeRow(const std::string & line, CaptureRangeRow & row);

/** The rows of every capture*.csv in directory (sorted by index, duplicates removed). */
std::vector<CaptureRangeRow>
ReadCaptureRangeRows(const std::string & directory);

/** The Markdown tables from the rows found: the successes per cell (tables 1 and 2 of the paper), then the median
 * of the mean corner error over each cell's successful rows ("-" when none succeeded), with two decimals. A cell
 * whose starts have not all finished shows "k (n run)" in the first table. Contains no timings. */
std::string
FormatCaptureRangeTable(const CaptureRangeOptions & options, const std::vector<CaptureRangeRow> & rows,
                        double successMm, const std::string & title);

struct CaptureRangeSummary
{
  std::size_t total{ 0 };       ///< rows of the study (all shards)
  std::size_t shardRows{ 0 };   ///< rows of this shard
  std::size_t alreadyDone{ 0 }; ///< rows of this shard found in the CSV files
  std::size_t performed{ 0 };   ///< registrations run now
  std::size_t failed{ 0 };      ///< of those, registrations that threw
  double      successMm{ 0.0 };
  double      seconds{ 0.0 };
  std::string csvPath;
  std::string tablePath;
  std::string optionsPath;
};

/** Run (or resume) the study with a StudyRunner (tsallisStudyRunner.h: the CSV, the jobs, the progress lines and
 * the threads). truth maps fixed physical points to moving physical points (a MatrixOffsetTransformBase). Progress
 * lines go to progress unless options.quiet or progress is null. Throws UsageError when the directory holds a study
 * with other options, std::invalid_argument on bad options. */
CaptureRangeSummary
RunCaptureRangeStudy(const CaptureImageType * fixed, const CaptureImageType * moving,
                     const CaptureTransformType * truth, const CaptureRangeOptions & options, std::ostream * progress);

} // namespace tsallis

#endif
