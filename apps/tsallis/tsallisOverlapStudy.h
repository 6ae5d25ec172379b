/*=========================================================================
 *  Experiment 1 of Amaral-Silva et al.: the half-circle overlap simulation
 *  (Studholme, Hill and Hawkes 1999). Sweeps the rotation theta for several
 *  fields of view with itk::HalfCircleOverlapModel (exact areas, no
 *  sampling), tabulates every measure, writes the table as CSV and describes
 *  the figures as tsallis::LineChart values. No VTK here: the charts are
 *  drawn by tsallisFigures.
 *=========================================================================*/
#ifndef tsallisOverlapStudy_h
#define tsallisOverlapStudy_h

#include "tsallisFigures.h"

#include <iosfwd>
#include <string>
#include <vector>

namespace tsallis
{

/** Parameters of the sweep. Lengths are in units of the disc radius R. */
struct OverlapStudySettings
{
  double              Radius{ 1.0 };     ///< disc radius R
  double              HalfHeight{ 1.5 }; ///< half height H of both fields of view
  std::vector<double> FieldsOfView{ 2.5, 5.0, 10.0, 20.0 };
  double              ThetaMinDegrees{ -180.0 };
  double              ThetaMaxDegrees{ 180.0 };
  double              ThetaStepDegrees{ 1.0 };
  std::vector<double> Qs{ 0.9, 1.0, 1.1, 1.2 }; ///< entropic indices of the Tsallis measures
};

/** One (FOV, theta) sample of the sweep. */
struct OverlapStudyRow
{
  double              FieldOfView{ 0.0 };
  double              ThetaDegrees{ 0.0 };
  double              OverlapArea{ 0.0 };
  double              P[4]{ 0.0, 0.0, 0.0, 0.0 }; ///< p(obj,obj), p(obj,bg), p(bg,obj), p(bg,bg); A first
  double              MI{ 0.0 };
  double              NMI{ 0.0 };
  double              ECC{ 0.0 };
  std::vector<double> MIT;  ///< one per settings.Qs
  std::vector<double> NMIT; ///< one per settings.Qs
};

struct OverlapStudyTable
{
  OverlapStudySettings         Settings;
  std::vector<double>          ThetaDegrees; ///< the sampled angles, identical for every FOV
  std::vector<OverlapStudyRow> Rows;         ///< FOV-major: Rows[f * ThetaDegrees.size() + t]

  const OverlapStudyRow &
  At(std::size_t fovIndex, std::size_t thetaIndex) const
  {
    return Rows[fovIndex * ThetaDegrees.size() + thetaIndex];
  }
};

/** Throws std::invalid_argument with a one-line message unless: R, H > 0; every FOV > 0 and finite; at least one
 * FOV; every q > 0 and finite; theta step > 0; theta min <= max; at most 100001 angles. */
void
VerifyOverlapStudySettings(const OverlapStudySettings & settings);

/** The angles min, min + step, ... up to max (max included when it is reached within 1e-9 of a step). */
std::vector<double>
OverlapStudyAngles(const OverlapStudySettings & settings);

/** Run the sweep. */
OverlapStudyTable
RunOverlapStudy(const OverlapStudySettings & settings);

/** Name of the Tsallis column for a q, for example "NMIT_q1.1". */
std::string
OverlapStudyColumnName(const std::string & measure, double q);

/** CSV: a header line
 *   fov,theta_deg,overlap_area,p_oo,p_ob,p_bo,p_bb,MI,NMI,ECC,MIT_q<q>...,NMIT_q<q>...
 * then one line per row, numbers with 17 significant digits, C locale. */
void
WriteOverlapStudyCsv(const OverlapStudyTable & table, std::ostream & os);

/** Where one measure peaks for one field of view. */
struct OverlapStudyPeak
{
  double      FieldOfView{ 0.0 };
  std::string Measure;             ///< "MI", "NMI", "ECC", "MIT_q<q>", "NMIT_q<q>"
  double      ThetaDegrees{ 0.0 }; ///< angle of the maximum (the one closest to 0 among equal maxima)
  double      Maximum{ 0.0 };
  double      ValueAtZero{ 0.0 }; ///< value at theta = 0 (NaN when 0 is not sampled)
};

/** The maximum of every measure for every field of view (FOV-major, measures in CSV column order). */
std::vector<OverlapStudyPeak>
FindOverlapStudyPeaks(const OverlapStudyTable & table);

/** CSV of the peaks: fov,measure,theta_at_max_deg,max,value_at_0. */
void
WriteOverlapStudyPeaksCsv(const std::vector<OverlapStudyPeak> & peaks, std::ostream & os);

/** A chart together with the file name (no directory) it should be written to. */
struct NamedChart
{
  std::string FileName;
  LineChart   Chart;
};

/** The figures of the experiment:
 * - overlap_NMI.png, overlap_MI.png, overlap_ECC.png: the measure against theta, one curve per FOV;
 * - overlap_NMIT_q<q>.png, overlap_MIT_q<q>.png for each q: one curve per FOV;
 * - overlap_fov<F>.png for each FOV: every measure rescaled to [0, 1] over the sweep, so that where each one
 *   peaks can be compared on one axis;
 * - overlap_peak_vs_fov.png: MakeOverlapPeakChart. */
std::vector<NamedChart>
MakeOverlapStudyCharts(const OverlapStudyTable & table);

/** The overlap effect in one picture: for every measure, the |rotation| of its maximum against the field of view
 * (from FindOverlapStudyPeaks; a measure suited to registration stays at 0). No series with fewer than 2 FOVs. */
NamedChart
MakeOverlapPeakChart(const OverlapStudyTable & table);

/** Shortest decimal text of a number that reads back as the same double (for file names and labels). */
std::string
FormatNumber(double value);

} // namespace tsallis

#endif
