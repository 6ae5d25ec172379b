/*=========================================================================
 *  RIRE-like synthetic patient from Colin27. See tsallisPhantom.h for the
 *  tissue model, the modalities and the pose conventions.
 *=========================================================================*/
#include "tsallisPhantom.h"

#include "tsallisPhantomRandom.h"

#include "itkImageRegionConstIteratorWithIndex.h"
#include "itkNearestNeighborInterpolateImageFunction.h"
#include "itkRecursiveGaussianImageFilter.h"
#include "itkResampleImageFilter.h"
#include "itkSmoothingRecursiveGaussianImageFilter.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <limits>
#include <random>
#include <vector>

namespace tsallis
{

namespace
{
constexpr double pi = 3.14159265358979323846;

using Random = PhantomRandom;

template <typename TImage>
typename TImage::Pointer
AllocateLike(const itk::ImageBase<3> * reference, typename TImage::PixelType value)
{
  auto image = TImage::New();
  image->SetRegions(reference->GetLargestPossibleRegion());
  image->SetSpacing(reference->GetSpacing());
  image->SetOrigin(reference->GetOrigin());
  image->SetDirection(reference->GetDirection());
  image->Allocate();
  image->FillBuffer(value);
  return image;
}

/** Chamfer distance (mm, 26-neighbourhood, weights s, s*sqrt2, s*sqrt3 for spacing s per axis) to the voxels
 * where inside[i] is true. */
std::vector<float>
ChamferDistance(const std::vector<unsigned char> & inside, const itk::Size<3> & size, const itk::Vector<double, 3> & sp)
{
  const long         nx = static_cast<long>(size[0]);
  const long         ny = static_cast<long>(size[1]);
  const long         nz = static_cast<long>(size[2]);
  std::vector<float> d(inside.size(), std::numeric_limits<float>::max() / 4);
  struct Offset
  {
    int   dx, dy, dz;
    float w;
  };
  std::vector<Offset> previous; // neighbours earlier in raster order
  for (int dz = -1; dz <= 1; ++dz)
  {
    for (int dy = -1; dy <= 1; ++dy)
    {
      for (int dx = -1; dx <= 1; ++dx)
      {
        if (dz < 0 || (dz == 0 && dy < 0) || (dz == 0 && dy == 0 && dx < 0))
        {
          const double w = std::sqrt(dx * dx * sp[0] * sp[0] + dy * dy * sp[1] * sp[1] + dz * dz * sp[2] * sp[2]);
          previous.push_back({ dx, dy, dz, static_cast<float>(w) });
        }
      }
    }
  }
  for (std::size_t i = 0; i < inside.size(); ++i)
  {
    if (inside[i])
    {
      d[i] = 0.0f;
    }
  }
  const auto pass = [&](int sign) {
    for (long zz = 0; zz < nz; ++zz)
    {
      const long z = sign > 0 ? zz : nz - 1 - zz;
      for (long yy = 0; yy < ny; ++yy)
      {
        const long y = sign > 0 ? yy : ny - 1 - yy;
        for (long xx = 0; xx < nx; ++xx)
        {
          const long x = sign > 0 ? xx : nx - 1 - xx;
          const long i = x + nx * (y + ny * z);
          float      best = d[i];
          for (const auto & o : previous)
          {
            const long x2 = x + sign * o.dx;
            const long y2 = y + sign * o.dy;
            const long z2 = z + sign * o.dz;
            if (x2 < 0 || y2 < 0 || z2 < 0 || x2 >= nx || y2 >= ny || z2 >= nz)
            {
              continue;
            }
            best = std::min(best, d[x2 + nx * (y2 + ny * z2)] + o.w);
          }
          d[i] = best;
        }
      }
    }
  };
  pass(+1);
  pass(-1);
  return d;
}

double
Percentile(std::vector<float> values, double fraction)
{
  const auto k = static_cast<std::size_t>(fraction * static_cast<double>(values.size() - 1));
  std::nth_element(values.begin(), values.begin() + static_cast<long>(k), values.end());
  return values[k];
}

void
SameGrid(const PhantomImageType * a, const PhantomImageType * b)
{
  bool same = a->GetLargestPossibleRegion() == b->GetLargestPossibleRegion();
  for (unsigned int d = 0; d < 3 && same; ++d)
  {
    same = std::abs(a->GetSpacing()[d] - b->GetSpacing()[d]) < 1e-4 &&
           std::abs(a->GetOrigin()[d] - b->GetOrigin()[d]) < 1e-3;
  }
  if (!same)
  {
    throw std::runtime_error("the T1 and the brain mask of the phantom model are not on the same grid");
  }
}

PhantomImageType::Pointer
BlurAlongZ(const PhantomImageType * image, double fwhm)
{
  auto filter = itk::RecursiveGaussianImageFilter<PhantomImageType, PhantomImageType>::New();
  filter->SetInput(image);
  filter->SetDirection(2);
  filter->SetSigma(fwhm / 2.354820045);
  filter->SetZeroOrder();
  filter->Update();
  return filter->GetOutput();
}

template <typename TImage>
typename TImage::Pointer
Resample(const TImage * model, const PhantomTransformType * imageToModel, const PhantomGeometry & g,
         typename TImage::PixelType background, bool nearest)
{
  auto resample = itk::ResampleImageFilter<TImage, TImage, double>::New();
  resample->SetInput(model);
  resample->SetTransform(imageToModel);
  resample->SetSize(g.size);
  resample->SetOutputSpacing(g.spacing);
  resample->SetOutputOrigin(g.origin);
  typename TImage::DirectionType direction;
  for (unsigned int r = 0; r < 3; ++r)
  {
    for (unsigned int c = 0; c < 3; ++c)
    {
      direction(r, c) = g.direction(r, c);
    }
  }
  resample->SetOutputDirection(direction);
  resample->SetDefaultPixelValue(background);
  if (nearest)
  {
    resample->SetInterpolator(itk::NearestNeighborInterpolateImageFunction<TImage, double>::New());
  }
  resample->Update();
  typename TImage::Pointer out = resample->GetOutput();
  out->DisconnectPipeline();
  return out;
}

PhantomTransformType::Pointer
DrawPose(Random & random, const PhantomOptions & options, const PhantomGeometry & g, const itk::Point<double, 3> & m,
         PhantomModality & modality)
{
  for (double & a : modality.rotationDegrees)
  {
    a = random.Uniform(-options.maxRotationDegrees, options.maxRotationDegrees);
  }
  for (double & t : modality.translationMm)
  {
    t = random.Uniform(-options.maxTranslationMm, options.maxTranslationMm);
  }
  return MakeImageToModel(g, m, modality.rotationDegrees, modality.translationMm);
}

} // namespace

itk::Point<double, 3>
PhantomGeometry::Centre() const
{
  itk::Point<double, 3> c;
  for (unsigned int r = 0; r < 3; ++r)
  {
    c[r] = origin[r];
    for (unsigned int k = 0; k < 3; ++k)
    {
      c[r] += direction(r, k) * spacing[k] * 0.5 * (static_cast<double>(size[k]) - 1.0);
    }
  }
  return c;
}

PhantomTransformType::Pointer
MakeImageToModel(const PhantomGeometry & g, const itk::Point<double, 3> & m, const double rotationDegrees[3],
                 const double translationMm[3])
{
  auto                                   w = PhantomTransformType::New();
  const itk::Point<double, 3>            c = g.Centre();
  PhantomTransformType::OutputVectorType translation;
  for (unsigned int d = 0; d < 3; ++d)
  {
    translation[d] = m[d] + translationMm[d] - c[d];
  }
  w->SetCenter(c);
  w->SetRotation(rotationDegrees[0] * pi / 180.0, rotationDegrees[1] * pi / 180.0, rotationDegrees[2] * pi / 180.0);
  w->SetTranslation(translation);
  return w;
}

Json
PhantomPointJson(const itk::Point<double, 3> & p)
{
  return Json::Array().Push(p[0]).Push(p[1]).Push(p[2]);
}

Json
PhantomTransformJson(const PhantomTransformType * t)
{
  Json matrix = Json::Array();
  for (unsigned int r = 0; r < 3; ++r)
  {
    matrix.Push(Json::Array().Push(t->GetMatrix()(r, 0)).Push(t->GetMatrix()(r, 1)).Push(t->GetMatrix()(r, 2)));
  }
  Json parameters = Json::Array();
  for (unsigned int i = 0; i < t->GetNumberOfParameters(); ++i)
  {
    parameters.Push(t->GetParameters()[i]);
  }
  return Json::Object()
    .Set("class", t->GetNameOfClass())
    .Set("parameters_angles_rad_then_translation_mm", parameters)
    .Set("center", PhantomPointJson(t->GetCenter()))
    .Set("matrix", matrix)
    .Set("offset", Json::Array().Push(t->GetOffset()[0]).Push(t->GetOffset()[1]).Push(t->GetOffset()[2]));
}
PhantomGeometry
RireGeometry(const std::string & modality)
{
  PhantomGeometry g;
  g.direction.SetIdentity();
  g.origin.Fill(0.0);
  if (modality == "mr")
  {
    g.size = { { 256, 256, 26 } };
    g.spacing[0] = g.spacing[1] = 1.25;
    g.spacing[2] = 4.0;
  }
  else if (modality == "ct")
  {
    g.size = { { 512, 512, 29 } };
    g.spacing[0] = g.spacing[1] = 0.65;
    g.spacing[2] = 4.0;
    for (unsigned int d = 0; d < 3; ++d) // scanner-like: the centre of the field of view at (0,0,0)
    {
      g.origin[d] = -0.5 * g.spacing[d] * (static_cast<double>(g.size[d]) - 1.0);
    }
  }
  else if (modality == "pet")
  {
    g.size = { { 128, 128, 15 } };
    g.spacing[0] = g.spacing[1] = 2.59;
    g.spacing[2] = 8.0;
  }
  else
  {
    throw std::invalid_argument("unknown phantom modality '" + modality + "' (mr, ct or pet)");
  }
  return g;
}

namespace
{
/** Step 1 of BuildTissueModel: the brain voxels (brainImage > 0), their T1 values in raster order and their centre of
 * mass (model physical, mm). */
void
SelectBrain(const PhantomImageType * t1, const PhantomImageType * brainImage, std::vector<unsigned char> & brain,
            std::vector<float> & brainValues, itk::Point<double, 3> & brainCentre)
{
  const itk::Size<3> size = t1->GetLargestPossibleRegion().GetSize();
  const std::size_t  n = size[0] * size[1] * size[2];
  const float *      t = t1->GetBufferPointer();
  const float *      b = brainImage->GetBufferPointer();
  brain.assign(n, 0);
  brainValues.clear();
  itk::Vector<double, 3> centreSum;
  centreSum.Fill(0.0);
  for (std::size_t i = 0; i < n; ++i)
  {
    if (b[i] > 0.0f)
    {
      brain[i] = 1;
      brainValues.push_back(t[i]);
      const PhantomImageType::IndexType index = { { static_cast<long>(i % size[0]),
                                                    static_cast<long>((i / size[0]) % size[1]),
                                                    static_cast<long>(i / (size[0] * size[1])) } };
      itk::Point<double, 3>             p;
      t1->TransformIndexToPhysicalPoint(index, p);
      for (unsigned int d = 0; d < 3; ++d)
      {
        centreSum[d] += p[d];
      }
    }
  }
  if (brainValues.size() < 1000)
  {
    throw std::runtime_error("the brain mask of the phantom model is (nearly) empty");
  }
  for (unsigned int d = 0; d < 3; ++d)
  {
    brainCentre[d] = centreSum[d] / static_cast<double>(brainValues.size());
  }
}

/** Step 2: the means of CSF, grey and white matter by 1D k-means on the brain's T1 values, started at their 5th,
 * 50th and 95th percentiles (at most 50 iterations). */
std::array<double, 3>
ThreeClassMeans(const std::vector<float> & brainValues)
{
  std::array<double, 3> means = { Percentile(brainValues, 0.05),
                                  Percentile(brainValues, 0.5),
                                  Percentile(brainValues, 0.95) };
  for (int iteration = 0; iteration < 50; ++iteration)
  {
    double       sums[3] = { 0, 0, 0 };
    double       counts[3] = { 0, 0, 0 };
    const double t01 = 0.5 * (means[0] + means[1]);
    const double t12 = 0.5 * (means[1] + means[2]);
    for (const float v : brainValues)
    {
      const int k = v < t01 ? 0 : (v < t12 ? 1 : 2);
      sums[k] += v;
      counts[k] += 1;
    }
    double change = 0.0;
    for (int k = 0; k < 3; ++k)
    {
      const double updated = counts[k] > 0 ? sums[k] / counts[k] : means[k];
      change += std::abs(updated - means[k]);
      means[k] = updated;
    }
    if (change < 1e-6)
    {
      break;
    }
  }
  return means;
}

/** Step 3: the air connected to the outside: dark (T1 < airThreshold) voxels more than 8 mm from the brain, flood
 * filled (6-neighbourhood) from those on the faces of the volume other than its bottom (z = 0). */
std::vector<unsigned char>
OutsideAir(const PhantomImageType * t1, const std::vector<unsigned char> & brain, const std::vector<float> & distance,
           double airThreshold)
{
  const itk::Size<3>         size = t1->GetLargestPossibleRegion().GetSize();
  const long                 nx = static_cast<long>(size[0]);
  const long                 ny = static_cast<long>(size[1]);
  const long                 nz = static_cast<long>(size[2]);
  const float *              t = t1->GetBufferPointer();
  std::vector<unsigned char> air(brain.size(), 0);
  const auto                 candidate = [&](std::size_t i) {
    return !brain[i] && !air[i] && t[i] < airThreshold && distance[i] > 8.0f;
  };
  std::vector<std::size_t> stack;
  for (long z = 0; z < nz; ++z)
  {
    for (long y = 0; y < ny; ++y)
    {
      for (long x = 0; x < nx; ++x)
      {
        const bool face = x == 0 || y == 0 || x == nx - 1 || y == ny - 1 || z == nz - 1;
        const auto i = static_cast<std::size_t>(x + nx * (y + ny * z));
        if (face && candidate(i))
        {
          air[i] = 1;
          stack.push_back(i);
        }
      }
    }
  }
  while (!stack.empty())
  {
    const std::size_t i = stack.back();
    stack.pop_back();
    const long x = static_cast<long>(i % size[0]);
    const long y = static_cast<long>((i / size[0]) % size[1]);
    const long z = static_cast<long>(i / (size[0] * size[1]));
    const long neighbours[6][3] = { { x - 1, y, z }, { x + 1, y, z }, { x, y - 1, z },
                                    { x, y + 1, z }, { x, y, z - 1 }, { x, y, z + 1 } };
    for (const auto & q : neighbours)
    {
      if (q[0] < 0 || q[1] < 0 || q[2] < 0 || q[0] >= nx || q[1] >= ny || q[2] >= nz)
      {
        continue;
      }
      const auto j = static_cast<std::size_t>(q[0] + nx * (q[1] + ny * q[2]));
      if (candidate(j))
      {
        air[j] = 1;
        stack.push_back(j);
      }
    }
  }
  return air;
}

/** Step 4a: the tissue of one voxel from its T1 value, whether it is brain or outside air, and its distance to the
 * brain (mm). */
Tissue
ClassifyVoxel(const TissueModel & model, float t1Value, bool isBrain, bool isAir, float distance)
{
  const double csfGrey = 0.5 * (model.csfMean + model.greyMean);
  const double greyWhite = 0.5 * (model.greyMean + model.whiteMean);
  if (isBrain)
  {
    return t1Value < csfGrey ? Tissue::CSF : (t1Value < greyWhite ? Tissue::GreyMatter : Tissue::WhiteMatter);
  }
  if (isAir)
  {
    return Tissue::Air;
  }
  if (t1Value < model.darkThreshold)
  {
    return distance <= 2.0f ? Tissue::CSF : (distance <= 14.0f ? Tissue::Bone : Tissue::Air);
  }
  return Tissue::SoftTissue;
}

/** Step 4b: the CT value (HU) and the PET uptake of a tissue; bone is denser where the T1 is darker. */
void
TissueValues(const TissueModel & model, Tissue tissue, float t1Value, float & ct, float & pet)
{
  switch (tissue)
  {
    case Tissue::Air:
      ct = -1000.0f;
      pet = 0.0f;
      break;
    case Tissue::SoftTissue:
      ct = 40.0f;
      pet = 2.0f;
      break;
    case Tissue::Bone: {
      const double density = std::clamp((model.darkThreshold - t1Value) / model.darkThreshold, 0.0, 1.0);
      ct = static_cast<float>(700.0 + 1200.0 * density);
      pet = 0.5f;
      break;
    }
    case Tissue::CSF:
      ct = 15.0f;
      pet = 1.0f;
      break;
    case Tissue::GreyMatter:
      ct = 40.0f;
      pet = 10.0f;
      break;
    case Tissue::WhiteMatter:
      ct = 25.0f;
      pet = 3.0f;
      break;
  }
}
} // namespace

TissueModel
BuildTissueModel(const PhantomImageType * t1, const PhantomImageType * brainImage)
{
  if (t1 == nullptr || brainImage == nullptr)
  {
    throw std::runtime_error("the phantom model needs a T1 and a brain mask");
  }
  SameGrid(t1, brainImage);
  const itk::Size<3> size = t1->GetLargestPossibleRegion().GetSize();
  const std::size_t  n = size[0] * size[1] * size[2];
  const float *      t = t1->GetBufferPointer();

  TissueModel model;
  auto        t1Copy = AllocateLike<PhantomImageType>(t1, 0.0f);
  std::copy(t, t + n, t1Copy->GetBufferPointer());
  model.t1 = t1Copy;

  // 1, 2. The brain and its classes by 1D k-means.
  std::vector<unsigned char> brain;
  std::vector<float>         brainValues;
  SelectBrain(t1, brainImage, brain, brainValues, model.brainCentre);
  const std::array<double, 3> means = ThreeClassMeans(brainValues);
  model.csfMean = means[0];
  model.greyMean = means[1];
  model.whiteMean = means[2];
  model.airThreshold = 0.25 * model.greyMean;
  model.darkThreshold = 0.5 * (model.csfMean + model.greyMean);

  // 3. Distance to the brain, and the air connected to the outside.
  const std::vector<float>         distance = ChamferDistance(brain, size, t1->GetSpacing());
  const std::vector<unsigned char> air = OutsideAir(t1, brain, distance, model.airThreshold);

  // 4. Labels, CT and PET values at 1 mm.
  model.labels = AllocateLike<PhantomLabelImageType>(t1, 0);
  model.ct = AllocateLike<PhantomImageType>(t1, -1000.0f);
  model.pet = AllocateLike<PhantomImageType>(t1, 0.0f);
  unsigned char * labels = model.labels->GetBufferPointer();
  float *         ct = model.ct->GetBufferPointer();
  float *         pet = model.pet->GetBufferPointer();
  for (std::size_t i = 0; i < n; ++i)
  {
    const Tissue tissue = ClassifyVoxel(model, t[i], brain[i] != 0, air[i] != 0, distance[i]);
    labels[i] = static_cast<unsigned char>(tissue);
    TissueValues(model, tissue, t[i], ct[i], pet[i]);
  }
  return model;
}

std::string
BrainMaskPathFor(const std::string & colinT1Path)
{
  namespace fs = std::filesystem;
  const fs::path t1Path(colinT1Path);
  std::string    name = t1Path.filename().string();
  std::string    extension;
  for (const char * e : { ".nii.gz", ".nii", ".mha", ".mhd", ".nrrd" })
  {
    const std::string ext = e;
    if (name.size() > ext.size() && name.compare(name.size() - ext.size(), ext.size(), ext) == 0)
    {
      extension = ext;
      name = name.substr(0, name.size() - ext.size());
      break;
    }
  }
  return (t1Path.parent_path() / (name + "bet" + extension)).string();
}

TissueModel
BuildTissueModel(const std::string & colinT1Path)
{
  namespace fs = std::filesystem;
  const std::string brainPath = BrainMaskPathFor(colinT1Path);
  std::error_code   ec;
  if (!fs::exists(colinT1Path, ec))
  {
    throw InputError("cannot read the Colin27 T1 '" + colinT1Path +
                     "': no such file (Debian package mricron-data installs it)");
  }
  if (!fs::exists(brainPath, ec))
  {
    throw InputError("cannot find the brain mask '" + brainPath + "' next to the T1 '" + colinT1Path + "'");
  }
  const auto t1 = ReadImage<3>(colinT1Path);
  const auto brain = ReadImage<3>(brainPath);
  return BuildTissueModel(t1, brain);
}

PhantomTransformType::Pointer
ComposeTruth(const PhantomTransformType * fixedToModel, const PhantomTransformType * movingToModel,
             const itk::Point<double, 3> & centre)
{
  // W_f(p) = A_f p + b_f, W_m^{-1}(y) = A_m^T (y - b_m)  =>  T(p) = A_m^T A_f p + A_m^T (b_f - b_m).
  const auto &              af = fixedToModel->GetMatrix();
  const auto &              am = movingToModel->GetMatrix();
  const auto                amT = am.GetTranspose();
  itk::Matrix<double, 3, 3> amInverse;
  for (unsigned int r = 0; r < 3; ++r)
  {
    for (unsigned int c = 0; c < 3; ++c)
    {
      amInverse(r, c) = amT(r, c);
    }
  }
  const itk::Matrix<double, 3, 3>              matrix = amInverse * af;
  const PhantomTransformType::OutputVectorType offset =
    amInverse * (fixedToModel->GetOffset() - movingToModel->GetOffset());
  auto truth = PhantomTransformType::New();
  truth->SetCenter(centre);
  truth->SetMatrix(matrix, 1e-8);
  truth->SetOffset(offset);
  return truth;
}

Phantom
SynthesisePhantom(const TissueModel & model, const PhantomOptions & options)
{
  Phantom phantom;
  phantom.options = options;
  Random                poseRandom(options.seed);
  const PhantomGeometry gMr = RireGeometry("mr");
  const PhantomGeometry gCt = RireGeometry("ct");
  const PhantomGeometry gPet = RireGeometry("pet");
  phantom.mr.name = "mr";
  phantom.ct.name = "ct";
  phantom.pet.name = "pet";
  phantom.mr.imageToModel = DrawPose(poseRandom, options, gMr, model.brainCentre, phantom.mr);
  phantom.ct.imageToModel = DrawPose(poseRandom, options, gCt, model.brainCentre, phantom.ct);
  phantom.pet.imageToModel = DrawPose(poseRandom, options, gPet, model.brainCentre, phantom.pet);
  phantom.ctTruth = ComposeTruth(phantom.mr.imageToModel, phantom.ct.imageToModel, gMr.Centre());
  phantom.petTruth = ComposeTruth(phantom.mr.imageToModel, phantom.pet.imageToModel, gMr.Centre());

  // MR: the T1 with a 4 mm slice profile.
  {
    const auto blurred = BlurAlongZ(model.t1, gMr.spacing[2]);
    phantom.mr.image = Resample<PhantomImageType>(blurred, phantom.mr.imageToModel, gMr, 0.0f, false);
  }
  // CT: HU with a 4 mm slice profile.
  {
    const auto blurred = BlurAlongZ(model.ct, gCt.spacing[2]);
    phantom.ct.image = Resample<PhantomImageType>(blurred, phantom.ct.imageToModel, gCt, -1000.0f, false);
  }
  // PET: 9 mm FWHM resolution, 8 mm slice profile along z.
  {
    const double fwhmToSigma = 1.0 / 2.354820045;
    auto         smooth = itk::SmoothingRecursiveGaussianImageFilter<PhantomImageType, PhantomImageType>::New();
    itk::SmoothingRecursiveGaussianImageFilter<PhantomImageType, PhantomImageType>::SigmaArrayType sigma;
    sigma[0] = sigma[1] = 9.0 * fwhmToSigma;
    sigma[2] = std::sqrt(9.0 * 9.0 + gPet.spacing[2] * gPet.spacing[2]) * fwhmToSigma;
    smooth->SetInput(model.pet);
    smooth->SetSigmaArray(sigma);
    smooth->Update();
    phantom.pet.image = Resample<PhantomImageType>(smooth->GetOutput(), phantom.pet.imageToModel, gPet, 0.0f, false);
  }
  if (options.makeLabels)
  {
    phantom.mr.labels = Resample<PhantomLabelImageType>(model.labels, phantom.mr.imageToModel, gMr, 0, true);
    phantom.ct.labels = Resample<PhantomLabelImageType>(model.labels, phantom.ct.imageToModel, gCt, 0, true);
    phantom.pet.labels = Resample<PhantomLabelImageType>(model.labels, phantom.pet.imageToModel, gPet, 0, true);
  }
  if (options.addNoise)
  {
    Random noise(options.seed * 7919U + 17U);
    {
      const double sigma = 0.02 * model.whiteMean; // Rician
      float *      p = phantom.mr.image->GetBufferPointer();
      const size_t n = phantom.mr.image->GetPixelContainer()->Size();
      for (size_t i = 0; i < n; ++i)
      {
        const double re = p[i] + sigma * noise.Normal();
        const double im = sigma * noise.Normal();
        p[i] = static_cast<float>(std::sqrt(re * re + im * im));
      }
    }
    {
      float *      p = phantom.ct.image->GetBufferPointer();
      const size_t n = phantom.ct.image->GetPixelContainer()->Size();
      for (size_t i = 0; i < n; ++i)
      {
        p[i] = static_cast<float>(p[i] + 8.0 * noise.Normal());
      }
    }
    {
      float *      p = phantom.pet.image->GetBufferPointer();
      const size_t n = phantom.pet.image->GetPixelContainer()->Size();
      for (size_t i = 0; i < n; ++i)
      {
        const double v = std::max(0.0f, p[i]);
        p[i] = static_cast<float>(std::max(0.0, v + 0.05 * std::sqrt(v * 10.0) * noise.Normal()));
      }
    }
  }
  return phantom;
}

Json
DescribePhantom(const TissueModel & model, const Phantom & phantom)
{
  const auto modalityJson = [](const PhantomModality & m) {
    const PhantomGeometry g = RireGeometry(m.name);
    return Json::Object()
      .Set("file", m.name + ".nii.gz")
      .Set("size", Json::Array().Push(g.size[0]).Push(g.size[1]).Push(g.size[2]))
      .Set("spacing_mm", Json::Array().Push(g.spacing[0]).Push(g.spacing[1]).Push(g.spacing[2]))
      .Set("origin_mm", PhantomPointJson(g.origin))
      .Set("direction", "identity")
      .Set("rotation_degrees_xyz",
           Json::Array().Push(m.rotationDegrees[0]).Push(m.rotationDegrees[1]).Push(m.rotationDegrees[2]))
      .Set("translation_mm", Json::Array().Push(m.translationMm[0]).Push(m.translationMm[1]).Push(m.translationMm[2]))
      .Set("image_to_model", PhantomTransformJson(m.imageToModel));
  };
  return Json::Object()
    .Set(
      "description",
      "RIRE-like synthetic patient from Colin27 (ch2.nii.gz, ch2bet.nii.gz); see apps/tsallis/phantom/tsallisPhantom.h")
    .Set("seed", phantom.options.seed)
    .Set("max_rotation_degrees", phantom.options.maxRotationDegrees)
    .Set("max_translation_mm", phantom.options.maxTranslationMm)
    .Set("noise", phantom.options.addNoise)
    .Set("pose_convention",
         "image physical point p shows model point W(p) = R (p - c) + m + t, c = centre of the image's field of view, "
         "m = brain centre of mass in the model; Euler3DTransform angles")
    .Set("truth_convention",
         "ct_truth.tfm / pet_truth.tfm map MR (fixed) physical points to CT / PET (moving) physical points, "
         "as ITK registration returns; the *_rire.txt files give the inverse mapping at the moving corners")
    .Set("model",
         Json::Object()
           .Set("t1_class_means_csf_grey_white",
                Json::Array().Push(model.csfMean).Push(model.greyMean).Push(model.whiteMean))
           .Set("air_threshold", model.airThreshold)
           .Set("dark_threshold", model.darkThreshold)
           .Set("brain_centre_mm", PhantomPointJson(model.brainCentre))
           .Set("labels", "0 air, 1 soft tissue, 2 bone, 3 CSF, 4 grey matter, 5 white matter")
           .Set("ct_hu", "air -1000, soft tissue 40, CSF 15, grey 40, white 25, bone 700..1900")
           .Set("pet_uptake", "grey 10, white 3, CSF 1, soft tissue 2, bone 0.5, air 0; 9 mm FWHM"))
    .Set("mr", modalityJson(phantom.mr))
    .Set("ct", modalityJson(phantom.ct))
    .Set("pet", modalityJson(phantom.pet))
    .Set("ct_truth", PhantomTransformJson(phantom.ctTruth))
    .Set("pet_truth", PhantomTransformJson(phantom.petTruth));
}

} // namespace tsallis
