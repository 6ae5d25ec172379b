/*=========================================================================
 *  The corpus generators "fuzzy" and "modern"; see tsallisCorpusPhantoms.h.
 *  They share with tsallis phantom only the pose convention (MakeImageToModel,
 *  ComposeTruth) and the random numbers: tissue model, intensities, PSF,
 *  slice profile, noise, bias, grids and file formats are their own. The
 *  building blocks (namespace tsallis::corpus) are declared in
 *  tsallisCorpusPhantomTools.h for the generators in other files.
 *=========================================================================*/
#include "tsallisCorpusPhantoms.h"

#include "tsallisCorpusPhantomTools.h"
#include "tsallisIniaPhantom.h"
#include "tsallisItkHeadPhantom.h"

#include "tsallisCommon.h"
#include "tsallisPhantomRandom.h"

#include "itkConnectedThresholdImageFilter.h"
#include "itkResampleImageFilter.h"
#include "itkSignedMaurerDistanceMapImageFilter.h"
#include "itkSmoothingRecursiveGaussianImageFilter.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <stdexcept>

namespace tsallis
{
namespace corpus
{
std::string
TemplatePath(const std::string & directory, const std::string & name)
{
  return (std::filesystem::path(directory) / name).string();
}

PhantomImageType::Pointer
ReadTemplate(const std::string & directory, const std::string & name)
{
  const std::string path = TemplatePath(directory, name);
  std::error_code   ec;
  if (!std::filesystem::exists(path, ec))
  {
    throw InputError("cannot read the template '" + path + "': no such file (Debian package mricron-data installs it)");
  }
  return ReadImage<3>(path);
}

PhantomImageType::Pointer
NewImageLike(const PhantomImageType * reference, float value)
{
  auto image = PhantomImageType::New();
  image->CopyInformation(reference);
  image->SetRegions(reference->GetLargestPossibleRegion());
  image->Allocate();
  image->FillBuffer(value);
  return image;
}

std::size_t
VoxelCount(const itk::ImageBase<3> * image)
{
  const auto size = image->GetLargestPossibleRegion().GetSize();
  return size[0] * size[1] * size[2];
}

PhantomImageType::Pointer
SignedDistance(const PhantomImageType * mask)
{
  auto binary = LabelImageType::New();
  binary->CopyInformation(mask);
  binary->SetRegions(mask->GetLargestPossibleRegion());
  binary->Allocate();
  const std::size_t n = VoxelCount(mask);
  for (std::size_t i = 0; i < n; ++i)
  {
    binary->GetBufferPointer()[i] = mask->GetBufferPointer()[i] > 0.0f ? 1 : 0;
  }
  auto distance = itk::SignedMaurerDistanceMapImageFilter<LabelImageType, PhantomImageType>::New();
  distance->SetInput(binary);
  distance->SetBackgroundValue(0);
  distance->SetInsideIsPositive(false);
  distance->SetSquaredDistance(false);
  distance->SetUseImageSpacing(true);
  distance->Update();
  PhantomImageType::Pointer out = distance->GetOutput();
  out->DisconnectPipeline();
  return out;
}

/** Euclidean distance (mm) of every voxel to the voxels where mask > 0 (0 inside), ITK's Maurer transform. */
std::vector<float>
DistanceToMask(const PhantomImageType * mask)
{
  const std::size_t  n = VoxelCount(mask);
  const auto         signedDistance = SignedDistance(mask);
  const float *      d = signedDistance->GetBufferPointer();
  std::vector<float> result(n);
  for (std::size_t i = 0; i < n; ++i)
  {
    result[i] = std::max(0.0f, d[i]);
  }
  return result;
}

/** The air around the head: voxels below threshold and further than minimumDistance mm from the brain, connected
 * (ITK's flood fill, face neighbours) to such voxels on the volume's faces other than its bottom one. */
std::vector<unsigned char>
AirAroundHead(const PhantomImageType * t1, double threshold, const std::vector<float> & distance, float minimumDistance)
{
  // Voxels near the brain (the dark skull among them) are made brighter than any threshold: the fill stops there.
  auto fillable = NewImageLike(t1, 0.0f);
  {
    const std::size_t n = VoxelCount(t1);
    const float *     in = t1->GetBufferPointer();
    float *           out = fillable->GetBufferPointer();
    for (std::size_t i = 0; i < n; ++i)
    {
      out[i] = distance[i] > minimumDistance ? in[i] : std::numeric_limits<float>::max();
    }
  }
  auto fill = itk::ConnectedThresholdImageFilter<PhantomImageType, LabelImageType>::New();
  fill->SetInput(fillable);
  fill->SetLower(std::numeric_limits<float>::lowest());
  fill->SetUpper(static_cast<float>(threshold));
  fill->SetReplaceValue(1);
  const auto size = t1->GetLargestPossibleRegion().GetSize();
  const auto start = t1->GetLargestPossibleRegion().GetIndex();
  bool       seeded = false;
  for (itk::IndexValueType z = 0; z < static_cast<itk::IndexValueType>(size[2]); ++z)
  {
    for (itk::IndexValueType y = 0; y < static_cast<itk::IndexValueType>(size[1]); ++y)
    {
      for (itk::IndexValueType x = 0; x < static_cast<itk::IndexValueType>(size[0]); ++x)
      {
        const bool face = x == 0 || y == 0 || x + 1 == static_cast<itk::IndexValueType>(size[0]) ||
                          y + 1 == static_cast<itk::IndexValueType>(size[1]) ||
                          z + 1 == static_cast<itk::IndexValueType>(size[2]);
        if (!face)
        {
          continue;
        }
        const PhantomImageType::IndexType index = { { start[0] + x, start[1] + y, start[2] + z } };
        if (fillable->GetPixel(index) < threshold)
        {
          fill->AddSeed(index);
          seeded = true;
        }
      }
    }
  }
  const std::size_t          n = VoxelCount(t1);
  std::vector<unsigned char> air(n, 0);
  if (!seeded)
  {
    return air;
  }
  fill->Update();
  std::copy(fill->GetOutput()->GetBufferPointer(), fill->GetOutput()->GetBufferPointer() + n, air.begin());
  return air;
}

/** Two-means of the given values (started at their 25th and 75th percentiles); returns the midpoint of the means. */
double
TwoMeansThreshold(std::vector<float> values)
{
  if (values.size() < 2)
  {
    throw std::runtime_error("the corpus phantom's tissue model found too few voxels to classify");
  }
  std::sort(values.begin(), values.end());
  double low = values[values.size() / 4];
  double high = values[(3 * values.size()) / 4];
  for (int iteration = 0; iteration < 100; ++iteration)
  {
    const double threshold = 0.5 * (low + high);
    const auto   split = std::lower_bound(values.begin(), values.end(), static_cast<float>(threshold));
    double       sumLow = 0.0;
    double       sumHigh = 0.0;
    for (auto it = values.begin(); it != split; ++it)
    {
      sumLow += *it;
    }
    for (auto it = split; it != values.end(); ++it)
    {
      sumHigh += *it;
    }
    const auto   nLow = static_cast<double>(split - values.begin());
    const auto   nHigh = static_cast<double>(values.end() - split);
    const double newLow = nLow > 0 ? sumLow / nLow : low;
    const double newHigh = nHigh > 0 ? sumHigh / nHigh : high;
    const bool   converged = std::abs(newLow - low) + std::abs(newHigh - high) < 1e-6;
    low = newLow;
    high = newHigh;
    if (converged)
    {
      break;
    }
  }
  return 0.5 * (low + high);
}

double
Median(std::vector<float> values)
{
  if (values.empty())
  {
    throw std::runtime_error("the corpus phantom's brain mask is empty");
  }
  const auto middle = values.begin() + static_cast<long>(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  return *middle;
}

itk::Point<double, 3>
MaskCentre(const PhantomImageType * mask, const std::string & what, std::array<double, 3> * low,
           std::array<double, 3> * high)
{
  itk::Vector<double, 3> sum;
  sum.Fill(0.0);
  std::array<double, 3> boxLow = { 1e30, 1e30, 1e30 };
  std::array<double, 3> boxHigh = { -1e30, -1e30, -1e30 };
  double                count = 0.0;
  for (itk::ImageRegionConstIteratorWithIndex<PhantomImageType> it(mask, mask->GetLargestPossibleRegion());
       !it.IsAtEnd();
       ++it)
  {
    if (it.Get() > 0.0f)
    {
      itk::Point<double, 3> p;
      mask->TransformIndexToPhysicalPoint(it.GetIndex(), p);
      for (unsigned int d = 0; d < 3; ++d)
      {
        sum[d] += p[d];
        boxLow[d] = std::min(boxLow[d], p[d]);
        boxHigh[d] = std::max(boxHigh[d], p[d]);
      }
      count += 1.0;
    }
  }
  if (count < 1000.0)
  {
    throw std::runtime_error(what + " is (nearly) empty");
  }
  itk::Point<double, 3> centre;
  for (unsigned int d = 0; d < 3; ++d)
  {
    centre[d] = sum[d] / count;
  }
  if (low != nullptr && high != nullptr)
  {
    *low = boxLow;
    *high = boxHigh;
  }
  return centre;
}

/** A grid whose field of view is centred on the physical origin. */
PhantomGeometry
CentredGeometry(const itk::Size<3> & size, const std::array<double, 3> & spacing,
                const itk::Matrix<double, 3, 3> & direction)
{
  PhantomGeometry g;
  g.size = size;
  g.direction = direction;
  for (unsigned int d = 0; d < 3; ++d)
  {
    g.spacing[d] = spacing[d];
  }
  for (unsigned int r = 0; r < 3; ++r)
  {
    g.origin[r] = 0.0;
    for (unsigned int k = 0; k < 3; ++k)
    {
      g.origin[r] -= direction(r, k) * spacing[k] * 0.5 * (static_cast<double>(size[k]) - 1.0);
    }
  }
  return g;
}

/** Draws a pose (angles in [-maxRotation, maxRotation] degrees, translations in [-maxTranslation, maxTranslation]
 * mm) and an extra shift along the model's z axis in [-maxSlabShift, maxSlabShift] mm. */
void
DrawCorpusPose(PhantomRandom & random, double maxRotation, double maxTranslation, double maxSlabShift,
               const itk::Point<double, 3> & brainCentre, CorpusModality & modality)
{
  for (double & a : modality.rotationDegrees)
  {
    a = random.Uniform(-maxRotation, maxRotation);
  }
  for (double & t : modality.translationMm)
  {
    t = random.Uniform(-maxTranslation, maxTranslation);
  }
  modality.translationMm[2] += maxSlabShift > 0.0 ? random.Uniform(-maxSlabShift, maxSlabShift) : 0.0;
  modality.imageToModel =
    MakeImageToModel(modality.geometry, brainCentre, modality.rotationDegrees, modality.translationMm);
}

/** Samples the model through W on the geometry with linear interpolation; with subSlices > 1 every voxel is the mean
 * of subSlices points spread evenly over its slice (a box slice profile of the slice thickness). */
PhantomImageType::Pointer
Acquire(const PhantomImageType * model, const PhantomTransformType * imageToModel, const PhantomGeometry & g,
        unsigned int subSlices, float background)
{
  PhantomGeometry fine = g;
  if (subSlices > 1)
  {
    fine.size[2] = g.size[2] * subSlices;
    fine.spacing[2] = g.spacing[2] / subSlices;
    const double shift = -0.5 * g.spacing[2] + 0.5 * fine.spacing[2];
    for (unsigned int r = 0; r < 3; ++r)
    {
      fine.origin[r] = g.origin[r] + g.direction(r, 2) * shift;
    }
  }
  auto resample = itk::ResampleImageFilter<PhantomImageType, PhantomImageType, double>::New();
  resample->SetInput(model);
  resample->SetTransform(imageToModel);
  resample->SetSize(fine.size);
  resample->SetOutputSpacing(fine.spacing);
  resample->SetOutputOrigin(fine.origin);
  PhantomImageType::DirectionType direction;
  for (unsigned int r = 0; r < 3; ++r)
  {
    for (unsigned int c = 0; c < 3; ++c)
    {
      direction(r, c) = g.direction(r, c);
    }
  }
  resample->SetOutputDirection(direction);
  resample->SetDefaultPixelValue(background);
  resample->Update();
  PhantomImageType::Pointer sampled = resample->GetOutput();
  sampled->DisconnectPipeline();
  if (subSlices <= 1)
  {
    return sampled;
  }
  auto image = PhantomImageType::New();
  image->SetRegions(g.size);
  image->SetSpacing(g.spacing);
  image->SetOrigin(g.origin);
  image->SetDirection(direction);
  image->Allocate();
  const std::size_t slice = g.size[0] * g.size[1];
  const float *     in = sampled->GetBufferPointer();
  float *           out = image->GetBufferPointer();
  for (std::size_t z = 0; z < g.size[2]; ++z)
  {
    for (std::size_t i = 0; i < slice; ++i)
    {
      double sum = 0.0;
      for (unsigned int s = 0; s < subSlices; ++s)
      {
        sum += in[(z * subSlices + s) * slice + i];
      }
      out[z * slice + i] = static_cast<float>(sum / subSlices);
    }
  }
  return image;
}

PhantomImageType::Pointer
AcquireAveraged(const PhantomImageType * model, const PhantomTransformType * imageToModel, const PhantomGeometry & g,
                const std::vector<std::array<double, 3>> & offsets, const std::vector<double> & weights,
                float background)
{
  PhantomImageType::Pointer image;
  double                    weightSum = 0.0;
  for (std::size_t s = 0; s < offsets.size(); ++s)
  {
    PhantomGeometry shifted = g;
    for (unsigned int r = 0; r < 3; ++r)
    {
      for (unsigned int k = 0; k < 3; ++k)
      {
        shifted.origin[r] += g.direction(r, k) * offsets[s][k];
      }
    }
    const auto sampled = Acquire(model, imageToModel, shifted, 1, background);
    const auto count = VoxelCount(sampled);
    if (!image)
    {
      image = PhantomImageType::New();
      image->CopyInformation(sampled);
      image->SetOrigin(g.origin);
      image->SetRegions(sampled->GetLargestPossibleRegion());
      image->Allocate();
      image->FillBuffer(0.0f);
    }
    const float * in = sampled->GetBufferPointer();
    float *       out = image->GetBufferPointer();
    for (std::size_t i = 0; i < count; ++i)
    {
      out[i] += static_cast<float>(weights[s] * in[i]);
    }
    weightSum += weights[s];
  }
  float *    out = image->GetBufferPointer();
  const auto count = VoxelCount(image);
  for (std::size_t i = 0; i < count; ++i)
  {
    out[i] = static_cast<float>(out[i] / weightSum);
  }
  return image;
}

Json
ProfileJson(const std::string & kind, const std::vector<double> & offsets, const std::vector<double> & weights)
{
  Json o = Json::Array();
  Json w = Json::Array();
  for (std::size_t s = 0; s < offsets.size(); ++s)
  {
    o.Push(offsets[s]);
    w.Push(weights[s]);
  }
  return Json::Object().Set("kind", kind).Set("offsets_mm", o).Set("weights", w);
}

/** Anisotropic Gaussian blur of the model: FWHM in mm along its x, y and z axes. */
PhantomImageType::Pointer
BlurModel(const PhantomImageType * model, double fwhmX, double fwhmY, double fwhmZ)
{
  using FilterType = itk::SmoothingRecursiveGaussianImageFilter<PhantomImageType, PhantomImageType>;
  auto                       filter = FilterType::New();
  FilterType::SigmaArrayType sigma;
  sigma[0] = fwhmX * fwhmToSigma;
  sigma[1] = fwhmY * fwhmToSigma;
  sigma[2] = fwhmZ * fwhmToSigma;
  filter->SetInput(model);
  filter->SetSigmaArray(sigma);
  filter->Update();
  PhantomImageType::Pointer out = filter->GetOutput();
  out->DisconnectPipeline();
  return out;
}

/** Multiplies the image by exp(sum c_ijk P_i(u) P_j(v) P_k(w)) over Legendre polynomials of degree i + j + k in
 * 1..2 of the index coordinates scaled to [-1, 1]; the nine coefficients are drawn from N(0, sigma^2). */
Json
ApplyQuadraticBias(PhantomImageType * image, PhantomRandom & random, double sigma)
{
  const auto                      size = image->GetLargestPossibleRegion().GetSize();
  std::vector<std::array<int, 3>> terms;
  std::vector<double>             c;
  for (int i = 0; i <= 2; ++i)
  {
    for (int j = 0; j <= 2 - i; ++j)
    {
      for (int k = 0; k <= 2 - i - j; ++k)
      {
        if (i + j + k > 0)
        {
          terms.push_back({ i, j, k });
          c.push_back(sigma * random.Normal());
        }
      }
    }
  }
  const auto legendre = [](int degree, double u) { return degree == 0 ? 1.0 : (degree == 1 ? u : 1.5 * u * u - 0.5); };
  float *    p = image->GetBufferPointer();
  for (std::size_t z = 0; z < size[2]; ++z)
  {
    const double w = size[2] > 1 ? 2.0 * z / (size[2] - 1.0) - 1.0 : 0.0;
    for (std::size_t y = 0; y < size[1]; ++y)
    {
      const double v = 2.0 * y / (size[1] - 1.0) - 1.0;
      for (std::size_t x = 0; x < size[0]; ++x)
      {
        const double u = 2.0 * x / (size[0] - 1.0) - 1.0;
        double       exponent = 0.0;
        for (std::size_t t = 0; t < terms.size(); ++t)
        {
          exponent += c[t] * legendre(terms[t][0], u) * legendre(terms[t][1], v) * legendre(terms[t][2], w);
        }
        p[x + size[0] * (y + size[1] * z)] *= static_cast<float>(std::exp(exponent));
      }
    }
  }
  Json coefficients = Json::Array();
  for (double value : c)
  {
    coefficients.Push(value);
  }
  return Json::Object()
    .Set("model", "exp(sum c_ijk P_i(u) P_j(v) P_k(w)), Legendre, 1 <= i+j+k <= 2, u v w index coordinates in [-1,1]")
    .Set("coefficients", coefficients);
}

void
AddRicianNoise(PhantomImageType * image, PhantomRandom & random, double sigma)
{
  float *           p = image->GetBufferPointer();
  const std::size_t n = VoxelCount(image);
  for (std::size_t i = 0; i < n; ++i)
  {
    const double re = p[i] + sigma * random.Normal();
    const double im = sigma * random.Normal();
    p[i] = static_cast<float>(std::sqrt(re * re + im * im));
  }
}

void
AddGaussianNoise(PhantomImageType * image, PhantomRandom & random, double sigma)
{
  float *           p = image->GetBufferPointer();
  const std::size_t n = VoxelCount(image);
  for (std::size_t i = 0; i < n; ++i)
  {
    p[i] = static_cast<float>(p[i] + sigma * random.Normal());
  }
}

/** Poisson counts of mean countsPerUnit * value, divided back by countsPerUnit. */
void
AddPoissonNoise(PhantomImageType * image, PhantomRandom & random, double countsPerUnit, double floor)
{
  float *           p = image->GetBufferPointer();
  const std::size_t n = VoxelCount(image);
  for (std::size_t i = 0; i < n; ++i)
  {
    p[i] = static_cast<float>(random.Poisson(countsPerUnit * (std::max(0.0f, p[i]) + floor)) / countsPerUnit - floor);
  }
}

Json
Triple(double a, double b, double c)
{
  return Json::Array().Push(a).Push(b).Push(c);
}

itk::Matrix<double, 3, 3>
Identity()
{
  itk::Matrix<double, 3, 3> m;
  m.SetIdentity();
  return m;
}

itk::AffineTransform<double, 3>::Pointer
ScalingToSource(const std::array<double, 3> & scale, const itk::Point<double, 3> & q0)
{
  auto                                              transform = itk::AffineTransform<double, 3>::New();
  itk::AffineTransform<double, 3>::MatrixType       m;
  itk::AffineTransform<double, 3>::OutputVectorType offset;
  m.Fill(0.0);
  for (unsigned int d = 0; d < 3; ++d)
  {
    m(d, d) = 1.0 / scale[d];
    offset[d] = q0[d];
  }
  transform->SetMatrix(m);
  transform->SetOffset(offset);
  return transform;
}

CorpusPhantom
StartCorpusPhantom(const std::string & generator, unsigned int seed, const std::string & extension, const Json & model)
{
  CorpusPhantom phantom;
  phantom.generator = generator;
  phantom.seed = seed;
  phantom.extension = extension;
  phantom.model = model;
  phantom.mr.name = "mr";
  phantom.ct.name = "ct";
  phantom.pet.name = "pet";
  return phantom;
}

} // namespace corpus

namespace
{
using namespace corpus;

/** The three 1 mm model images (MR, CT, PET before acquisition) and the model's description. */
struct ModelImages
{
  PhantomImageType::Pointer mr;
  PhantomImageType::Pointer ct;
  PhantomImageType::Pointer pet;
  itk::Point<double, 3>     brainCentre;
  Json                      description;
};

/** The "fuzzy" model: memberships from ch2better's 0.5 mm sub-voxels in the brain, fuzzy bone outside it. */
ModelImages
FuzzyModel(const std::string & directory, PhantomRandom & random)
{
  const auto t1 = ReadTemplate(directory, "ch2.nii.gz");
  const auto mask = ReadTemplate(directory, "ch2bet.nii.gz");
  const auto better = ReadTemplate(directory, "ch2better.nii.gz");
  if (t1->GetLargestPossibleRegion() != mask->GetLargestPossibleRegion())
  {
    throw std::runtime_error("ch2.nii.gz and ch2bet.nii.gz are not on the same grid");
  }
  const std::size_t n = VoxelCount(t1);
  const float *     t = t1->GetBufferPointer();
  const float *     b = mask->GetBufferPointer();

  std::vector<float> betterValues;
  {
    const float *     v = better->GetBufferPointer();
    const std::size_t nb = VoxelCount(better);
    for (std::size_t i = 0; i < nb; i += 3)
    {
      if (v[i] > 0.0f)
      {
        betterValues.push_back(v[i]);
      }
    }
  }
  const double       greyWhite = TwoMeansThreshold(betterValues);
  std::vector<float> brainT1;
  for (std::size_t i = 0; i < n; ++i)
  {
    if (b[i] > 0.0f)
    {
      brainT1.push_back(t[i]);
    }
  }
  const double brainMedian = Median(brainT1);
  const double darkLimit = 0.55 * brainMedian;
  const auto   distance = DistanceToMask(mask);
  const auto   air = AirAroundHead(t1, 0.3 * brainMedian, distance, 6.0f);

  // Per seed: PET activity of air, soft tissue, bone, CSF, grey and white matter.
  const std::array<double, 6> petActivity = { 0.0,
                                              random.Uniform(1.0, 2.5),
                                              random.Uniform(0.3, 0.8),
                                              random.Uniform(0.5, 1.5),
                                              random.Uniform(8.0, 12.0),
                                              random.Uniform(2.0, 4.0) };
  const std::array<double, 6> mrValue = { 0.0, 95.0, 12.0, 30.0, 70.0, 105.0 };
  const std::array<double, 6> ctValue = { -1000.0, 25.0, 0.0, 10.0, 38.0, 27.0 }; // bone: 800 + 900 density

  ModelImages model;
  model.mr = NewImageLike(t1, 0.0f);
  model.ct = NewImageLike(t1, -1000.0f);
  model.pet = NewImageLike(t1, 0.0f);
  model.brainCentre = MaskCentre(mask);
  const auto   size = t1->GetLargestPossibleRegion().GetSize();
  const auto   start = t1->GetLargestPossibleRegion().GetIndex();
  const auto & betterRegion = better->GetLargestPossibleRegion();
  for (std::size_t i = 0; i < n; ++i)
  {
    const PhantomImageType::IndexType index = { { start[0] + static_cast<long>(i % size[0]),
                                                  start[1] + static_cast<long>((i / size[0]) % size[1]),
                                                  start[2] + static_cast<long>(i / (size[0] * size[1])) } };
    itk::Point<double, 3>             p;
    t1->TransformIndexToPhysicalPoint(index, p);
    std::array<double, 6> m = { 0, 0, 0, 0, 0, 0 }; // air, soft, bone, csf, grey, white
    double                nonBrain = 0.0;
    for (int s = 0; s < 8; ++s)
    {
      itk::Point<double, 3> q = p;
      q[0] += (s & 1) ? 0.25 : -0.25;
      q[1] += (s & 2) ? 0.25 : -0.25;
      q[2] += (s & 4) ? 0.25 : -0.25;
      const PhantomImageType::IndexType j = better->TransformPhysicalPointToIndex(q);
      const float                       v = betterRegion.IsInside(j) ? better->GetPixel(j) : 0.0f;
      if (v > 0.0f)
      {
        m[v < greyWhite ? 4 : 5] += 0.125;
      }
      else if (b[i] > 0.0f)
      {
        m[3] += 0.125;
      }
      else
      {
        nonBrain += 0.125;
      }
    }
    double boneDensity = 0.0;
    if (nonBrain > 0.0)
    {
      if (air[i])
      {
        m[0] += nonBrain;
      }
      else if (t[i] < darkLimit)
      {
        if (distance[i] <= 2.5f)
        {
          m[3] += nonBrain;
        }
        else if (distance[i] <= 15.0f)
        {
          boneDensity = std::clamp((darkLimit - t[i]) / (0.3 * brainMedian), 0.0, 1.0);
          m[2] += nonBrain * boneDensity;
          m[1] += nonBrain * (1.0 - boneDensity);
        }
        else
        {
          m[0] += nonBrain;
        }
      }
      else
      {
        m[1] += nonBrain;
      }
    }
    double mr = 0.0;
    double ct = m[2] * (800.0 + 900.0 * boneDensity);
    double pet = 0.0;
    for (int k = 0; k < 6; ++k)
    {
      mr += m[k] * mrValue[k];
      ct += m[k] * ctValue[k];
      pet += m[k] * petActivity[k];
    }
    model.mr->GetBufferPointer()[i] = static_cast<float>(mr);
    model.ct->GetBufferPointer()[i] = static_cast<float>(ct);
    model.pet->GetBufferPointer()[i] = static_cast<float>(pet);
  }
  Json activity = Json::Array();
  for (double a : petActivity)
  {
    activity.Push(a);
  }
  model.description =
    Json::Object()
      .Set("anatomy", "brain: ch2better.nii.gz (0.5 mm); head: ch2.nii.gz with the brain mask ch2bet.nii.gz")
      .Set("tissue_model",
           "memberships per 1 mm voxel: the fractions of its eight 0.5 mm ch2better sub-voxels that are grey "
           "(0 < value < threshold), white (value >= threshold) or CSF (value 0 inside the brain mask); the rest is "
           "air (flood-filled from the faces below 0.3 x the brain's median T1, further than 6 mm from the brain), CSF "
           "(dark, within 2.5 mm of the "
           "brain), bone and soft tissue (dark, within 15 mm; bone membership (0.55 m - T1) / (0.3 m)) or soft tissue")
      .Set("grey_white_threshold", greyWhite)
      .Set("brain_median_t1", brainMedian)
      .Set("classes", "air, soft tissue, bone, CSF, grey matter, white matter")
      .Set("mr_values", Json::Array().Push(0).Push(95).Push(12).Push(30).Push(70).Push(105))
      .Set("ct_hu", "air -1000, soft tissue 25, bone 800 + 900 x membership, CSF 10, grey 38, white 27")
      .Set("pet_activity", activity);
  return model;
}

/** The "modern" model: hard labels, grey matter from the AAL atlas with an uptake per region. */
ModelImages
ModernModel(const std::string & directory, PhantomRandom & random)
{
  const auto t1 = ReadTemplate(directory, "ch2.nii.gz");
  const auto mask = ReadTemplate(directory, "ch2bet.nii.gz");
  const auto aal = ReadTemplate(directory, "aal.nii.gz");
  if (t1->GetLargestPossibleRegion() != mask->GetLargestPossibleRegion() ||
      t1->GetLargestPossibleRegion() != aal->GetLargestPossibleRegion())
  {
    throw std::runtime_error("ch2.nii.gz, ch2bet.nii.gz and aal.nii.gz are not on the same grid");
  }
  const std::size_t  n = VoxelCount(t1);
  const float *      t = t1->GetBufferPointer();
  const float *      b = mask->GetBufferPointer();
  const float *      a = aal->GetBufferPointer();
  std::vector<float> brainT1;
  std::vector<float> restT1;
  for (std::size_t i = 0; i < n; ++i)
  {
    if (b[i] > 0.0f)
    {
      brainT1.push_back(t[i]);
      if (a[i] <= 0.0f)
      {
        restT1.push_back(t[i]);
      }
    }
  }
  const double       brainMedian = Median(brainT1);
  const double       csfWhite = TwoMeansThreshold(restT1);
  const double       darkLimit = 0.5 * brainMedian;
  const auto         distance = DistanceToMask(mask);
  const auto         air = AirAroundHead(t1, 0.2 * brainMedian, distance, 5.0f);
  std::vector<float> sortedBrain = brainT1;
  std::sort(sortedBrain.begin(), sortedBrain.end());
  const double whiteReference = sortedBrain[(95 * sortedBrain.size()) / 100];

  // An FDG uptake factor per AAL region, drawn in the order of the labels.
  std::map<int, double> regionFactor;
  for (std::size_t i = 0; i < n; ++i)
  {
    if (a[i] > 0.0f)
    {
      regionFactor[static_cast<int>(std::lround(a[i]))] = 0.0;
    }
  }
  for (auto & entry : regionFactor)
  {
    entry.second = random.Uniform(0.75, 1.25);
  }
  const double greyActivity = 10.0;

  ModelImages model;
  model.mr = NewImageLike(t1, 0.0f);
  model.ct = NewImageLike(t1, -1000.0f);
  model.pet = NewImageLike(t1, 0.0f);
  model.brainCentre = MaskCentre(mask);
  float * mr = model.mr->GetBufferPointer();
  float * ct = model.ct->GetBufferPointer();
  float * pet = model.pet->GetBufferPointer();
  for (std::size_t i = 0; i < n; ++i)
  {
    // The MR: the T1 with a gamma of 0.85 (another scanner's contrast), 100 at the brain's 95th percentile.
    mr[i] = static_cast<float>(100.0 * std::pow(std::max(0.0, t[i] / whiteReference), 0.85));
    if (b[i] > 0.0f)
    {
      if (a[i] > 0.0f)
      {
        ct[i] = 40.0f;
        pet[i] = static_cast<float>(greyActivity * regionFactor[static_cast<int>(std::lround(a[i]))]);
      }
      else if (t[i] >= csfWhite)
      {
        ct[i] = 28.0f;
        pet[i] = 2.5f;
      }
      else
      {
        ct[i] = 12.0f;
        pet[i] = 0.6f;
      }
    }
    else if (air[i])
    {
      ct[i] = -1000.0f;
      pet[i] = 0.0f;
    }
    else if (t[i] < darkLimit)
    {
      if (distance[i] <= 1.5f)
      {
        ct[i] = 12.0f;
        pet[i] = 0.6f;
      }
      else if (distance[i] <= 12.0f)
      {
        ct[i] = static_cast<float>(1000.0 + 700.0 * std::clamp((darkLimit - t[i]) / darkLimit, 0.0, 1.0));
        pet[i] = 0.5f;
      }
      else
      {
        ct[i] = -1000.0f;
        pet[i] = 0.0f;
      }
    }
    else
    {
      ct[i] = 35.0f;
      pet[i] = 1.5f;
    }
  }
  model.description =
    Json::Object()
      .Set("anatomy", "ch2.nii.gz, its brain mask ch2bet.nii.gz and the AAL atlas aal.nii.gz")
      .Set("tissue_model",
           "hard labels: grey matter = AAL region inside the brain mask; the rest of the brain white matter or CSF "
           "by 2-means of its T1; outside: air flood-filled from the faces below 0.2 x the brain's median T1 further "
           "than 5 mm from the brain, "
           "dark voxels (T1 < 0.5 m) CSF within 1.5 mm of the brain, bone within 12 mm, air further; else soft "
           "tissue")
      .Set("csf_white_threshold", csfWhite)
      .Set("brain_median_t1", brainMedian)
      .Set("aal_regions", static_cast<double>(regionFactor.size()))
      .Set("mr", "100 (T1 / T1_95)^0.85, T1_95 the brain's 95th percentile")
      .Set("ct_hu", "air -1000, soft tissue 35, bone 1000 + 700 (0.5 m - T1) / (0.5 m), CSF 12, grey 40, white 28")
      .Set("pet_activity",
           "grey 10 x a factor in [0.75, 1.25] per AAL region, white 2.5, CSF 0.6, soft tissue 1.5, "
           "bone 0.5, air 0");
  return model;
}


CorpusPhantom
SynthesiseFuzzy(const std::string & directory, unsigned int seed, bool addNoise)
{
  PhantomRandom     random(seed * 2654435761U + 101U);
  const ModelImages model = FuzzyModel(directory, random);
  CorpusPhantom     phantom = StartCorpusPhantom("fuzzy", seed, ".mha", model.description);
  phantom.mr.geometry = RireGeometry("mr");
  phantom.ct.geometry = RireGeometry("ct");
  phantom.pet.geometry = RireGeometry("pet");
  DrawCorpusPose(random, 8.0, 8.0, 20.0, model.brainCentre, phantom.mr);
  DrawCorpusPose(random, 6.0, 8.0, 0.0, model.brainCentre, phantom.ct);
  DrawCorpusPose(random, 6.0, 8.0, 0.0, model.brainCentre, phantom.pet);
  const double           petFwhmXY = random.Uniform(6.0, 10.0);
  const double           petFwhmZ = random.Uniform(6.0, 10.0);
  constexpr unsigned int subSlices = 8;

  phantom.mr.image = Acquire(model.mr, phantom.mr.imageToModel, phantom.mr.geometry, subSlices, 0.0f);
  phantom.ct.image = Acquire(model.ct, phantom.ct.imageToModel, phantom.ct.geometry, subSlices, -1000.0f);
  {
    const auto blurred = BlurModel(model.pet, petFwhmXY, petFwhmXY, petFwhmZ);
    phantom.pet.image = Acquire(blurred, phantom.pet.imageToModel, phantom.pet.geometry, subSlices, 0.0f);
  }
  const std::string boxProfile = "box over the slice thickness (mean of 8 sub-slices)";
  phantom.mr.acquisition = Json::Object().Set("psf", "none").Set("slice_profile", boxProfile);
  phantom.ct.acquisition = Json::Object().Set("psf", "none").Set("slice_profile", boxProfile);
  phantom.pet.acquisition = Json::Object()
                              .Set("psf_fwhm_mm_model_xyz", Triple(petFwhmXY, petFwhmXY, petFwhmZ))
                              .Set("slice_profile", boxProfile);
  phantom.mr.acquisition.Set("bias", ApplyQuadraticBias(phantom.mr.image, random, 0.08));
  if (addNoise)
  {
    AddRicianNoise(phantom.mr.image, random, 0.03 * 105.0);
    AddGaussianNoise(phantom.ct.image, random, 10.0);
    AddPoissonNoise(phantom.pet.image, random, 4.0);
    phantom.mr.acquisition.Set("noise", "Rician, sigma 3.15 (3% of white matter)");
    phantom.ct.acquisition.Set("noise", "Gaussian, sigma 10 HU");
    phantom.pet.acquisition.Set("noise", "Poisson, 4 counts per unit of activity");
  }
  return phantom;
}

CorpusPhantom
SynthesiseModern(const std::string & directory, unsigned int seed, bool addNoise)
{
  PhantomRandom     random(seed * 40503U + 7U);
  const ModelImages model = ModernModel(directory, random);
  CorpusPhantom     phantom = StartCorpusPhantom("modern", seed, ".nrrd", model.description);
  phantom.mr.geometry = CentredGeometry({ { 256, 256, 36 } }, { 0.9375, 0.9375, 3.0 }, Identity());
  itk::Matrix<double, 3, 3> tilt; // a 12 degree gantry tilt: rotation about x
  tilt.SetIdentity();
  const double tiltAngle = 12.0 * pi / 180.0;
  tilt(1, 1) = std::cos(tiltAngle);
  tilt(1, 2) = -std::sin(tiltAngle);
  tilt(2, 1) = std::sin(tiltAngle);
  tilt(2, 2) = std::cos(tiltAngle);
  phantom.ct.geometry = CentredGeometry({ { 512, 512, 100 } }, { 0.48828125, 0.48828125, 1.5 }, tilt);
  itk::Matrix<double, 3, 3> flipped = Identity();
  flipped(0, 0) = -1.0;
  flipped(1, 1) = -1.0;
  phantom.pet.geometry = CentredGeometry({ { 128, 128, 80 } }, { 2.0, 2.0, 2.0 }, flipped);
  DrawCorpusPose(random, 10.0, 10.0, 20.0, model.brainCentre, phantom.mr);
  DrawCorpusPose(random, 8.0, 10.0, 0.0, model.brainCentre, phantom.ct);
  DrawCorpusPose(random, 8.0, 10.0, 0.0, model.brainCentre, phantom.pet);
  const double petFwhm = random.Uniform(6.0, 7.5);

  phantom.mr.image = Acquire(model.mr, phantom.mr.imageToModel, phantom.mr.geometry, 1, 0.0f);
  phantom.ct.image = Acquire(model.ct, phantom.ct.imageToModel, phantom.ct.geometry, 1, -1000.0f);
  {
    const auto blurred = BlurModel(model.pet, petFwhm, petFwhm, petFwhm);
    phantom.pet.image = Acquire(blurred, phantom.pet.imageToModel, phantom.pet.geometry, 1, 0.0f);
  }
  // A linear coil-sensitivity gradient along a random in-plane direction: 1 + g (cos(a) u + sin(a) v).
  const double gradient = random.Uniform(0.05, 0.15);
  const double angle = random.Uniform(0.0, 2.0 * pi);
  {
    const auto size = phantom.mr.geometry.size;
    float *    p = phantom.mr.image->GetBufferPointer();
    for (std::size_t z = 0; z < size[2]; ++z)
    {
      for (std::size_t y = 0; y < size[1]; ++y)
      {
        for (std::size_t x = 0; x < size[0]; ++x)
        {
          const double u = 2.0 * x / (size[0] - 1.0) - 1.0;
          const double v = 2.0 * y / (size[1] - 1.0) - 1.0;
          p[x + size[0] * (y + size[1] * z)] *=
            static_cast<float>(1.0 + gradient * (std::cos(angle) * u + std::sin(angle) * v));
        }
      }
    }
  }
  const std::string point = "point sampling (trilinear, no slice integration)";
  phantom.mr.acquisition =
    Json::Object()
      .Set("psf", "none")
      .Set("slice_profile", point)
      .Set("bias", Json::Object().Set("model", "1 + g (cos(a) u + sin(a) v)").Set("g", gradient).Set("a_rad", angle));
  phantom.ct.acquisition = Json::Object().Set("psf", "none").Set("slice_profile", point).Set("gantry_tilt_degrees", 12);
  phantom.pet.acquisition =
    Json::Object().Set("psf_fwhm_mm_model_xyz", Triple(petFwhm, petFwhm, petFwhm)).Set("slice_profile", point);
  if (addNoise)
  {
    AddRicianNoise(phantom.mr.image, random, 2.0);
    AddGaussianNoise(phantom.ct.image, random, 20.0);
    AddPoissonNoise(phantom.pet.image, random, 8.0);
    phantom.mr.acquisition.Set("noise", "Rician, sigma 2 (2% of the 95th percentile)");
    phantom.ct.acquisition.Set("noise", "Gaussian, sigma 20 HU");
    phantom.pet.acquisition.Set("noise", "Poisson, 8 counts per unit of activity");
  }
  return phantom;
}

Json
MatrixJson(const itk::Matrix<double, 3, 3> & m)
{
  Json rows = Json::Array();
  for (unsigned int r = 0; r < 3; ++r)
  {
    rows.Push(Triple(m(r, 0), m(r, 1), m(r, 2)));
  }
  return rows;
}

} // namespace

std::vector<std::string>
PhantomGeneratorNames()
{
  return { "colin-rire", "fuzzy", "modern", "inia", "itk-head" };
}

void
VerifyPhantomGeneratorName(const std::string & name)
{
  const auto names = PhantomGeneratorNames();
  if (std::find(names.begin(), names.end(), name) == names.end())
  {
    throw std::invalid_argument("unknown phantom generator '" + name +
                                "' (colin-rire, fuzzy, modern, inia or itk-head)");
  }
}

std::string
CorpusPhantomHeader(const std::string & generator)
{
  if (generator == "inia")
  {
    return "tsallisIniaPhantom.h";
  }
  if (generator == "itk-head")
  {
    return "tsallisItkHeadPhantom.h";
  }
  return generator == "colin-rire" ? "tsallisPhantom.h" : "tsallisCorpusPhantoms.h";
}

std::vector<std::string>
CorpusPhantomInputs(const std::string & generator, const std::string & templateDirectory)
{
  VerifyPhantomGeneratorName(generator);
  std::vector<std::string> names = { "ch2.nii.gz", "ch2bet.nii.gz" };
  if (generator == "inia")
  {
    names = IniaPhantomTemplateNames();
  }
  else if (generator == "itk-head")
  {
    names = ItkHeadPhantomInputNames();
  }
  else if (generator == "fuzzy")
  {
    names.push_back("ch2better.nii.gz");
  }
  else if (generator == "modern")
  {
    names.push_back("aal.nii.gz");
  }
  std::vector<std::string> paths;
  for (const auto & name : names)
  {
    paths.push_back(TemplatePath(templateDirectory, name));
  }
  return paths;
}

CorpusPhantom
SynthesiseCorpusPhantom(const std::string & generator, const std::string & templateDirectory, unsigned int seed,
                        bool addNoise)
{
  VerifyPhantomGeneratorName(generator);
  CorpusPhantom phantom;
  if (generator == "fuzzy")
  {
    phantom = SynthesiseFuzzy(templateDirectory, seed, addNoise);
  }
  else if (generator == "modern")
  {
    phantom = SynthesiseModern(templateDirectory, seed, addNoise);
  }
  else if (generator == "inia")
  {
    phantom = SynthesiseIniaPhantom(templateDirectory, seed, addNoise);
  }
  else if (generator == "itk-head")
  {
    phantom = SynthesiseItkHeadPhantom(templateDirectory, seed, addNoise);
  }
  else
  {
    throw std::invalid_argument("the generator colin-rire is tsallis::SynthesisePhantom(), not a corpus generator");
  }
  const itk::Point<double, 3> mrCentre = phantom.mr.geometry.Centre();
  phantom.ctTruth = ComposeTruth(phantom.mr.imageToModel, phantom.ct.imageToModel, mrCentre);
  phantom.petTruth = ComposeTruth(phantom.mr.imageToModel, phantom.pet.imageToModel, mrCentre);
  return phantom;
}

Json
DescribeCorpusPhantom(const CorpusPhantom & phantom)
{
  const auto modalityJson = [&phantom](const CorpusModality & m) {
    const PhantomGeometry & g = m.geometry;
    return Json::Object()
      .Set("file", m.name + phantom.extension)
      .Set("size", Json::Array().Push(g.size[0]).Push(g.size[1]).Push(g.size[2]))
      .Set("spacing_mm", Triple(g.spacing[0], g.spacing[1], g.spacing[2]))
      .Set("origin_mm", PhantomPointJson(g.origin))
      .Set("direction", MatrixJson(g.direction))
      .Set("rotation_degrees_xyz", Triple(m.rotationDegrees[0], m.rotationDegrees[1], m.rotationDegrees[2]))
      .Set("translation_mm", Triple(m.translationMm[0], m.translationMm[1], m.translationMm[2]))
      .Set("image_to_model", PhantomTransformJson(m.imageToModel))
      .Set("acquisition", m.acquisition);
  };
  return Json::Object()
    .Set("description",
         "corpus phantom of generator '" + phantom.generator + "' (apps/tsallis/phantom/" +
           CorpusPhantomHeader(phantom.generator) + ")")
    .Set("generator", phantom.generator)
    .Set("seed", phantom.seed)
    .Set("pose_convention",
         "image physical point p shows model point W(p) = R (p - c) + m + t, c = centre of the image's field of view, "
         "m = brain centre of mass in the model; Euler3DTransform angles")
    .Set("truth_convention",
         "ct_truth.tfm / pet_truth.tfm map MR (fixed) physical points to CT / PET (moving) "
         "physical points, as ITK registration returns")
    .Set("model", phantom.model)
    .Set("mr", modalityJson(phantom.mr))
    .Set("ct", modalityJson(phantom.ct))
    .Set("pet", modalityJson(phantom.pet))
    .Set("ct_truth", PhantomTransformJson(phantom.ctTruth))
    .Set("pet_truth", PhantomTransformJson(phantom.petTruth));
}

} // namespace tsallis
