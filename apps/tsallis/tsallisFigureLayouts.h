/*=========================================================================
 *  The figures of the studies as descriptions: which panels, labels, numbers
 *  and colours each figure shows, computed from the studies' data (CSV files,
 *  tracks, slices). No VTK and no display here: tsallisFigures draws the
 *  descriptions, and the tests inspect them.
 *
 *  - Capture range (experiment 2): a heat map of the success counts per
 *    measure (rows) and level x field of view (columns), the paper's layout
 *    of tables 1 and 2, and a heat map comparing each cell with the paper's
 *    (apps/tsallis/data/paper_capture_range.csv, built into the tool).
 *    capture*.csv is read by column NAME, so that added columns do not matter.
 *  - Clinical (experiment 3): the tracking chart of a pair (one line per
 *    measure, the pyramid levels marked) and the overlay figure of a pair
 *    (a row per registration, a column per view: fixed image in grey, the
 *    moving image's edges in colour).
 *=========================================================================*/
#ifndef tsallisFigureLayouts_h
#define tsallisFigureLayouts_h

#include "tsallisFigures.h"

#include <array>
#include <string>
#include <vector>

namespace tsallis
{

// ---------------------------------------------------------------------------------------------------------
// Capture range

/** The columns of a capture*.csv row that the figures use. */
struct CaptureFigureRow
{
  std::size_t  index{ 0 }; ///< the "index" column (or the line number when there is none)
  std::string  measure;
  std::string  fov;     ///< label, e.g. TF1
  std::string  fovSpec; ///< e.g. 0.6 or 150mm (empty when the column is missing)
  double       level{ 0.0 };
  unsigned int start{ 0 };
  bool         success{ false };
};

/** The rows of a capture CSV text, columns found by name in the header (index, measure, fov, fov_spec, level,
 * start, success; measure, fov, level and success are required). An incomplete last line (no newline) is skipped.
 * Throws InputError naming the source for a missing column or a malformed value. */
std::vector<CaptureFigureRow>
ParseCaptureFigureRows(const std::string & text, const std::string & sourceName = "capture.csv");

/** The rows of every capture*.csv in directory, one per index (the first one found). */
std::vector<CaptureFigureRow>
ReadCaptureFigureRows(const std::string & directory);

/** Success counts per measure, level and field of view. */
struct CaptureGrid
{
  std::vector<std::string> measures; ///< in the order of the study (first appearance by index)
  std::vector<double>      levels;   ///< ascending
  std::vector<std::string> fovs;     ///< labels in the order of the study
  std::vector<std::string> fovSpecs; ///< the same order
  unsigned int             starts{ 0 };
  /** [measure][level][fov] */
  std::vector<std::vector<std::vector<unsigned int>>> successes;
  std::vector<std::vector<std::vector<unsigned int>>> finished;
};

/** The grid of the rows; starts = 0 takes the largest start index + 1. */
CaptureGrid
MakeCaptureGrid(const std::vector<CaptureFigureRow> & rows, unsigned int starts = 0);

/** "CT", "PET", or the label given, for the figure titles. */
std::string
ModalityTitle(const std::string & modality);

/** The modality of a capture-range study from its moving image's file name: "pet" when the name contains "pet",
 * else "ct" when it contains "ct", else empty. */
std::string
CaptureModalityFromPath(const std::string & movingPath);

/** The paper's layout: a row per measure, a group of columns per level, a column per field of view in it; each
 * cell coloured by the success rate and showing the count ("k/n" when only n of the starts have finished). */
HeatMap
MakeCaptureSuccessHeatMap(const CaptureGrid & grid, const std::string & modality, double successMm);

/** One cell of the paper's tables 1 (ct) and 2 (pet). */
struct PaperCaptureCell
{
  std::string  modality; ///< ct | pet
  std::string  measure;  ///< in the tool's syntax: ncc, mi, mit:0.9, ...
  double       level{ 0.0 };
  std::string  fov; ///< TF1, TF2, TF3
  unsigned int successes{ 0 };
  unsigned int starts{ 0 };
};

/** Parse the data file of the paper's numbers (header modality,measure,level_mm,fov,successes,starts; '#' starts
 * a comment line). Throws InputError. */
std::vector<PaperCaptureCell>
ParsePaperCaptureCells(const std::string & text, const std::string & sourceName = "paper_capture_range.csv");

/** The text of apps/tsallis/data/paper_capture_range.csv, built into the tool. */
const char *
PaperCaptureRangeCsv();

/** True when two measure texts name the same measure ("mit:1" and "mit:1.0"). */
bool
SameMeasure(const std::string & a, const std::string & b);

/** Ours against the paper, cell by cell: text "ours% / paper%" (success rates), colour ours - paper in percentage
 * points (diverging: blue where we recover more, red where fewer); cells the paper does not have are grey. A field
 * of view is matched by its fraction (the paper's TF1, TF2, TF3 are 0.6, 0.8, 1), not by our label. */
HeatMap
MakeCaptureComparisonHeatMap(const CaptureGrid & grid, const std::vector<PaperCaptureCell> & paper,
                             const std::string & modality);

/** A heat map and the file name (no directory) it is written to. */
struct NamedHeatMap
{
  std::string FileName;
  HeatMap     Map;
};

/** The figures of the capture-range study in directory, from every capture*.csv there (and the number of starts
 * of capture_options.json): capture_successes.png (MakeCaptureSuccessHeatMap) and, when the modality is ct or pet,
 * capture_vs_paper.png (MakeCaptureComparisonHeatMap against the built-in paper tables). Empty when no row has
 * finished. */
std::vector<NamedHeatMap>
MakeCaptureRangeFigures(const std::string & directory, const std::string & modality, double successMm);

// ---------------------------------------------------------------------------------------------------------
// Clinical

/** One measure's track: (level, iteration within the level, metric value) per optimiser iteration. */
struct MeasureTrack
{
  std::string               measure;
  std::vector<unsigned int> levels;
  std::vector<std::size_t>  iterations;
  std::vector<double>       values; ///< metric values (minus the similarity)
};

/** The tracking chart: one line per measure of similarity (- metric value) against the iteration, the levels laid
 * side by side (level L starts where the longest level L - 1 of all measures ended) and marked by a labelled line
 * ("level 2: 3 mm", from levelsMm). Tracks with fewer than 2 points are left out. */
LineChart
MakeTrackingChart(const std::string & title, const std::vector<MeasureTrack> & tracks,
                  const std::vector<double> & levelsMm);

/** Three views of a volume through one point: axial, coronal, sagittal (superior at the top), on a grid of equal
 * spacing in every direction, so that a view's pixel aspect is its physical aspect. */
using OrthogonalViews = std::array<Slice2D, 3>;

/** A panel: the fixed slice in grey (1st to 99.5th percentile window) with the edges of the moving slice (thin
 * ridges of its gradient magnitude) in edgeColour, both resampled (bilinear) to width x height. */
RgbImage
ComposeEdgeOverlay(const Slice2D & fixed, const Slice2D & moving, unsigned int width, unsigned int height,
                   const double edgeColour[3]);

/** One row of an overlay figure: its title and the three views of the moving image through the row's transform. */
struct OverlayFigureRow
{
  std::string     title;
  OrthogonalViews moving;
};

/** The colour of the moving image's edges in overlay figures. */
extern const double OverlayEdgeColour[3];

/** The overlay figure of a pair: a row per registration, a column per view, each view cropped to the fixed
 * image's foreground (the same box in every row) and filling its cell with the physical aspect (row height chosen
 * so that the figure is about maxWidth pixels wide), a colour key naming the fixed and the moving image. The
 * moving views of every row must be the size of the fixed ones. */
PanelFigure
MakeOverlayFigure(const std::string & title, const std::string & fixedName, const std::string & movingName,
                  const OrthogonalViews & fixed, const std::vector<OverlayFigureRow> & rows, int maxWidth = 1200);

} // namespace tsallis

#endif
