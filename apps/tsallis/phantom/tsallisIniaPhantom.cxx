/*=========================================================================
 *  The corpus generator "inia"; see tsallisIniaPhantom.h for the model.
 *  It shares with the other generators only the pose convention
 *  (MakeImageToModel through DrawCorpusPose, ComposeTruth), the random
 *  numbers and the basic resampling and noise functions of
 *  tsallisCorpusPhantomTools.h.
 *=========================================================================*/
#include "tsallisIniaPhantom.h"

#include "tsallisCorpusPhantomTools.h"

#include "itkAffineTransform.h"
#include "itkImageRegionIteratorWithIndex.h"
#include "itkNearestNeighborInterpolateImageFunction.h"
#include "itkResampleImageFilter.h"
#include "itkSignedMaurerDistanceMapImageFilter.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <initializer_list>
#include <map>
#include <stdexcept>

namespace tsallis
{
namespace
{
using namespace corpus;
using Vector3 = std::array<double, 3>;

const char * const t1Template = "inia19-t1-brain.nii.gz";
const char * const labelTemplate = "inia19-NeuroMaps.nii.gz";

/** The NeuroMaps label without its hemisphere: the right hemisphere's labels are the left's plus 1000. */
int
LeftLabel(float label)
{
  const int value = static_cast<int>(std::lround(label));
  return value > 1000 ? value - 1000 : value;
}

bool
IsOneOf(int label, std::initializer_list<int> labels)
{
  return std::find(labels.begin(), labels.end(), label) != labels.end();
}

/** Cerebellar cortex (the amyloid reference region): the lobules, vermis, flocculus, paraflocculus and tonsil of the
 * NeuroMaps atlas (names in the header extension of inia19-NeuroMaps.nii.gz). */
bool
IsCerebellarCortex(int label)
{
  return (label >= 224 && label <= 231) || (label >= 233 && label <= 236) || (label >= 240 && label <= 242) ||
         (label >= 244 && label <= 250) || IsOneOf(label, { 252, 253, 504, 505, 517 });
}

/** Where amyloid-positive patients accumulate the tracer: precuneus, cingulate, frontal and orbital gyri, parietal
 * and temporal association cortex, insula, and the striatum (caudate, putamen). */
bool
IsAmyloidTarget(int label)
{
  return IsOneOf(label, { 8, 9, 10, 37, 45, 54, 58, 65, 82, 98, 153, 180, 196, 213, 214, 215, 216, 217, 220 });
}

/** Iron-rich nuclei, dark in T2: the globus pallidus and the substantia nigra. */
bool
IsIronRich(int label)
{
  return IsOneOf(label, { 162, 171, 387, 489, 490 });
}

bool
IsThalamus(int label)
{
  return label == 497;
}

Vector3
RandomUnitVector(PhantomRandom & random)
{
  Vector3 v{ random.Normal(), random.Normal(), random.Normal() };
  double  norm = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  if (norm < 1e-9)
  {
    v = { 0.0, 0.0, 1.0 };
    norm = 1.0;
  }
  for (double & c : v)
  {
    c /= norm;
  }
  return v;
}

Json
VectorJson(const Vector3 & v)
{
  return Triple(v[0], v[1], v[2]);
}

/** The piecewise-linear map through (x[i], y[i]), constant beyond the ends (x increasing). */
double
PiecewiseLinear(double v, const std::array<double, 3> & x, const std::array<double, 3> & y)
{
  if (v <= x[0])
  {
    return y[0];
  }
  for (unsigned int i = 1; i < 3; ++i)
  {
    if (v <= x[i])
    {
      return y[i - 1] + (y[i] - y[i - 1]) * (v - x[i - 1]) / (x[i] - x[i - 1]);
    }
  }
  return y[2];
}

/** 1D k-means with three classes on a 4096-bin histogram of the values (started at their 5th, 50th and 95th
 * percentiles); returns the three means, increasing. */
std::array<double, 3>
ThreeMeans(const std::vector<float> & values)
{
  if (values.size() < 1000)
  {
    throw std::runtime_error("the inia phantom's brain mask is (nearly) empty");
  }
  const auto [minIt, maxIt] = std::minmax_element(values.begin(), values.end());
  const double        lo = *minIt;
  const double        width = std::max(1e-6, (*maxIt - lo) / 4096.0);
  std::vector<double> histogram(4096, 0.0);
  for (float v : values)
  {
    histogram[std::min<std::size_t>(4095, static_cast<std::size_t>((v - lo) / width))] += 1.0;
  }
  const auto binValue = [lo, width](std::size_t b) { return lo + (static_cast<double>(b) + 0.5) * width; };
  const auto percentile = [&](double q) {
    const double target = q * static_cast<double>(values.size());
    double       sum = 0.0;
    for (std::size_t b = 0; b < histogram.size(); ++b)
    {
      sum += histogram[b];
      if (sum >= target)
      {
        return binValue(b);
      }
    }
    return binValue(histogram.size() - 1);
  };
  std::array<double, 3> means = { percentile(0.05), percentile(0.5), percentile(0.95) };
  for (int iteration = 0; iteration < 200; ++iteration)
  {
    std::array<double, 3> sum = { 0, 0, 0 };
    std::array<double, 3> count = { 0, 0, 0 };
    const double          t01 = 0.5 * (means[0] + means[1]);
    const double          t12 = 0.5 * (means[1] + means[2]);
    for (std::size_t b = 0; b < histogram.size(); ++b)
    {
      const double v = binValue(b);
      const int    k = v < t01 ? 0 : (v < t12 ? 1 : 2);
      sum[k] += histogram[b] * v;
      count[k] += histogram[b];
    }
    double change = 0.0;
    for (int k = 0; k < 3; ++k)
    {
      const double m = count[k] > 0 ? sum[k] / count[k] : means[k];
      change += std::abs(m - means[k]);
      means[k] = m;
    }
    if (change < 1e-9)
    {
      break;
    }
  }
  return means;
}

/** A grid centred on the given physical point. */
PhantomGeometry
GeometryCentredAt(const itk::Size<3> & size, const std::array<double, 3> & spacing,
                  const itk::Matrix<double, 3, 3> & direction, const itk::Point<double, 3> & centre)
{
  PhantomGeometry g = CentredGeometry(size, spacing, direction);
  for (unsigned int d = 0; d < 3; ++d)
  {
    g.origin[d] += centre[d];
  }
  return g;
}

/** Offsets (mm) along the slice normal as offsets along the image's three axes. */
std::vector<Vector3>
AlongTheNormal(const std::vector<double> & offsets)
{
  std::vector<Vector3> along;
  for (const double o : offsets)
  {
    along.push_back({ 0.0, 0.0, o });
  }
  return along;
}

/** The 1 mm model: MR (T2-weighted), CT (HU) and PET (amyloid-like activity) images and the brain's centre. */
struct IniaModel
{
  PhantomImageType::Pointer mr;
  PhantomImageType::Pointer ct;
  PhantomImageType::Pointer pet;
  itk::Point<double, 3>     brainCentre;
  Json                      description;
};

IniaModel
BuildIniaModel(const std::string & directory, PhantomRandom & random)
{
  const auto t1 = ReadTemplate(directory, t1Template);
  const auto labels = ReadTemplate(directory, labelTemplate);
  if (t1->GetLargestPossibleRegion() != labels->GetLargestPossibleRegion())
  {
    throw std::runtime_error(std::string(t1Template) + " and " + labelTemplate + " are not on the same grid");
  }

  // The template brain's centre of mass and bounding box (physical, mm).
  Vector3                     boxLow;
  Vector3                     boxHigh;
  const itk::Point<double, 3> q0 = MaskCentre(t1, std::string("the brain of ") + t1Template, &boxLow, &boxHigh);

  // Per seed: the scale to a human-sized brain, the layers' thicknesses and the tissues' values.
  const double isotropicScale = random.Uniform(1.9, 2.15);
  Vector3      scale;
  for (double & s : scale)
  {
    s = isotropicScale * random.Uniform(0.96, 1.04);
  }
  const double     csfRim = random.Uniform(1.5, 3.0);
  const double     skull0 = random.Uniform(5.5, 7.5);
  const Vector3    skullV1 = RandomUnitVector(random);
  const Vector3    skullV2 = RandomUnitVector(random);
  const double     scalp0 = random.Uniform(4.5, 7.0);
  const Vector3    scalpV = RandomUnitVector(random);
  const double     mrCsf = random.Uniform(95.0, 105.0);
  const double     mrGrey = random.Uniform(58.0, 66.0);
  const double     mrWhite = random.Uniform(38.0, 46.0);
  const double     mrMarrow = random.Uniform(35.0, 50.0);
  const double     mrFat = random.Uniform(60.0, 75.0);
  const double     ctTable = random.Uniform(1500.0, 1900.0);
  const double     ctDiploe = random.Uniform(500.0, 800.0);
  const double     beamHardening = random.Uniform(8.0, 18.0);
  const double     petWhite = random.Uniform(5.0, 7.0);
  const double     petGrey = petWhite * random.Uniform(0.5, 0.6);
  const double     petCerebellum = petWhite * random.Uniform(0.45, 0.55);
  const bool       amyloidPositive = random.Uniform() < 0.5;
  const double     amyloidLoad = amyloidPositive ? random.Uniform(0.5, 1.0) : 0.0;
  constexpr double mrBone = 4.0;
  constexpr double mrScalp = 35.0;
  constexpr double skullMin = 3.5;
  constexpr double skullMax = 11.0;
  constexpr double margin = 30.0; // > csfRim + skullMax + 1.2 * 7 mm of scalp

  // The 1 mm model grid around the scaled brain, centred on the brain's centre (model point 0).
  auto         model = PhantomImageType::New();
  itk::Size<3> size;
  double       origin[3];
  for (unsigned int d = 0; d < 3; ++d)
  {
    const double low = scale[d] * (boxLow[d] - q0[d]) - margin;
    const double high = scale[d] * (boxHigh[d] - q0[d]) + margin;
    origin[d] = std::floor(low);
    size[d] = static_cast<itk::SizeValueType>(std::ceil(high) - origin[d]) + 1;
  }
  model->SetRegions(size);
  model->SetOrigin(origin);
  model->Allocate();

  // Model point p shows the template point q = S^-1 p + q0.
  const auto toTemplate = ScalingToSource(scale, q0);
  const auto resample = [&](const PhantomImageType * input, bool nearest) {
    auto filter = itk::ResampleImageFilter<PhantomImageType, PhantomImageType, double>::New();
    filter->SetInput(input);
    filter->SetTransform(toTemplate);
    filter->SetOutputParametersFromImage(model);
    filter->SetDefaultPixelValue(0.0f);
    if (nearest)
    {
      filter->SetInterpolator(itk::NearestNeighborInterpolateImageFunction<PhantomImageType, double>::New());
    }
    filter->Update();
    PhantomImageType::Pointer out = filter->GetOutput();
    out->DisconnectPipeline();
    return out;
  };
  const auto scaledT1 = resample(t1, false);
  const auto scaledLabels = resample(labels, true);

  // The brain and its classes.
  const std::size_t  n = VoxelCount(model);
  const float *      t = scaledT1->GetBufferPointer();
  const float *      label = scaledLabels->GetBufferPointer();
  std::vector<float> positive;
  for (std::size_t i = 0; i < n; ++i)
  {
    if (t[i] > 0.0f)
    {
      positive.push_back(t[i]);
    }
  }
  if (positive.size() < 1000)
  {
    throw std::runtime_error("the inia phantom's scaled brain is empty");
  }
  std::nth_element(positive.begin(), positive.begin() + static_cast<long>(positive.size() / 20), positive.end());
  const double       brainThreshold = 0.4 * positive[positive.size() / 20];
  auto               brain = NewImageLike(model, 0.0f);
  float *            inBrain = brain->GetBufferPointer();
  std::vector<float> brainT1;
  for (std::size_t i = 0; i < n; ++i)
  {
    if (t[i] > brainThreshold)
    {
      inBrain[i] = 1.0f;
      brainT1.push_back(t[i]);
    }
  }
  const auto            means = ThreeMeans(brainT1);
  const double          csfGrey = 0.5 * (means[0] + means[1]);
  const double          greyWhite = 0.5 * (means[1] + means[2]);
  const auto            distanceImage = SignedDistance(brain);
  const float *         distance = distanceImage->GetBufferPointer();
  itk::Point<double, 3> brainCentre = MaskCentre(brain);

  // The amyloid load of every target region, drawn in the order of the labels.
  std::map<int, double> regionFactor;
  for (std::size_t i = 0; i < n; ++i)
  {
    const int l = LeftLabel(label[i]);
    if (inBrain[i] > 0.0f && IsAmyloidTarget(l))
    {
      regionFactor[static_cast<int>(std::lround(label[i]))] = 0.0;
    }
  }
  for (auto & entry : regionFactor)
  {
    entry.second = random.Uniform(0.6, 1.1);
  }

  IniaModel result;
  result.brainCentre = brainCentre;
  result.mr = NewImageLike(model, 0.0f);
  result.ct = NewImageLike(model, -1000.0f);
  result.pet = NewImageLike(model, 0.0f);
  float *                     mr = result.mr->GetBufferPointer();
  float *                     ct = result.ct->GetBufferPointer();
  float *                     pet = result.pet->GetBufferPointer();
  const std::array<double, 3> mrOfT1 = { mrCsf, mrGrey, mrWhite };
  const std::array<double, 3> ctOfT1 = { 8.0, 38.0, 28.0 };
  double                      bone = 0.0;
  for (std::size_t i = 0; i < n; ++i)
  {
    const auto            index = model->ComputeIndex(static_cast<itk::OffsetValueType>(i));
    itk::Point<double, 3> p;
    model->TransformIndexToPhysicalPoint(index, p);
    Vector3      u = { p[0] - brainCentre[0], p[1] - brainCentre[1], p[2] - brainCentre[2] };
    const double r = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    for (double & c : u)
    {
      c = r > 1e-9 ? c / r : 0.0;
    }
    const auto   dot = [&u](const Vector3 & v) { return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]; };
    const double skull = std::clamp(
      skull0 * (1.0 + 0.25 * dot(skullV1) + 0.2 * (dot(skullV2) * dot(skullV2) - 1.0 / 3.0)), skullMin, skullMax);
    const double scalp = scalp0 * (1.0 + 0.2 * dot(scalpV));
    const double d = distance[i];
    // Beam hardening: the brain and CSF under thick bone darker, fading with the depth below the inner table.
    const double hardening = beamHardening * (skull / skull0) * std::exp(-std::max(0.0, csfRim - d) / 5.0);
    if (inBrain[i] > 0.0f)
    {
      const int    l = LeftLabel(label[i]);
      const double v = t[i];
      mr[i] = static_cast<float>(PiecewiseLinear(v, means, mrOfT1) * (IsIronRich(l) ? 0.8 : 1.0));
      ct[i] = static_cast<float>(PiecewiseLinear(v, means, ctOfT1) - hardening);
      if (v < csfGrey)
      {
        pet[i] = static_cast<float>(0.12 * petWhite);
      }
      else if (v >= greyWhite)
      {
        pet[i] = static_cast<float>(petWhite);
      }
      else if (IsThalamus(l))
      {
        pet[i] = static_cast<float>(0.75 * petWhite);
      }
      else if (IsCerebellarCortex(l))
      {
        pet[i] = static_cast<float>(petCerebellum);
      }
      else if (IsAmyloidTarget(l))
      {
        pet[i] =
          static_cast<float>(petGrey * (1.0 + amyloidLoad * regionFactor[static_cast<int>(std::lround(label[i]))]));
      }
      else
      {
        pet[i] = static_cast<float>(petGrey);
      }
    }
    else if (d <= csfRim)
    {
      mr[i] = static_cast<float>(mrCsf);
      ct[i] = static_cast<float>(8.0 - hardening);
      pet[i] = static_cast<float>(0.12 * petWhite);
    }
    else if (d <= csfRim + skull)
    {
      const double f = (d - csfRim) / skull; // 0 at the inner table, 1 at the outer one
      const bool   diploe = skull >= 4.0 && f > 0.3 && f < 0.7;
      mr[i] = static_cast<float>(diploe ? mrMarrow : mrBone);
      ct[i] = static_cast<float>(diploe ? ctDiploe : ctTable);
      pet[i] = static_cast<float>((diploe ? 0.25 : 0.15) * petWhite);
      bone += 1.0;
    }
    else if (d <= csfRim + skull + scalp)
    {
      const double f = (d - csfRim - skull) / scalp;
      const bool   fat = f > 1.0 / 3.0 && f < 2.0 / 3.0;
      mr[i] = static_cast<float>(fat ? mrFat : mrScalp);
      ct[i] = fat ? -90.0f : 40.0f;
      pet[i] = static_cast<float>((fat ? 0.08 : 0.2) * petWhite);
    }
  }
  Json factors = Json::Object();
  for (const auto & entry : regionFactor)
  {
    factors.Set(std::to_string(entry.first), entry.second);
  }
  result.description =
    Json::Object()
      .Set("anatomy",
           std::string(t1Template) + " (INIA19 rhesus macaque brain, 0.5 mm) with its NeuroMaps labels " +
             labelTemplate + ", scaled about the brain's centre of mass to a human-sized brain on a 1 mm grid")
      .Set("scale_xyz", Triple(scale[0], scale[1], scale[2]))
      .Set("model_size", Json::Array().Push(size[0]).Push(size[1]).Push(size[2]))
      .Set("tissue_model",
           "brain = scaled T1 above 40 % of its 5th percentile; CSF / grey / white by 3-means of its T1; outside, by "
           "the Maurer distance d to the brain: CSF rim (d <= c), skull (c < d <= c + k(u), outer and inner 30 % "
           "tables, diploe between where k >= 4 mm), scalp (up to c + k + s(u), its middle third fat), air beyond; "
           "k(u) = k0 (1 + 0.25 v1.u + 0.2 ((v2.u)^2 - 1/3)) clamped to [3.5, 11] mm, s(u) = s0 (1 + 0.2 v3.u), u the "
           "direction from the brain's centre")
      .Set("t1_means_csf_grey_white", Triple(means[0], means[1], means[2]))
      .Set("brain_threshold", brainThreshold)
      .Set("csf_rim_mm", csfRim)
      .Set("skull_k0_mm", skull0)
      .Set("skull_v1", VectorJson(skullV1))
      .Set("skull_v2", VectorJson(skullV2))
      .Set("scalp_s0_mm", scalp0)
      .Set("scalp_v3", VectorJson(scalpV))
      .Set("bone_fraction_of_model", bone / static_cast<double>(n))
      .Set("mr",
           Json::Object()
             .Set("weighting", "T2 (CSF bright), piecewise linear in the T1 through the three means in the brain")
             .Set("csf", mrCsf)
             .Set("grey", mrGrey)
             .Set("white", mrWhite)
             .Set("iron_rich_factor", 0.8)
             .Set("bone", mrBone)
             .Set("diploe", mrMarrow)
             .Set("scalp", mrScalp)
             .Set("fat", mrFat))
      .Set("ct_hu",
           Json::Object()
             .Set("air", -1000)
             .Set("fat", -90)
             .Set("scalp", 40)
             .Set("csf_grey_white", Triple(8, 38, 28))
             .Set("tables", ctTable)
             .Set("diploe", ctDiploe)
             .Set("beam_hardening", "-b (k / k0) exp(-depth below the inner table / 5 mm) in the brain and CSF")
             .Set("beam_hardening_b_hu", beamHardening))
      .Set("pet_activity",
           Json::Object()
             .Set("tracer", "amyloid-like: high non-specific white matter, cerebellar cortex the reference region")
             .Set("white", petWhite)
             .Set("grey", petGrey)
             .Set("cerebellar_cortex", petCerebellum)
             .Set("amyloid_positive", amyloidPositive)
             .Set("amyloid_load", amyloidLoad)
             .Set("target_regions", "grey x (1 + load x factor), a factor in [0.6, 1.1] per NeuroMaps label")
             .Set("target_factors", factors)
             .Set("thalamus", 0.75 * petWhite)
             .Set("csf", 0.12 * petWhite)
             .Set("bone_diploe", Json::Array().Push(0.15 * petWhite).Push(0.25 * petWhite))
             .Set("scalp_fat", Json::Array().Push(0.2 * petWhite).Push(0.08 * petWhite)));
  return result;
}

/** A rotation about x by the given angle (radians). */
itk::Matrix<double, 3, 3>
RotationAboutX(double angle)
{
  itk::Matrix<double, 3, 3> m = Identity();
  m(1, 1) = std::cos(angle);
  m(1, 2) = -std::sin(angle);
  m(2, 1) = std::sin(angle);
  m(2, 2) = std::cos(angle);
  return m;
}

/** Multiplies the MR by 1 + sum a_k exp(-|x - mu_k|^2 / (2 sigma_k^2)) (x physical); returns the bumps. */
Json
ApplyCoilBumps(PhantomImageType * image, const PhantomGeometry & g, PhantomRandom & random)
{
  struct Bump
  {
    itk::Point<double, 3> centre;
    double                amplitude;
    double                sigma;
  };
  const int                   count = 2 + std::min(2, static_cast<int>(3.0 * random.Uniform()));
  std::vector<Bump>           bumps;
  const itk::Point<double, 3> c = g.Centre();
  Json                        json = Json::Array();
  for (int k = 0; k < count; ++k)
  {
    const double angle = random.Uniform(0.0, 2.0 * pi);
    const double radius = random.Uniform(70.0, 100.0);
    const double along = random.Uniform(-40.0, 40.0);
    // On a ring about the slab's axis (its third direction) through its centre.
    Bump b;
    for (unsigned int r = 0; r < 3; ++r)
    {
      b.centre[r] = c[r] + radius * (std::cos(angle) * g.direction(r, 0) + std::sin(angle) * g.direction(r, 1)) +
                    along * g.direction(r, 2);
    }
    b.amplitude = random.Uniform(0.15, 0.4);
    b.sigma = random.Uniform(40.0, 70.0);
    bumps.push_back(b);
    json.Push(Json::Object()
                .Set("centre_mm", PhantomPointJson(b.centre))
                .Set("amplitude", b.amplitude)
                .Set("sigma_mm", b.sigma));
  }
  for (itk::ImageRegionIteratorWithIndex<PhantomImageType> it(image, image->GetLargestPossibleRegion()); !it.IsAtEnd();
       ++it)
  {
    itk::Point<double, 3> x;
    image->TransformIndexToPhysicalPoint(it.GetIndex(), x);
    double gain = 1.0;
    for (const auto & b : bumps)
    {
      gain += b.amplitude * std::exp(-x.SquaredEuclideanDistanceTo(b.centre) / (2.0 * b.sigma * b.sigma));
    }
    it.Set(static_cast<float>(it.Get() * gain));
  }
  return Json::Object().Set("model", "1 + sum a_k exp(-|x - mu_k|^2 / (2 sigma_k^2)), x physical").Set("bumps", json);
}

/** The headrest and the table in the CT's frame: a U-shaped carbon shell (300 HU, 3 mm) at least 5 mm below the
 * head's lowest point in every column and the flat table (100 HU, 8 mm) under it, along +y (posterior) of the
 * image, in every slice; only air is replaced. */
Json
AddHeadrest(PhantomImageType * ct)
{
  const auto   size = ct->GetLargestPossibleRegion().GetSize();
  const double dy = ct->GetSpacing()[1];
  const double dx = ct->GetSpacing()[0];
  float *      v = ct->GetBufferPointer();
  const auto   at = [&](std::size_t x, std::size_t y, std::size_t z) -> float & {
    return v[x + size[0] * (y + size[1] * z)];
  };
  std::vector<long> lowest(size[0], -1); // per column x: the largest row y showing the head in any slice
  for (std::size_t z = 0; z < size[2]; ++z)
  {
    for (std::size_t y = 0; y < size[1]; ++y)
    {
      for (std::size_t x = 0; x < size[0]; ++x)
      {
        if (at(x, y, z) > -500.0f)
        {
          lowest[x] = std::max(lowest[x], static_cast<long>(y));
        }
      }
    }
  }
  long deepest = -1;
  long first = -1;
  long last = -1;
  for (std::size_t x = 0; x < size[0]; ++x)
  {
    if (lowest[x] >= 0)
    {
      deepest = std::max(deepest, lowest[x]);
      first = first < 0 ? static_cast<long>(x) : first;
      last = static_cast<long>(x);
    }
  }
  if (deepest < 0)
  {
    return Json::Object().Set("headrest", "none (no head in the CT)");
  }
  const double gap = 5.0 / dy;
  const double shell = 3.0 / dy;
  const double centre = 0.5 * (first + last);
  const double halfWidth = 0.5 * (last - first) + 10.0 / dx;
  const double depth = 40.0 / dy;
  const auto   fill = [&](std::size_t x, double from, double to, float hu) {
    const long begin = std::max(0L, static_cast<long>(std::ceil(from)));
    const long end = std::min(static_cast<long>(size[1]), static_cast<long>(std::ceil(to)));
    for (long y = begin; y < end; ++y)
    {
      for (std::size_t z = 0; z < size[2]; ++z)
      {
        float & value = at(x, static_cast<std::size_t>(y), z);
        if (value <= -500.0f)
        {
          value = hu;
        }
      }
    }
  };
  for (std::size_t x = 0; x < size[0]; ++x)
  {
    const double w = (static_cast<double>(x) - centre) / halfWidth;
    if (std::abs(w) <= 1.0)
    {
      double inner = deepest + gap - depth * w * w;
      if (lowest[x] >= 0)
      {
        inner = std::max(inner, lowest[x] + gap);
      }
      fill(x, inner, inner + shell, 300.0f);
    }
    const double table = deepest + gap + shell + 4.0 / dy;
    fill(x, table, table + 8.0 / dy, 100.0f);
  }
  return Json::Object()
    .Set("headrest", "U-shaped shell 300 HU, 3 mm, >= 5 mm below the head, 40 mm deep, along +y of the image")
    .Set("table", "100 HU, 8 mm, 4 mm under the headrest")
    .Set("head_lowest_row", static_cast<double>(deepest));
}

/** Streaks through the lowest slices (the skull base): lines of Gaussian profile in every slice below a level,
 * fading towards it. */
Json
AddStreaks(PhantomImageType * ct, PhantomRandom & random)
{
  const auto   size = ct->GetLargestPossibleRegion().GetSize();
  const auto   spacing = ct->GetSpacing();
  const int    count = 3 + std::min(3, static_cast<int>(4.0 * random.Uniform()));
  const double level = random.Uniform(0.2, 0.4) * static_cast<double>(size[2]);
  Json         json = Json::Array();
  float *      v = ct->GetBufferPointer();
  const double cx = 0.5 * (size[0] - 1.0) * spacing[0];
  const double cy = 0.5 * (size[1] - 1.0) * spacing[1];
  for (int k = 0; k < count; ++k)
  {
    const double angle = random.Uniform(0.0, pi);
    const double x0 = cx + random.Uniform(-20.0, 20.0);
    const double y0 = cy + random.Uniform(-20.0, 20.0);
    const double amplitude = (random.Uniform() < 0.5 ? -1.0 : 1.0) * random.Uniform(15.0, 40.0);
    const double width = random.Uniform(0.6, 1.2);
    const double nx = -std::sin(angle);
    const double ny = std::cos(angle);
    json.Push(Json::Object()
                .Set("angle_rad", angle)
                .Set("through_mm_in_slice", Json::Array().Push(x0).Push(y0))
                .Set("amplitude_hu", amplitude)
                .Set("sigma_mm", width));
    for (std::size_t z = 0; z < size[2] && static_cast<double>(z) < level; ++z)
    {
      const double fade = 1.0 - static_cast<double>(z) / level;
      for (std::size_t y = 0; y < size[1]; ++y)
      {
        for (std::size_t x = 0; x < size[0]; ++x)
        {
          const double distance = nx * (x * spacing[0] - x0) + ny * (y * spacing[1] - y0);
          if (std::abs(distance) < 4.0 * width)
          {
            v[x + size[0] * (y + size[1] * z)] +=
              static_cast<float>(fade * amplitude * std::exp(-0.5 * distance * distance / (width * width)));
          }
        }
      }
    }
  }
  return Json::Object().Set("slices_below", level).Set("streaks", json);
}
} // namespace

std::vector<std::string>
IniaPhantomTemplateNames()
{
  return { t1Template, labelTemplate };
}

CorpusPhantom
SynthesiseIniaPhantom(const std::string & directory, unsigned int seed, bool addNoise)
{
  PhantomRandom   random(seed * 2246822519U + 3266489917U);
  const IniaModel model = BuildIniaModel(directory, random);
  CorpusPhantom   phantom = StartCorpusPhantom("inia", seed, ".nii.gz", model.description);
  phantom.rireMr = "MR_T2";

  // Grids: an oblique clinical T2 slab, a scanner-like head CT at a couch position, a brain PET.
  const double mrTilt = random.Uniform(5.0, 20.0);
  phantom.mr.geometry = CentredGeometry({ { 256, 256, 24 } }, { 0.9, 0.9, 5.0 }, RotationAboutX(mrTilt * pi / 180.0));
  itk::Point<double, 3> ctCentre;
  ctCentre.Fill(0.0);
  ctCentre[2] = -random.Uniform(350.0, 500.0);
  phantom.ct.geometry = GeometryCentredAt({ { 512, 512, 52 } }, { 0.5, 0.5, 3.0 }, Identity(), ctCentre);
  itk::Point<double, 3> petCentre;
  petCentre.Fill(0.0);
  petCentre[2] = -random.Uniform(80.0, 140.0);
  phantom.pet.geometry = GeometryCentredAt({ { 80, 80, 48 } }, { 3.3, 3.3, 3.3 }, Identity(), petCentre);

  DrawCorpusPose(random, 10.0, 15.0, 15.0, model.brainCentre, phantom.mr);
  DrawCorpusPose(random, 10.0, 15.0, 0.0, model.brainCentre, phantom.ct);
  DrawCorpusPose(random, 10.0, 15.0, 0.0, model.brainCentre, phantom.pet);
  const double petFwhmXY = random.Uniform(4.5, 6.0);
  const double petFwhmZ = random.Uniform(4.5, 6.0);

  // MR: 4 mm thick slices every 5 mm, a trapezoidal profile (flat to +-1.5 mm, zero at +-2.5 mm).
  std::vector<double> mrOffsets;
  std::vector<double> mrWeights;
  for (int s = 0; s < 10; ++s)
  {
    const double o = -2.25 + 0.5 * s;
    mrOffsets.push_back(o);
    mrWeights.push_back(std::clamp(2.5 - std::abs(o), 0.0, 1.0));
  }
  phantom.mr.image =
    AcquireAveraged(model.mr, phantom.mr.imageToModel, phantom.mr.geometry, AlongTheNormal(mrOffsets), mrWeights, 0.0f);
  // CT: a triangular profile of FWHM 3 mm (zero at +-3 mm), four sub-slices.
  const std::vector<double> ctOffsets = { -2.25, -0.75, 0.75, 2.25 };
  std::vector<double>       ctWeights;
  for (double o : ctOffsets)
  {
    ctWeights.push_back(1.0 - std::abs(o) / 3.0);
  }
  phantom.ct.image = AcquireAveraged(
    model.ct, phantom.ct.imageToModel, phantom.ct.geometry, AlongTheNormal(ctOffsets), ctWeights, -1000.0f);
  // PET: the sharp PSF, a broad scatter background, point sampling.
  {
    auto          blurred = BlurModel(model.pet, petFwhmXY, petFwhmXY, petFwhmZ);
    const auto    scatter = BlurModel(model.pet, 60.0, 60.0, 60.0);
    float *       b = blurred->GetBufferPointer();
    const float * s = scatter->GetBufferPointer();
    const auto    n = VoxelCount(blurred);
    for (std::size_t i = 0; i < n; ++i)
    {
      b[i] += 0.1f * s[i];
    }
    phantom.pet.image = Acquire(blurred, phantom.pet.imageToModel, phantom.pet.geometry, 1, 0.0f);
  }

  phantom.mr.acquisition = Json::Object()
                             .Set("weighting", "T2")
                             .Set("slice_thickness_mm", 4.0)
                             .Set("slice_gap_mm", 1.0)
                             .Set("slice_profile", ProfileJson("trapezoid, FWHM 4 mm", mrOffsets, mrWeights))
                             .Set("tilt_about_x_degrees", mrTilt);
  phantom.mr.acquisition.Set("bias", ApplyCoilBumps(phantom.mr.image, phantom.mr.geometry, random));
  phantom.ct.acquisition =
    Json::Object().Set("slice_profile", ProfileJson("triangle, FWHM 3 mm", ctOffsets, ctWeights));
  phantom.ct.acquisition.Set("bed", AddHeadrest(phantom.ct.image));
  phantom.ct.acquisition.Set("streaks", AddStreaks(phantom.ct.image, random));
  phantom.pet.acquisition = Json::Object()
                              .Set("psf_fwhm_mm_model_xyz", Triple(petFwhmXY, petFwhmXY, petFwhmZ))
                              .Set("scatter", "0.1 x the activity blurred with 60 mm FWHM")
                              .Set("slice_profile", "point sampling of the blurred activity");
  if (addNoise)
  {
    AddRicianNoise(phantom.mr.image, random, 2.5);
    AddGaussianNoise(phantom.ct.image, random, 12.0);
    AddPoissonNoise(phantom.pet.image, random, 5.0);
    phantom.mr.acquisition.Set("noise", "Rician, sigma 2.5");
    phantom.ct.acquisition.Set("noise", "Gaussian, sigma 12 HU");
    phantom.pet.acquisition.Set("noise", "Poisson, 5 counts per unit of activity");
  }
  // A scanner's CT stores whole Hounsfield units.
  {
    float *    v = phantom.ct.image->GetBufferPointer();
    const auto n = VoxelCount(phantom.ct.image);
    for (std::size_t i = 0; i < n; ++i)
    {
      v[i] = std::round(v[i]);
    }
  }
  phantom.ct.acquisition.Set("quantisation", "whole HU (rounded)");
  return phantom;
}
} // namespace tsallis
