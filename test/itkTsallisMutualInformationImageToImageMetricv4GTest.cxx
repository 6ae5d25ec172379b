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
#include "itkFastCorrelationImageToImageMetricv4.h"
#include "itkNormalizedTsallisMutualInformationImageToImageMetricv4.h"
#include "itkTsallisMutualInformationImageToImageMetricv4.h"

#include "itkAffineTransform.h"
#include "itkCompositeTransform.h"
#include "itkCorrelationImageToImageMetricv4.h"
#include "itkIdentityTransform.h"
#include "itkShrinkImageFilter.h"
#include "itkEuler2DTransform.h"
#include "itkEuler3DTransform.h"
#include "itkImageMaskSpatialObject.h"
#include "itkImageRegionConstIteratorWithIndex.h"
#include "itkImageRegionIterator.h"
#include "itkImageRegionIteratorWithIndex.h"
#include "itkLinearInterpolateImageFunction.h"
#include "itkNearestNeighborInterpolateImageFunction.h"
#include "itkTranslationTransform.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <vector>

namespace
{
using Image3D = itk::Image<float, 3>;
using Image2D = itk::Image<float, 2>;
using MIMetric3D = itk::TsallisMutualInformationImageToImageMetricv4<Image3D>;
using NMIMetric3D = itk::NormalizedTsallisMutualInformationImageToImageMetricv4<Image3D>;
using Enums = itk::TsallisMetricv4Enums;

template <typename TImage>
typename TImage::Pointer
MakeImage(const typename TImage::SizeType & size, double spacing = 1.0)
{
  auto image = TImage::New();
  image->SetRegions(size);
  typename TImage::SpacingType s;
  s.Fill(spacing);
  image->SetSpacing(s);
  image->Allocate();
  image->FillBuffer(0.0f);
  return image;
}

// Smooth image: sum of Gaussian blobs plus a gentle ramp (values spread over the range).
Image3D::Pointer
SmoothImage3D(unsigned int n, unsigned int seed, double spacing = 1.0)
{
  Image3D::SizeType size;
  size.Fill(n);
  auto                                   image = MakeImage<Image3D>(size, spacing);
  std::mt19937                           rng(seed);
  std::uniform_real_distribution<double> u(0.2, 0.8);
  struct Blob
  {
    double c[3], s, a;
  };
  std::vector<Blob> blobs;
  for (int i = 0; i < 5; ++i)
  {
    blobs.push_back({ { u(rng) * n, u(rng) * n, u(rng) * n }, 0.12 * n + 0.1 * n * u(rng), u(rng) * 100.0 });
  }
  itk::ImageRegionIteratorWithIndex<Image3D> it(image, image->GetLargestPossibleRegion());
  for (; !it.IsAtEnd(); ++it)
  {
    const auto idx = it.GetIndex();
    double     v = 5.0 * idx[0] / n + 3.0 * idx[2] / n;
    for (const auto & b : blobs)
    {
      double r2 = 0.0;
      for (int d = 0; d < 3; ++d)
      {
        r2 += (idx[d] - b.c[d]) * (idx[d] - b.c[d]);
      }
      v += b.a * std::exp(-r2 / (2.0 * b.s * b.s));
    }
    it.Set(static_cast<float>(v));
  }
  return image;
}

template <typename TImage>
typename TImage::Pointer
RandomImage(const typename TImage::SizeType & size, unsigned int seed, double spacing = 1.0)
{
  auto                                      image = MakeImage<TImage>(size, spacing);
  std::mt19937                              rng(seed);
  std::uniform_real_distribution<double>    u(-50.0, 250.0);
  itk::ImageRegionIteratorWithIndex<TImage> it(image, image->GetLargestPossibleRegion());
  for (; !it.IsAtEnd(); ++it)
  {
    it.Set(static_cast<float>(u(rng)));
  }
  return image;
}

/** Independent reference: histogram by a plain loop using ITK's own linear interpolator, then the entropies and
 * measures by the textbook formulas. */
struct Reference
{
  std::vector<double> joint; // nb x nb
  std::vector<double> pa, pb;
  double              N{ 0 };
  unsigned int        nb{ 0 };

  static double
  S(const std::vector<double> & p, double q)
  {
    double sum = 0.0;
    for (double v : p)
    {
      if (v > 0.0)
      {
        sum += (q == 1.0) ? -v * std::log(v) : std::pow(v, q);
      }
    }
    return (q == 1.0) ? sum : (1.0 - sum) / (q - 1.0);
  }
  double
  SA(double q) const
  {
    return S(pa, q);
  }
  double
  SB(double q) const
  {
    return S(pb, q);
  }
  double
  SAB(double q) const
  {
    return S(joint, q);
  }
  double
  PseudoAdditiveMI(double q) const
  {
    return SA(q) + SB(q) + (1 - q) * SA(q) * SB(q) - SAB(q);
  }
  double
  AdditiveMI(double q) const
  {
    return SA(q) + SB(q) - SAB(q);
  }
  double
  RelativeEntropy(double q) const
  {
    double sum = 0.0;
    for (unsigned int a = 0; a < nb; ++a)
    {
      for (unsigned int b = 0; b < nb; ++b)
      {
        const double p = joint[a * nb + b];
        if (p > 0.0)
        {
          sum += (q == 1.0) ? p * std::log(p / (pa[a] * pb[b])) : std::pow(p, q) * std::pow(pa[a] * pb[b], 1 - q);
        }
      }
    }
    return (q == 1.0) ? sum : (sum - 1.0) / (q - 1.0);
  }
};

template <typename TImage, typename TTransform>
Reference
BruteForce(const TImage * fixed, const TImage * moving, const TTransform * transform, unsigned int nb,
           const itk::ImageMaskSpatialObject<TImage::ImageDimension> * mask = nullptr)
{
  auto interpolator = itk::LinearInterpolateImageFunction<TImage, double>::New();
  interpolator->SetInputImage(moving);
  auto range = [](const TImage * im, double & lo, double & hi) {
    lo = std::numeric_limits<double>::max();
    hi = -lo;
    itk::ImageRegionConstIteratorWithIndex<TImage> it(im, im->GetLargestPossibleRegion());
    for (; !it.IsAtEnd(); ++it)
    {
      lo = std::min(lo, double(it.Get()));
      hi = std::max(hi, double(it.Get()));
    }
  };
  double fmin, fmax, mmin, mmax;
  range(fixed, fmin, fmax);
  range(moving, mmin, mmax);
  Reference r;
  r.nb = nb;
  r.joint.assign(nb * nb, 0.0);
  itk::ImageRegionConstIteratorWithIndex<TImage> it(fixed, fixed->GetLargestPossibleRegion());
  for (; !it.IsAtEnd(); ++it)
  {
    typename TImage::PointType p;
    fixed->TransformIndexToPhysicalPoint(it.GetIndex(), p);
    if (mask && !mask->IsInsideInWorldSpace(p))
    {
      continue;
    }
    const auto mp = transform->TransformPoint(p);
    if (!interpolator->IsInsideBuffer(mp))
    {
      continue;
    }
    const double m = interpolator->Evaluate(mp);
    const int    a = std::min<int>(nb - 1, std::max(0, int(std::floor((it.Get() - fmin) / (fmax - fmin) * nb))));
    const int    b = std::min<int>(nb - 1, std::max(0, int(std::floor((m - mmin) / (mmax - mmin) * nb))));
    r.joint[a * nb + b] += 1.0;
    r.N += 1.0;
  }
  r.pa.assign(nb, 0.0);
  r.pb.assign(nb, 0.0);
  for (unsigned int a = 0; a < nb; ++a)
  {
    for (unsigned int b = 0; b < nb; ++b)
    {
      r.joint[a * nb + b] /= r.N;
      r.pa[a] += r.joint[a * nb + b];
      r.pb[b] += r.joint[a * nb + b];
    }
  }
  return r;
}

itk::Euler3DTransform<double>::Pointer
MakeEuler(const Image3D * image, double rx, double ry, double rz, double tx, double ty, double tz)
{
  auto t = itk::Euler3DTransform<double>::New();
  // Rotate about the image centre.
  const auto &                    size = image->GetLargestPossibleRegion().GetSize();
  Image3D::PointType              centre;
  itk::ContinuousIndex<double, 3> ci;
  for (int d = 0; d < 3; ++d)
  {
    ci[d] = (size[d] - 1) / 2.0;
  }
  image->TransformContinuousIndexToPhysicalPoint(ci, centre);
  t->SetCenter(centre);
  t->SetRotation(rx, ry, rz);
  itk::Euler3DTransform<double>::OutputVectorType tr;
  tr[0] = tx;
  tr[1] = ty;
  tr[2] = tz;
  t->SetTranslation(tr);
  return t;
}

// A mask covering the whole image: it changes nothing but sends the evaluation through the general path.
itk::ImageMaskSpatialObject<3>::Pointer
FullMask(const Image3D * image)
{
  using MaskImage = itk::Image<unsigned char, 3>;
  auto maskImage = MaskImage::New();
  maskImage->CopyInformation(image);
  maskImage->SetRegions(image->GetLargestPossibleRegion());
  maskImage->Allocate();
  maskImage->FillBuffer(1);
  auto mask = itk::ImageMaskSpatialObject<3>::New();
  mask->SetImage(maskImage);
  mask->Update();
  return mask;
}

// A smooth moving image extending `margin` voxels beyond an n^3 fixed image of the same spacing on every side, so
// that small perturbations of the transform never move a sample out of the overlap (which would make the value
// jump).
Image3D::Pointer
PaddedMovingImage(unsigned int n, unsigned int margin, unsigned int seed, double spacing)
{
  auto               moving = SmoothImage3D(n + 2 * margin, seed, spacing);
  Image3D::PointType origin;
  origin.Fill(-static_cast<double>(margin) * spacing);
  moving->SetOrigin(origin);
  return moving;
}

// A general affine map whose parameters have no simple decimal relation to the grid: with "round" values a fraction
// of the samples would map exactly onto voxel faces, where trilinear interpolation has a kink and the central
// difference is the mean of the two one-sided derivatives rather than the derivative.
itk::AffineTransform<double, 3>::Pointer
MakeGeneralAffine(const itk::AffineTransform<double, 3>::InputPointType & centre)
{
  auto affine = itk::AffineTransform<double, 3>::New();
  affine->SetCenter(centre);
  auto         parameters = affine->GetParameters();
  const double values[12] = { 1.0213, 0.0317,  -0.0229, -0.0131, 0.9787,  0.0419,
                              0.0237, -0.0293, 1.0113,  0.6173,  -0.4129, 0.3347 };
  for (unsigned int i = 0; i < 12; ++i)
  {
    parameters[i] = values[i];
  }
  affine->SetParameters(parameters);
  return affine;
}

template <typename TMetric>
typename TMetric::Pointer
MakeMetric(const Image3D * fixed, const Image3D * moving, itk::Transform<double, 3, 3> * transform, double q,
           unsigned int bins = 32)
{
  auto metric = TMetric::New();
  metric->SetFixedImage(fixed);
  metric->SetMovingImage(moving);
  metric->SetMovingTransform(transform);
  metric->SetEntropicIndex(q);
  metric->SetNumberOfHistogramBins(bins);
  metric->Initialize();
  return metric;
}

double
RelativeDifference(double a, double b)
{
  return std::abs(a - b) / std::max(1e-12, std::max(std::abs(a), std::abs(b)));
}
} // namespace

// ---------------------------------------------------------------------------------------------------------------
TEST(TsallisMetric, MatchesBruteForceForAllDefinitionsAndQ)
{
  Image3D::SizeType size = { { 20, 18, 14 } };
  auto              fixed = RandomImage<Image3D>(size, 1, 1.5);
  auto              moving = RandomImage<Image3D>(size, 2, 1.5);
  // Make the moving image depend on the fixed one so that the MI is not tiny.
  for (itk::SizeValueType i = 0; i < fixed->GetBufferedRegion().GetNumberOfPixels(); ++i)
  {
    moving->GetBufferPointer()[i] = 0.7f * fixed->GetBufferPointer()[i] + 0.3f * moving->GetBufferPointer()[i];
  }
  auto euler = MakeEuler(fixed, 0.05, -0.03, 0.08, 1.2, -0.7, 0.9);
  auto translation = itk::TranslationTransform<double, 3>::New(); // not a matrix-offset transform: general path
  itk::TranslationTransform<double, 3>::OutputVectorType shift;
  shift[0] = 1.3;
  shift[1] = -2.1;
  shift[2] = 0.6;
  translation->Translate(shift);

  const unsigned int nb = 16;
  auto               fullMask = FullMask(fixed);
  for (int pass = 0; pass < 3; ++pass)
  {
    // Euler (fast path), Euler with a full mask (general path), translation (fast path).
    itk::Transform<double, 3, 3> * transform =
      pass < 2 ? static_cast<itk::Transform<double, 3, 3> *>(euler.GetPointer()) : translation.GetPointer();
    const Reference ref = BruteForce(fixed.GetPointer(), moving.GetPointer(), transform, nb);
    for (double q : { 0.3, 0.9, 1.0, 1.1, 2.0 })
    {
      auto mi = MIMetric3D::New();
      mi->SetFixedImage(fixed);
      mi->SetMovingImage(moving);
      mi->SetMovingTransform(transform);
      mi->SetEntropicIndex(q);
      mi->SetNumberOfHistogramBins(nb);
      if (pass == 1)
      {
        mi->SetFixedImageMask(fullMask);
      }
      mi->Initialize();
      mi->SetMutualInformationDefinition(Enums::MutualInformationDefinition::PseudoAdditive);
      EXPECT_LT(RelativeDifference(-mi->GetValue(), ref.PseudoAdditiveMI(q)), 1e-10) << "q=" << q;
      EXPECT_EQ(mi->GetNumberOfValidPoints(), static_cast<itk::SizeValueType>(ref.N));
      EXPECT_EQ(mi->GetUsedFastPath(), pass != 1);
      EXPECT_LT(RelativeDifference(mi->GetFixedEntropy(), ref.SA(q)), 1e-10);
      EXPECT_LT(RelativeDifference(mi->GetMovingEntropy(), ref.SB(q)), 1e-10);
      EXPECT_TRUE(mi->ComputesEntropies());
      EXPECT_LT(RelativeDifference(mi->GetJointEntropy(), ref.SAB(q)), 1e-10);
      mi->SetMutualInformationDefinition(Enums::MutualInformationDefinition::Additive);
      EXPECT_LT(RelativeDifference(-mi->GetValue(), ref.AdditiveMI(q)), 1e-10) << "q=" << q;
      mi->SetMutualInformationDefinition(Enums::MutualInformationDefinition::RelativeEntropy);
      EXPECT_LT(RelativeDifference(-mi->GetValue(), ref.RelativeEntropy(q)), 1e-9) << "q=" << q;

      auto nmi = MakeMetric<NMIMetric3D>(fixed, moving, transform, q, nb);
      EXPECT_LT(RelativeDifference(-nmi->GetValue(), (ref.SA(q) + ref.SB(q)) / ref.SAB(q)), 1e-10) << "q=" << q;
      nmi->SetNormalization(Enums::Normalization::OnePlusMutualInformationOverJointEntropy);
      EXPECT_LT(RelativeDifference(-nmi->GetValue(), 1.0 + ref.PseudoAdditiveMI(q) / ref.SAB(q)), 1e-10);
      nmi->SetNormalization(Enums::Normalization::EntropyCorrelationCoefficient);
      EXPECT_LT(RelativeDifference(-nmi->GetValue(), 2.0 * ref.PseudoAdditiveMI(q) / (ref.SA(q) + ref.SB(q))), 1e-10);
    }
  }
}

TEST(TsallisMetric, ShannonLimitAndNormalisedRelations)
{
  Image3D::SizeType size = { { 16, 16, 10 } };
  auto              fixed = SmoothImage3D(16, 3);
  auto              moving = SmoothImage3D(16, 4);
  auto              euler = MakeEuler(fixed, 0.02, 0.01, -0.04, 0.5, 0.2, -0.3);
  auto              mi = MakeMetric<MIMetric3D>(fixed, moving, euler, 1.0);
  auto              nmi = MakeMetric<NMIMetric3D>(fixed, moving, euler, 1.0);
  const double      shannonMI = -mi->GetValue();
  const double      shannonNMI = -nmi->GetValue();
  // At q = 1 the three MI definitions coincide (Shannon MI).
  for (auto def : { Enums::MutualInformationDefinition::Additive, Enums::MutualInformationDefinition::RelativeEntropy })
  {
    mi->SetMutualInformationDefinition(def);
    EXPECT_NEAR(-mi->GetValue(), shannonMI, 1e-12);
  }
  // Near q = 1 the value is continuous.
  for (double q : { 1.0 - 1e-6, 1.0 + 1e-6 })
  {
    mi->SetEntropicIndex(q);
    mi->SetMutualInformationDefinition(Enums::MutualInformationDefinition::PseudoAdditive);
    EXPECT_NEAR(-mi->GetValue(), shannonMI, 1e-5);
    nmi->SetEntropicIndex(q);
    EXPECT_NEAR(-nmi->GetValue(), shannonNMI, 1e-5);
  }
  // ECC = 2 - 2/NMI at q = 1 (Maes), and 1 + MI/H_AB with the additive MI is the entropy ratio.
  nmi->SetEntropicIndex(1.0);
  nmi->SetNormalization(Enums::Normalization::EntropyCorrelationCoefficient);
  EXPECT_NEAR(-nmi->GetValue(), 2.0 - 2.0 / shannonNMI, 1e-12);
  nmi->SetEntropicIndex(1.3);
  nmi->SetNormalization(Enums::Normalization::EntropyRatio);
  const double ratio = -nmi->GetValue();
  nmi->SetNormalization(Enums::Normalization::OnePlusMutualInformationOverJointEntropy);
  nmi->SetMutualInformationDefinition(Enums::MutualInformationDefinition::Additive);
  EXPECT_NEAR(-nmi->GetValue(), ratio, 1e-12);
  (void)size;
}

TEST(TsallisMetric, IdenticalImages)
{
  auto image = SmoothImage3D(16, 5);
  auto identity = itk::TranslationTransform<double, 3>::New();
  for (double q : { 0.5, 1.0, 2.0 })
  {
    auto mi = MakeMetric<MIMetric3D>(image, image, identity, q);
    mi->SetMutualInformationDefinition(Enums::MutualInformationDefinition::Additive);
    const double value = -mi->GetValue();
    // The joint histogram is diagonal: S_AB = S_A = S_B, additive MI_q = S_A.
    EXPECT_NEAR(mi->GetJointEntropy(), mi->GetFixedEntropy(), 1e-12);
    EXPECT_NEAR(mi->GetMovingEntropy(), mi->GetFixedEntropy(), 1e-12);
    EXPECT_NEAR(value, mi->GetFixedEntropy(), 1e-12);
    EXPECT_GT(value, 0.0);
    auto nmi = MakeMetric<NMIMetric3D>(image, image, identity, q);
    EXPECT_NEAR(nmi->GetValue(), -2.0, 1e-12);
  }
}

TEST(TsallisMetric, IndependentImagesHaveZeroPseudoAdditiveMI)
{
  // Fixed varies along x only, moving along y only: on the full grid the joint histogram is exactly the product of
  // its marginals.
  Image3D::SizeType                          size = { { 24, 20, 4 } };
  auto                                       fixed = MakeImage<Image3D>(size);
  auto                                       moving = MakeImage<Image3D>(size);
  itk::ImageRegionIteratorWithIndex<Image3D> it(fixed, fixed->GetLargestPossibleRegion());
  for (; !it.IsAtEnd(); ++it)
  {
    const auto idx = it.GetIndex();
    it.Set(static_cast<float>((idx[0] * 7) % 11));
    moving->SetPixel(idx, static_cast<float>((idx[1] * idx[1]) % 13));
  }
  auto identity = itk::TranslationTransform<double, 3>::New();
  for (double q : { 0.3, 0.9, 1.0, 1.1, 2.0 })
  {
    auto         mi = MakeMetric<MIMetric3D>(fixed, moving, identity, q, 16);
    const double pseudo = -mi->GetValue();
    EXPECT_NEAR(pseudo, 0.0, 1e-12) << "q=" << q;
    EXPECT_GT(mi->GetFixedEntropy(), 0.1);
    EXPECT_GT(mi->GetMovingEntropy(), 0.1);
    mi->SetMutualInformationDefinition(Enums::MutualInformationDefinition::RelativeEntropy);
    EXPECT_NEAR(-mi->GetValue(), 0.0, 1e-12) << "q=" << q;
    mi->SetMutualInformationDefinition(Enums::MutualInformationDefinition::Additive);
    // Additive MI of independent images is -(1-q) S_A S_B.
    EXPECT_NEAR(-mi->GetValue(), (q - 1.0) * mi->GetFixedEntropy() * mi->GetMovingEntropy(), 1e-12) << "q=" << q;
  }
}

TEST(TsallisMetric, TwoDimensionalImagesMatchBruteForce)
{
  using Metric2D = itk::NormalizedTsallisMutualInformationImageToImageMetricv4<Image2D>;
  Image2D::SizeType size = { { 40, 33 } };
  auto              fixed = RandomImage<Image2D>(size, 7, 0.8);
  auto              moving = RandomImage<Image2D>(size, 8, 0.8);
  auto              euler = itk::Euler2DTransform<double>::New();
  euler->SetAngle(0.1);
  itk::Euler2DTransform<double>::OutputVectorType t;
  t[0] = 1.5;
  t[1] = -0.5;
  euler->SetTranslation(t);
  const Reference ref = BruteForce(fixed.GetPointer(), moving.GetPointer(), euler.GetPointer(), 8);
  auto            metric = Metric2D::New();
  metric->SetFixedImage(fixed);
  metric->SetMovingImage(moving);
  metric->SetMovingTransform(euler);
  metric->SetNumberOfHistogramBins(8);
  metric->SetEntropicIndex(1.1);
  metric->Initialize();
  EXPECT_LT(RelativeDifference(-metric->GetValue(), (ref.SA(1.1) + ref.SB(1.1)) / ref.SAB(1.1)), 1e-10);
  EXPECT_TRUE(metric->GetUsedFastPath());
}

TEST(TsallisMetric, MasksAndSampledPointSets)
{
  auto fixed = SmoothImage3D(18, 9);
  auto moving = SmoothImage3D(18, 10);
  auto euler = MakeEuler(fixed, 0.03, 0.0, 0.05, 0.7, -0.4, 0.2);

  // A fixed mask covering the lower half in z.
  using MaskImage = itk::Image<unsigned char, 3>;
  auto maskImage = MaskImage::New();
  maskImage->CopyInformation(fixed);
  maskImage->SetRegions(fixed->GetLargestPossibleRegion());
  maskImage->Allocate();
  maskImage->FillBuffer(0);
  itk::ImageRegionIteratorWithIndex<MaskImage> mit(maskImage, maskImage->GetLargestPossibleRegion());
  for (; !mit.IsAtEnd(); ++mit)
  {
    mit.Set(mit.GetIndex()[2] < 9 ? 1 : 0);
  }
  auto mask = itk::ImageMaskSpatialObject<3>::New();
  mask->SetImage(maskImage);
  mask->Update();

  const Reference ref = BruteForce(fixed.GetPointer(), moving.GetPointer(), euler.GetPointer(), 32, mask.GetPointer());
  auto            metric = MIMetric3D::New();
  metric->SetFixedImage(fixed);
  metric->SetMovingImage(moving);
  metric->SetMovingTransform(euler);
  metric->SetNumberOfHistogramBins(32);
  metric->SetFixedImageMask(mask);
  metric->Initialize();
  EXPECT_LT(RelativeDifference(-metric->GetValue(), ref.PseudoAdditiveMI(1.0)), 1e-10);
  EXPECT_FALSE(metric->GetUsedFastPath());
  EXPECT_EQ(metric->GetNumberOfValidPoints(), static_cast<itk::SizeValueType>(ref.N));

  // A sampled point set holding every voxel centre gives the dense value.
  auto dense = MakeMetric<MIMetric3D>(fixed, moving, euler, 1.0);
  using PointSetType = MIMetric3D::FixedSampledPointSetType;
  auto                                            points = PointSetType::New();
  itk::ImageRegionConstIteratorWithIndex<Image3D> it(fixed, fixed->GetLargestPossibleRegion());
  itk::SizeValueType                              k = 0;
  for (; !it.IsAtEnd(); ++it)
  {
    Image3D::PointType p;
    fixed->TransformIndexToPhysicalPoint(it.GetIndex(), p);
    points->SetPoint(k++, p);
  }
  auto sampled = MIMetric3D::New();
  sampled->SetFixedImage(fixed);
  sampled->SetMovingImage(moving);
  sampled->SetMovingTransform(euler);
  sampled->SetNumberOfHistogramBins(32);
  sampled->SetFixedSampledPointSet(points);
  sampled->SetUseSampledPointSet(true);
  sampled->Initialize();
  EXPECT_NEAR(sampled->GetValue(), dense->GetValue(), 1e-12);
  EXPECT_EQ(sampled->GetNumberOfValidPoints(), dense->GetNumberOfValidPoints());
}

// Both estimations add integers per work unit (samples, or Parzen weights in fixed point), so the value does not
// depend on how the samples are split, on the fast path and on the general one; a Parzen histogram's cells add up
// to exactly the number of samples.
TEST(TsallisMetric, ValueIsIdenticalForAnyNumberOfWorkUnits)
{
  auto fixed = SmoothImage3D(24, 11);
  auto moving = SmoothImage3D(24, 12);
  auto euler = MakeEuler(fixed, 0.04, -0.02, 0.1, 1.1, 0.3, -0.8);
  auto fullMask = FullMask(fixed);
  for (auto mode : { Enums::HistogramEstimation::NearestBin, Enums::HistogramEstimation::ParzenWindow })
  {
    for (bool general : { false, true })
    {
      for (double q : { 0.9, 1.0, 1.2 })
      {
        std::vector<double> values;
        for (unsigned int units : { 1u, 2u, 4u, 7u })
        {
          auto metric = NMIMetric3D::New();
          metric->SetFixedImage(fixed);
          metric->SetMovingImage(moving);
          metric->SetMovingTransform(euler);
          metric->SetEntropicIndex(q);
          metric->SetHistogramEstimation(mode);
          if (general)
          {
            metric->SetFixedImageMask(fullMask);
          }
          metric->Initialize();
          metric->SetMaximumNumberOfWorkUnits(units);
          values.push_back(metric->GetValue());
          EXPECT_EQ(metric->GetNumberOfWorkUnitsUsed(), units);
          EXPECT_EQ(metric->GetUsedFastPath(), !general);
          const auto & joint = metric->GetJointHistogram();
          double       total = 0.0;
          for (double cell : joint)
          {
            EXPECT_GE(cell, 0.0);
            total += cell;
          }
          EXPECT_EQ(total, static_cast<double>(metric->GetNumberOfValidPoints()));
        }
        for (double v : values)
        {
          EXPECT_EQ(v, values[0]) << mode << (general ? ", general path" : ", fast path"); // bit-identical
        }
      }
    }
  }
}

// The AVX2 kernels and the scalar kernels build the same histogram, cell for cell, with nearest bins and with
// Parzen windows, for rotations, shears and shifts that leave part of each row outside the moving image (rows of
// every length modulo 4), in 3D and 2D, whether the kernel is switched off by the metric option or by the
// environment.
TEST(TsallisMetric, VectorAndScalarKernelsCountTheSameHistogram)
{
  using Estimation = itk::TsallisMetricv4Enums::HistogramEstimation;
  const Estimation estimations[] = { Estimation::NearestBin, Estimation::ParzenWindow };
  if (!NMIMetric3D::IsSIMDAvailable())
  {
    GTEST_SKIP() << "this processor has no AVX2 (or TSALLIS_REGISTRATION_SIMD=0): only the scalar kernel runs";
  }
  auto         fixed = SmoothImage3D(31, 21); // rows of 31 samples: interior lengths of every residue modulo 4 occur
  auto         moving = SmoothImage3D(29, 22, 1.1);
  const double poses[][6] = { { 0.0, 0.0, 0.0, 0.0, 0.0, 0.0 },
                              { 0.05, -0.03, 0.2, 1.3, -0.7, 0.4 },
                              { 0.3, 0.2, -0.6, 4.1, 2.2, -3.3 },
                              { 0.0, 0.0, 1.2, 9.5, 0.0, 0.0 },
                              { -0.4, 0.7, 0.1, -6.0, 5.0, 2.0 } };
  for (const auto & pose : poses)
  {
    auto euler = MakeEuler(fixed, pose[0], pose[1], pose[2], pose[3], pose[4], pose[5]);
    for (double q : { 1.0, 1.3 })
    {
      for (const Estimation estimation : estimations)
      {
        auto vector = MakeMetric<NMIMetric3D>(fixed, moving, euler, q, 24);
        auto scalar = MakeMetric<NMIMetric3D>(fixed, moving, euler, q, 24);
        vector->SetHistogramEstimation(estimation);
        scalar->SetHistogramEstimation(estimation);
        scalar->UseSIMDOff();
        const double v = vector->GetValue();
        EXPECT_EQ(v, scalar->GetValue());
        EXPECT_TRUE(vector->GetUsedSIMD());
        EXPECT_FALSE(scalar->GetUsedSIMD());
        EXPECT_EQ(vector->GetJointHistogram(), scalar->GetJointHistogram());
        EXPECT_EQ(vector->GetNumberOfValidPoints(), scalar->GetNumberOfValidPoints());
        // And both agree with the general path (a full mask sends the evaluation there), which maps every point
        // through the transform: up to the few samples that rounding puts on the other side of a bin edge.
        auto general = MakeMetric<NMIMetric3D>(fixed, moving, euler, q, 24);
        general->SetHistogramEstimation(estimation);
        general->SetFixedImageMask(FullMask(fixed));
        general->Initialize();
        general->GetValue();
        EXPECT_FALSE(general->GetUsedFastPath());
        double difference = 0.0;
        for (std::size_t i = 0; i < general->GetJointHistogram().size(); ++i)
        {
          difference += std::abs(vector->GetJointHistogram()[i] - general->GetJointHistogram()[i]);
        }
        const auto n = static_cast<double>(general->GetNumberOfValidPoints());
        EXPECT_GT(n, 1000.0);
        EXPECT_LE(difference, 1e-3 * n);
        EXPECT_LE(std::abs(static_cast<double>(vector->GetNumberOfValidPoints()) - n), 1e-3 * n);
      }
    }
  }

  // The kernels work in chunks of 128 samples: rows of 129 to 260 samples, in 3D, end chunks of every length
  // modulo 4 (the rotation shortens the interior of some rows).
  for (unsigned int width : { 257u, 258u, 259u, 260u })
  {
    Image3D::SizeType size3 = { { width, 6, 5 } };
    auto              fixed3 = RandomImage<Image3D>(size3, 41, 0.9);
    auto              moving3 = RandomImage<Image3D>(size3, 42, 0.8);
    auto              rotated = MakeEuler(fixed3, 0.002, -0.003, 0.004, 1.25, 0.5, -0.25);
    for (const Estimation estimation : estimations)
    {
      auto vector = MakeMetric<NMIMetric3D>(fixed3, moving3, rotated, 1.0, 24);
      auto scalar = MakeMetric<NMIMetric3D>(fixed3, moving3, rotated, 1.0, 24);
      vector->SetHistogramEstimation(estimation);
      scalar->SetHistogramEstimation(estimation);
      scalar->UseSIMDOff();
      EXPECT_EQ(vector->GetValue(), scalar->GetValue()) << "width " << width;
      EXPECT_TRUE(vector->GetUsedSIMD());
      EXPECT_EQ(vector->GetJointHistogram(), scalar->GetJointHistogram()) << "width " << width;
      EXPECT_GT(vector->GetNumberOfValidPoints(), width * 12) << "width " << width;
    }
  }

  using Metric2D = itk::TsallisMutualInformationImageToImageMetricv4<Image2D>;
  for (unsigned int width : { 41u, 42u, 43u, 44u, 129u, 130u, 131u, 132u })
  {
    Image2D::SizeType size2 = { { width, 35 } };
    auto              fixed2 = RandomImage<Image2D>(size2, 31, 0.9);
    auto              moving2 = RandomImage<Image2D>(size2, 32, 0.8);
    auto              euler2 = itk::Euler2DTransform<double>::New();
    euler2->SetAngle(0.37);
    itk::Euler2DTransform<double>::OutputVectorType t;
    t[0] = 2.25;
    t[1] = -1.5;
    euler2->SetTranslation(t);
    for (const Estimation estimation : estimations)
    {
      std::vector<double> histograms[2];
      for (int simd = 0; simd < 2; ++simd)
      {
        auto metric = Metric2D::New();
        metric->SetFixedImage(fixed2);
        metric->SetMovingImage(moving2);
        metric->SetMovingTransform(euler2);
        metric->SetNumberOfHistogramBins(16);
        metric->SetHistogramEstimation(estimation);
        metric->SetUseSIMD(simd == 1);
        metric->Initialize();
        metric->GetValue();
        EXPECT_EQ(metric->GetUsedSIMD(), simd == 1);
        histograms[simd] = metric->GetJointHistogram();
      }
      EXPECT_EQ(histograms[0], histograms[1]) << "width " << width;
    }
  }

  // The environment switch selects the scalar kernel for every metric.
  auto         euler = MakeEuler(fixed, 0.05, -0.03, 0.2, 1.3, -0.7, 0.4);
  auto         metric = MakeMetric<NMIMetric3D>(fixed, moving, euler, 1.0, 24);
  const double withVector = metric->GetValue();
  ASSERT_EQ(setenv("TSALLIS_REGISTRATION_SIMD", "0", 1), 0);
  EXPECT_FALSE(NMIMetric3D::IsSIMDAvailable());
  EXPECT_EQ(metric->GetValue(), withVector);
  EXPECT_FALSE(metric->GetUsedSIMD());
  unsetenv("TSALLIS_REGISTRATION_SIMD");
  EXPECT_TRUE(NMIMetric3D::IsSIMDAvailable());
}

// On a shrunk virtual domain (a coarse pyramid level: the virtual grid is not the fixed grid) the second
// evaluation with the same fixed sampling tabulates the fixed bins of the virtual samples; every later evaluation
// reads them, and the vector kernels run. Values and histograms are those of the interpolated fixed values, bit for
// bit, with both estimations, for poses that leave samples outside the moving image, and for 1 and 2 work units;
// changing the fixed transform gives new fixed bins, never the table of the old one.
TEST(TsallisMetric, ShrunkVirtualDomainTabulatesTheFixedBinsWithoutChangingTheValue)
{
  using Estimation = itk::TsallisMetricv4Enums::HistogramEstimation;
  auto fixed = SmoothImage3D(33, 23);
  auto moving = SmoothImage3D(30, 24, 1.1);
  auto shrink = itk::ShrinkImageFilter<Image3D, Image3D>::New();
  shrink->SetInput(fixed);
  shrink->SetShrinkFactors(2);
  shrink->Update();
  const double poses[][6] = { { 0.0, 0.0, 0.0, 0.0, 0.0, 0.0 },
                              { 0.05, -0.03, 0.2, 1.3, -0.7, 0.4 },
                              { 0.3, 0.2, -0.6, 4.1, 2.2, -3.3 },
                              { -0.4, 0.7, 0.1, -6.0, 5.0, 2.0 } };
  auto         makeMetric = [&](Estimation estimation, itk::Transform<double, 3, 3> * transform) {
    auto metric = NMIMetric3D::New();
    metric->SetFixedImage(fixed);
    metric->SetMovingImage(moving);
    metric->SetVirtualDomainFromImage(shrink->GetOutput());
    metric->SetMovingTransform(transform);
    metric->SetNumberOfHistogramBins(24);
    metric->SetHistogramEstimation(estimation);
    metric->Initialize();
    return metric;
  };
  for (const Estimation estimation : { Estimation::NearestBin, Estimation::ParzenWindow })
  {
    for (unsigned int units : { 1u, 2u })
    {
      auto reused = MakeEuler(fixed, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
      auto metric = makeMetric(estimation, reused);
      metric->SetMaximumNumberOfWorkUnits(units);
      for (int pass = 0; pass < 2; ++pass)
      {
        for (const auto & pose : poses)
        {
          reused->SetParameters(
            MakeEuler(fixed, pose[0], pose[1], pose[2], pose[3], pose[4], pose[5])->GetParameters());
          const double value = metric->GetValue();
          EXPECT_TRUE(metric->GetUsedFastPath());
          // The first evaluation interpolates; from the second on the table is read (and the vector kernel runs).
          const bool first = pass == 0 && &pose == &poses[0];
          if (NMIMetric3D::IsSIMDAvailable())
          {
            EXPECT_EQ(metric->GetUsedSIMD(), !first);
          }
          // A new metric's first evaluation of this pose interpolates every fixed value.
          auto euler = MakeEuler(fixed, pose[0], pose[1], pose[2], pose[3], pose[4], pose[5]);
          auto fresh = makeMetric(estimation, euler);
          fresh->SetMaximumNumberOfWorkUnits(units);
          EXPECT_EQ(value, fresh->GetValue());
          EXPECT_FALSE(fresh->GetUsedSIMD());
          EXPECT_EQ(metric->GetJointHistogram(), fresh->GetJointHistogram());
          EXPECT_EQ(metric->GetNumberOfValidPoints(), fresh->GetNumberOfValidPoints());
          if (&pose - poses >= 2) // shifts of 4 to 6 mm: some samples leave the moving image
          {
            EXPECT_LT(metric->GetNumberOfValidPoints(),
                      shrink->GetOutput()->GetLargestPossibleRegion().GetNumberOfPixels());
          }
        }
      }
      // A fixed transform that moves the fixed sampling: the values follow the interpolated ones, not the table.
      auto fixedTransform = itk::TranslationTransform<double, 3>::New();
      auto offset = fixedTransform->GetParameters();
      offset[0] = 0.7;
      offset[1] = -1.1;
      offset[2] = 0.3;
      fixedTransform->SetParameters(offset);
      const double before = metric->GetValue();
      metric->SetFixedTransform(fixedTransform);
      auto fresh = makeMetric(estimation, reused);
      fresh->SetFixedTransform(fixedTransform);
      fresh->SetMaximumNumberOfWorkUnits(units);
      const double expected = fresh->GetValue();
      EXPECT_NE(expected, before);
      for (int k = 0; k < 3; ++k)
      {
        EXPECT_EQ(metric->GetValue(), expected) << k;
        EXPECT_TRUE(metric->GetUsedFastPath());
        EXPECT_EQ(metric->GetJointHistogram(), fresh->GetJointHistogram()) << k;
        if (NMIMetric3D::IsSIMDAvailable())
        {
          EXPECT_EQ(metric->GetUsedSIMD(), k > 0) << k; // a new table from the second evaluation on
        }
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------------------------
namespace
{
template <typename TMetric>
void
CheckDerivative(TMetric * metric, itk::Transform<double, 3, 3> * transform, const std::vector<double> & steps,
                const char * what)
{
  typename TMetric::DerivativeType derivative;
  typename TMetric::MeasureType    value;
  metric->GetValueAndDerivative(value, derivative);
  EXPECT_NEAR(value, metric->GetValue(), 1e-14);
  const auto          base = transform->GetParameters();
  double              maxAbs = 0.0;
  std::vector<double> fd(base.size());
  for (unsigned int p = 0; p < base.size(); ++p)
  {
    auto plus = base;
    auto minus = base;
    plus[p] += steps[p];
    minus[p] -= steps[p];
    transform->SetParameters(plus);
    const double vp = metric->GetValue();
    transform->SetParameters(minus);
    const double vm = metric->GetValue();
    // ITK v4 metrics return the negative gradient of the value.
    fd[p] = -(vp - vm) / (2.0 * steps[p]);
    maxAbs = std::max(maxAbs, std::abs(fd[p]));
  }
  transform->SetParameters(base);
  ASSERT_GT(maxAbs, 0.0);
  // Relative error of the derivative vector, and of every component against the vector's size.
  double diff2 = 0.0;
  double norm2 = 0.0;
  for (unsigned int p = 0; p < base.size(); ++p)
  {
    diff2 += (derivative[p] - fd[p]) * (derivative[p] - fd[p]);
    norm2 += fd[p] * fd[p];
  }
  EXPECT_LT(std::sqrt(diff2 / norm2), 1e-3) << what;
  for (unsigned int p = 0; p < base.size(); ++p)
  {
    EXPECT_LT(std::abs(derivative[p] - fd[p]), 1e-3 * std::sqrt(norm2))
      << what << " parameter " << p << " analytic " << derivative[p] << " fd " << fd[p];
  }
}
} // namespace

TEST(TsallisMetric, ParzenDerivativeMatchesFiniteDifferences)
{
  auto fixed = SmoothImage3D(20, 13, 1.2);
  auto moving = PaddedMovingImage(20, 5, 14, 1.2);
  // Euler 3D about the centre and a general affine map.
  auto euler = MakeEuler(fixed, 0.05, -0.04, 0.06, 0.8, -0.6, 0.5);
  auto affine = MakeGeneralAffine(euler->GetCenter());
  auto translation = itk::TranslationTransform<double, 3>::New();
  auto tp = translation->GetParameters();
  tp[0] = 0.4173;
  tp[1] = -0.3129;
  tp[2] = 0.2347;
  translation->SetParameters(tp);

  auto fullMask = FullMask(fixed);
  for (double q : { 0.5, 1.0, 1.5 })
  {
    for (int kind = 0; kind < 3; ++kind)
    {
      itk::Transform<double, 3, 3> * transform =
        kind == 0   ? static_cast<itk::Transform<double, 3, 3> *>(euler.GetPointer())
        : kind == 1 ? static_cast<itk::Transform<double, 3, 3> *>(affine.GetPointer())
                    : translation.GetPointer();
      std::vector<double> steps;
      if (kind == 0)
      {
        steps = { 1e-5, 1e-5, 1e-5, 1e-4, 1e-4, 1e-4 };
      }
      else if (kind == 1)
      {
        steps = std::vector<double>(9, 1e-5);
        steps.insert(steps.end(), { 1e-4, 1e-4, 1e-4 });
      }
      else
      {
        steps = { 1e-4, 1e-4, 1e-4 };
      }
      for (auto def :
           { Enums::MutualInformationDefinition::PseudoAdditive, Enums::MutualInformationDefinition::RelativeEntropy })
      {
        auto mi = MIMetric3D::New();
        mi->SetFixedImage(fixed);
        mi->SetMovingImage(moving);
        mi->SetMovingTransform(transform);
        mi->SetEntropicIndex(q);
        mi->SetNumberOfHistogramBins(24);
        mi->SetHistogramEstimation(Enums::HistogramEstimation::ParzenWindow);
        mi->SetMutualInformationDefinition(def);
        if (kind == 2)
        {
          mi->SetFixedImageMask(fullMask); // general path
        }
        mi->Initialize();
        CheckDerivative(mi.GetPointer(), transform, steps, "MI");
        EXPECT_EQ(mi->GetUsedFastPath(), kind != 2);
      }
      for (auto norm : { Enums::Normalization::EntropyRatio,
                         Enums::Normalization::EntropyCorrelationCoefficient,
                         Enums::Normalization::OnePlusMutualInformationOverJointEntropy })
      {
        auto nmi = NMIMetric3D::New();
        nmi->SetFixedImage(fixed);
        nmi->SetMovingImage(moving);
        nmi->SetMovingTransform(transform);
        nmi->SetEntropicIndex(q);
        nmi->SetNumberOfHistogramBins(24);
        nmi->SetHistogramEstimation(Enums::HistogramEstimation::ParzenWindow);
        nmi->SetNormalization(norm);
        nmi->Initialize();
        CheckDerivative(nmi.GetPointer(), transform, steps, "NMI");
      }
    }
  }
}

TEST(TsallisMetric, FastAndGeneralPathsAgree)
{
  auto fixed = SmoothImage3D(20, 15);
  auto moving = SmoothImage3D(20, 16);
  auto euler = MakeEuler(fixed, 0.0, 0.0, 0.0, 0.7, -1.3, 0.4); // pure translation as an Euler transform
  auto translation = itk::TranslationTransform<double, 3>::New();
  auto tp = translation->GetParameters();
  tp[0] = 0.7;
  tp[1] = -1.3;
  tp[2] = 0.4;
  translation->SetParameters(tp);
  for (auto mode : { Enums::HistogramEstimation::NearestBin, Enums::HistogramEstimation::ParzenWindow })
  {
    auto a = MIMetric3D::New();
    auto b = MIMetric3D::New();
    for (auto * m : { a.GetPointer(), b.GetPointer() })
    {
      m->SetFixedImage(fixed);
      m->SetMovingImage(moving);
      m->SetHistogramEstimation(mode);
      m->SetEntropicIndex(1.2);
    }
    a->SetMovingTransform(euler);
    b->SetMovingTransform(translation);
    b->SetFixedImageMask(FullMask(fixed));
    a->Initialize();
    b->Initialize();
    EXPECT_NEAR(a->GetValue(), b->GetValue(), 1e-12);
    EXPECT_TRUE(a->GetUsedFastPath());
    EXPECT_FALSE(b->GetUsedFastPath());
    if (mode == Enums::HistogramEstimation::ParzenWindow)
    {
      MIMetric3D::DerivativeType da, db;
      MIMetric3D::MeasureType    va, vb;
      a->GetValueAndDerivative(va, da);
      b->GetValueAndDerivative(vb, db);
      // The Euler translation parameters are the last three.
      for (unsigned int i = 0; i < 3; ++i)
      {
        EXPECT_NEAR(da[3 + i], db[i], 1e-9 * std::max(1.0, std::abs(db[i])));
      }
    }
  }
}

TEST(TsallisMetric, FastAndGeneralPathDerivativesAgreeForAffine)
{
  auto                                            fixed = SmoothImage3D(16, 21, 1.1);
  auto                                            moving = PaddedMovingImage(16, 4, 22, 1.1);
  itk::AffineTransform<double, 3>::InputPointType centre;
  centre.Fill(0.0);
  auto affine = MakeGeneralAffine(centre);
  // A mask covering the whole fixed image sends the evaluation through the general path.
  auto                       mask = FullMask(fixed);
  MIMetric3D::DerivativeType d[2];
  MIMetric3D::MeasureType    v[2];
  for (int k = 0; k < 2; ++k)
  {
    auto m = MIMetric3D::New();
    m->SetFixedImage(fixed);
    m->SetMovingImage(moving);
    m->SetMovingTransform(affine);
    m->SetHistogramEstimation(Enums::HistogramEstimation::ParzenWindow);
    m->SetNumberOfHistogramBins(24);
    if (k == 1)
    {
      m->SetFixedImageMask(mask);
    }
    m->Initialize();
    m->GetValueAndDerivative(v[k], d[k]);
    EXPECT_EQ(m->GetUsedFastPath(), k == 0);
  }
  EXPECT_NEAR(v[0], v[1], 1e-12);
  for (unsigned int i = 0; i < 12; ++i)
  {
    EXPECT_NEAR(d[0][i], d[1][i], 1e-9 * std::max(1.0, std::abs(d[1][i]))) << "parameter " << i;
  }
}

TEST(TsallisMetric, CompositeTransformsAndShrunkVirtualDomainsUseTheFastPath)
{
  // What ImageRegistrationMethodv4 hands to a metric: a CompositeTransform (initial transform + optimised
  // transform) as moving transform, and at coarse levels a shrunk virtual domain that is not the fixed grid.
  auto fixed = SmoothImage3D(22, 23, 1.1);
  auto moving = PaddedMovingImage(22, 4, 24, 1.1);
  auto initial = MakeEuler(fixed, 0.0213, -0.0117, 0.0311, 0.3179, -0.2113, 0.1237);
  auto optimised = MakeEuler(fixed, -0.0109, 0.0231, 0.0173, 0.4127, 0.2919, -0.3313);
  auto composite = itk::CompositeTransform<double, 3>::New();
  composite->AddTransform(initial);
  composite->AddTransform(optimised);
  composite->SetOnlyMostRecentTransformToOptimizeOn();

  auto shrink = itk::ShrinkImageFilter<Image3D, Image3D>::New();
  shrink->SetInput(fixed);
  shrink->SetShrinkFactors(2);
  shrink->Update();
  Image3D::Pointer virtualDomain = shrink->GetOutput();

  for (bool shrunk : { false, true })
  {
    for (auto mode : { Enums::HistogramEstimation::NearestBin, Enums::HistogramEstimation::ParzenWindow })
    {
      MIMetric3D::Pointer metrics[2];
      for (int k = 0; k < 2; ++k)
      {
        metrics[k] = MIMetric3D::New();
        metrics[k]->SetFixedImage(fixed);
        metrics[k]->SetMovingImage(moving);
        metrics[k]->SetMovingTransform(composite);
        metrics[k]->SetHistogramEstimation(mode);
        metrics[k]->SetEntropicIndex(1.1);
        metrics[k]->SetNumberOfHistogramBins(24);
        if (shrunk)
        {
          metrics[k]->SetVirtualDomainFromImage(virtualDomain);
        }
        if (k == 1)
        {
          metrics[k]->SetFixedImageMask(FullMask(fixed)); // general path: the independent computation
        }
        metrics[k]->Initialize();
      }
      const double fast = metrics[0]->GetValue();
      const double general = metrics[1]->GetValue();
      EXPECT_TRUE(metrics[0]->GetUsedFastPath());
      EXPECT_FALSE(metrics[1]->GetUsedFastPath());
      EXPECT_EQ(metrics[0]->GetNumberOfValidPoints(), metrics[1]->GetNumberOfValidPoints());
      EXPECT_LT(RelativeDifference(fast, general), 1e-6) << "shrunk " << shrunk;
      if (mode == Enums::HistogramEstimation::ParzenWindow)
      {
        MIMetric3D::DerivativeType d[2];
        MIMetric3D::MeasureType    v[2];
        for (int k = 0; k < 2; ++k)
        {
          metrics[k]->GetValueAndDerivative(v[k], d[k]);
        }
        ASSERT_EQ(d[0].size(), 6u); // only the most recent transform is optimised
        double norm = 0.0;
        for (unsigned int i = 0; i < 6; ++i)
        {
          norm = std::max(norm, std::abs(d[1][i]));
        }
        for (unsigned int i = 0; i < 6; ++i)
        {
          EXPECT_NEAR(d[0][i], d[1][i], 1e-5 * norm) << "shrunk " << shrunk << " parameter " << i;
        }
        // And the analytic derivative through the composite matches finite differences.
        if (!shrunk)
        {
          CheckDerivative(
            metrics[0].GetPointer(), composite.GetPointer(), { 1e-5, 1e-5, 1e-5, 1e-4, 1e-4, 1e-4 }, "composite");
        }
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------------------------
TEST(TsallisMetric, BadInputGivesClearErrors)
{
  auto fixed = SmoothImage3D(12, 17);
  auto moving = SmoothImage3D(12, 18);
  auto metric = MIMetric3D::New();
  EXPECT_THROW(metric->SetEntropicIndex(0.0), itk::ExceptionObject);
  EXPECT_THROW(metric->SetEntropicIndex(-0.5), itk::ExceptionObject);
  EXPECT_THROW(metric->SetEntropicIndex(std::numeric_limits<double>::quiet_NaN()), itk::ExceptionObject);
  EXPECT_THROW(metric->SetNumberOfHistogramBins(1), itk::ExceptionObject);
  EXPECT_THROW(metric->SetNumberOfHistogramBins(0), itk::ExceptionObject);
  EXPECT_EQ(metric->GetEntropicIndex(), 1.0);
  EXPECT_EQ(metric->GetNumberOfHistogramBins(), 64u);

  auto expectMessage = [](auto && f, const char * fragment) {
    try
    {
      f();
      ADD_FAILURE() << "no exception; expected one mentioning '" << fragment << "'";
    }
    catch (const itk::ExceptionObject & e)
    {
      EXPECT_NE(std::string(e.GetDescription()).find(fragment), std::string::npos) << e.GetDescription();
    }
  };

  // Not initialised.
  expectMessage([&] { metric->GetValue(); }, "not initialized");

  // NaN and infinite intensities.
  Image3D::SizeType size = { { 12, 12, 12 } };
  auto              withNaN = SmoothImage3D(12, 19);
  withNaN->GetBufferPointer()[100] = std::numeric_limits<float>::quiet_NaN();
  auto withInf = SmoothImage3D(12, 19);
  withInf->GetBufferPointer()[7] = std::numeric_limits<float>::infinity();
  auto identity = itk::TranslationTransform<double, 3>::New();
  for (auto * bad : { withNaN.GetPointer(), withInf.GetPointer() })
  {
    expectMessage([&] { MakeMetric<MIMetric3D>(bad, moving, identity, 1.0); }, "NaN or infinite");
    expectMessage([&] { MakeMetric<MIMetric3D>(fixed, bad, identity, 1.0); }, "NaN or infinite");
  }
  // The message names the voxel: buffer offset 100 of a 12^3 image is index [4, 8, 0], offset 7 is [7, 0, 0].
  expectMessage([&] { MakeMetric<MIMetric3D>(withNaN, moving, identity, 1.0); }, "at index [4, 8, 0]");
  expectMessage([&] { MakeMetric<MIMetric3D>(fixed, withInf, identity, 1.0); }, "at index [7, 0, 0]");

  // Constant images.
  auto constant = MakeImage<Image3D>(size);
  constant->FillBuffer(3.0f);
  expectMessage([&] { MakeMetric<NMIMetric3D>(constant, moving, identity, 1.0); }, "constant");
  expectMessage([&] { MakeMetric<NMIMetric3D>(fixed, constant, identity, 1.0); }, "constant");

  // No overlap under the current transform.
  auto far = itk::TranslationTransform<double, 3>::New();
  auto fp = far->GetParameters();
  fp[0] = 1000.0;
  far->SetParameters(fp);
  auto noOverlap = MakeMetric<MIMetric3D>(fixed, moving, far, 1.0);
  expectMessage([&] { noOverlap->GetValue(); }, "overlap");
  auto farEuler = MakeEuler(fixed, 0, 0, 0, 500.0, 0, 0);
  auto noOverlapFast = MakeMetric<NMIMetric3D>(fixed, moving, farEuler, 1.0);
  expectMessage([&] { noOverlapFast->GetValue(); }, "overlap");

  // Empty fixed mask.
  using MaskImage = itk::Image<unsigned char, 3>;
  auto maskImage = MaskImage::New();
  maskImage->CopyInformation(fixed);
  maskImage->SetRegions(fixed->GetLargestPossibleRegion());
  maskImage->Allocate();
  maskImage->FillBuffer(0);
  auto mask = itk::ImageMaskSpatialObject<3>::New();
  mask->SetImage(maskImage);
  mask->Update();
  auto masked = MIMetric3D::New();
  masked->SetFixedImage(fixed);
  masked->SetMovingImage(moving);
  masked->SetMovingTransform(identity);
  masked->SetFixedImageMask(mask);
  masked->Initialize();
  expectMessage([&] { masked->GetValue(); }, "masks are not empty");

  // Derivative of the piecewise-constant nearest-bin estimate.
  auto                       nearest = MakeMetric<MIMetric3D>(fixed, moving, identity, 1.0);
  MIMetric3D::DerivativeType derivative;
  expectMessage([&] { nearest->GetDerivative(derivative); }, "ParzenWindow");

  // A moving interpolator other than linear.
  auto other = MIMetric3D::New();
  other->SetFixedImage(fixed);
  other->SetMovingImage(moving);
  other->SetMovingTransform(identity);
  other->SetMovingInterpolator(itk::NearestNeighborInterpolateImageFunction<Image3D, double>::New());
  expectMessage([&] { other->Initialize(); }, "LinearInterpolateImageFunction");
}

TEST(TsallisMetric, DegenerateOverlapHasDocumentedValue)
{
  // The moving image is constant inside the overlap but not overall: S_AB can be 0 only if both marginals are
  // degenerate too; make the fixed image constant over the overlap by shifting the moving image so that only a
  // constant slab of both overlaps.
  Image3D::SizeType                          size = { { 10, 10, 10 } };
  auto                                       fixed = MakeImage<Image3D>(size);
  auto                                       moving = MakeImage<Image3D>(size);
  itk::ImageRegionIteratorWithIndex<Image3D> it(fixed, fixed->GetLargestPossibleRegion());
  for (; !it.IsAtEnd(); ++it)
  {
    it.Set(it.GetIndex()[0] < 8 ? 0.0f : 1.0f);                          // fixed: constant for x < 8
    moving->SetPixel(it.GetIndex(), it.GetIndex()[0] > 5 ? 0.0f : 2.0f); // moving: constant for x > 5
  }
  auto shift = itk::TranslationTransform<double, 3>::New();
  auto p = shift->GetParameters();
  p[0] = 7.0; // fixed x in [-0.5, 2] maps to moving x in [6.5, 9]: both constant there
  shift->SetParameters(p);
  auto fixedMask = itk::ImageMaskSpatialObject<3>::New();
  auto nmi = MakeMetric<NMIMetric3D>(fixed, moving, shift, 1.0);
  EXPECT_EQ(nmi->GetValue(), -1.0);
  EXPECT_EQ(nmi->GetJointEntropy(), 0.0);
  nmi->SetNormalization(Enums::Normalization::EntropyCorrelationCoefficient);
  EXPECT_EQ(nmi->GetValue(), 0.0);
  auto mi = MakeMetric<MIMetric3D>(fixed, moving, shift, 1.5);
  EXPECT_EQ(mi->GetValue(), 0.0);
}

// ---------------------------------------------------------------------------------------------------------------
// FastCorrelationImageToImageMetricv4: the value of ITK's CorrelationImageToImageMetricv4 on the fast path.
namespace
{
using FastCorrelation3D = itk::FastCorrelationImageToImageMetricv4<Image3D>;

template <typename TMetric, typename TImage, typename TTransform>
typename TMetric::Pointer
MakeCorrelationMetric(const TImage * fixed, const TImage * moving, TTransform * transform)
{
  auto metric = TMetric::New();
  metric->SetFixedImage(fixed);
  metric->SetMovingImage(moving);
  metric->SetMovingTransform(transform);
  metric->Initialize();
  return metric;
}

// -rho^2 by a plain loop over the fixed voxels: ITK's linear interpolator in double, its IsInsideBuffer() as the
// overlap rule, and two passes in long double.
template <typename TImage, typename TTransform>
double
BruteForceCorrelation(const TImage * fixed, const TImage * moving, const TTransform * transform, std::size_t & count)
{
  using Interpolator = itk::LinearInterpolateImageFunction<TImage, double>;
  auto interpolator = Interpolator::New();
  interpolator->SetInputImage(moving);
  std::vector<std::pair<long double, long double>> pairs;
  itk::ImageRegionConstIteratorWithIndex<TImage>   it(fixed, fixed->GetLargestPossibleRegion());
  for (; !it.IsAtEnd(); ++it)
  {
    typename TImage::PointType p;
    fixed->TransformIndexToPhysicalPoint(it.GetIndex(), p);
    const auto q = transform->TransformPoint(p);
    if (interpolator->IsInsideBuffer(q))
    {
      pairs.emplace_back(it.Get(), interpolator->Evaluate(q));
    }
  }
  count = pairs.size();
  long double mf = 0, mm = 0;
  for (const auto & v : pairs)
  {
    mf += v.first;
    mm += v.second;
  }
  mf /= pairs.size();
  mm /= pairs.size();
  long double sff = 0, smm = 0, sfm = 0;
  for (const auto & v : pairs)
  {
    sff += (v.first - mf) * (v.first - mf);
    smm += (v.second - mm) * (v.second - mm);
    sfm += (v.first - mf) * (v.second - mm);
  }
  return static_cast<double>(-sfm * sfm / (sff * smm));
}
} // namespace

// ITK's metric rounds every interpolated moving value to the pixel type (float), so it agrees with the exact value
// to about 1e-8; this module's metric keeps doubles and agrees with a brute-force computation to rounding.
TEST(FastCorrelationMetric, EqualsITKCorrelationMetric)
{
  // Moving image larger than the fixed one and rotated: samples near the moving border are outside, as ITK's
  // interpolator decides.
  auto fixed = SmoothImage3D(24, 31);
  auto moving = PaddedMovingImage(24, 2, 32, 1.0);
  auto euler = MakeEuler(fixed, 0.11, -0.07, 0.19, 1.3, -2.1, 0.8);
  auto ours = MakeCorrelationMetric<FastCorrelation3D>(fixed.GetPointer(), moving.GetPointer(), euler.GetPointer());
  auto itkMetric = MakeCorrelationMetric<itk::CorrelationImageToImageMetricv4<Image3D, Image3D>>(
    fixed.GetPointer(), moving.GetPointer(), euler.GetPointer());
  std::size_t  count = 0;
  const double expected = BruteForceCorrelation(fixed.GetPointer(), moving.GetPointer(), euler.GetPointer(), count);
  const double value = ours->GetValue();
  EXPECT_TRUE(ours->GetUsedFastPath());
  EXPECT_LT(expected, -0.01); // the images are correlated: a meaningful comparison
  EXPECT_LT(count, fixed->GetLargestPossibleRegion().GetNumberOfPixels()); // some samples leave the overlap
  EXPECT_LT(RelativeDifference(value, expected), 1e-12) << value << " vs " << expected;
  EXPECT_EQ(ours->GetNumberOfValidPoints(), count);
  EXPECT_LT(RelativeDifference(itkMetric->GetValue(), expected), 1e-7);
  EXPECT_EQ(itkMetric->GetNumberOfValidPoints(), count);
  EXPECT_NEAR(ours->GetCorrelationCoefficient() * ours->GetCorrelationCoefficient(), -value, 1e-15);

  // The general path (a mask that covers everything) gives the same value.
  auto general = FastCorrelation3D::New();
  general->SetFixedImage(fixed);
  general->SetMovingImage(moving);
  general->SetMovingTransform(euler);
  general->SetFixedImageMask(FullMask(fixed));
  general->Initialize();
  EXPECT_LT(RelativeDifference(general->GetValue(), expected), 1e-12);
  EXPECT_FALSE(general->GetUsedFastPath());

  // A shrunk virtual domain (as on the coarse pyramid levels) also takes the fast path, with fixed values
  // interpolated; ITK's metric on the same domain agrees.
  auto shrink = itk::ShrinkImageFilter<Image3D, Image3D>::New();
  shrink->SetInput(fixed);
  shrink->SetShrinkFactors(2);
  shrink->Update();
  auto shrunkOurs = FastCorrelation3D::New();
  auto shrunkITK = itk::CorrelationImageToImageMetricv4<Image3D, Image3D>::New();
  shrunkOurs->SetVirtualDomainFromImage(shrink->GetOutput());
  shrunkITK->SetVirtualDomainFromImage(shrink->GetOutput());
  for (itk::ImageToImageMetricv4<Image3D, Image3D> * m :
       { static_cast<itk::ImageToImageMetricv4<Image3D, Image3D> *>(shrunkOurs.GetPointer()),
         static_cast<itk::ImageToImageMetricv4<Image3D, Image3D> *>(shrunkITK.GetPointer()) })
  {
    m->SetFixedImage(fixed);
    m->SetMovingImage(moving);
    m->SetMovingTransform(euler);
    m->Initialize();
  }
  EXPECT_LT(RelativeDifference(shrunkOurs->GetValue(), shrunkITK->GetValue()), 1e-7);
  EXPECT_TRUE(shrunkOurs->GetUsedFastPath());
  EXPECT_EQ(shrunkOurs->GetNumberOfValidPoints(), shrunkITK->GetNumberOfValidPoints());
  EXPECT_GT(RelativeDifference(shrunkOurs->GetValue(), value), 1e-6); // another domain, another value

  // Two work units agree with one to rounding.
  ours->SetMaximumNumberOfWorkUnits(1);
  const double single = ours->GetValue();
  ours->SetMaximumNumberOfWorkUnits(2);
  EXPECT_LT(RelativeDifference(ours->GetValue(), single), 1e-12);
}

TEST(FastCorrelationMetric, EqualsITKCorrelationMetricIn2D)
{
  Image2D::SizeType size;
  size[0] = 37;
  size[1] = 29;
  auto fixed = RandomImage<Image2D>(size, 41, 1.5);
  auto moving = RandomImage<Image2D>(size, 42, 1.5);
  // Moving = fixed plus independent noise, so the correlation is clearly nonzero.
  itk::ImageRegionIterator<Image2D> f(fixed, fixed->GetLargestPossibleRegion());
  itk::ImageRegionIterator<Image2D> m(moving, moving->GetLargestPossibleRegion());
  for (; !f.IsAtEnd(); ++f, ++m)
  {
    m.Set(f.Get() + 0.5f * m.Get());
  }
  auto rigid = itk::Euler2DTransform<double>::New();
  auto p = rigid->GetParameters();
  p[0] = 0.05;
  p[1] = 0.9;
  p[2] = -0.6;
  rigid->SetParameters(p);
  auto ours = MakeCorrelationMetric<itk::FastCorrelationImageToImageMetricv4<Image2D>>(
    fixed.GetPointer(), moving.GetPointer(), rigid.GetPointer());
  auto itkMetric = MakeCorrelationMetric<itk::CorrelationImageToImageMetricv4<Image2D, Image2D>>(
    fixed.GetPointer(), moving.GetPointer(), rigid.GetPointer());
  std::size_t  count = 0;
  const double expected = BruteForceCorrelation(fixed.GetPointer(), moving.GetPointer(), rigid.GetPointer(), count);
  EXPECT_LT(expected, -0.1);
  EXPECT_LT(RelativeDifference(ours->GetValue(), expected), 1e-12);
  EXPECT_EQ(ours->GetNumberOfValidPoints(), count);
  EXPECT_LT(RelativeDifference(itkMetric->GetValue(), expected), 1e-7);
}

TEST(FastCorrelationMetric, LinearRelationGivesMinusOne)
{
  // m = 7 - 3 f on the same grid under the identity: rho = -1, value -1 (the square hides the sign).
  auto fixed = SmoothImage3D(16, 51);
  auto moving = Image3D::New();
  moving->CopyInformation(fixed);
  moving->SetRegions(fixed->GetLargestPossibleRegion());
  moving->Allocate();
  itk::ImageRegionConstIterator<Image3D> f(fixed, fixed->GetLargestPossibleRegion());
  itk::ImageRegionIterator<Image3D>      m(moving, moving->GetLargestPossibleRegion());
  for (; !f.IsAtEnd(); ++f, ++m)
  {
    m.Set(7.0f - 3.0f * f.Get());
  }
  auto identity = itk::IdentityTransform<double, 3>::New();
  auto metric =
    MakeCorrelationMetric<FastCorrelation3D>(fixed.GetPointer(), moving.GetPointer(), identity.GetPointer());
  EXPECT_NEAR(metric->GetValue(), -1.0, 1e-6); // float rounding of 7 - 3 f
  EXPECT_NEAR(metric->GetCorrelationCoefficient(), -1.0, 1e-6);
  EXPECT_EQ(metric->GetNumberOfValidPoints(), fixed->GetLargestPossibleRegion().GetNumberOfPixels());
  EXPECT_FALSE(metric->ComputesEntropies()); // a moments measure: no histogram, no entropies
}

TEST(FastCorrelationMetric, BadInputGivesClearErrors)
{
  auto fixed = SmoothImage3D(12, 61);
  auto moving = SmoothImage3D(12, 62);
  auto far = MakeEuler(fixed, 0.0, 0.0, 0.0, 500.0, 0.0, 0.0);
  auto metric = MakeCorrelationMetric<FastCorrelation3D>(fixed.GetPointer(), moving.GetPointer(), far.GetPointer());
  EXPECT_THROW(
    {
      try
      {
        metric->GetValue();
      }
      catch (const itk::ExceptionObject & e)
      {
        EXPECT_NE(std::string(e.GetDescription()).find("No sample lies in the overlap"), std::string::npos);
        throw;
      }
    },
    itk::ExceptionObject);

  auto near = MakeEuler(fixed, 0.0, 0.0, 0.0, 0.5, 0.0, 0.0);
  metric->SetMovingTransform(near);
  FastCorrelation3D::MeasureType    value;
  FastCorrelation3D::DerivativeType derivative;
  EXPECT_THROW(
    {
      try
      {
        metric->GetValueAndDerivative(value, derivative);
      }
      catch (const itk::ExceptionObject & e)
      {
        EXPECT_NE(std::string(e.GetDescription()).find("no derivative"), std::string::npos);
        throw;
      }
    },
    itk::ExceptionObject);

  auto constant = MakeImage<Image3D>(fixed->GetLargestPossibleRegion().GetSize());
  constant->FillBuffer(3.0f);
  auto bad = FastCorrelation3D::New();
  bad->SetFixedImage(fixed);
  bad->SetMovingImage(constant);
  bad->SetMovingTransform(near);
  EXPECT_THROW(bad->Initialize(), itk::ExceptionObject);
}
