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
#include "tsallisClinical.h"
#include "tsallisFigureLayouts.h"

#include "tsallisStudyRunner.h"
#include "tsallisText.h"

#include "itkEuler3DTransform.h"
#include "itkHillClimbingOptimizerv4.h"
#include "itkIdentityTransform.h"
#include "itkMultiResolutionHillClimbingRegistration.h"
#include "itkTsallisMetricFactory.h"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <map>
#include <set>
#include <sstream>

namespace tsallis
{
namespace fs = std::filesystem;

namespace
{
std::string
Number(double v, int precision = 4)
{
  if (!std::isfinite(v))
  {
    return "nan";
  }
  std::ostringstream os;
  os << std::fixed << std::setprecision(precision) << v;
  return os.str();
}

std::string
Upper(std::string s)
{
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
  return s;
}

std::string
FileStem(const std::string & path)
{
  std::string name = fs::path(path).filename().string();
  for (const char * ext : { ".nii.gz", ".nii", ".mhd", ".mha", ".nrrd", ".nhdr", ".gz" })
  {
    const std::string e = ext;
    if (name.size() > e.size() && name.compare(name.size() - e.size(), e.size(), e) == 0)
    {
      return name.substr(0, name.size() - e.size());
    }
  }
  return fs::path(name).stem().string();
}

bool
EndsWith(const std::string & s, const std::string & suffix)
{
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// RIRE "From"/"To" names and patient number of a pair.
void
RireNames(const ClinicalPair & pair, std::string & from, std::string & to, std::string & patient)
{
  const auto u = pair.modality.find('_');
  from = Upper(u == std::string::npos ? pair.modality : pair.modality.substr(0, u));
  to = u == std::string::npos ? std::string("MR_T1") : Upper(pair.modality.substr(u + 1));
  const std::string rectified = "_RECTIFIED";
  if (EndsWith(to, rectified))
  {
    to = to.substr(0, to.size() - rectified.size()) + "-rectified";
  }
  std::string digits;
  for (char c : pair.patient)
  {
    if (std::isdigit(static_cast<unsigned char>(c)))
    {
      digits += c;
    }
  }
  patient = digits.empty() ? pair.patient : digits;
}

std::string
Today()
{
  const std::time_t t = std::time(nullptr);
  std::tm           tm{};
  localtime_r(&t, &tm);
  char buffer[32];
  std::strftime(buffer, sizeof(buffer), "%Y-%m-%d %H:%M:%S", &tm);
  return buffer;
}
} // namespace

std::string
SafeName(const std::string & label)
{
  std::string out;
  for (char c : label)
  {
    if (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '_')
    {
      out += c;
    }
    else if (c == ':')
    {
      continue;
    }
    else
    {
      out += '_';
    }
  }
  return out.empty() ? std::string("_") : out;
}

// -------------------------------------------------------------------------------------------------------------
// Manifest

std::vector<ClinicalPair>
ParseClinicalManifest(const std::string & text, const std::string & sourceName, const std::string & baseDirectory)
{
  std::istringstream        in(text);
  std::string               line;
  std::size_t               lineNumber = 0;
  std::vector<std::string>  header;
  std::vector<ClinicalPair> pairs;
  std::set<std::string>     seen;
  const auto                resolve = [&baseDirectory](const std::string & p) {
    if (p.empty() || baseDirectory.empty() || fs::path(p).is_absolute())
    {
      return p;
    }
    return (fs::path(baseDirectory) / p).lexically_normal().string();
  };
  const auto fail = [&](const std::string & message) {
    throw InputError(sourceName + " line " + std::to_string(lineNumber) + ": " + message);
  };
  while (std::getline(in, line))
  {
    ++lineNumber;
    const std::string trimmed = Trim(line);
    if (trimmed.empty() || trimmed[0] == '#')
    {
      continue;
    }
    auto fields = SplitCsvLine(trimmed);
    for (auto & f : fields)
    {
      f = Trim(f);
    }
    if (header.empty())
    {
      header = fields;
      const bool good = (header.size() == 4 || header.size() == 5) && header[0] == "patient" && header[1] == "fixed" &&
                        header[2] == "moving" && header[3] == "gold" && (header.size() == 4 || header[4] == "modality");
      if (!good)
      {
        fail("the header must be 'patient,fixed,moving,gold' or 'patient,fixed,moving,gold,modality', not '" + trimmed +
             "'");
      }
      continue;
    }
    if (fields.size() != header.size())
    {
      fail("expected " + std::to_string(header.size()) + " columns, found " + std::to_string(fields.size()));
    }
    ClinicalPair pair;
    pair.line = lineNumber;
    pair.patient = fields[0];
    pair.fixed = resolve(fields[1]);
    pair.moving = resolve(fields[2]);
    pair.gold = resolve(fields[3]);
    pair.modality = header.size() == 5 ? fields[4] : std::string();
    if (pair.patient.empty() || fields[1].empty() || fields[2].empty())
    {
      fail("patient, fixed and moving must not be empty");
    }
    if (pair.modality.empty())
    {
      pair.modality = FileStem(pair.moving);
    }
    if (!seen.insert(pair.patient + "\n" + pair.modality).second)
    {
      fail("patient '" + pair.patient + "' already has a pair '" + pair.modality +
           "' (give a distinct modality column)");
    }
    pairs.push_back(pair);
  }
  if (header.empty())
  {
    throw InputError(sourceName + ": empty manifest (expected the header 'patient,fixed,moving,gold[,modality]')");
  }
  if (pairs.empty())
  {
    throw InputError(sourceName + ": the manifest lists no pair");
  }
  return pairs;
}

std::vector<ClinicalPair>
ReadClinicalManifest(const std::string & path)
{
  if (!fs::is_regular_file(path))
  {
    throw InputError("cannot read the manifest '" + path +
                     "': " + (fs::exists(path) ? "it is not a regular file" : "no such file"));
  }
  return ParseClinicalManifest(ReadTextFile(path), path, fs::path(path).parent_path().string());
}

std::string
FormatClinicalManifest(const std::vector<ClinicalPair> & pairs)
{
  std::string out = "patient,fixed,moving,gold,modality\n";
  for (const auto & p : pairs)
  {
    out += CsvField(p.patient) + ',' + CsvField(p.fixed) + ',' + CsvField(p.moving) + ',' + CsvField(p.gold) + ',' +
           CsvField(p.modality) + '\n';
  }
  return out;
}

namespace
{
// The image of a RIRE modality directory: a .mhd, else a single other image file, else the directory (DICOM).
std::string
FindModalityImage(const fs::path & directory)
{
  std::vector<std::string> mhd;
  std::vector<std::string> other;
  for (const auto & entry : fs::directory_iterator(directory))
  {
    if (!entry.is_regular_file())
    {
      continue;
    }
    const std::string name = entry.path().filename().string();
    if (EndsWith(name, ".mhd") || EndsWith(name, ".mha"))
    {
      mhd.push_back(entry.path().string());
    }
    else if (EndsWith(name, ".nii") || EndsWith(name, ".nii.gz") || EndsWith(name, ".nrrd"))
    {
      other.push_back(entry.path().string());
    }
  }
  std::sort(mhd.begin(), mhd.end());
  std::sort(other.begin(), other.end());
  if (!mhd.empty())
  {
    return mhd.front();
  }
  if (!other.empty())
  {
    return other.front();
  }
  return directory.string(); // a DICOM series, checked when read
}
} // namespace

std::vector<ClinicalPair>
ScanRireDirectory(const std::string & directory, const std::vector<std::string> & fixedModalities,
                  const std::vector<std::string> & movingModalities)
{
  if (!fs::is_directory(directory))
  {
    throw InputError("cannot read the RIRE directory '" + directory + "': not a directory");
  }
  std::vector<fs::path> patients;
  for (const auto & entry : fs::directory_iterator(directory))
  {
    const std::string name = entry.path().filename().string();
    if (entry.is_directory() && (name.rfind("patient", 0) == 0 || name.rfind("training", 0) == 0))
    {
      patients.push_back(entry.path());
    }
  }
  std::sort(patients.begin(), patients.end());
  std::vector<ClinicalPair> pairs;
  for (const auto & patient : patients)
  {
    for (const auto & f : fixedModalities)
    {
      if (!fs::is_directory(patient / f))
      {
        continue;
      }
      for (const auto & m : movingModalities)
      {
        if (!fs::is_directory(patient / m))
        {
          continue;
        }
        ClinicalPair pair;
        pair.patient = patient.filename().string();
        pair.fixed = FindModalityImage(patient / f);
        pair.moving = FindModalityImage(patient / m);
        pair.modality = m + "_" + f;
        for (const auto & dir : { patient, patient / "gold" })
        {
          for (const char * suffix : { ".standard", ".txt", "_rire.txt" })
          {
            const fs::path candidate = dir / (m + "_" + f + suffix);
            if (pair.gold.empty() && fs::is_regular_file(candidate))
            {
              pair.gold = candidate.string();
            }
          }
        }
        pairs.push_back(pair);
      }
    }
  }
  if (pairs.empty())
  {
    throw InputError("the RIRE directory '" + directory +
                     "' has no patient_*/ (or training_*/) directory with a fixed and a moving modality directory");
  }
  return pairs;
}

std::vector<ClinicalPair>
PairsForPhantomDirectory(const std::string & directory, const std::string & patient)
{
  std::vector<ClinicalPair> pairs;
  for (const char * m : { "ct", "pet" })
  {
    ClinicalPair pair;
    pair.patient = patient;
    pair.fixed = (fs::path(directory) / "mr.nii.gz").string();
    pair.moving = (fs::path(directory) / (std::string(m) + ".nii.gz")).string();
    pair.gold = (fs::path(directory) / (std::string(m) + "_truth.tfm")).string();
    pair.modality = std::string(m) + "_mr";
    pairs.push_back(pair);
  }
  return pairs;
}

std::vector<std::string>
ParseMeasureList(const std::string & text)
{
  std::vector<std::string> measures;
  std::istringstream       in(text);
  std::string              item;
  while (std::getline(in, item, ','))
  {
    item = Trim(item);
    if (item.empty())
    {
      throw std::invalid_argument("--measures needs a comma-separated list of measures, got '" + text + "'");
    }
    RegistrationOptions options;
    options.metric = item;
    VerifyRegistrationOptions(options);
    if (std::find(measures.begin(), measures.end(), item) == measures.end())
    {
      measures.push_back(item);
    }
  }
  if (measures.empty())
  {
    throw std::invalid_argument("--measures needs at least one measure");
  }
  return measures;
}

// -------------------------------------------------------------------------------------------------------------
// Registration with per-iteration tracking

RegistrationResult
RegisterImagesTracked(const itk::Image<float, 3> * fixed, const itk::Image<float, 3> * moving,
                      const RegistrationOptions & options, std::vector<TrackPoint> * track)
{
  RegistrationOptions tracked = options;
  if (track != nullptr)
  {
    tracked.iterationProgress = [track](unsigned int level, std::size_t iteration, double value) {
      TrackPoint p;
      p.level = level;
      p.iteration = iteration;
      p.value = value;
      track->push_back(p);
    };
  }
  return RegisterImages<3>(fixed, moving, tracked, nullptr);
}

namespace
{
itk::Point<double, 3>
GeometricCentre(const itk::ImageBase<3> * image)
{
  const auto                      region = image->GetLargestPossibleRegion();
  itk::ContinuousIndex<double, 3> index;
  for (unsigned int d = 0; d < 3; ++d)
  {
    index[d] = region.GetIndex()[d] + (static_cast<double>(region.GetSize()[d]) - 1.0) / 2.0;
  }
  itk::Point<double, 3> p;
  image->TransformContinuousIndexToPhysicalPoint(index, p);
  return p;
}
} // namespace

itk::Transform<double, 3, 3>::Pointer
CentresAlignedTransform(const itk::ImageBase<3> * fixed, const itk::ImageBase<3> * moving)
{
  auto       t = itk::Euler3DTransform<double>::New();
  const auto cf = GeometricCentre(fixed);
  const auto cm = GeometricCentre(moving);
  t->SetCenter(cf);
  itk::Euler3DTransform<double>::OutputVectorType translation;
  for (unsigned int d = 0; d < 3; ++d)
  {
    translation[d] = cm[d] - cf[d];
  }
  t->SetTranslation(translation);
  return t.GetPointer();
}

void
MakeOrthogonalViews(const itk::Image<float, 3> * fixed, const itk::Image<float, 3> * moving,
                    const itk::TransformBase * fixedToMoving, OrthogonalViews & fixedViews,
                    OrthogonalViews & movingViews, unsigned int maxSize)
{
  using ImageType = itk::Image<float, 3>;
  const auto            corners = RireCornerPoints(fixed);
  itk::Point<double, 3> lo = corners[0];
  itk::Point<double, 3> hi = corners[0];
  double minSpacing = std::min({ fixed->GetSpacing()[0], fixed->GetSpacing()[1], fixed->GetSpacing()[2] });
  for (const auto & c : corners)
  {
    for (unsigned int d = 0; d < 3; ++d)
    {
      lo[d] = std::min(lo[d], c[d]);
      hi[d] = std::max(hi[d], c[d]);
    }
  }
  double extent = 0.0;
  for (unsigned int d = 0; d < 3; ++d)
  {
    extent = std::max(extent, hi[d] - lo[d]);
  }
  // One spacing in every direction: a view's pixel aspect is its physical aspect.
  const double        spacing = std::max(minSpacing, extent / std::max(1u, maxSize - 1));
  auto                reference = ImageType::New();
  ImageType::SizeType size;
  for (unsigned int d = 0; d < 3; ++d)
  {
    size[d] = static_cast<itk::SizeValueType>(std::floor((hi[d] - lo[d]) / spacing)) + 1;
  }
  reference->SetRegions(ImageType::RegionType(size));
  reference->SetOrigin(lo);
  ImageType::SpacingType s;
  s.Fill(spacing);
  reference->SetSpacing(s);
  reference->Allocate(true);
  auto               identity = itk::IdentityTransform<double, 3>::New();
  const auto         f = ResampleMovingImage<3>(reference, fixed, identity);
  const auto         m = ResampleMovingImage<3>(reference, moving, fixedToMoving);
  const unsigned int nx = size[0], ny = size[1], nz = size[2];
  const auto         fill = [&](const ImageType * image, OrthogonalViews & views) {
    const auto at = [&](unsigned int i, unsigned int j, unsigned int k) {
      return image->GetPixel({ { static_cast<itk::IndexValueType>(i),
                                 static_cast<itk::IndexValueType>(j),
                                 static_cast<itk::IndexValueType>(k) } });
    };
    const unsigned int widths[3] = { nx, nx, ny };
    const unsigned int heights[3] = { ny, nz, nz };
    for (unsigned int v = 0; v < 3; ++v)
    {
      views[v].Width = widths[v];
      views[v].Height = heights[v];
      views[v].Values.assign(static_cast<std::size_t>(widths[v]) * heights[v], 0.0f);
    }
    // Through the centre voxel (nx / 2, ny / 2, nz / 2) of the display grid, superior (largest z) at the top of
    // the coronal and sagittal views.
    for (unsigned int j = 0; j < ny; ++j)
    {
      for (unsigned int i = 0; i < nx; ++i)
      {
        views[0].Values[i + j * nx] = at(i, j, nz / 2);
      }
    }
    for (unsigned int k = 0; k < nz; ++k)
    {
      for (unsigned int i = 0; i < nx; ++i)
      {
        views[1].Values[i + (nz - 1 - k) * nx] = at(i, ny / 2, k);
      }
      for (unsigned int j = 0; j < ny; ++j)
      {
        views[2].Values[j + (nz - 1 - k) * ny] = at(nx / 2, j, k);
      }
    }
  };
  fill(f, fixedViews);
  fill(m, movingViews);
}

// -------------------------------------------------------------------------------------------------------------
// Rows, tables

namespace
{
const std::vector<std::string> &
CsvColumns()
{
  static const std::vector<std::string> columns = {
    "patient",    "pair",          "measure",      "status",      "has_gold",
    "mean_mm",    "median_mm",     "max_mm",       "corner1_mm",  "corner2_mm",
    "corner3_mm", "corner4_mm",    "corner5_mm",   "corner6_mm",  "corner7_mm",
    "corner8_mm", "start_mean_mm", "start_max_mm", "final_value", "metric_evaluations",
    "iterations", "seconds",       "rire_file",    "transform",   "message",
    "preset"
  };
  return columns;
}

/** A count of a row read back: a whole number from 0 to 2^53 (a NaN cast to std::size_t was found by the study fuzz
 * harness). */
std::size_t
ParseCount(const std::string & text, const std::string & column, const std::string & where)
{
  double v = 0.0;
  if (!ParseWholeNumber(text, 9007199254740992.0, v))
  {
    throw InputError(where + ": the " + column + " '" + text + "' is not a whole number from 0 to 2^53");
  }
  return static_cast<std::size_t>(v);
}

double
ParseDouble(const std::string & text, const std::string & where)
{
  if (text == "nan" || text.empty())
  {
    return std::numeric_limits<double>::quiet_NaN();
  }
  char *       end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0')
  {
    throw InputError(where + ": '" + text + "' is not a number");
  }
  return v;
}
} // namespace

std::string
ClinicalCsvHeader(bool qa)
{
  std::string out;
  for (const auto & c : CsvColumns())
  {
    out += (out.empty() ? "" : ",") + c;
  }
  return out + (qa ? ",qa_verdict,qa_spread_mm,qa_gap,qa_seconds" : "");
}

std::string
FormatClinicalCsvRow(const ClinicalRow & r)
{
  std::vector<std::string> f;
  f.push_back(CsvField(r.patient));
  f.push_back(CsvField(r.pair));
  f.push_back(CsvField(r.measure));
  f.push_back(r.status);
  f.push_back(r.hasGold ? "1" : "0");
  const bool e = r.hasGold && r.status == "ok";
  f.push_back(e ? Number(r.errors.mean) : "nan");
  f.push_back(e ? Number(r.errors.median) : "nan");
  f.push_back(e ? Number(r.errors.max) : "nan");
  for (double c : r.errors.perCorner)
  {
    f.push_back(e ? Number(c) : "nan");
  }
  f.push_back(r.hasGold ? Number(r.startErrors.mean) : "nan");
  f.push_back(r.hasGold ? Number(r.startErrors.max) : "nan");
  f.push_back(Json::FormatNumber(r.finalValue));
  f.push_back(std::to_string(r.metricEvaluations));
  f.push_back(std::to_string(r.iterations));
  f.push_back(Number(r.seconds, 2));
  f.push_back(CsvField(r.rireFile));
  f.push_back(CsvField(r.transform));
  f.push_back(CsvField(r.message));
  f.push_back(CsvField(r.preset));
  if (r.hasQa)
  {
    f.push_back(r.qaVerdict);
    f.push_back(Number(r.qaSpreadMm));
    f.push_back(Number(r.qaGap));
    f.push_back(Number(r.qaSeconds, 2));
  }
  std::string out;
  for (std::size_t i = 0; i < f.size(); ++i)
  {
    out += (i ? "," : "") + f[i];
  }
  return out;
}

std::vector<ClinicalRow>
ParseClinicalCsv(const std::string & text, const std::string & sourceName)
{
  std::istringstream       in(text);
  std::string              line;
  std::vector<ClinicalRow> rows;
  std::size_t              lineNumber = 0;
  bool                     header = false;
  bool                     qa = false;
  while (std::getline(in, line))
  {
    ++lineNumber;
    if (Trim(line).empty())
    {
      continue;
    }
    const std::string where = sourceName + " line " + std::to_string(lineNumber);
    if (!header)
    {
      qa = Trim(line) == ClinicalCsvHeader(true);
      if (!qa && Trim(line) != ClinicalCsvHeader(false))
      {
        throw InputError(where + ": not a clinical table (unexpected header)");
      }
      header = true;
      continue;
    }
    const auto        f = SplitCsvLine(line);
    const std::size_t columns = CsvColumns().size() + (qa ? 4 : 0);
    if (f.size() != columns)
    {
      throw InputError(where + ": expected " + std::to_string(columns) + " columns, found " + std::to_string(f.size()));
    }
    ClinicalRow r;
    r.patient = f[0];
    r.pair = f[1];
    r.measure = f[2];
    r.status = f[3];
    r.hasGold = f[4] == "1";
    r.errors.mean = ParseDouble(f[5], where);
    r.errors.median = ParseDouble(f[6], where);
    r.errors.max = ParseDouble(f[7], where);
    for (unsigned int c = 0; c < 8; ++c)
    {
      r.errors.perCorner[c] = ParseDouble(f[8 + c], where);
    }
    r.startErrors.mean = ParseDouble(f[16], where);
    r.startErrors.max = ParseDouble(f[17], where);
    r.finalValue = ParseDouble(f[18], where);
    r.metricEvaluations = ParseCount(f[19], "metric_evaluations", where);
    r.iterations = ParseCount(f[20], "iterations", where);
    r.seconds = ParseDouble(f[21], where);
    r.rireFile = f[22];
    r.transform = f[23];
    r.message = f[24];
    r.preset = f[25];
    if (qa)
    {
      r.hasQa = true;
      r.qaVerdict = f[26];
      if (r.qaVerdict != "pass" && r.qaVerdict != "suspect" && r.qaVerdict != "error")
      {
        throw InputError(where + ": '" + r.qaVerdict + "' is not a QA verdict");
      }
      r.qaSpreadMm = ParseDouble(f[27], where);
      r.qaGap = ParseDouble(f[28], where);
      r.qaSeconds = ParseDouble(f[29], where);
    }
    rows.push_back(r);
  }
  return rows;
}

std::vector<ClinicalSummary>
SummariseClinicalRows(const std::vector<ClinicalRow> & rows)
{
  std::vector<ClinicalSummary>                               summaries;
  std::map<std::pair<std::string, std::string>, std::size_t> index;
  std::vector<std::vector<double>>                           means, medians;
  for (const auto & r : rows)
  {
    const auto key = std::make_pair(r.measure, r.pair);
    auto       it = index.find(key);
    if (it == index.end())
    {
      it = index.emplace(key, summaries.size()).first;
      ClinicalSummary s;
      s.measure = r.measure;
      s.pair = r.pair;
      summaries.push_back(s);
      means.emplace_back();
      medians.emplace_back();
    }
    auto & s = summaries[it->second];
    if (r.status != "ok")
    {
      ++s.failures;
      continue;
    }
    if (!r.hasGold)
    {
      continue;
    }
    ++s.count;
    means[it->second].push_back(r.errors.mean);
    medians[it->second].push_back(r.errors.median);
    s.maxOfMax = std::max(s.maxOfMax, r.errors.max);
  }
  for (std::size_t i = 0; i < summaries.size(); ++i)
  {
    auto & s = summaries[i];
    if (s.count == 0)
    {
      s.meanOfMeans = s.medianOfMedians = s.maxOfMax = std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    double sum = 0.0;
    for (double v : means[i])
    {
      sum += v;
    }
    s.meanOfMeans = sum / static_cast<double>(means[i].size());
    auto m = medians[i];
    std::sort(m.begin(), m.end());
    const std::size_t n = m.size();
    s.medianOfMedians = n % 2 ? m[n / 2] : 0.5 * (m[n / 2 - 1] + m[n / 2]);
  }
  return summaries;
}

std::string
FormatClinicalMarkdown(const std::vector<ClinicalRow> & rows, const std::string & description)
{
  std::ostringstream os;
  os << "# Clinical experiment (RIRE protocol)\n\n";
  if (!description.empty())
  {
    os << description << "\n\n";
  }
  os << "Errors are distances (mm) between the registered and the gold-standard positions of the 8 corner voxel "
        "centres of the moving volume (RIRE). \"Start\" is the error of the starting estimate (centres aligned, no "
        "rotation).\n\n";
  os << "## Corner errors per pair and measure\n\n";
  os << "| Patient | Pair | Measure | Mean (mm) | Median (mm) | Max (mm) | Start mean (mm) | Time (s) | RIRE file |\n";
  os << "|---|---|---|---:|---:|---:|---:|---:|---|\n";
  for (const auto & r : rows)
  {
    const bool e = r.status == "ok" && r.hasGold;
    os << "| " << r.patient << " | " << r.pair << " | " << r.measure << " | "
       << (e ? Number(r.errors.mean, 2) : (r.status == "ok" ? "no gold" : "failed")) << " | "
       << (e ? Number(r.errors.median, 2) : "-") << " | " << (e ? Number(r.errors.max, 2) : "-") << " | "
       << (r.hasGold ? Number(r.startErrors.mean, 2) : "-") << " | " << Number(r.seconds, 1) << " | "
       << (r.rireFile.empty() ? "-" : "[" + fs::path(r.rireFile).filename().string() + "](" + r.rireFile + ")")
       << " |\n";
  }
  os << "\n## Summary per measure\n\n";
  os << "| Pair | Measure | n | Failed | Mean of means (mm) | Median of medians (mm) | Max (mm) |\n";
  os << "|---|---|---:|---:|---:|---:|---:|\n";
  for (const auto & s : SummariseClinicalRows(rows))
  {
    os << "| " << s.pair << " | " << s.measure << " | " << s.count << " | " << s.failures << " | "
       << (s.count ? Number(s.meanOfMeans, 2) : "-") << " | " << (s.count ? Number(s.medianOfMedians, 2) : "-") << " | "
       << (s.count ? Number(s.maxOfMax, 2) : "-") << " |\n";
  }
  if (std::any_of(rows.begin(), rows.end(), [](const ClinicalRow & r) { return r.hasQa; }))
  {
    os << "\n## QA verdict (--qa)\n\n"
          "The verdict without ground truth: short restarts from the result and from perturbed starts around it "
          "(spread: the farthest restart end, mm; gap: the best restart's relative value gain).\n\n";
    os << "| Patient | Pair | Measure | Mean (mm) | QA verdict | Spread (mm) | Gap | QA time (s) |\n";
    os << "|---|---|---|---:|---|---:|---:|---:|\n";
    for (const auto & r : rows)
    {
      if (!r.hasQa)
      {
        continue;
      }
      const bool e = r.status == "ok" && r.hasGold;
      os << "| " << r.patient << " | " << r.pair << " | " << r.measure << " | "
         << (e ? Number(r.errors.mean, 2) : (r.status == "ok" ? "no gold" : "failed")) << " | " << r.qaVerdict << " | "
         << Number(r.qaSpreadMm, 2) << " | " << Number(r.qaGap, 4) << " | " << Number(r.qaSeconds, 1) << " |\n";
    }
  }
  for (const auto & r : rows)
  {
    if (r.status != "ok")
    {
      os << "\nFailed: " << r.patient << " " << r.pair << " " << r.measure << ": " << r.message << "\n";
    }
  }
  return os.str();
}

// -------------------------------------------------------------------------------------------------------------
// The study

namespace
{
struct Gold
{
  bool                                  present{ false };
  itk::Transform<double, 3, 3>::Pointer transform; ///< fixed -> moving
  bool                                  isRire{ false };
  RireTransformation                    rire;
};

Gold
ReadGold(const std::string & path)
{
  Gold gold;
  if (path.empty())
  {
    return gold;
  }
  if (!fs::is_regular_file(path))
  {
    throw InputError("cannot read the gold standard '" + path + "': no such file");
  }
  gold.present = true;
  const std::string text = ReadTextFile(path);
  const bool        itkFile = text.rfind("#Insight Transform File", 0) == 0 || EndsWith(path, ".tfm") ||
                       EndsWith(path, ".h5") || EndsWith(path, ".hdf5") || EndsWith(path, ".mat");
  if (itkFile)
  {
    auto base = ReadTransform(path);
    gold.transform = dynamic_cast<itk::Transform<double, 3, 3> *>(base.GetPointer());
    if (gold.transform.IsNull())
    {
      throw InputError("the gold standard '" + path + "' is not a 3D transform");
    }
  }
  else
  {
    gold.isRire = true;
    gold.rire = ParseRireTransformation(text, path);
  }
  return gold;
}

CornerErrors
ErrorsAgainstGold(const Gold & gold, const itk::Transform<double, 3, 3> * fixedToMoving,
                  const itk::ImageBase<3> * moving)
{
  if (gold.isRire)
  {
    return CompareRireTransformations(MakeRireTransformation(fixedToMoving, moving), gold.rire);
  }
  return CornerErrorsBetweenTransforms(fixedToMoving, gold.transform, moving);
}

std::string
Key(const std::string & patient, const std::string & pair, const std::string & measure)
{
  return patient + "\n" + pair + "\n" + measure;
}

} // namespace

std::vector<TrackPoint>
ReadTrackingCsv(const std::string & path, std::size_t numberOfLevels)
{
  std::vector<TrackPoint> points;
  if (!fs::is_regular_file(path))
  {
    return points;
  }
  std::istringstream in(ReadTextFile(path));
  std::string        line;
  std::getline(in, line);
  if (Trim(line) != "level,iteration,value,similarity")
  {
    throw InputError(path + ": not a tracking file of the clinical study (its first line is not "
                            "'level,iteration,value,similarity')");
  }
  for (std::size_t number = 2; std::getline(in, line); ++number)
  {
    if (Trim(line).empty())
    {
      continue;
    }
    const auto f = SplitCsvLine(line);
    const auto where = path + " line " + std::to_string(number);
    double     level = 0.0;
    double     iteration = 0.0;
    TrackPoint p;
    if (f.size() != 4)
    {
      throw InputError(where + ": " + std::to_string(f.size()) +
                       " fields, not the 4 of level,iteration,value,similarity");
    }
    if (numberOfLevels == 0 || !ParseWholeNumber(f[0], static_cast<double>(numberOfLevels - 1), level))
    {
      throw InputError(where + ": the level '" + f[0] + "' is not a whole number from 0 to " +
                       std::to_string(numberOfLevels) + " - 1 (the study's pyramid levels)");
    }
    if (!ParseWholeNumber(f[1], 9007199254740992.0, iteration) || iteration < 1.0)
    {
      throw InputError(where + ": the iteration '" + f[1] + "' is not a whole number from 1 to 2^53");
    }
    if (Trim(f[2]) == "null")
    {
      p.value = std::numeric_limits<double>::quiet_NaN(); // as Json::FormatNumber writes a value that is not finite
    }
    else if (!ParseNumber(f[2], p.value))
    {
      throw InputError(where + ": the value '" + f[2] + "' is not a number");
    }
    p.level = static_cast<unsigned int>(level);
    p.iteration = static_cast<std::size_t>(iteration);
    points.push_back(p);
  }
  return points;
}

namespace
{
using StudyImageType = itk::Image<float, 3>;

/** Every measure and every input checked before the first registration; returns the gold standards. */
std::vector<Gold>
CheckClinicalInputs(const std::vector<ClinicalPair> & pairs, const ClinicalSettings & settings)
{
  for (const auto & m : settings.measures)
  {
    RegistrationOptions o = settings.registration;
    o.metric = m;
    try
    {
      VerifyRegistrationOptions(o);
    }
    catch (const std::invalid_argument & e)
    {
      throw UsageError(std::string("measure '") + m + "': " + e.what());
    }
  }
  // Check every input before the first registration.
  std::vector<Gold> golds;
  for (const auto & p : pairs)
  {
    for (const auto * path : { &p.fixed, &p.moving })
    {
      const auto info = ReadImageInformation(*path);
      if (info.dimension != 3)
      {
        throw InputError("the image '" + *path + "' is " + std::to_string(info.dimension) +
                         "D; the clinical experiment needs 3D images");
      }
    }
    golds.push_back(ReadGold(p.gold));
  }

  return golds;
}

/** clinical.md and clinical_summary.csv from the rows (clinical.csv is the StudyRunner's). */
void
WriteClinicalTables(const std::vector<ClinicalRow> & rows, const ClinicalSettings & settings, const fs::path & out)
{
  WriteTextFile((out / "clinical.md").string(), FormatClinicalMarkdown(rows, settings.description));
  std::string summary = "pair,measure,n,failed,mean_of_means_mm,median_of_medians_mm,max_mm\n";
  for (const auto & s : SummariseClinicalRows(rows))
  {
    summary += CsvField(s.pair) + "," + CsvField(s.measure) + "," + std::to_string(s.count) + "," +
               std::to_string(s.failures) + "," + Number(s.meanOfMeans) + "," + Number(s.medianOfMedians) + "," +
               Number(s.maxOfMax) + "\n";
  }
  WriteTextFile((out / "clinical_summary.csv").string(), summary);
}

void
WriteClinicalJson(const std::vector<ClinicalPair> & pairs, const ClinicalSettings & settings, const fs::path & out)
{
  auto json = Json::Object();
  json.Set("experiment", "clinical");
  json.Set("description", settings.description);
  json.Set("date", Today());
  auto measures = Json::Array();
  for (const auto & m : settings.measures)
  {
    measures.Push(m);
  }
  json.Set("measures", measures);
  auto list = Json::Array();
  for (const auto & p : pairs)
  {
    list.Push(Json::Object()
                .Set("patient", p.patient)
                .Set("pair", p.modality)
                .Set("fixed", p.fixed)
                .Set("moving", p.moving)
                .Set("gold", p.gold));
  }
  json.Set("pairs", list);
  auto levels = Json::Array();
  for (double l : settings.registration.levels)
  {
    levels.Push(l);
  }
  json.Set("levels_mm", levels);
  json.Set("bins", settings.registration.bins);
  json.Set("transform", settings.registration.transform);
  json.Set("starting_estimate", "image centres aligned, no rotation");
  json.Set("settings", settings.metadata);
  WriteTextFile((out / "clinical.json").string(), json.Dump());
}

/** Register the pair with one measure from the centres aligned; writes the transforms and the track. A failed
 * registration gives a row with status "failed". */
ClinicalRow
RegisterMeasure(const ClinicalPair & pair, const Gold & gold, const StudyImageType * fixed,
                const StudyImageType * moving, const CornerErrors & startErrors, const std::string & measure,
                const ClinicalSettings & settings, const fs::path & out)
{
  ClinicalRow row;
  row.preset = ScheduleName(settings.registration);
  row.patient = pair.patient;
  row.pair = pair.modality;
  row.measure = measure;
  row.hasGold = gold.present;
  row.startErrors = startErrors;
  std::string from, to, patientNumber;
  RireNames(pair, from, to, patientNumber);
  const std::string   name = SafeName(pair.patient) + "_" + SafeName(pair.modality) + "_" + SafeName(measure);
  RegistrationOptions options = settings.registration;
  options.metric = measure;
  options.progress = nullptr;
  if (settings.petFWHM > 0.0 && pair.modality.rfind("pet", 0) == 0)
  {
    options.fixedFWHM = 1.0;
    options.movingFWHM = settings.petFWHM;
  }
  std::vector<TrackPoint> track;
  try
  {
    const auto   result = RegisterImagesTracked(fixed, moving, options, &track);
    const auto * t = dynamic_cast<const itk::Transform<double, 3, 3> *>(result.transform.GetPointer());
    row.finalValue = result.finalValue;
    row.metricEvaluations = result.metricEvaluations;
    for (const auto & l : result.levels)
    {
      row.iterations += l.iterations;
    }
    row.seconds = result.seconds;
    auto rire = MakeRireTransformation(t, moving, from, to, patientNumber, "tsallis " + measure);
    if (gold.present)
    {
      row.errors = gold.isRire ? CompareRireTransformations(rire, gold.rire)
                               : CornerErrorsBetweenTransforms(t, gold.transform, moving);
    }
    row.rireFile = "transforms/" + name + "_rire.txt";
    row.transform = "transforms/" + name + ".tfm";
    WriteRireTransformation(rire, (out / row.rireFile).string());
    WriteTransform(result.transform, (out / row.transform).string());
    std::string trackCsv = "level,iteration,value,similarity\n";
    for (const auto & p : track)
    {
      trackCsv += std::to_string(p.level) + "," + std::to_string(p.iteration) + "," + Json::FormatNumber(p.value) +
                  "," + Json::FormatNumber(-p.value) + "\n";
    }
    WriteTextFile((out / "tracking" / (name + ".csv")).string(), trackCsv);
    if (settings.quality.enabled)
    {
      const auto qa = CheckRegistration<3>(fixed, options, result, settings.quality);
      row.hasQa = true;
      row.qaVerdict = qa.verdict;
      row.qaSpreadMm = qa.spreadMm;
      row.qaGap = qa.similarityGap;
      row.qaSeconds = qa.seconds;
    }
  }
  catch (const itk::ExceptionObject & e)
  {
    row.status = "failed";
    row.message = ExceptionText(e);
  }
  catch (const std::invalid_argument & e)
  {
    row.status = "failed";
    row.message = OneLine(e.what());
  }
  if (settings.quality.enabled && row.status != "ok")
  {
    row.hasQa = true;
    row.qaVerdict = "error";
  }
  return row;
}

/** What a progress line says about a row: "patient pair measure: mean 1.23 mm, ..., 4.5 s". */
std::string
ClinicalProgressText(const ClinicalRow & row)
{
  std::ostringstream line;
  line << row.patient << " " << row.pair << " " << row.measure << ": ";
  if (row.status != "ok")
  {
    line << "FAILED (" << row.message << ")";
  }
  else if (row.hasGold)
  {
    line << "mean " << Number(row.errors.mean, 2) << " mm, median " << Number(row.errors.median, 2) << " mm, max "
         << Number(row.errors.max, 2) << " mm (start " << Number(row.startErrors.mean, 2) << " mm)";
  }
  else
  {
    line << "wrote " << row.rireFile;
  }
  line << ", " << Number(row.seconds, 1) << " s";
  return line.str();
}

/** "CT" for "ct", "PET" for "pet_mr_T1": the moving modality of a pair label, for figure keys. */
std::string
MovingModalityName(const std::string & pair)
{
  std::string name = pair.substr(0, pair.find('_'));
  std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return std::toupper(c); });
  return name.empty() ? std::string("moving") : name;
}

/** The rows of a pair's overlay figure: before (centres aligned), then every measure with a written transform. */
std::vector<OverlayFigureRow>
OverlayRows(const ClinicalPair & pair, const std::vector<ClinicalRow> & rows, const ClinicalSettings & settings,
            const fs::path & out, const StudyImageType * fixed, const StudyImageType * moving,
            OrthogonalViews & fixedViews)
{
  const auto                    start = CentresAlignedTransform(fixed, moving);
  const ClinicalRow *           withGold = nullptr;
  std::vector<OverlayFigureRow> figureRows(1);
  figureRows[0].title = "before: image centres aligned";
  for (const auto & measure : settings.measures)
  {
    for (const auto & r : rows)
    {
      if (r.patient != pair.patient || r.pair != pair.modality || r.measure != measure)
      {
        continue;
      }
      withGold = r.hasGold ? &r : withGold;
      if (r.status != "ok" || !fs::is_regular_file(out / r.transform))
      {
        continue;
      }
      OverlayFigureRow row;
      row.title = "after " + measure + (r.hasGold ? ": mean corner error " + Number(r.errors.mean, 2) + " mm" : "");
      const auto      transform = ReadTransform((out / r.transform).string());
      OrthogonalViews unused;
      MakeOrthogonalViews(fixed, moving, transform, unused, row.moving, 256);
      figureRows.push_back(row);
    }
  }
  if (withGold != nullptr)
  {
    figureRows[0].title += ": mean corner error " + Number(withGold->startErrors.mean, 2) + " mm";
  }
  MakeOrthogonalViews(fixed, moving, start, fixedViews, figureRows[0].moving, 256);
  return figureRows;
}

/** The figures of a pair, from the study's files: its tracking chart and its overlay figure. */
void
DrawPairFigures(const ClinicalPair & pair, const ClinicalSettings & settings, const fs::path & out,
                std::vector<ClinicalRow> rows, StudyImageType::ConstPointer fixed, StudyImageType::ConstPointer moving,
                StudyRunner & runner)
{
  const std::string base = SafeName(pair.patient) + "_" + SafeName(pair.modality);
  if (settings.figures && settings.drawChart)
  {
    std::vector<MeasureTrack> tracks;
    for (const auto & measure : settings.measures)
    {
      MeasureTrack t;
      t.measure = measure;
      for (const auto & p : ReadTrackingCsv((out / "tracking" / (base + "_" + SafeName(measure) + ".csv")).string(),
                                            settings.registration.levels.size()))
      {
        t.levels.push_back(p.level);
        t.iterations.push_back(p.iteration);
        t.values.push_back(p.value);
      }
      tracks.push_back(t);
    }
    const LineChart chart = MakeTrackingChart(
      "Information measure tracking: " + pair.patient + " " + pair.modality, tracks, settings.registration.levels);
    if (!chart.Series.empty())
    {
      runner.Locked([&]() { settings.drawChart(chart, (out / "figures" / ("tracking_" + base + ".png")).string()); });
    }
  }
  if (settings.overlays && settings.drawOverlay)
  {
    fixed = fixed ? fixed : StudyImageType::ConstPointer(ReadImage<3>(pair.fixed));
    moving = moving ? moving : StudyImageType::ConstPointer(ReadImage<3>(pair.moving));
    OrthogonalViews   fixedViews;
    const auto        figureRows = OverlayRows(pair, rows, settings, out, fixed, moving, fixedViews);
    const std::string movingName = MovingModalityName(pair.modality);
    const auto figure = MakeOverlayFigure("Fused overlay: " + pair.patient + " " + pair.modality + " (MR fixed, " +
                                            movingName + " moving)",
                                          "MR",
                                          movingName,
                                          fixedViews,
                                          figureRows);
    runner.Locked([&]() { settings.drawOverlay(figure, (out / "figures" / ("overlay_" + base + ".png")).string()); });
  }
}
} // namespace

namespace
{
/** The rows of the study grouped into one job per pair (its measures in order), and those in the CSV. A pair whose
 * rows are all done is still run, for its figures. */
StudyPlan
ClinicalPlan(const std::vector<ClinicalPair> & pairs, const ClinicalSettings & settings,
             const std::vector<ClinicalRow> & rows)
{
  StudyPlan plan;
  plan.runFinishedJobs = true;
  for (const auto & r : rows)
  {
    plan.done.insert(Key(r.patient, r.pair, r.measure));
  }
  for (const auto & p : pairs)
  {
    std::vector<std::string> keys;
    for (const auto & m : settings.measures)
    {
      keys.push_back(Key(p.patient, p.modality, m));
    }
    plan.jobs.push_back(keys);
  }
  return plan;
}

/** One job: the measures of a pair not yet done (each row recorded, and the tables rewritten, as it ends), then the
 * pair's figures from all its rows. */
void
RunClinicalPair(const ClinicalPair & pair, const Gold & gold, const StudyJob & job, const ClinicalSettings & settings,
                const fs::path & out, StudyRunner & runner, std::vector<ClinicalRow> & rows)
{
  StudyImageType::Pointer fixed, moving;
  if (!job.rows.empty())
  {
    fixed = ReadImage<3>(pair.fixed);
    moving = ReadImage<3>(pair.moving);
    CornerErrors startErrors;
    if (gold.present)
    {
      startErrors = ErrorsAgainstGold(gold, CentresAlignedTransform(fixed, moving), moving);
    }
    for (const std::size_t m : job.rows)
    {
      const ClinicalRow row =
        RegisterMeasure(pair, gold, fixed, moving, startErrors, settings.measures[m], settings, out);
      runner.Record(FormatClinicalCsvRow(row), ClinicalProgressText(row), [&]() {
        rows.push_back(row);
        WriteClinicalTables(rows, settings, out);
      });
    }
  }
  std::vector<ClinicalRow> snapshot;
  runner.Locked([&]() { snapshot = rows; });
  DrawPairFigures(pair, settings, out, snapshot, fixed.GetPointer(), moving.GetPointer(), runner);
}
} // namespace

std::vector<ClinicalRow>
RunClinicalStudy(const std::vector<ClinicalPair> & pairs, const ClinicalSettings & settings)
{
  const fs::path out(settings.outputDirectory);
  CreateDirectories(out.string());
  CreateDirectories((out / "transforms").string());
  CreateDirectories((out / "tracking").string());
  if ((settings.figures && settings.drawChart) || (settings.overlays && settings.drawOverlay))
  {
    CreateDirectories((out / "figures").string());
  }
  const std::vector<Gold> golds = CheckClinicalInputs(pairs, settings);
  // The registration settings of the rows: resuming with others is refused (measures and pairs may change).
  Json record = Json::Object();
  record.Set("study", "tsallis clinical 1");
  AddRegistrationRecord(record, settings.registration);
  record.Set("pet_fwhm", Json::FormatNumber(settings.petFWHM));
  AddQualityCheckRecord(record, settings.quality);
  CheckStudyRecord(
    "tsallis clinical", settings.outputDirectory, (out / "clinical_options.json").string(), record.Dump(2) + "\n");
  StudyRunnerSettings runnerSettings;
  runnerSettings.csvPath = (out / "clinical.csv").string();
  runnerSettings.csvHeader = ClinicalCsvHeader(settings.quality.enabled);
  runnerSettings.jobs = settings.jobs;
  runnerSettings.threads = settings.threads; // shared out among the jobs
  runnerSettings.log = settings.log;
  StudyRunner              runner(runnerSettings);
  std::vector<ClinicalRow> rows;
  runner.LoadCsv([&](const std::string & text) {
    rows = ParseClinicalCsv(text, runnerSettings.csvPath);
    std::vector<std::string> lines;
    for (const auto & r : rows)
    {
      lines.push_back(FormatClinicalCsvRow(r));
    }
    return lines;
  });
  const StudyPlan plan = ClinicalPlan(pairs, settings, rows);
  WriteClinicalJson(pairs, settings, out);
  if (settings.log)
  {
    settings.log("clinical: " + std::to_string(pairs.size()) + " pairs x " + std::to_string(settings.measures.size()) +
                 " measures, " + std::to_string(rows.size()) + " already in " + runnerSettings.csvPath + ", " +
                 std::to_string(plan.Rows() - plan.RowsDone()) + " to run");
  }
  try
  {
    runner.Run(plan, [&](const StudyJob & job) {
      RunClinicalPair(pairs[job.index], golds[job.index], job, settings, out, runner, rows);
    });
  }
  catch (...)
  {
    WriteClinicalTables(rows, settings, out);
    throw;
  }
  WriteClinicalTables(rows, settings, out);
  return rows;
}

} // namespace tsallis
