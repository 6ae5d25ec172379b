/*=========================================================================
 *  RIRE transformation files and corner errors. See tsallisRire.h.
 *=========================================================================*/
#include "tsallisRire.h"
#include "tsallisText.h"

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <sstream>

namespace tsallis
{

namespace
{
const char * const rireRule = "-------------------------------------------------------------------------";

RireTransformType::ConstPointer
InverseOf(const RireTransformType * fixedToMoving)
{
  if (fixedToMoving == nullptr)
  {
    throw std::runtime_error("no transform given");
  }
  auto inverse = fixedToMoving->GetInverseTransform();
  if (inverse.IsNull())
  {
    throw std::runtime_error(std::string("the transform (") + fixedToMoving->GetNameOfClass() +
                             ") has no inverse, which the RIRE corner table (moving -> fixed) needs");
  }
  return RireTransformType::ConstPointer(inverse.GetPointer());
}

std::string
Today()
{
  const std::time_t now = std::time(nullptr);
  char              buffer[32];
  std::tm           tm{};
  localtime_r(&now, &tm);
  std::strftime(buffer, sizeof(buffer), "%Y-%m-%d", &tm);
  return buffer;
}
} // namespace

RireCorners
RireCornerPoints(const itk::ImageBase<3> * image)
{
  if (image == nullptr)
  {
    throw std::runtime_error("no image geometry given for the RIRE corners");
  }
  const auto & region = image->GetLargestPossibleRegion();
  RireCorners  corners;
  for (unsigned int c = 0; c < 8; ++c)
  {
    itk::ContinuousIndex<double, 3> index;
    for (unsigned int d = 0; d < 3; ++d)
    {
      const bool upper = (c >> d) & 1U;
      index[d] = static_cast<double>(region.GetIndex(d)) + (upper ? static_cast<double>(region.GetSize(d)) - 1.0 : 0.0);
    }
    image->TransformContinuousIndexToPhysicalPoint(index, corners[c]);
  }
  return corners;
}

RireTransformation
MakeRireTransformationFromMovingToFixed(const RireTransformType * movingToFixed,
                                        const itk::ImageBase<3> * movingGeometry, const std::string & from,
                                        const std::string & to, const std::string & patient, const std::string & method)
{
  if (movingToFixed == nullptr)
  {
    throw std::runtime_error("no transform given");
  }
  RireTransformation t;
  t.from = from;
  t.to = to;
  t.patient = patient;
  t.method = method;
  t.points = RireCornerPoints(movingGeometry);
  for (unsigned int c = 0; c < 8; ++c)
  {
    t.newPoints[c] = movingToFixed->TransformPoint(t.points[c]);
  }
  return t;
}

RireTransformation
MakeRireTransformation(const RireTransformType * fixedToMoving, const itk::ImageBase<3> * movingGeometry,
                       const std::string & from, const std::string & to, const std::string & patient,
                       const std::string & method)
{
  const auto inverse = InverseOf(fixedToMoving);
  return MakeRireTransformationFromMovingToFixed(inverse, movingGeometry, from, to, patient, method);
}

std::string
FormatRireTransformation(const RireTransformation & t)
{
  std::ostringstream os;
  os << rireRule << '\n'
     << "Transformation Parameters\n\n"
     << "Investigator(s): " << t.investigators << "\n\n"
     << "Site: " << t.site << "\n\n"
     << "Method: " << t.method << '\n'
     << "Date: " << (t.date.empty() ? Today() : t.date) << '\n'
     << "Patient number: " << t.patient << '\n'
     << "From: " << t.from << '\n'
     << "To: " << t.to << "\n\n"
     << "Point      x          y          z        new_x       new_y       new_z\n\n";
  for (unsigned int c = 0; c < 8; ++c)
  {
    char line[160];
    std::snprintf(line,
                  sizeof(line),
                  "%3u %10.4f %10.4f %10.4f %10.4f %10.4f %10.4f\n",
                  c + 1,
                  t.points[c][0],
                  t.points[c][1],
                  t.points[c][2],
                  t.newPoints[c][0],
                  t.newPoints[c][1],
                  t.newPoints[c][2]);
    os << line;
  }
  os << "\n(All distances are in millimeters.)\n" << rireRule << '\n';
  return os.str();
}

RireTransformation
ParseRireTransformation(const std::string & text, const std::string & sourceName)
{
  RireTransformation t;
  t.investigators.clear();
  t.method.clear();
  t.patient.clear();
  t.from.clear();
  t.to.clear();
  std::array<bool, 8> seen{};
  std::istringstream  in(text);
  std::string         line;
  while (std::getline(in, line))
  {
    const std::string trimmed = Trim(line);
    if (trimmed.empty())
    {
      continue;
    }
    // A table row: point number and six numbers.
    std::istringstream row(trimmed);
    int                number = 0;
    double             v[6];
    if (std::isdigit(static_cast<unsigned char>(trimmed.front())) && (row >> number))
    {
      for (double & value : v)
      {
        if (!(row >> value))
        {
          throw InputError("cannot read " + sourceName + ": malformed table row '" + trimmed + "'");
        }
      }
      if (number < 1 || number > 8)
      {
        throw InputError("cannot read " + sourceName + ": point number " + std::to_string(number) +
                         " is not between 1 and 8");
      }
      const auto c = static_cast<unsigned int>(number - 1);
      if (seen[c])
      {
        throw InputError("cannot read " + sourceName + ": point " + std::to_string(number) + " is listed twice");
      }
      seen[c] = true;
      for (unsigned int d = 0; d < 3; ++d)
      {
        t.points[c][d] = v[d];
        t.newPoints[c][d] = v[3 + d];
      }
      continue;
    }
    const auto colon = trimmed.find(':');
    if (colon == std::string::npos)
    {
      continue;
    }
    const std::string key = Trim(trimmed.substr(0, colon));
    const std::string value = Trim(trimmed.substr(colon + 1));
    if (key == "Investigator(s)")
    {
      t.investigators = value;
    }
    else if (key == "Site")
    {
      t.site = value;
    }
    else if (key == "Method")
    {
      t.method = value;
    }
    else if (key == "Date")
    {
      t.date = value;
    }
    else if (key == "Patient number" || key == "Patient")
    {
      t.patient = value;
    }
    else if (key == "From")
    {
      t.from = value;
    }
    else if (key == "To")
    {
      t.to = value;
    }
  }
  for (unsigned int c = 0; c < 8; ++c)
  {
    if (!seen[c])
    {
      throw InputError("cannot read " + sourceName + ": the table has no point " + std::to_string(c + 1) +
                       " (a RIRE transformation file lists 8 points)");
    }
  }
  return t;
}

void
WriteRireTransformation(const RireTransformation & transformation, const std::string & path)
{
  WriteTextFile(path, FormatRireTransformation(transformation));
}

RireTransformation
ReadRireTransformation(const std::string & path)
{
  return ParseRireTransformation(ReadTextFile(path), "RIRE file '" + path + "'");
}

CornerErrors
SummariseCornerErrors(const std::array<double, 8> & perCorner)
{
  CornerErrors e;
  e.perCorner = perCorner;
  double sum = 0.0;
  for (const double v : perCorner)
  {
    sum += v;
    e.max = std::max(e.max, v);
  }
  e.mean = sum / 8.0;
  std::array<double, 8> sorted = perCorner;
  std::sort(sorted.begin(), sorted.end());
  e.median = 0.5 * (sorted[3] + sorted[4]);
  return e;
}

CornerErrors
CompareRireTransformations(const RireTransformation & result, const RireTransformation & gold)
{
  std::array<double, 8> errors{};
  for (unsigned int c = 0; c < 8; ++c)
  {
    if (result.points[c].EuclideanDistanceTo(gold.points[c]) > 0.01)
    {
      throw InputError("the result and the gold standard list different corner points (point " + std::to_string(c + 1) +
                       "): they describe different From volumes");
    }
    errors[c] = result.newPoints[c].EuclideanDistanceTo(gold.newPoints[c]);
  }
  return SummariseCornerErrors(errors);
}

CornerErrors
CornerErrorsBetweenTransforms(const RireTransformType * fixedToMovingA, const RireTransformType * fixedToMovingB,
                              const itk::ImageBase<3> * movingGeometry)
{
  const auto            inverseA = InverseOf(fixedToMovingA);
  const auto            inverseB = InverseOf(fixedToMovingB);
  const RireCorners     corners = RireCornerPoints(movingGeometry);
  std::array<double, 8> errors{};
  for (unsigned int c = 0; c < 8; ++c)
  {
    errors[c] = inverseA->TransformPoint(corners[c]).EuclideanDistanceTo(inverseB->TransformPoint(corners[c]));
  }
  return SummariseCornerErrors(errors);
}

Json
ToJson(const CornerErrors & errors)
{
  Json perCorner = Json::Array();
  for (const double e : errors.perCorner)
  {
    perCorner.Push(e);
  }
  return Json::Object()
    .Set("per_corner", perCorner)
    .Set("mean", errors.mean)
    .Set("median", errors.median)
    .Set("max", errors.max);
}

} // namespace tsallis
