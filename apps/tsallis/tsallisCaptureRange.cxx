/*=========================================================================
 *  Experiment 2 (capture range): see tsallisCaptureRange.h.
 *=========================================================================*/
#include "tsallisCaptureRange.h"

#include "tsallisCommon.h"
#include "tsallisRire.h"
#include "tsallisStudyRunner.h"
#include "tsallisText.h"

#include "itkEuler3DTransform.h"
#include "itkImageRegionConstIterator.h"
#include "itkImageRegionIterator.h"
#include "itkMatrixOffsetTransformBase.h"

#include <algorithm>
#include <limits>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <iomanip>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>
#include <tuple>

namespace fs = std::filesystem;

namespace tsallis
{
namespace
{
using MatrixOffsetType = itk::MatrixOffsetTransformBase<double, 3, 3>;
using EulerType = itk::Euler3DTransform<double>;
constexpr double pi = 3.14159265358979323846;

std::string
Number(double value)
{
  return Json::FormatNumber(value);
}

/** A uniform double in [0, 1) from the raw 64-bit output (portable, unlike std::uniform_real_distribution). */
double
Uniform(std::mt19937_64 & generator)
{
  return static_cast<double>(generator() >> 11) * (1.0 / 9007199254740992.0);
}

std::array<double, 3>
UnitVector(std::mt19937_64 & generator)
{
  const double z = 2.0 * Uniform(generator) - 1.0;
  const double phi = 2.0 * pi * Uniform(generator);
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  return { r * std::cos(phi), r * std::sin(phi), z };
}

const MatrixOffsetType *
AsMatrixOffset(const CaptureTransformType * transform)
{
  const auto * t = dynamic_cast<const MatrixOffsetType *>(transform);
  if (t == nullptr)
  {
    throw std::invalid_argument(std::string("the truth must be a matrix-and-offset (rigid or affine) transform, not ") +
                                (transform ? transform->GetNameOfClass() : "null"));
  }
  return t;
}

std::string
QOf(const std::string & measure)
{
  const auto colon = measure.find(':');
  if (colon != std::string::npos)
  {
    return measure.substr(colon + 1);
  }
  if (measure == "mit" || measure == "nmit")
  {
    return "1";
  }
  return "";
}

struct PlannedRow
{
  std::size_t  index;
  std::size_t  level;
  unsigned int start;
  std::size_t  fov;
  std::size_t  measure;
};

std::vector<PlannedRow>
PlanRows(const CaptureRangeOptions & options)
{
  std::vector<PlannedRow> rows;
  std::size_t             index = 0;
  for (std::size_t l = 0; l < options.levels.size(); ++l)
  {
    for (unsigned int s = 0; s < options.starts; ++s)
    {
      for (std::size_t f = 0; f < options.fieldsOfView.size(); ++f)
      {
        for (std::size_t m = 0; m < options.measures.size(); ++m)
        {
          rows.push_back({ index++, l, s, f, m });
        }
      }
    }
  }
  return rows;
}

std::string
CanonicalOrEmpty(const std::string & path)
{
  if (path.empty())
  {
    return "";
  }
  std::error_code ec;
  const auto      p = fs::weakly_canonical(fs::path(path), ec);
  return ec ? path : p.string();
}

Json
OptionsRecord(const CaptureRangeOptions & options, double successMm)
{
  std::string fovs;
  for (std::size_t f = 0; f < options.fieldsOfView.size(); ++f)
  {
    fovs += (f ? "," : "") + options.fieldsOfView[f].Text();
  }
  std::string measures;
  for (std::size_t m = 0; m < options.measures.size(); ++m)
  {
    measures += (m ? "," : "") + options.measures[m];
  }
  const auto & r = options.registration;
  Json         j = Json::Object();
  j.Set("study", "tsallis capture-range 2")
    .Set("fixed", CanonicalOrEmpty(options.fixedPath))
    .Set("moving", CanonicalOrEmpty(options.movingPath))
    .Set("truth", CanonicalOrEmpty(options.truthPath))
    .Set("starts", options.starts)
    .Set("levels", Json::FormatNumbers(options.levels))
    .Set("fov", fovs)
    .Set("measures", measures)
    .Set("seed", options.seed)
    .Set("success_mm", Number(successMm))
    .Set("success_rule", options.successMm > 0.0 ? "given" : "auto");
  AddRegistrationRecord(j, r);
  AddQualityCheckRecord(j, options.quality);
  return j;
}

std::string
ShardCsvName(const CaptureRangeOptions & options)
{
  return options.shardCount > 1 ? "capture_shard_" + std::to_string(options.shardIndex) + ".csv" : "capture.csv";
}

} // namespace

// ---------------------------------------------------------------------------------------------------------

std::string
CaptureFieldOfView::Text() const
{
  return widthMm > 0.0 ? Number(widthMm) + "mm" : Number(fraction);
}

std::vector<CaptureFieldOfView>
ParseCaptureFieldsOfView(const std::string & text)
{
  std::vector<CaptureFieldOfView> fovs;
  const std::string               t = Trim(text);
  const auto                      items = t == "auto" ? std::vector<std::string>{ "0.6", "0.8", "1" } : Split(t, ',');
  for (const auto & raw : items)
  {
    std::string        item = Trim(raw);
    CaptureFieldOfView fov;
    fov.label = "TF" + std::to_string(fovs.size() + 1);
    double value = 0.0;
    if (item.size() > 2 && item.compare(item.size() - 2, 2, "mm") == 0)
    {
      if (!ParseNumber(item.substr(0, item.size() - 2), value) || !(value > 0.0))
      {
        throw std::invalid_argument("--fov: a width must be a number > 0 followed by 'mm', got '" + item + "'");
      }
      fov.widthMm = value;
    }
    else
    {
      if (!ParseNumber(item, value) || !(value > 0.0) || value > 1.0)
      {
        throw std::invalid_argument("--fov must be 'auto' or a list of fractions in (0,1] and widths such as "
                                    "'150mm', got '" +
                                    item + "'");
      }
      fov.fraction = value;
    }
    fovs.push_back(fov);
  }
  return fovs;
}

void
VerifyCaptureRangeOptions(const CaptureRangeOptions & options)
{
  if (options.starts < 1)
  {
    throw std::invalid_argument("--starts must be at least 1");
  }
  if (options.levels.empty())
  {
    throw std::invalid_argument("--levels needs at least one misalignment size");
  }
  for (double l : options.levels)
  {
    if (!(l > 0.0) || !std::isfinite(l))
    {
      throw std::invalid_argument("--levels must be sizes > 0 (mm and degrees)");
    }
  }
  if (std::set<double>(options.levels.begin(), options.levels.end()).size() != options.levels.size())
  {
    throw std::invalid_argument("--levels has a repeated size");
  }
  if (options.fieldsOfView.empty())
  {
    throw std::invalid_argument("--fov needs at least one field of view");
  }
  if (options.measures.empty())
  {
    throw std::invalid_argument("--measures needs at least one measure");
  }
  if (std::set<std::string>(options.measures.begin(), options.measures.end()).size() != options.measures.size())
  {
    throw std::invalid_argument("--measures has a repeated measure");
  }
  for (const auto & m : options.measures)
  {
    RegistrationOptions r = options.registration;
    r.metric = m;
    r.qGiven = false;
    r.transform = "euler";
    VerifyRegistrationOptions(r);
  }
  if (!(options.successMm >= 0.0) || !std::isfinite(options.successMm))
  {
    throw std::invalid_argument("--success-mm must be a number > 0 or 'auto'");
  }
  if (options.jobs < 1)
  {
    throw std::invalid_argument("--jobs must be at least 1");
  }
  if (options.shardCount < 1 || options.shardIndex >= options.shardCount)
  {
    throw std::invalid_argument("--shard must be I/N with 0 <= I < N");
  }
  if (options.outputDirectory.empty())
  {
    throw std::invalid_argument("--out is required");
  }
}

std::pair<unsigned int, unsigned int>
SlurmArrayShard(const std::function<const char *(const char *)> & getVariable)
{
  auto read = [&](const char * name, bool required, long long fallback) {
    const char * text = getVariable(name);
    if (text == nullptr || text[0] == '\0')
    {
      if (required)
      {
        throw std::invalid_argument(std::string("--shard slurm: ") + name +
                                    " is not set; run it as a task of a Slurm job array (sbatch --array=...), or "
                                    "give --shard I/N");
      }
      return fallback;
    }
    double value = 0.0;
    if (!ParseNumber(text, value) || value != std::floor(value) || value < 0.0 || value > 4e9)
    {
      throw std::invalid_argument(std::string("--shard slurm: ") + name + " is '" + text +
                                  "', not a non-negative integer");
    }
    return static_cast<long long>(value);
  };
  const long long id = read("SLURM_ARRAY_TASK_ID", true, 0);
  const long long count = read("SLURM_ARRAY_TASK_COUNT", true, 0);
  const long long minimum = read("SLURM_ARRAY_TASK_MIN", true, 0);
  const long long maximum = read("SLURM_ARRAY_TASK_MAX", true, 0);
  const long long step = read("SLURM_ARRAY_TASK_STEP", false, 1);
  if (count < 1 || step < 1 || maximum < minimum || (maximum - minimum) % step != 0 ||
      (maximum - minimum) / step + 1 != count)
  {
    throw std::invalid_argument("--shard slurm: the job array (tasks " + std::to_string(minimum) + " to " +
                                std::to_string(maximum) + ", step " + std::to_string(step) + ", " +
                                std::to_string(count) +
                                " tasks) is not a regular range A-B[:S]; submit one, or give --shard I/N");
  }
  if (id < minimum || id > maximum || (id - minimum) % step != 0)
  {
    throw std::invalid_argument("--shard slurm: SLURM_ARRAY_TASK_ID " + std::to_string(id) +
                                " is not a task of the array " + std::to_string(minimum) + "-" +
                                std::to_string(maximum) + ":" + std::to_string(step));
  }
  return { static_cast<unsigned int>((id - minimum) / step), static_cast<unsigned int>(count) };
}

bool
ParseCaptureRangeArguments(const std::vector<std::string> & arguments, CaptureRangeOptions & options,
                           std::ostream * helpStream)
{
  ArgumentParser parser("tsallis capture-range",
                        "Experiment 2 of Amaral-Silva et al. (tables 1 and 2): register the moving image to the fixed "
                        "one from random starts about the truth, for several measures, in-plane fields of view and "
                        "misalignment sizes, and count the successes (with the median error of the successful ones). "
                        "Resumable; --shard splits it over a job array.");
  parser.AddOption("fixed", "FILE", "fixed (reference) image, e.g. the MR", "", true);
  parser.AddOption("moving", "FILE", "moving image, e.g. the CT or the PET", "", true);
  parser.AddOption("truth", "FILE", "ITK transform file of the truth (fixed -> moving), e.g. ct_truth.tfm", "", true);
  parser.AddOption("out", "DIR", "output directory (CSV, table, options; resumed when it holds a study)", "", true);
  parser.AddOption("starts", "N", "random starts per misalignment level (>= 1)", "50");
  parser.AddOption("levels", "LIST", "misalignment sizes: L mm translation and L degrees rotation", "10,20,30");
  parser.AddOption("fov",
                   "LIST",
                   "in-plane fields of view TF1,TF2,...: fractions in (0,1] or widths like 150mm; auto = 0.6,0.8,1",
                   "auto");
  parser.AddOption("measures",
                   "LIST",
                   "measures (ncc, mi, mit:Q, nmi, nmit:Q, ecc, mattes)",
                   "ecc,ncc,mi,mit:0.9,mit:1.0,mit:1.1,nmi,nmit:0.9,nmit:1.0,nmit:1.1");
  parser.AddOption("seed", "N", "seed of the random starts", "1");
  parser.AddOption("success-mm",
                   "MM",
                   "success: mean corner error below MM; auto = max(2, cbrt(moving voxel volume) rounded up to 0.5)",
                   "auto");
  AddScheduleOptions(parser, "pyramid");
  AddQualityCheckOptions(parser, false);
  parser.AddOption("bins", "N", "histogram bins per image", "64");
  parser.AddOption("fixed-fwhm", "MM", "fixed image resolution (FWHM mm, or mr|ct|pet); with --moving-fwhm");
  parser.AddOption("moving-fwhm", "MM", "moving image resolution (FWHM mm, or mr|ct|pet: 1, 1, 8.5 mm)");
  parser.AddOption("jobs", "N", "registrations in parallel (each single-threaded when N > 1)", "1");
  parser.AddOption("threads", "N", "ITK threads in all, for one registration at a time (default: all cores)");
  parser.AddOption("shard",
                   "I/N",
                   "run only the rows whose index % N == I (writes capture_shard_I.csv); 'slurm': I and N of this "
                   "Slurm job array task");
  parser.AddFlag("merge", "run nothing: write the table from every capture*.csv in DIR");
  parser.AddFlag("quiet", "no progress output");
  if (!parser.Parse(arguments, helpStream))
  {
    return false;
  }
  try
  {
    options.fixedPath = parser.GetString("fixed");
    options.movingPath = parser.GetString("moving");
    options.truthPath = parser.GetString("truth");
    options.outputDirectory = parser.GetString("out");
    options.starts = static_cast<unsigned int>(parser.GetInt("starts", 1, 1000000));
    options.levels = parser.GetDoubleList("levels", 0, 0.0, true);
    options.fieldsOfView = ParseCaptureFieldsOfView(parser.GetString("fov"));
    options.measures.clear();
    for (const auto & m : Split(parser.GetString("measures"), ','))
    {
      options.measures.push_back(Trim(m));
    }
    options.seed = static_cast<unsigned int>(parser.GetInt("seed", 0));
    const std::string success = parser.GetString("success-mm");
    options.successMm = success == "auto" ? 0.0 : parser.GetDouble("success-mm", 0.0, 1e6, true);
    ReadScheduleOptions(parser, "pyramid", options.registration);
    options.quality = ReadQualityCheckOptions(parser, false);
    options.registration.bins = static_cast<unsigned int>(parser.GetInt("bins", 2, 4096));
    options.registration.transform = "euler";
    if (parser.IsSet("fixed-fwhm") != parser.IsSet("moving-fwhm"))
    {
      parser.Fail("--fixed-fwhm and --moving-fwhm go together");
    }
    auto fwhm = [&](const std::string & name) {
      const std::string v = parser.GetString(name);
      if (v == "mr" || v == "ct")
      {
        return 1.0;
      }
      if (v == "pet")
      {
        return 8.5;
      }
      return parser.GetDouble(name, 0.0, 1e3, true);
    };
    if (parser.IsSet("fixed-fwhm"))
    {
      options.registration.fixedFWHM = fwhm("fixed-fwhm");
      options.registration.movingFWHM = fwhm("moving-fwhm");
    }
    options.jobs = static_cast<unsigned int>(parser.GetInt("jobs", 1, 1024));
    options.threads = parser.IsSet("threads") ? static_cast<unsigned int>(parser.GetInt("threads", 1, 1024)) : 0u;
    if (parser.IsSet("shard") && parser.GetString("shard") == "slurm")
    {
      std::tie(options.shardIndex, options.shardCount) =
        SlurmArrayShard([](const char * name) { return std::getenv(name); });
    }
    else if (parser.IsSet("shard"))
    {
      const auto parts = Split(parser.GetString("shard"), '/');
      double     i = -1.0;
      double     n = 0.0;
      if (parts.size() != 2 || !ParseNumber(parts[0], i) || !ParseNumber(parts[1], n) || i != std::floor(i) ||
          n != std::floor(n) || n < 1.0 || i < 0.0 || i >= n || n > 1e6)
      {
        parser.Fail("--shard must be I/N with integers 0 <= I < N, got '" + parser.GetString("shard") + "'");
      }
      options.shardIndex = static_cast<unsigned int>(i);
      options.shardCount = static_cast<unsigned int>(n);
    }
    options.mergeOnly = parser.GetFlag("merge");
    options.quiet = parser.GetFlag("quiet");
    VerifyCaptureRangeOptions(options);
  }
  catch (const std::invalid_argument & e)
  {
    parser.Fail(e.what());
  }
  return true;
}

itk::Point<double, 3>
CaptureImageCentre(const CaptureImageType * image)
{
  const auto                      region = image->GetLargestPossibleRegion();
  itk::ContinuousIndex<double, 3> index;
  for (unsigned int d = 0; d < 3; ++d)
  {
    index[d] = static_cast<double>(region.GetIndex()[d]) + 0.5 * (static_cast<double>(region.GetSize()[d]) - 1.0);
  }
  itk::Point<double, 3> centre;
  image->TransformContinuousIndexToPhysicalPoint(index, centre);
  return centre;
}

CaptureStart
DrawCaptureStart(const CaptureTransformType * truth, const itk::Point<double, 3> & fixedCentre, double level,
                 unsigned int index, unsigned int seed)
{
  const auto *    t = AsMatrixOffset(truth);
  std::seed_seq   sequence{ static_cast<std::uint32_t>(seed),
                          static_cast<std::uint32_t>(std::llround(1000.0 * level)),
                          static_cast<std::uint32_t>(index) };
  std::mt19937_64 generator(sequence);
  CaptureStart    start;
  start.level = level;
  start.index = index;
  start.axis = UnitVector(generator);
  start.direction = UnitVector(generator);

  // Rodrigues: R = cos a I + sin a [u]x + (1 - cos a) u u^T.
  const double              a = level * pi / 180.0;
  const double              c = std::cos(a);
  const double              s = std::sin(a);
  const auto &              u = start.axis;
  itk::Matrix<double, 3, 3> r;
  const double              cross[3][3] = { { 0, -u[2], u[1] }, { u[2], 0, -u[0] }, { -u[1], u[0], 0 } };
  for (unsigned int i = 0; i < 3; ++i)
  {
    for (unsigned int j = 0; j < 3; ++j)
    {
      r[i][j] = (i == j ? c : 0.0) + s * cross[i][j] + (1.0 - c) * u[i] * u[j];
    }
  }
  // P(x) = R x + oP with oP = centre - R centre + level * direction; start = truth o P.
  itk::Vector<double, 3> oP;
  for (unsigned int i = 0; i < 3; ++i)
  {
    oP[i] = fixedCentre[i] + level * start.direction[i];
    for (unsigned int j = 0; j < 3; ++j)
    {
      oP[i] -= r[i][j] * fixedCentre[j];
    }
  }
  const auto             matrix = t->GetMatrix() * r;
  itk::Vector<double, 3> offset = t->GetMatrix() * oP + t->GetOffset();
  auto                   euler = EulerType::New();
  euler->SetCenter(fixedCentre);
  euler->SetMatrix(matrix, 1e-6);
  euler->SetOffset(offset);
  start.transform = euler;
  start.parameters.assign(euler->GetParameters().begin(), euler->GetParameters().end());
  return start;
}

CaptureImageType::Pointer
TruncateInPlane(const CaptureImageType * image, const CaptureFieldOfView & fov)
{
  const auto region = image->GetLargestPossibleRegion();
  auto       index = region.GetIndex();
  auto       size = region.GetSize();
  for (unsigned int d = 0; d < 2; ++d)
  {
    const auto n = static_cast<double>(size[d]);
    double keep = fov.widthMm > 0.0 ? std::round(fov.widthMm / image->GetSpacing()[d]) : std::round(fov.fraction * n);
    keep = std::min(n, std::max(1.0, keep));
    const auto k = static_cast<itk::SizeValueType>(keep);
    index[d] += static_cast<itk::IndexValueType>((size[d] - k) / 2);
    size[d] = k;
  }
  const CaptureImageType::RegionType sub(index, size);
  auto                               output = CaptureImageType::New();
  CaptureImageType::PointType        origin;
  image->TransformIndexToPhysicalPoint(index, origin);
  CaptureImageType::RegionType outRegion;
  outRegion.SetSize(size);
  output->SetRegions(outRegion);
  output->SetSpacing(image->GetSpacing());
  output->SetOrigin(origin);
  output->SetDirection(image->GetDirection());
  output->Allocate();
  itk::ImageRegionConstIterator<CaptureImageType> in(image, sub);
  itk::ImageRegionIterator<CaptureImageType>      out(output, outRegion);
  for (; !in.IsAtEnd(); ++in, ++out)
  {
    out.Set(in.Get());
  }
  return output;
}

double
AutoCaptureSuccessThreshold(const CaptureImageType * moving)
{
  const auto   s = moving->GetSpacing();
  const double g = std::cbrt(s[0] * s[1] * s[2]);
  return std::max(2.0, std::ceil(g * 2.0 - 1e-9) / 2.0);
}

std::string
CaptureMeasureLabel(const std::string & measure)
{
  std::string name = measure.substr(0, measure.find(':'));
  std::string upper;
  for (char c : name)
  {
    upper += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  }
  const std::string q = QOf(measure);
  return (name == "mit" || name == "nmit") ? upper + " " + q : upper;
}

// ---------------------------------------------------------------------------------------------------------
// CSV

std::string
CaptureRangeCsvHeader(bool qa)
{
  return std::string("index,measure,q,fov,fov_spec,level,start,start_ax,start_ay,start_az,start_tx,start_ty,start_tz,"
                     "start_error_mean,final_ax,final_ay,final_az,final_tx,final_ty,final_tz,error_mean,error_max,"
                     "success,metric_evaluations,seconds,status,preset") +
         (qa ? ",qa_verdict,qa_spread_mm,qa_gap,qa_drift_mm,qa_disagreements,qa_better,qa_seconds,qa_distances_mm,qa_"
               "gaps"
             : "");
}

std::string
FormatCaptureRangeRow(const CaptureRangeRow & row)
{
  std::ostringstream os;
  os << row.index << ',' << row.measure << ',' << row.q << ',' << row.fov << ',' << row.fovSpec << ','
     << Number(row.level) << ',' << row.start;
  for (std::size_t i = 0; i < 6; ++i)
  {
    os << ',' << (i < row.startParameters.size() ? Number(row.startParameters[i]) : "");
  }
  os << ',' << Number(row.startErrorMean);
  const bool ok = row.finalParameters.size() == 6;
  for (std::size_t i = 0; i < 6; ++i)
  {
    os << ',' << (ok ? Number(row.finalParameters[i]) : "");
  }
  os << ',' << (ok ? Number(row.errorMean) : "") << ',' << (ok ? Number(row.errorMax) : "") << ','
     << (row.success ? 1 : 0) << ',' << row.metricEvaluations << ',' << Number(row.seconds) << ',';
  std::string status = OneLine(row.status);
  std::replace(status.begin(), status.end(), ',', ';');
  std::replace(status.begin(), status.end(), '"', '\'');
  os << status << ',' << row.preset;
  if (row.hasQa)
  {
    os << ',' << row.qaVerdict << ',' << Number(row.qaSpreadMm) << ',' << Number(row.qaGap) << ','
       << Number(row.qaDriftMm) << ',' << row.qaDisagreements << ',' << row.qaBetter << ',' << Number(row.qaSeconds);
    for (const auto * list : { &row.qaDistancesMm, &row.qaGaps })
    {
      os << ',';
      for (std::size_t i = 0; i < list->size(); ++i)
      {
        os << (i ? ";" : "") << (std::isfinite((*list)[i]) ? Number((*list)[i]) : std::string("nan"));
      }
    }
  }
  return os.str();
}

bool
ParseCaptureRangeRow(const std::string & line, CaptureRangeRow & row)
{
  const auto f = Split(line, ',');
  if (f.size() != 27 && f.size() != 36)
  {
    return false;
  }
  double v = 0.0;
  if (!ParseWholeNumber(f[0], 9007199254740992.0, v))
  {
    return false;
  }
  row.index = static_cast<std::size_t>(v);
  row.measure = f[1];
  row.q = f[2];
  row.fov = f[3];
  row.fovSpec = f[4];
  if (!ParseNumber(f[5], row.level) || !ParseWholeNumber(f[6], 4294967295.0, v))
  {
    return false;
  }
  row.start = static_cast<unsigned int>(v);
  row.startParameters.assign(6, 0.0);
  for (int i = 0; i < 6; ++i)
  {
    if (!ParseNumber(f[7 + i], row.startParameters[i]))
    {
      return false;
    }
  }
  if (!ParseNumber(f[13], row.startErrorMean))
  {
    return false;
  }
  row.finalParameters.clear();
  if (!f[14].empty())
  {
    row.finalParameters.assign(6, 0.0);
    for (int i = 0; i < 6; ++i)
    {
      if (!ParseNumber(f[14 + i], row.finalParameters[i]))
      {
        return false;
      }
    }
    if (!ParseNumber(f[20], row.errorMean) || !ParseNumber(f[21], row.errorMax))
    {
      return false;
    }
  }
  if (f[22] != "0" && f[22] != "1")
  {
    return false;
  }
  row.success = f[22] == "1";
  if (!ParseWholeNumber(f[23], 9007199254740992.0, v))
  {
    return false;
  }
  row.metricEvaluations = static_cast<std::size_t>(v);
  if (!ParseNumber(f[24], row.seconds))
  {
    return false;
  }
  row.status = f[25];
  row.preset = f[26];
  row.hasQa = f.size() == 36;
  if (row.hasQa)
  {
    row.qaVerdict = f[27];
    double disagreements = 0.0;
    double better = 0.0;
    if ((row.qaVerdict != "pass" && row.qaVerdict != "suspect" && row.qaVerdict != "error") ||
        !ParseNumber(f[28], row.qaSpreadMm) || !ParseNumber(f[29], row.qaGap) || !ParseNumber(f[30], row.qaDriftMm) ||
        !ParseWholeNumber(f[31], 64.0, disagreements) || !ParseWholeNumber(f[32], 64.0, better) ||
        !ParseNumber(f[33], row.qaSeconds))
    {
      return false;
    }
    row.qaDisagreements = static_cast<unsigned int>(disagreements);
    row.qaBetter = static_cast<unsigned int>(better);
    std::vector<double> * lists[2] = { &row.qaDistancesMm, &row.qaGaps };
    for (int k = 0; k < 2; ++k)
    {
      lists[k]->clear();
      if (f[34 + k].empty())
      {
        continue;
      }
      for (const auto & item : Split(f[34 + k], ';'))
      {
        double x = std::numeric_limits<double>::quiet_NaN();
        if (item != "nan" && !ParseNumber(item, x))
        {
          return false;
        }
        lists[k]->push_back(x);
      }
    }
  }
  return !row.status.empty() && !row.preset.empty();
}

std::vector<CaptureRangeRow>
ReadCaptureRangeRows(const std::string & directory)
{
  std::map<std::size_t, CaptureRangeRow> byIndex;
  if (!fs::is_directory(directory))
  {
    return {};
  }
  std::vector<fs::path> files;
  for (const auto & entry : fs::directory_iterator(directory))
  {
    const std::string name = entry.path().filename().string();
    if (entry.is_regular_file() && name.compare(0, 7, "capture") == 0 && entry.path().extension() == ".csv")
    {
      files.push_back(entry.path());
    }
  }
  std::sort(files.begin(), files.end());
  for (const auto & file : files)
  {
    const std::string text = ReadTextFile(file.string());
    const auto        lines = Split(text, '\n');
    for (std::size_t i = 0; i + 1 < lines.size(); ++i) // the last piece has no newline: incomplete
    {
      CaptureRangeRow row;
      if (ParseCaptureRangeRow(lines[i], row))
      {
        byIndex.emplace(row.index, row);
      }
    }
  }
  std::vector<CaptureRangeRow> rows;
  for (auto & kv : byIndex)
  {
    rows.push_back(kv.second);
  }
  return rows;
}

std::string
FormatCaptureRangeTable(const CaptureRangeOptions & options, const std::vector<CaptureRangeRow> & rows,
                        double successMm, const std::string & title)
{
  const std::size_t nl = options.levels.size();
  const std::size_t nf = options.fieldsOfView.size();
  const std::size_t nm = options.measures.size();
  struct Cell
  {
    unsigned int        successes{ 0 };
    unsigned int        finished{ 0 };
    std::vector<double> successErrors; // mean corner errors of the successful rows
    unsigned int        qaRows{ 0 };
    unsigned int        flaggedFailures{ 0 }; // failures with a suspect (or error) verdict
    unsigned int        qaFailures{ 0 };
    unsigned int        flaggedSuccesses{ 0 }; // successes with a suspect verdict
  };
  bool anyQa = false;
  // cells[m][l][f]
  std::vector<std::vector<std::vector<Cell>>> cells(nm, std::vector<std::vector<Cell>>(nl, std::vector<Cell>(nf)));
  const auto                                  plan = PlanRows(options);
  for (const auto & row : rows)
  {
    if (row.index >= plan.size())
    {
      continue;
    }
    const auto & p = plan[row.index];
    auto &       c = cells[p.measure][p.level][p.fov];
    c.finished += 1;
    if (row.success)
    {
      c.successes += 1;
      c.successErrors.push_back(row.errorMean);
    }
    if (row.hasQa)
    {
      anyQa = true;
      c.qaRows += 1;
      const bool flagged = row.qaVerdict != "pass";
      c.qaFailures += row.success ? 0 : 1;
      c.flaggedFailures += (!row.success && flagged) ? 1 : 0;
      c.flaggedSuccesses += (row.success && flagged) ? 1 : 0;
    }
  }
  std::ostringstream os;
  os << "# " << title << "\n\n";
  os << "Successful recoveries out of N = " << options.starts
     << " random starts per cell (the same starts for every measure and field of view). A start perturbs the truth "
        "by a rotation of L degrees about a random axis and a translation of L mm in a random direction (seed "
     << options.seed << "). Success: mean error at the 8 corners of the moving volume below " << Number(successMm)
     << " mm" << (options.successMm > 0.0 ? " (--success-mm)" : " (auto from the moving voxel size)")
     << ". Fields of view (in-plane, about each image's centre):";
  for (std::size_t f = 0; f < nf; ++f)
  {
    const auto & fov = options.fieldsOfView[f];
    os << ' ' << fov.label << " = "
       << (fov.widthMm > 0.0 ? Number(fov.widthMm) + " mm" : Number(100.0 * fov.fraction) + "%")
       << (f + 1 < nf ? "," : ".");
  }
  os << " Registration schedule " << ScheduleName(options.registration) << ": pyramid "
     << Json::FormatNumbers(options.registration.levels, "/") << " mm, final step "
     << Number(options.registration.levels.back()) << "/" << Number(options.registration.finalStepDivisor)
     << " mm. ECC is the entropy correlation coefficient, NCC the normalised cross correlation. Which one is the "
        "paper's \"Correlation\" row: its text calls the row ECC (\"Curiously ECC presented better success rates "
        "than MI\"), but ECC = 2 - 2/NMI is a monotone function of NMI, so on the same histogram it takes every "
        "hill-climbing step NMI takes (the ECC and NMI rows here are equal), while the paper's row differs from its "
        "NMI row (CT, 30 mm 30 deg, TF1: 39 against 50). NCC, the fourth cost function of the paper's "
        "introduction, assumes a linear relation between the intensities, which CT or PET and MR do not have: on "
        "the RIRE-like phantoms it recovers none of the starts, while the paper's row recovers most of them. "
        "Neither reading reproduces the row; it is most likely an ECC computed on another histogram (the paper "
        "gives no details). Both are given.\n\n";
  // One table: a header, then a row per measure with a cell per level and field of view.
  auto table = [&](const std::function<std::string(const Cell &)> & cellText) {
    os << "| Measure |";
    for (std::size_t l = 0; l < nl; ++l)
    {
      for (std::size_t f = 0; f < nf; ++f)
      {
        os << ' ' << Number(options.levels[l]) << "mm " << Number(options.levels[l]) << "° "
           << options.fieldsOfView[f].label << " |";
      }
    }
    os << "\n|---|";
    for (std::size_t i = 0; i < nl * nf; ++i)
    {
      os << "---:|";
    }
    os << '\n';
    for (std::size_t m = 0; m < nm; ++m)
    {
      os << "| " << CaptureMeasureLabel(options.measures[m]) << " |";
      for (std::size_t l = 0; l < nl; ++l)
      {
        for (std::size_t f = 0; f < nf; ++f)
        {
          os << ' ' << cellText(cells[m][l][f]) << " |";
        }
      }
      os << '\n';
    }
  };
  bool incomplete = false;
  table([&](const Cell & c) {
    if (c.finished == options.starts)
    {
      return std::to_string(c.successes);
    }
    incomplete = true;
    return std::to_string(c.successes) + " (" + std::to_string(c.finished) + " run)";
  });
  if (incomplete)
  {
    os << "\nCells marked '(k run)' are incomplete: only k of the " << options.starts << " starts have finished.\n";
  }
  os << "\n## Accuracy of the successful registrations\n\n"
        "Median of the mean corner error (mm) over the successful registrations of each cell ('-' where none "
        "succeeded). A count above says whether a measure captured the truth; this says how close its optimum lies "
        "to it, which the success threshold hides.\n\n";
  table([](const Cell & c) {
    if (c.successErrors.empty())
    {
      return std::string("-");
    }
    auto       e = c.successErrors;
    const auto n = e.size();
    const auto middle = e.begin() + static_cast<std::ptrdiff_t>(n / 2);
    std::nth_element(e.begin(), middle, e.end());
    double median = *middle;
    if (n % 2 == 0)
    {
      median = 0.5 * (median + *std::max_element(e.begin(), middle));
    }
    std::ostringstream text;
    text << std::fixed << std::setprecision(2) << median;
    return text.str();
  });
  if (anyQa)
  {
    unsigned int failures = 0;
    unsigned int flaggedFailures = 0;
    unsigned int successes = 0;
    unsigned int flaggedSuccesses = 0;
    for (const auto & byMeasure : cells)
    {
      for (const auto & byLevel : byMeasure)
      {
        for (const auto & c : byLevel)
        {
          failures += c.qaFailures;
          flaggedFailures += c.flaggedFailures;
          successes += c.qaRows - c.qaFailures;
          flaggedSuccesses += c.flaggedSuccesses;
        }
      }
    }
    os << "\n## QA verdict (--qa)\n\n"
          "The verdict without ground truth (short restarts from the result and from perturbed starts) against the "
          "truth's label. Each cell: failures flagged / failures, then successes flagged / successes. In all: "
       << flaggedFailures << " of " << failures << " failures flagged, " << flaggedSuccesses << " of " << successes
       << " successes flagged.\n\n";
    table([](const Cell & c) {
      return std::to_string(c.flaggedFailures) + "/" + std::to_string(c.qaFailures) + ", " +
             std::to_string(c.flaggedSuccesses) + "/" + std::to_string(c.qaRows - c.qaFailures);
    });
  }
  return os.str();
}

// ---------------------------------------------------------------------------------------------------------
// The study

namespace
{
/** The options record: refuse a directory holding another study; write it for a new one (not when merging). */
void
CheckCaptureOptionsRecord(const CaptureRangeOptions & options, const CaptureRangeSummary & summary)
{
  const std::string record = OptionsRecord(options, summary.successMm).Dump(2) + "\n";
  if (!fs::exists(summary.optionsPath))
  {
    if (!ReadCaptureRangeRows(options.outputDirectory).empty())
    {
      throw UsageError("tsallis capture-range: '" + options.outputDirectory +
                       "' has capture CSV files but no capture_options.json; refusing to mix studies");
    }
    if (!options.mergeOnly)
    {
      WriteTextFile(summary.optionsPath, record);
    }
    return;
  }
  CheckStudyRecord("tsallis capture-range", options.outputDirectory, summary.optionsPath, record);
}

std::string
CaptureTableTitle(const CaptureRangeOptions & options)
{
  return "Capture range: " +
         (options.movingPath.empty() ? std::string("moving") : fs::path(options.movingPath).filename().string()) +
         " to " + (options.fixedPath.empty() ? std::string("fixed") : fs::path(options.fixedPath).filename().string());
}

/** The complete rows of a capture CSV text (as FormatCaptureRangeRow writes them): the header and lines that are not
 * rows are left out. */
std::vector<std::string>
CompleteCaptureRows(const std::string & text)
{
  std::vector<std::string> rows;
  const auto               lines = Split(text, '\n');
  for (std::size_t i = 0; i < lines.size(); ++i)
  {
    CaptureRangeRow row;
    const bool header = i == 0 && (lines[i] == CaptureRangeCsvHeader(false) || lines[i] == CaptureRangeCsvHeader(true));
    if (!lines[i].empty() && !header && ParseCaptureRangeRow(lines[i], row))
    {
      rows.push_back(FormatCaptureRangeRow(row));
    }
  }
  return rows;
}

/** The indices (as text) of the rows in any CSV of the study's directory; throws UsageError for a row that is not
 * one of this study's. */
std::set<std::string>
DoneCaptureRows(const CaptureRangeOptions & options, const std::vector<PlannedRow> & plan)
{
  std::set<std::string> done;
  for (const auto & row : ReadCaptureRangeRows(options.outputDirectory))
  {
    if (row.index >= plan.size())
    {
      throw UsageError("tsallis capture-range: '" + options.outputDirectory + "' has row " + std::to_string(row.index) +
                       " beyond this study's " + std::to_string(plan.size()) + " rows");
    }
    const auto & p = plan[row.index];
    if (row.measure != options.measures[p.measure] || row.fov != options.fieldsOfView[p.fov].label ||
        row.level != options.levels[p.level] || row.start != p.start)
    {
      throw UsageError("tsallis capture-range: row " + std::to_string(row.index) + " of '" + options.outputDirectory +
                       "' does not match this study's layout");
    }
    done.insert(std::to_string(row.index));
  }
  return done;
}

/** This shard's rows, start by start (every level, field of view and measure of start 0, then of start 1, ...): an
 * interrupted study then holds the same number of starts in every cell, so its partial table is already balanced.
 * The row indices, and so resuming, do not depend on this order. */
std::vector<PlannedRow>
ShardRows(const CaptureRangeOptions & options, const std::vector<PlannedRow> & plan)
{
  std::vector<PlannedRow> rows;
  for (const auto & p : plan)
  {
    if (p.index % options.shardCount == options.shardIndex)
    {
      rows.push_back(p);
    }
  }
  std::stable_sort(rows.begin(), rows.end(), [](const PlannedRow & a, const PlannedRow & b) {
    return std::tie(a.start, a.level, a.fov, a.measure) < std::tie(b.start, b.level, b.fov, b.measure);
  });
  return rows;
}

/** The images truncated to one field of view, kept by a worker for its next rows (each worker has its own copies:
 * registrations running at once do not share an input image). */
struct TruncatedImages
{
  std::size_t               fov{ static_cast<std::size_t>(-1) };
  CaptureImageType::Pointer fixed;
  CaptureImageType::Pointer moving;
};

/** One registration of the study. A registration that throws gives a row with the error as its status. */
CaptureRangeRow
RunCaptureRow(const CaptureImageType * fixed, const CaptureImageType * moving, const CaptureTransformType * truth,
              const CaptureRangeOptions & options, double successMm, const PlannedRow & p, const CaptureStart & start,
              TruncatedImages & images)
{
  CaptureRangeRow row;
  row.index = p.index;
  row.preset = ScheduleName(options.registration);
  row.measure = options.measures[p.measure];
  row.q = QOf(row.measure);
  row.fov = options.fieldsOfView[p.fov].label;
  row.fovSpec = options.fieldsOfView[p.fov].Text();
  row.level = options.levels[p.level];
  row.start = p.start;
  row.startParameters = start.parameters;
  try
  {
    row.startErrorMean = CornerErrorsBetweenTransforms(truth, start.transform, moving).mean;
    if (images.fov != p.fov)
    {
      images.fixed = TruncateInPlane(fixed, options.fieldsOfView[p.fov]);
      images.moving = TruncateInPlane(moving, options.fieldsOfView[p.fov]);
      images.fov = p.fov;
    }
    RegistrationOptions r = options.registration;
    r.metric = row.measure;
    r.qGiven = false;
    r.transform = "euler";
    r.progress = nullptr;
    const auto   result = RegisterImages<3>(images.fixed, images.moving, r, start.transform.GetPointer());
    const auto * resultTransform = dynamic_cast<const CaptureTransformType *>(result.transform.GetPointer());
    const auto   errors = CornerErrorsBetweenTransforms(truth, resultTransform, moving);
    row.finalParameters = result.parameters;
    row.errorMean = errors.mean;
    row.errorMax = errors.max;
    row.success = errors.mean < successMm;
    row.metricEvaluations = result.metricEvaluations;
    row.seconds = result.seconds;
    row.status = "ok";
    if (options.quality.enabled)
    {
      row.hasQa = true;
      const auto qa = CheckRegistration<3>(images.fixed, r, result, options.quality);
      row.qaVerdict = qa.verdict;
      row.qaSpreadMm = qa.spreadMm;
      row.qaGap = qa.similarityGap;
      row.qaDriftMm = std::isfinite(qa.referenceDriftMm) ? qa.referenceDriftMm : -1.0;
      row.qaDisagreements = qa.disagreements;
      row.qaBetter = qa.betterRestarts;
      row.qaSeconds = qa.seconds;
      row.qaDistancesMm = qa.distancesMm;
      row.qaGaps = qa.gaps;
    }
  }
  catch (const itk::ExceptionObject & e)
  {
    row.finalParameters.clear();
    row.success = false;
    row.status = "error: " + ExceptionText(e);
  }
  catch (const std::exception & e)
  {
    row.finalParameters.clear();
    row.success = false;
    row.status = std::string("error: ") + OneLine(e.what());
  }
  if (options.quality.enabled && row.status != "ok")
  {
    // A registration that throws says so itself: no verdict is needed.
    row.hasQa = true;
    row.qaVerdict = "error";
    row.qaSpreadMm = row.qaGap = row.qaDriftMm = row.qaSeconds = 0.0;
    row.qaDisagreements = row.qaBetter = 0;
  }
  return row;
}

/** What a progress line says about a row: "nmi TF1 10mm start 3: 1.23 mm ok (4.56 s)". */
std::string
CaptureProgressText(const CaptureRangeRow & row)
{
  std::ostringstream line;
  line << row.measure << ' ' << row.fov << ' ' << Number(row.level) << "mm start " << row.start << ": ";
  if (row.status == "ok")
  {
    line << std::fixed << std::setprecision(2) << row.errorMean << " mm " << (row.success ? "ok" : "FAIL") << " ("
         << row.seconds << " s)";
    if (row.hasQa)
    {
      line << ", QA " << row.qaVerdict << " (spread " << row.qaSpreadMm << " mm, " << row.qaSeconds << " s)";
    }
  }
  else
  {
    line << row.status;
  }
  return line.str();
}
} // namespace

CaptureRangeSummary
RunCaptureRangeStudy(const CaptureImageType * fixed, const CaptureImageType * moving,
                     const CaptureTransformType * truth, const CaptureRangeOptions & options, std::ostream * progress)
{
  VerifyCaptureRangeOptions(options);
  if (fixed == nullptr || moving == nullptr)
  {
    throw std::invalid_argument("capture range: both images are needed");
  }
  AsMatrixOffset(truth);
  CaptureRangeSummary summary;
  summary.successMm = options.successMm > 0.0 ? options.successMm : AutoCaptureSuccessThreshold(moving);
  const fs::path dir(options.outputDirectory);
  CreateDirectories(dir.string());
  summary.optionsPath = (dir / "capture_options.json").string();
  summary.csvPath = (dir / ShardCsvName(options)).string();
  summary.tablePath = (dir / "capture_table.md").string();
  CheckCaptureOptionsRecord(options, summary);
  const auto plan = PlanRows(options);
  summary.total = plan.size();
  if (options.mergeOnly)
  {
    const auto rows = ReadCaptureRangeRows(dir.string());
    WriteTextFile(summary.tablePath,
                  FormatCaptureRangeTable(options, rows, summary.successMm, CaptureTableTitle(options)));
    return summary;
  }

  StudyRunnerSettings settings;
  settings.csvPath = summary.csvPath;
  settings.csvHeader = CaptureRangeCsvHeader(options.quality.enabled);
  settings.jobs = options.jobs;
  settings.threads = options.threads;
  settings.singleThreadedJobs = true; // so that a row does not depend on the load
  if (progress != nullptr && !options.quiet)
  {
    settings.log = [progress](const std::string & line) { *progress << line + "\n" << std::flush; };
  }
  StudyRunner runner(settings);
  // This shard's file without a partial line, then the rows already done in any CSV of DIR.
  runner.LoadCsv(CompleteCaptureRows);
  StudyPlan study;
  study.done = DoneCaptureRows(options, plan);
  const auto shard = ShardRows(options, plan);
  for (const auto & p : shard)
  {
    study.jobs.push_back({ std::to_string(p.index) });
  }
  // The starts (cheap; computed once).
  const auto                             fixedCentre = CaptureImageCentre(fixed);
  std::vector<std::vector<CaptureStart>> starts(options.levels.size());
  for (std::size_t l = 0; l < options.levels.size(); ++l)
  {
    for (unsigned int s = 0; s < options.starts; ++s)
    {
      starts[l].push_back(DrawCaptureStart(truth, fixedCentre, options.levels[l], s, options.seed));
    }
  }
  std::vector<TruncatedImages> images(options.jobs);
  const auto                   run = runner.Run(study, [&](const StudyJob & job) {
    const auto &          p = shard[job.index];
    const CaptureRangeRow row =
      RunCaptureRow(fixed, moving, truth, options, summary.successMm, p, starts[p.level][p.start], images[job.worker]);
    runner.Record(
      FormatCaptureRangeRow(row), CaptureProgressText(row), [&]() { summary.failed += row.status == "ok" ? 0 : 1; });
  });
  summary.shardRows = run.rows;
  summary.alreadyDone = run.alreadyDone;
  summary.performed = run.recorded;
  summary.seconds = run.seconds;

  const auto rows = ReadCaptureRangeRows(dir.string());
  WriteTextFile(summary.tablePath,
                FormatCaptureRangeTable(options, rows, summary.successMm, CaptureTableTitle(options)));
  return summary;
}

} // namespace tsallis
