/*=========================================================================
 *  The corpus generator "itk-head"; see tsallisItkHeadPhantom.h for the
 *  model. It shares with the other generators only the pose convention
 *  (MakeImageToModel through DrawCorpusPose, ComposeTruth), the random
 *  numbers and the basic resampling, distance, blur and noise functions of
 *  tsallisCorpusPhantomTools.h.
 *=========================================================================*/
#include "tsallisItkHeadPhantom.h"

#include "tsallisCommon.h"
#include "tsallisCorpusPhantomTools.h"

#include "itkAffineTransform.h"
#include "itkBSplineInterpolateImageFunction.h"
#include "itkImageRegionIteratorWithIndex.h"
#include "itkResampleImageFilter.h"
#include "itkSmoothingRecursiveGaussianImageFilter.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <stdexcept>

namespace tsallis
{
namespace
{
using namespace corpus;
using Vector3 = std::array<double, 3>;

const char * const t1Name = "KmeansTest_T1UCharRaw.nii.gz";
const char * const brainName = "KmeansTest_T1RawSkullStrip.nii.gz";

PhantomImageType::Pointer
ReadInput(const std::string & directory, const std::string & name)
{
  const std::string path = TemplatePath(directory, name);
  std::error_code   ec;
  if (!std::filesystem::exists(path, ec))
  {
    throw InputError("cannot read the input '" + path +
                     "': no such file (Debian package insighttoolkit5-examples installs it)");
  }
  return ReadImage<3>(path);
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

/** A one-dimensional Gaussian mixture of three classes, ordered by increasing mean. */
struct Mixture
{
  std::array<double, 3> weight{ 0, 0, 0 };
  std::array<double, 3> mean{ 0, 0, 0 };
  std::array<double, 3> sigma{ 1, 1, 1 };

  /** The posteriors of the three classes at v; v is clamped to [mean[0], mean[2]] first, so that the darkest and the
   * brightest class keep their tails (a broad middle class cannot take them over). */
  std::array<double, 3>
  Posteriors(double v) const
  {
    v = std::clamp(v, mean[0], mean[2]);
    std::array<double, 3> p;
    double                sum = 0.0;
    for (int k = 0; k < 3; ++k)
    {
      const double z = (v - mean[k]) / sigma[k];
      p[k] = weight[k] / sigma[k] * std::exp(-0.5 * z * z);
      sum += p[k];
    }
    for (double & q : p)
    {
      q = sum > 0.0 ? q / sum : 1.0 / 3.0;
    }
    return p;
  }

  Json
  ToJson() const
  {
    return Json::Object()
      .Set("weights", Triple(weight[0], weight[1], weight[2]))
      .Set("means", Triple(mean[0], mean[1], mean[2]))
      .Set("sigmas", Triple(sigma[0], sigma[1], sigma[2]));
  }
};

/** Fits a three-class Gaussian mixture to the values by expectation maximisation on a 512-bin histogram, started at
 * their 15th, 50th and 85th percentiles with equal weights; tied: one variance shared by the classes. */
Mixture
FitMixture(const std::vector<float> & values, const std::string & what, bool tied)
{
  if (values.size() < 1000)
  {
    throw std::runtime_error("the itk-head phantom's " + what + " is (nearly) empty");
  }
  constexpr std::size_t bins = 512;
  const auto [minIt, maxIt] = std::minmax_element(values.begin(), values.end());
  const double        lo = *minIt;
  const double        width = std::max(1e-6, (*maxIt - lo) / static_cast<double>(bins));
  std::vector<double> histogram(bins, 0.0);
  for (float v : values)
  {
    histogram[std::min(bins - 1, static_cast<std::size_t>((v - lo) / width))] += 1.0;
  }
  const auto binValue = [lo, width](std::size_t b) { return lo + (static_cast<double>(b) + 0.5) * width; };
  const auto percentile = [&](double q) {
    const double target = q * static_cast<double>(values.size());
    double       sum = 0.0;
    for (std::size_t b = 0; b < bins; ++b)
    {
      sum += histogram[b];
      if (sum >= target)
      {
        return binValue(b);
      }
    }
    return binValue(bins - 1);
  };
  Mixture      m;
  const double spread = std::max(2.0 * width, (percentile(0.95) - percentile(0.05)) / 6.0);
  m.mean = { percentile(0.15), percentile(0.5), percentile(0.85) };
  m.weight = { 1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0 };
  m.sigma = { spread, spread, spread };
  const double total = static_cast<double>(values.size());
  const double minimumSigma = std::max(0.5, width);
  for (int iteration = 0; iteration < 300; ++iteration)
  {
    std::array<double, 3> n = { 0, 0, 0 };
    std::array<double, 3> s1 = { 0, 0, 0 };
    std::array<double, 3> s2 = { 0, 0, 0 };
    for (std::size_t b = 0; b < bins; ++b)
    {
      if (histogram[b] <= 0.0)
      {
        continue;
      }
      const double          v = binValue(b);
      std::array<double, 3> p;
      double                sum = 0.0;
      for (int k = 0; k < 3; ++k)
      {
        const double z = (v - m.mean[k]) / m.sigma[k];
        p[k] = m.weight[k] / m.sigma[k] * std::exp(-0.5 * z * z);
        sum += p[k];
      }
      for (int k = 0; k < 3; ++k)
      {
        const double r = histogram[b] * (sum > 0.0 ? p[k] / sum : 1.0 / 3.0);
        n[k] += r;
        s1[k] += r * v;
        s2[k] += r * v * v;
      }
    }
    double change = 0.0;
    double scatter = 0.0;
    for (int k = 0; k < 3; ++k)
    {
      if (n[k] < 1.0)
      {
        continue;
      }
      const double mean = s1[k] / n[k];
      const double classScatter = std::max(0.0, s2[k] - n[k] * mean * mean);
      scatter += classScatter;
      change += std::abs(mean - m.mean[k]);
      m.mean[k] = mean;
      m.weight[k] = n[k] / total;
      if (!tied)
      {
        const double sigma = std::max(minimumSigma, std::sqrt(classScatter / n[k]));
        change += std::abs(sigma - m.sigma[k]);
        m.sigma[k] = sigma;
      }
    }
    if (tied)
    {
      const double sigma = std::max(minimumSigma, std::sqrt(scatter / total));
      change += std::abs(sigma - m.sigma[0]);
      m.sigma = { sigma, sigma, sigma };
    }
    if (change < 1e-6)
    {
      break;
    }
  }
  // Keep the classes ordered by their means.
  std::array<int, 3> order = { 0, 1, 2 };
  std::sort(order.begin(), order.end(), [&m](int a, int b) { return m.mean[a] < m.mean[b]; });
  Mixture sorted;
  for (int k = 0; k < 3; ++k)
  {
    sorted.weight[k] = m.weight[order[k]];
    sorted.mean[k] = m.mean[order[k]];
    sorted.sigma[k] = m.sigma[order[k]];
  }
  return sorted;
}

/** The posteriors of a mixture tabulated on [0, upper] in 4096 steps (the T1 is 8-bit data, resampled). */
class PosteriorTable
{
public:
  PosteriorTable(const Mixture & mixture, double upper)
    : m_Step(upper / 4095.0)
    , m_Table(4096)
  {
    for (std::size_t i = 0; i < m_Table.size(); ++i)
    {
      m_Table[i] = mixture.Posteriors(static_cast<double>(i) * m_Step);
    }
  }
  const std::array<double, 3> &
  operator()(double v) const
  {
    const auto i = static_cast<long>(std::lround(v / m_Step));
    return m_Table[static_cast<std::size_t>(std::clamp(i, 0L, static_cast<long>(m_Table.size()) - 1))];
  }

private:
  double                             m_Step;
  std::vector<std::array<double, 3>> m_Table;
};

/** The value of every tissue in one modality. */
struct TissueValues
{
  double csf;
  double grey;
  double white;
  double bone;
  double diploe;
  double soft;
  double fat;
  double air;

  Json
  ToJson() const
  {
    return Json::Object()
      .Set("csf", csf)
      .Set("grey", grey)
      .Set("white", white)
      .Set("bone", bone)
      .Set("diploe", diploe)
      .Set("soft_tissue", soft)
      .Set("fat", fat)
      .Set("air", air);
  }
};

/** The 1 mm model: MR (proton density), CT (HU) and PET (FDG-like activity) images and the brain's centre. */
struct ItkHeadModel
{
  PhantomImageType::Pointer mr;
  PhantomImageType::Pointer ct;
  PhantomImageType::Pointer pet;
  itk::Point<double, 3>     brainCentre;
  Json                      description;
};

PhantomImageType::Pointer
ResampleThrough(const PhantomImageType * input, const itk::AffineTransform<double, 3> * transform,
                const PhantomImageType * grid, bool cubic)
{
  auto filter = itk::ResampleImageFilter<PhantomImageType, PhantomImageType, double>::New();
  filter->SetInput(input);
  filter->SetTransform(transform);
  filter->SetOutputParametersFromImage(grid);
  filter->SetDefaultPixelValue(0.0f);
  if (cubic)
  {
    auto interpolator = itk::BSplineInterpolateImageFunction<PhantomImageType, double, double>::New();
    interpolator->SetSplineOrder(3);
    filter->SetInterpolator(interpolator);
  }
  filter->Update();
  PhantomImageType::Pointer out = filter->GetOutput();
  out->DisconnectPipeline();
  return out;
}

ItkHeadModel
BuildItkHeadModel(const std::string & directory, PhantomRandom & random)
{
  const auto t1 = ReadInput(directory, t1Name);
  const auto strip = ReadInput(directory, brainName);
  if (t1->GetLargestPossibleRegion() != strip->GetLargestPossibleRegion())
  {
    throw std::runtime_error(std::string(t1Name) + " and " + brainName + " are not on the same grid");
  }
  // The brain: labels 5 and 6 of the skull-stripped image (label 4 marks a few stray voxels outside the head).
  auto sourceBrain = NewImageLike(strip, 0.0f);
  {
    const std::size_t n = VoxelCount(strip);
    for (std::size_t i = 0; i < n; ++i)
    {
      sourceBrain->GetBufferPointer()[i] = strip->GetBufferPointer()[i] >= 4.5f ? 1.0f : 0.0f;
    }
  }
  Vector3                     boxLow;
  Vector3                     boxHigh;
  const itk::Point<double, 3> q0 = MaskCentre(sourceBrain, std::string("the brain of ") + brainName, &boxLow, &boxHigh);

  // Per seed: the head's scale, the CSF rim and every tissue's values.
  Vector3 scale;
  for (double & s : scale)
  {
    s = random.Uniform(0.95, 1.05);
  }
  const double       csfRim = random.Uniform(1.0, 2.5);
  const TissueValues mrValues = { random.Uniform(85, 95), random.Uniform(75, 82),
                                  random.Uniform(60, 67), random.Uniform(5, 10),
                                  random.Uniform(55, 65), random.Uniform(50, 58),
                                  random.Uniform(85, 95), 0.0 };
  const TissueValues ctValues = { random.Uniform(3, 10),     random.Uniform(36, 42),
                                  random.Uniform(26, 31),    random.Uniform(1200, 1600),
                                  random.Uniform(450, 750),  random.Uniform(40, 55),
                                  random.Uniform(-110, -80), -1000.0 };
  const double       petWhite = 2.5;
  const double       greyToWhite = random.Uniform(3.0, 4.0);
  const TissueValues petValues = { 0.05 * petWhite, greyToWhite * petWhite, petWhite,       0.12 * petWhite,
                                   0.3 * petWhite,  0.35 * petWhite,        0.1 * petWhite, 0.0 };
  struct Wave
  {
    Vector3 direction;
    double  wavelength;
    double  phase;
    double  amplitude;
  };
  std::array<Wave, 3> waves;
  Json                wavesJson = Json::Array();
  for (auto & w : waves)
  {
    w.direction = RandomUnitVector(random);
    w.wavelength = random.Uniform(60.0, 120.0);
    w.phase = random.Uniform(0.0, 2.0 * pi);
    w.amplitude = random.Uniform(0.03, 0.06);
    wavesJson.Push(Json::Object()
                     .Set("direction", Triple(w.direction[0], w.direction[1], w.direction[2]))
                     .Set("wavelength_mm", w.wavelength)
                     .Set("phase_rad", w.phase)
                     .Set("amplitude", w.amplitude));
  }

  // The 1 mm model grid around the scaled brain (model point 0 = the brain's centre in the source): 25 mm beyond
  // the brain on every side but the bottom, 45 mm below it (the skull base and the upper neck).
  auto         model = PhantomImageType::New();
  itk::Size<3> size;
  double       origin[3];
  for (unsigned int d = 0; d < 3; ++d)
  {
    const double low = scale[d] * (boxLow[d] - q0[d]) - (d == 2 ? 45.0 : 25.0);
    const double high = scale[d] * (boxHigh[d] - q0[d]) + 25.0;
    origin[d] = std::floor(low);
    size[d] = static_cast<itk::SizeValueType>(std::ceil(high) - origin[d]) + 1;
  }
  model->SetRegions(size);
  model->SetOrigin(origin);
  model->Allocate();
  const auto    toSource = ScalingToSource(scale, q0);
  const auto    t1Model = ResampleThrough(t1, toSource, model, true);
  const auto    brainModel = ResampleThrough(sourceBrain, toSource, model, false);
  const auto    n = VoxelCount(model);
  float *       t = t1Model->GetBufferPointer();
  const float * b = brainModel->GetBufferPointer();
  for (std::size_t i = 0; i < n; ++i)
  {
    t[i] = std::clamp(t[i], 0.0f, 255.0f); // the cubic B-spline overshoots at edges
  }

  // The brain's mixture (CSF, grey, white) on the voxels that are mostly brain.
  auto               brainBinary = NewImageLike(model, 0.0f);
  std::vector<float> brainT1;
  for (std::size_t i = 0; i < n; ++i)
  {
    if (b[i] >= 0.5f)
    {
      brainBinary->GetBufferPointer()[i] = 1.0f;
      brainT1.push_back(t[i]);
    }
  }
  // One variance shared by the brain's classes: with free variances a broad dark class takes most of the
  // partial-volume grey matter of this bias-uncorrected T1 (40 % of the brain). Outside the brain the classes differ
  // in their spread (the bright fat and marrow most): free variances.
  const Mixture               brainMixture = FitMixture(brainT1, "brain", true);
  const itk::Point<double, 3> brainCentre = MaskCentre(brainBinary, "the itk-head phantom's scaled brain");
  const auto                  distanceImage = SignedDistance(brainBinary);
  const float *               distance = distanceImage->GetBufferPointer();

  // The head: everything but the air connected to the model's faces (not the bottom one, where the neck leaves).
  std::vector<float> outside(n);
  for (std::size_t i = 0; i < n; ++i)
  {
    outside[i] = std::max(0.0f, distance[i]);
  }
  const double airThreshold = brainMixture.mean[0] / 3.0;
  const auto   air = AirAroundHead(t1Model, airThreshold, outside, 5.0f);
  auto         headBinary = NewImageLike(model, 0.0f);
  for (std::size_t i = 0; i < n; ++i)
  {
    headBinary->GetBufferPointer()[i] = air[i] ? 0.0f : 1.0f;
  }
  PhantomImageType::Pointer headFraction;
  {
    using FilterType = itk::SmoothingRecursiveGaussianImageFilter<PhantomImageType, PhantomImageType>;
    auto filter = FilterType::New();
    filter->SetInput(headBinary);
    filter->SetSigma(0.8);
    filter->Update();
    headFraction = filter->GetOutput();
    headFraction->DisconnectPipeline();
  }
  const float *      h = headFraction->GetBufferPointer();
  std::vector<float> outerT1;
  for (std::size_t i = 0; i < n; ++i)
  {
    if (!air[i] && b[i] < 0.5f && distance[i] <= 20.0f)
    {
      outerT1.push_back(t[i]);
    }
  }
  const Mixture        outerMixture = FitMixture(outerT1, "head outside the brain", false);
  const PosteriorTable brainPosteriors(brainMixture, 256.0);
  const PosteriorTable outerPosteriors(outerMixture, 256.0);

  ItkHeadModel result;
  result.brainCentre = brainCentre;
  result.mr = NewImageLike(model, 0.0f);
  result.ct = NewImageLike(model, -1000.0f);
  result.pet = NewImageLike(model, 0.0f);
  float *                       mr = result.mr->GetBufferPointer();
  float *                       ct = result.ct->GetBufferPointer();
  float *                       pet = result.pet->GetBufferPointer();
  std::array<double, 8>         volume{}; // mm^3 of csf, grey, white, bone, diploe, soft, fat, air
  const itk::Point<double, 3> & c = brainCentre;
  std::size_t                   i = 0;
  for (std::size_t z = 0; z < size[2]; ++z)
  {
    for (std::size_t y = 0; y < size[1]; ++y)
    {
      for (std::size_t x = 0; x < size[0]; ++x, ++i)
      {
        const double                fb = std::clamp(static_cast<double>(b[i]), 0.0, 1.0);
        const double                head = std::max(fb, std::clamp(static_cast<double>(h[i]), 0.0, 1.0));
        const double                fo = head - fb;
        const auto &                pb = brainPosteriors(t[i]);
        const auto &                po = outerPosteriors(t[i]);
        const double                d = distance[i];
        const double                boneWeight = d < csfRim ? 0.0 : std::clamp((csfRim + 20.0 - d) / 8.0, 0.0, 1.0);
        const double                darkCsf = d < csfRim ? 1.0 : 0.0;
        const double                brightDiploe = d < csfRim + 7.0 ? 1.0 : 0.0;
        const std::array<double, 8> f = { fb * pb[0] + fo * po[0] * darkCsf,
                                          fb * pb[1],
                                          fb * pb[2],
                                          fo * po[0] * (1.0 - darkCsf) * boneWeight,
                                          fo * po[2] * brightDiploe,
                                          fo * (po[1] + po[0] * (1.0 - darkCsf) * (1.0 - boneWeight)),
                                          fo * po[2] * (1.0 - brightDiploe),
                                          1.0 - head };
        const double                px = origin[0] + static_cast<double>(x) - c[0];
        const double                py = origin[1] + static_cast<double>(y) - c[1];
        const double                pz = origin[2] + static_cast<double>(z) - c[2];
        double                      greyUptake = 1.0;
        for (const auto & w : waves)
        {
          greyUptake +=
            w.amplitude *
            std::cos(2.0 * pi * (w.direction[0] * px + w.direction[1] * py + w.direction[2] * pz) / w.wavelength +
                     w.phase);
        }
        const auto mix = [&f](const TissueValues & v, double greyFactor) {
          return f[0] * v.csf + f[1] * v.grey * greyFactor + f[2] * v.white + f[3] * v.bone + f[4] * v.diploe +
                 f[5] * v.soft + f[6] * v.fat + f[7] * v.air;
        };
        mr[i] = static_cast<float>(mix(mrValues, 1.0));
        ct[i] = static_cast<float>(mix(ctValues, 1.0));
        pet[i] = static_cast<float>(mix(petValues, greyUptake));
        for (unsigned int k = 0; k < 8; ++k)
        {
          volume[k] += f[k];
        }
      }
    }
  }
  const double brainVolume = volume[0] + volume[1] + volume[2];
  result.description =
    Json::Object()
      .Set("anatomy",
           std::string(t1Name) +
             " (ITK's example T1 head of a human subject, 2 x 2 x 3 mm coronal slices, with skull, "
             "scalp, face and neck) and its brain mask " +
             brainName +
             " (labels 5, 6), scaled about the brain's centre of mass and resampled on a 1 mm grid (T1 cubic "
             "B-spline, brain mask linear: the brain fraction)")
      .Set("scale_xyz", Triple(scale[0], scale[1], scale[2]))
      .Set("model_size", Json::Array().Push(size[0]).Push(size[1]).Push(size[2]))
      .Set("tissue_model",
           "soft posteriors of two 3-class Gaussian mixtures fitted by EM (the brain's with one shared variance) to "
           "the T1: in the brain CSF / grey / white, "
           "outside it dark / mid / bright; every voxel = brain fraction b x the brain posteriors + (head fraction h - "
           "b) x the outer ones; dark = CSF for d < c, bone up to c + 12 mm fading to soft tissue at c + 20 mm; bright "
           "= diploe for d < c + 7 mm, fat beyond; mid = soft tissue (d the Maurer distance to the brain)")
      .Set("brain_mixture", brainMixture.ToJson())
      .Set("outer_mixture", outerMixture.ToJson())
      .Set("air_threshold", airThreshold)
      .Set("csf_rim_mm", csfRim)
      .Set("brain_centre_mm", PhantomPointJson(brainCentre))
      .Set("volumes_ml",
           Json::Object()
             .Set("brain", brainVolume / 1000.0)
             .Set("csf", volume[0] / 1000.0)
             .Set("grey", volume[1] / 1000.0)
             .Set("white", volume[2] / 1000.0)
             .Set("bone", volume[3] / 1000.0)
             .Set("diploe", volume[4] / 1000.0)
             .Set("soft_tissue", volume[5] / 1000.0)
             .Set("fat", volume[6] / 1000.0))
      .Set("mr_proton_density", mrValues.ToJson())
      .Set("ct_hu", ctValues.ToJson())
      .Set("pet_activity",
           Json::Object()
             .Set("tracer", "FDG-like: grey matter 3-4 x white, CSF near 0")
             .Set("grey_to_white", greyToWhite)
             .Set("values", petValues.ToJson())
             .Set("grey_variation", "1 + sum a cos(2 pi u.(x - brain centre) / lambda + phi)")
             .Set("grey_waves", wavesJson));
  return result;
}

/** The offsets' components along the slice normal (the image's third axis), for the profile's record. */
std::vector<double>
NormalOffsets(const std::vector<Vector3> & offsets)
{
  std::vector<double> normal;
  for (const auto & o : offsets)
  {
    normal.push_back(o[2]);
  }
  return normal;
}

/** The sagittal MR's direction cosines: rows along +y (posterior), columns along -z (head to foot), slices along +x
 * (the head's left-right axis). */
itk::Matrix<double, 3, 3>
SagittalDirection()
{
  itk::Matrix<double, 3, 3> m;
  m.Fill(0.0);
  m(1, 0) = 1.0;
  m(2, 1) = -1.0;
  m(0, 2) = 1.0;
  return m;
}

/** Multiplies the MR by the receive sensitivity of a posterior loop coil on a volume coil,
 * g = a0 + a1 ((R^2 + D^2) / (R^2 + |x - x_coil|^2))^(3/2) with x_coil D mm behind (+y) the slab's centre. */
Json
ApplyLoopCoil(PhantomImageType * image, const PhantomGeometry & g, PhantomRandom & random)
{
  const double          radius = random.Uniform(70.0, 100.0);
  const double          behind = random.Uniform(110.0, 140.0);
  const double          a1 = random.Uniform(0.12, 0.25);
  const double          a0 = 1.0 - a1;
  itk::Point<double, 3> coil = g.Centre();
  coil[1] += behind;
  const double r2 = radius * radius;
  for (itk::ImageRegionIteratorWithIndex<PhantomImageType> it(image, image->GetLargestPossibleRegion()); !it.IsAtEnd();
       ++it)
  {
    itk::Point<double, 3> x;
    image->TransformIndexToPhysicalPoint(it.GetIndex(), x);
    const double ratio = (r2 + behind * behind) / (r2 + x.SquaredEuclideanDistanceTo(coil));
    it.Set(static_cast<float>(it.Get() * (a0 + a1 * ratio * std::sqrt(ratio))));
  }
  return Json::Object()
    .Set("model", "a0 + a1 ((R^2 + D^2) / (R^2 + |x - x_coil|^2))^(3/2), x physical (posterior loop coil)")
    .Set("coil_centre_mm", PhantomPointJson(coil))
    .Set("radius_mm", radius)
    .Set("distance_behind_centre_mm", behind)
    .Set("a0", a0)
    .Set("a1", a1);
}

/** Adds low-dose CT noise: white Gaussian noise filtered in every slice by a Gaussian of sigma 0.7 mm (separable,
 * radius 3 sigma), rescaled to the standard deviation sigmaHu. */
void
AddCorrelatedCtNoise(PhantomImageType * ct, PhantomRandom & random, double sigmaHu)
{
  const auto        size = ct->GetLargestPossibleRegion().GetSize();
  const auto        spacing = ct->GetSpacing();
  const std::size_t nx = size[0];
  const std::size_t ny = size[1];
  const double      sx = 0.7 / spacing[0];
  const double      sy = 0.7 / spacing[1];
  const auto        kernel = [](double s) {
    const int           radius = static_cast<int>(std::ceil(3.0 * s));
    std::vector<double> k(2 * radius + 1);
    double              sum = 0.0;
    for (int j = -radius; j <= radius; ++j)
    {
      k[j + radius] = std::exp(-0.5 * j * j / (s * s));
      sum += k[j + radius];
    }
    for (double & v : k)
    {
      v /= sum;
    }
    return k;
  };
  const auto kx = kernel(sx);
  const auto ky = kernel(sy);
  double     energyX = 0.0;
  double     energyY = 0.0;
  for (double v : kx)
  {
    energyX += v * v;
  }
  for (double v : ky)
  {
    energyY += v * v;
  }
  const double        gain = sigmaHu / std::sqrt(energyX * energyY);
  const int           rx = static_cast<int>(kx.size() / 2);
  const int           ry = static_cast<int>(ky.size() / 2);
  std::vector<double> white(nx * ny);
  std::vector<double> alongX(nx * ny);
  float *             v = ct->GetBufferPointer();
  for (std::size_t z = 0; z < size[2]; ++z)
  {
    for (double & w : white)
    {
      w = random.Normal();
    }
    for (std::size_t y = 0; y < ny; ++y)
    {
      for (std::size_t x = 0; x < nx; ++x)
      {
        double sum = 0.0;
        for (int j = -rx; j <= rx; ++j)
        {
          // Periodic continuation: the noise is stationary up to the slice's edges.
          const std::size_t xx = static_cast<std::size_t>(static_cast<long>(x + nx) + j) % nx;
          sum += kx[j + rx] * white[y * nx + xx];
        }
        alongX[y * nx + x] = sum;
      }
    }
    for (std::size_t y = 0; y < ny; ++y)
    {
      for (std::size_t x = 0; x < nx; ++x)
      {
        double sum = 0.0;
        for (int j = -ry; j <= ry; ++j)
        {
          const std::size_t yy = static_cast<std::size_t>(static_cast<long>(y + ny) + j) % ny;
          sum += ky[j + ry] * alongX[yy * nx + x];
        }
        v[(z * ny + y) * nx + x] += static_cast<float>(gain * sum);
      }
    }
  }
}
} // namespace

std::string
ItkHeadPhantomDefaultDataDirectory()
{
  return "/usr/share/doc/insighttoolkit5-examples/examples/Data";
}

std::vector<std::string>
ItkHeadPhantomInputNames()
{
  return { t1Name, brainName };
}

CorpusPhantom
SynthesiseItkHeadPhantom(const std::string & directory, unsigned int seed, bool addNoise)
{
  PhantomRandom      random(seed * 2654435761U + 40503U);
  const ItkHeadModel model = BuildItkHeadModel(directory, random);
  CorpusPhantom      phantom = StartCorpusPhantom("itk-head", seed, ".mhd", model.description);
  phantom.rireMr = "MR_PD";

  // Grids: a sagittal 2D PD slab, a thin-pixel head CT covering part of the head, an older scanner's brain PET.
  phantom.mr.geometry = CentredGeometry({ { 256, 256, 34 } }, { 0.94, 0.94, 4.0 }, SagittalDirection());
  phantom.ct.geometry = CentredGeometry({ { 512, 512, 56 } }, { 0.45, 0.45, 2.0 }, Identity());
  phantom.pet.geometry = CentredGeometry({ { 128, 128, 63 } }, { 2.06, 2.06, 2.425 }, Identity());
  DrawCorpusPose(random, 12.0, 12.0, 0.0, model.brainCentre, phantom.mr);
  const double mrSlabShift = random.Uniform(-10.0, 10.0);
  phantom.mr.translationMm[0] += mrSlabShift;
  phantom.mr.imageToModel =
    MakeImageToModel(phantom.mr.geometry, model.brainCentre, phantom.mr.rotationDegrees, phantom.mr.translationMm);
  DrawCorpusPose(random, 12.0, 12.0, 25.0, model.brainCentre, phantom.ct);
  DrawCorpusPose(random, 12.0, 12.0, 0.0, model.brainCentre, phantom.pet);
  const double petFwhmXY = random.Uniform(5.0, 6.5);
  const double petFwhmZ = random.Uniform(6.5, 8.0);
  const double ctNoise = random.Uniform(30.0, 40.0);

  // MR: slices 3 mm thick every 4 mm, a cos^2 profile of FWHM 3 mm (zero at +-3 mm), six sub-slices.
  std::vector<Vector3> mrOffsets;
  std::vector<double>  mrWeights;
  for (int s = 0; s < 6; ++s)
  {
    const double o = -2.5 + 1.0 * s;
    const double c = std::cos(pi * o / 6.0);
    mrOffsets.push_back({ 0.0, 0.0, o });
    mrWeights.push_back(c * c);
  }
  phantom.mr.image =
    AcquireAveraged(model.mr, phantom.mr.imageToModel, phantom.mr.geometry, mrOffsets, mrWeights, 0.0f);
  phantom.mr.acquisition =
    Json::Object()
      .Set("weighting", "proton density")
      .Set("orientation", "sagittal 2D slices (slice normal along the head's left-right axis)")
      .Set("slice_thickness_mm", 3.0)
      .Set("slice_gap_mm", 1.0)
      .Set("slab_shift_mm_model_x", mrSlabShift)
      .Set("slice_profile", ProfileJson("cos^2, FWHM 3 mm", NormalOffsets(mrOffsets), mrWeights));
  phantom.mr.acquisition.Set("bias", ApplyLoopCoil(phantom.mr.image, phantom.mr.geometry, random));

  // CT: a 2 mm box convolved with a Gaussian of sigma 0.45 mm, five sub-slices 0.8 mm apart.
  std::vector<Vector3> ctOffsets;
  std::vector<double>  ctWeights;
  for (int s = 0; s < 5; ++s)
  {
    const double o = -1.6 + 0.8 * s;
    const double edge = 0.45 * std::sqrt(2.0);
    ctOffsets.push_back({ 0.0, 0.0, o });
    ctWeights.push_back(0.5 * (std::erf((o + 1.0) / edge) - std::erf((o - 1.0) / edge)));
  }
  phantom.ct.image =
    AcquireAveraged(model.ct, phantom.ct.imageToModel, phantom.ct.geometry, ctOffsets, ctWeights, -1000.0f);
  phantom.ct.acquisition =
    Json::Object()
      .Set("coverage_mm", 112.0)
      .Set("slice_profile",
           ProfileJson(
             "2 mm box convolved with a Gaussian of sigma 0.45 mm (erf edges)", NormalOffsets(ctOffsets), ctWeights));

  // PET: a Gaussian core with a tail, scatter, the mean over each voxel (2 x 2 x 2 sub-samples).
  {
    auto          blurred = BlurModel(model.pet, petFwhmXY, petFwhmXY, petFwhmZ);
    const auto    tail = BlurModel(model.pet, 2.5 * petFwhmXY, 2.5 * petFwhmXY, 2.5 * petFwhmZ);
    const auto    scatter = BlurModel(model.pet, 80.0, 80.0, 50.0);
    float *       p = blurred->GetBufferPointer();
    const float * q = tail->GetBufferPointer();
    const float * s = scatter->GetBufferPointer();
    const auto    count = VoxelCount(blurred);
    for (std::size_t i = 0; i < count; ++i)
    {
      p[i] = 0.8f * p[i] + 0.2f * q[i] + 0.12f * s[i];
    }
    std::vector<Vector3> offsets;
    for (int k = 0; k < 8; ++k)
    {
      offsets.push_back(
        { ((k & 1) ? 0.25 : -0.25) * 2.06, ((k & 2) ? 0.25 : -0.25) * 2.06, ((k & 4) ? 0.25 : -0.25) * 2.425 });
    }
    phantom.pet.image = AcquireAveraged(
      blurred, phantom.pet.imageToModel, phantom.pet.geometry, offsets, std::vector<double>(8, 1.0), 0.0f);
  }
  const double randoms = 0.08 * 2.5;
  phantom.pet.acquisition =
    Json::Object()
      .Set("psf", "0.8 G(core) + 0.2 G(2.5 core), Gaussian core of FWHM psf_fwhm_mm_model_xyz")
      .Set("psf_fwhm_mm_model_xyz", Triple(petFwhmXY, petFwhmXY, petFwhmZ))
      .Set("scatter", "0.12 x the activity blurred with 80 mm FWHM in the plane, 50 mm axially (not corrected)")
      .Set("sampling", "the mean over each voxel, 2 x 2 x 2 sub-samples")
      .Set("randoms_floor", randoms);
  if (addNoise)
  {
    AddRicianNoise(phantom.mr.image, random, 2.5);
    AddCorrelatedCtNoise(phantom.ct.image, random, ctNoise);
    AddPoissonNoise(phantom.pet.image, random, 8.0, randoms);
    phantom.mr.acquisition.Set("noise", "Rician, sigma 2.5");
    phantom.ct.acquisition.Set("noise", "Gaussian, correlated in the slice (sigma 0.7 mm filter)")
      .Set("noise_sigma_hu", ctNoise);
    phantom.pet.acquisition.Set(
      "noise", "Poisson, 8 counts per unit of (activity + scatter + randoms floor), randoms floor subtracted");
  }
  return phantom;
}
} // namespace tsallis
