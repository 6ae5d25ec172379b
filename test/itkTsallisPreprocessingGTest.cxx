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
// Tests of the paper's pre-processing: resampling to cubic voxels and resolution matching.
#include "itkDiscreteGaussianVarianceCheck.h"
#include "itkGaussianResolutionMatchingImageFilter.h"
#include "itkResampleToCubicVoxelsImageFilter.h"

#include "itkDiscreteGaussianImageFilter.h"
#include "itkEuler3DTransform.h"
#include "itkIdentityTransform.h"
#include "itkImageRegionConstIteratorWithIndex.h"
#include "itkImageRegionIteratorWithIndex.h"
#include "itkLinearInterpolateImageFunction.h"
#include "itkResampleImageFilter.h"

#include "itkTsallisThrownMessage.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

namespace
{
using Image3D = itk::Image<float, 3>;
using Image2D = itk::Image<float, 2>;

Image3D::DirectionType
ObliqueDirection()
{
  auto t = itk::Euler3DTransform<double>::New();
  t->SetRotation(0.3, -0.2, 0.5);
  Image3D::DirectionType d;
  d = t->GetMatrix();
  return d;
}

template <typename TImage>
typename TImage::Pointer
MakeImage(const typename TImage::SizeType & size, const typename TImage::SpacingType & spacing, float value)
{
  auto image = TImage::New();
  image->SetRegions(size);
  image->SetSpacing(spacing);
  image->Allocate();
  image->FillBuffer(value);
  return image;
}

double
Sum(const Image3D * image)
{
  double sum = 0.0;
  for (itk::ImageRegionConstIterator<Image3D> it(image, image->GetLargestPossibleRegion()); !it.IsAtEnd(); ++it)
  {
    sum += it.Get();
  }
  return sum;
}

// Full width at half maximum, in mm, of the profile through index `centre` along `axis`, from its second moment:
// FWHM = 2 sqrt(2 ln 2) sigma, exact for a Gaussian profile (also a sampled one wider than a voxel).
double
MeasureFWHM(const Image3D * image, const Image3D::IndexType & centre, unsigned int axis)
{
  const auto         region = image->GetLargestPossibleRegion();
  Image3D::IndexType index = centre;
  double             sumW = 0.0, sumX = 0.0, sumXX = 0.0;
  for (itk::IndexValueType k = region.GetIndex(axis); k < region.GetUpperIndex()[axis] + 1; ++k)
  {
    index[axis] = k;
    const double w = image->GetPixel(index);
    const double x = (k - centre[axis]) * image->GetSpacing()[axis];
    sumW += w;
    sumX += w * x;
    sumXX += w * x * x;
  }
  const double mean = sumX / sumW;
  return 2.354820045030949 * std::sqrt(sumXX / sumW - mean * mean);
}
} // namespace

TEST(ResampleToCubicVoxels, OutputGridIsExact)
{
  Image3D::SizeType    size{ { 10, 20, 5 } };
  Image3D::SpacingType spacing;
  spacing[0] = 0.5;
  spacing[1] = 1.25;
  spacing[2] = 4.0;
  auto input = MakeImage<Image3D>(size, spacing, 1.0f);
  input->SetDirection(ObliqueDirection());
  Image3D::PointType origin;
  origin[0] = 1.0;
  origin[1] = -2.0;
  origin[2] = 30.0;
  input->SetOrigin(origin);

  auto filter = itk::ResampleToCubicVoxelsImageFilter<Image3D>::New();
  filter->SetInput(input);
  filter->SetVoxelSize(2.0);
  filter->Update();
  const Image3D * output = filter->GetOutput();

  // extents 5, 25, 20 mm: 2.5 -> 3, 12.5 -> 13, 10 voxels.
  EXPECT_EQ(output->GetLargestPossibleRegion().GetSize(0), 3u);
  EXPECT_EQ(output->GetLargestPossibleRegion().GetSize(1), 13u);
  EXPECT_EQ(output->GetLargestPossibleRegion().GetSize(2), 10u);
  for (unsigned int d = 0; d < 3; ++d)
  {
    EXPECT_EQ(output->GetSpacing()[d], 2.0);
  }
  EXPECT_EQ(output->GetDirection(), input->GetDirection());

  // The centre of the field of view is kept: centre = origin + D diag(s) (N-1)/2 for input and output.
  const auto & D = input->GetDirection();
  for (unsigned int i = 0; i < 3; ++i)
  {
    double inCentre = origin[i];
    double outCentre = output->GetOrigin()[i];
    for (unsigned int j = 0; j < 3; ++j)
    {
      inCentre += D[i][j] * spacing[j] * 0.5 * (size[j] - 1.0);
      outCentre += D[i][j] * 2.0 * 0.5 * (output->GetLargestPossibleRegion().GetSize(j) - 1.0);
    }
    EXPECT_NEAR(outCentre, inCentre, 1e-12);
  }
}

TEST(ResampleToCubicVoxels, ConstantImageStaysConstant)
{
  Image3D::SizeType    size{ { 12, 16, 6 } };
  Image3D::SpacingType spacing;
  spacing[0] = 0.7;
  spacing[1] = 1.1;
  spacing[2] = 4.0;
  auto input = MakeImage<Image3D>(size, spacing, 7.25f);
  input->SetDirection(ObliqueDirection());
  auto filter = itk::ResampleToCubicVoxelsImageFilter<Image3D>::New();
  filter->SetInput(input);
  filter->SetVoxelSize(1.5);
  filter->Update();
  for (itk::ImageRegionConstIterator<Image3D> it(filter->GetOutput(), filter->GetOutput()->GetLargestPossibleRegion());
       !it.IsAtEnd();
       ++it)
  {
    ASSERT_NEAR(it.Get(), 7.25, 1e-4);
  }
}

TEST(ResampleToCubicVoxels, IntegralOfABlobIsPreserved)
{
  // A Gaussian blob well inside the field of view: sum(values) * voxel volume is the integral, which blurring and
  // resampling must keep (to within the sampling error of a smooth function).
  Image3D::SizeType    size{ { 80, 60, 16 } };
  Image3D::SpacingType spacing;
  spacing[0] = 0.5;
  spacing[1] = 0.75;
  spacing[2] = 3.0;
  auto input = MakeImage<Image3D>(size, spacing, 0.0f);
  for (itk::ImageRegionIteratorWithIndex<Image3D> it(input, input->GetLargestPossibleRegion()); !it.IsAtEnd(); ++it)
  {
    Image3D::PointType p;
    input->TransformIndexToPhysicalPoint(it.GetIndex(), p);
    const double dx = p[0] - 20.0, dy = p[1] - 22.0, dz = p[2] - 24.0;
    it.Set(100.0 * std::exp(-(dx * dx + dy * dy + dz * dz) / (2.0 * 5.0 * 5.0)));
  }
  const double inputIntegral = Sum(input) * spacing[0] * spacing[1] * spacing[2];
  for (double voxel : { 1.0, 2.0, 4.0 })
  {
    auto filter = itk::ResampleToCubicVoxelsImageFilter<Image3D>::New();
    filter->SetInput(input);
    filter->SetVoxelSize(voxel);
    filter->Update();
    const double outputIntegral = Sum(filter->GetOutput()) * voxel * voxel * voxel;
    EXPECT_NEAR(outputIntegral / inputIntegral, 1.0, 0.01) << "voxel " << voxel;
  }
}

TEST(ResampleToCubicVoxels, UpsamplingIsExactOnLinearRamps)
{
  // Trilinear interpolation reproduces a function linear in physical coordinates exactly, whatever the direction.
  Image2D::SizeType    size{ { 8, 30 } };
  Image2D::SpacingType spacing;
  spacing[0] = 4.0;
  spacing[1] = 1.0;
  auto                   input = MakeImage<Image2D>(size, spacing, 0.0f);
  Image2D::DirectionType direction;
  const double           a = 0.4;
  direction[0][0] = std::cos(a);
  direction[0][1] = -std::sin(a);
  direction[1][0] = std::sin(a);
  direction[1][1] = std::cos(a);
  input->SetDirection(direction);
  auto ramp = [](const Image2D::PointType & p) { return 3.0 * p[0] - 2.0 * p[1] + 5.0; };
  for (itk::ImageRegionIteratorWithIndex<Image2D> it(input, input->GetLargestPossibleRegion()); !it.IsAtEnd(); ++it)
  {
    Image2D::PointType p;
    input->TransformIndexToPhysicalPoint(it.GetIndex(), p);
    it.Set(ramp(p));
  }
  auto filter = itk::ResampleToCubicVoxelsImageFilter<Image2D>::New();
  filter->SetInput(input);
  filter->SetVoxelSize(1.0);
  filter->Update();
  const Image2D * output = filter->GetOutput();
  ASSERT_EQ(output->GetLargestPossibleRegion().GetSize(0), 32u);
  ASSERT_EQ(output->GetLargestPossibleRegion().GetSize(1), 30u);
  unsigned int checked = 0;
  for (itk::ImageRegionConstIteratorWithIndex<Image2D> it(output, output->GetLargestPossibleRegion()); !it.IsAtEnd();
       ++it)
  {
    // Skip the outer half input voxel along axis 0, where the interpolator holds the edge value.
    if (it.GetIndex()[0] < 2 || it.GetIndex()[0] > 29)
    {
      continue;
    }
    Image2D::PointType p;
    output->TransformIndexToPhysicalPoint(it.GetIndex(), p);
    ASSERT_NEAR(it.Get(), ramp(p), 1e-3) << it.GetIndex();
    ++checked;
  }
  EXPECT_EQ(checked, 28u * 30u);
}

TEST(ResampleToCubicVoxels, SlabsGiveTheOutputOfOnePiece)
{
  // 40 MiB of float input: computed in several slabs (the blurred input is never held whole), which must give,
  // bit for bit, what the blur and the resampler give in one piece.
  Image3D::SizeType    size{ { 256, 256, 160 } };
  Image3D::SpacingType spacing;
  spacing[0] = 0.5;
  spacing[1] = 0.5;
  spacing[2] = 0.8;
  auto input = MakeImage<Image3D>(size, spacing, 0.0f);
  input->SetDirection(ObliqueDirection());
  unsigned int state = 12345u;
  for (itk::ImageRegionIterator<Image3D> it(input, input->GetLargestPossibleRegion()); !it.IsAtEnd(); ++it)
  {
    state = state * 1664525u + 1013904223u;
    it.Set(static_cast<float>(state >> 8) / 65536.0f);
  }
  using Filter = itk::ResampleToCubicVoxelsImageFilter<Image3D>;
  auto filter = Filter::New();
  filter->SetInput(input);
  filter->SetVoxelSize(1.5);
  filter->Update();
  const Image3D * output = filter->GetOutput();
  EXPECT_GT(Filter::ComputeNumberOfStreamDivisions(input, output), 1u);

  const auto sigmas = Filter::ComputeBlurSigmas(spacing, 1.5);
  auto       blur = itk::DiscreteGaussianImageFilter<Image3D, Image3D>::New();
  itk::DiscreteGaussianImageFilter<Image3D, Image3D>::ArrayType variance;
  for (unsigned int d = 0; d < 3; ++d)
  {
    variance[d] = sigmas[d] * sigmas[d];
  }
  blur->SetInput(input);
  blur->SetVariance(variance);
  blur->SetUseImageSpacing(true);
  blur->SetMaximumKernelWidth(filter->GetMaximumKernelWidth());
  blur->SetMaximumError(filter->GetMaximumError());
  auto resample = itk::ResampleImageFilter<Image3D, Image3D, double, double>::New();
  resample->SetInput(blur->GetOutput());
  resample->SetInterpolator(itk::LinearInterpolateImageFunction<Image3D, double>::New());
  resample->SetTransform(itk::IdentityTransform<double, 3>::New());
  resample->SetOutputParametersFromImage(output);
  resample->SetDefaultPixelValue(0);
  resample->Update();
  const Image3D * reference = resample->GetOutput();
  ASSERT_EQ(reference->GetLargestPossibleRegion(), output->GetLargestPossibleRegion());
  std::size_t differ = 0;
  for (itk::ImageRegionConstIteratorWithIndex<Image3D> it(output, output->GetLargestPossibleRegion()); !it.IsAtEnd();
       ++it)
  {
    differ += it.Get() != reference->GetPixel(it.GetIndex());
  }
  EXPECT_EQ(differ, 0u);
}

TEST(ResampleToCubicVoxels, RejectsBadVoxelSize)
{
  Image3D::SizeType    size{ { 4, 4, 4 } };
  Image3D::SpacingType spacing(1.0);
  auto                 input = MakeImage<Image3D>(size, spacing, 1.0f);
  for (double bad : { 0.0, -1.0, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity() })
  {
    auto filter = itk::ResampleToCubicVoxelsImageFilter<Image3D>::New();
    filter->SetInput(input);
    filter->SetVoxelSize(bad);
    EXPECT_THROW(filter->Update(), itk::ExceptionObject) << bad;
  }
}

TEST(ResampleToCubicVoxels, BlurSigmasFollowTheFWHMRule)
{
  using Filter = itk::ResampleToCubicVoxelsImageFilter<Image3D>;
  Image3D::SpacingType spacing;
  spacing[0] = 0.65;
  spacing[1] = 1.5;
  spacing[2] = 4.0;
  const auto sigmas = Filter::ComputeBlurSigmas(spacing, 1.5);
  EXPECT_NEAR(sigmas[0], std::sqrt(1.5 * 1.5 - 0.65 * 0.65) / 2.354820045, 1e-9);
  EXPECT_EQ(sigmas[1], 0.0);
  EXPECT_EQ(sigmas[2], 0.0);
}

TEST(GaussianResolutionMatching, PointSourceHasTheTargetFWHM)
{
  Image3D::SizeType    size{ { 61, 61, 41 } };
  Image3D::SpacingType spacing;
  spacing[0] = 1.0;
  spacing[1] = 0.5;
  spacing[2] = 1.0;
  auto               input = MakeImage<Image3D>(size, spacing, 0.0f);
  Image3D::IndexType centre{ { 30, 30, 20 } };
  input->SetPixel(centre, 1000.0f);

  auto filter = itk::GaussianResolutionMatchingImageFilter<Image3D>::New();
  filter->SetInput(input);
  itk::FixedArray<double, 3> target;
  target[0] = 8.5;
  target[1] = 6.0;
  target[2] = 4.0;
  filter->SetSourceFWHM(0.0);
  filter->SetTargetFWHM(target);
  filter->Update();
  for (unsigned int axis = 0; axis < 3; ++axis)
  {
    const double fwhm = MeasureFWHM(filter->GetOutput(), centre, axis);
    EXPECT_NEAR(fwhm / target[axis], 1.0, 0.05) << "axis " << axis << ": " << fwhm << " mm";
  }
  // A normalised kernel on a point well inside the image keeps the total.
  EXPECT_NEAR(Sum(filter->GetOutput()), 1000.0, 0.5);
}

TEST(GaussianResolutionMatching, WidthsAddInQuadrature)
{
  // A Gaussian of FWHM 4 mm blurred to a target of 10 mm has FWHM 10 mm.
  Image3D::SizeType    size{ { 81, 9, 9 } };
  Image3D::SpacingType spacing(1.0);
  auto                 input = MakeImage<Image3D>(size, spacing, 0.0f);
  const double         sigma0 = 4.0 / 2.354820045;
  for (itk::ImageRegionIteratorWithIndex<Image3D> it(input, input->GetLargestPossibleRegion()); !it.IsAtEnd(); ++it)
  {
    const double x = it.GetIndex()[0] - 40.0;
    it.Set(std::exp(-x * x / (2.0 * sigma0 * sigma0)));
  }
  auto filter = itk::GaussianResolutionMatchingImageFilter<Image3D>::New();
  filter->SetInput(input);
  itk::FixedArray<double, 3> source, target;
  source.Fill(0.0);
  source[0] = 4.0;
  target.Fill(0.0);
  target[0] = 10.0;
  filter->SetSourceFWHM(source);
  filter->SetTargetFWHM(target);
  filter->Update();
  Image3D::IndexType centre{ { 40, 4, 4 } };
  EXPECT_NEAR(MeasureFWHM(filter->GetOutput(), centre, 0) / 10.0, 1.0, 0.05);
  EXPECT_NEAR(filter->GetOutput()->GetPixel(centre), 0.4, 0.01); // peak falls by 4/10
}

TEST(GaussianResolutionMatching, ConstantImageStaysConstant)
{
  Image3D::SizeType    size{ { 20, 20, 8 } };
  Image3D::SpacingType spacing(1.5);
  auto                 input = MakeImage<Image3D>(size, spacing, -3.5f);
  auto                 filter = itk::GaussianResolutionMatchingImageFilter<Image3D>::New();
  filter->SetInput(input);
  filter->SetSourceFWHM(1.0);
  filter->SetTargetFWHM(8.5);
  filter->Update();
  for (itk::ImageRegionConstIterator<Image3D> it(filter->GetOutput(), filter->GetOutput()->GetLargestPossibleRegion());
       !it.IsAtEnd();
       ++it)
  {
    ASSERT_NEAR(it.Get(), -3.5, 1e-4);
  }
}

TEST(GaussianResolutionMatching, RejectsATargetSharperThanTheSource)
{
  Image3D::SizeType    size{ { 8, 8, 8 } };
  Image3D::SpacingType spacing(1.0);
  auto                 input = MakeImage<Image3D>(size, spacing, 1.0f);
  auto                 filter = itk::GaussianResolutionMatchingImageFilter<Image3D>::New();
  filter->SetInput(input);
  filter->SetSourceFWHM(8.5);
  filter->SetTargetFWHM(1.0);
  EXPECT_THROW(filter->Update(), itk::ExceptionObject);
  filter->SetSourceFWHM(-1.0);
  filter->SetTargetFWHM(1.0);
  EXPECT_THROW(filter->Update(), itk::ExceptionObject);
  EXPECT_THROW(filter->ComputeSigmas(itk::FixedArray<double, 3>(2.0), itk::FixedArray<double, 3>(1.0)),
               itk::ExceptionObject);
}

// The range of DiscreteGaussianImageFilter (itkDiscreteGaussianVarianceCheck.h), checked against the filter itself: a
// variance the check accepts blurs a constant 1D signal into the same constant; one it refuses gives NaN.
TEST(DiscreteGaussianVarianceCheck, AgreesWithTheFilter)
{
  using Image1D = itk::Image<float, 1>;
  const auto blurConstant = [](double variance) {
    auto input = MakeImage<Image1D>(Image1D::SizeType{ { 9 } }, Image1D::SpacingType(1.0), 2.0f);
    auto blur = itk::DiscreteGaussianImageFilter<Image1D, Image1D>::New();
    blur->SetInput(input);
    blur->SetVariance(variance);
    blur->SetMaximumError(0.001);
    blur->SetMaximumKernelWidth(4096); // no truncation (and no warning) up to the largest variance tried
    blur->Update();
    return blur->GetOutput()->GetPixel(Image1D::IndexType{ { 4 } });
  };
  for (double variance : { 0.25, 1.0, 100.0, 400.0, 700.0 })
  {
    EXPECT_TRUE(itk::IsDiscreteGaussianVarianceComputable(variance)) << variance;
    EXPECT_NEAR(blurConstant(variance), 2.0, 1e-4) << variance;
  }
  for (double variance : { 720.0, 1000.0, 1e5 })
  {
    EXPECT_FALSE(itk::IsDiscreteGaussianVarianceComputable(variance)) << variance;
    EXPECT_TRUE(std::isnan(blurConstant(variance))) << variance;
  }
  EXPECT_TRUE(itk::IsDiscreteGaussianVarianceComputable(0.0));
  EXPECT_FALSE(itk::IsDiscreteGaussianVarianceComputable(-1.0));
  EXPECT_FALSE(itk::IsDiscreteGaussianVarianceComputable(std::numeric_limits<double>::quiet_NaN()));
  EXPECT_FALSE(itk::IsDiscreteGaussianVarianceComputable(std::numeric_limits<double>::infinity()));
}

TEST(ResampleToCubicVoxels, RefusesABlurBeyondTheFiltersRange)
{
  // 1 mm voxels to 100 mm: sigma sqrt(100^2 - 1) / 2.3548 = 42.46 voxels, a variance of 1803 voxels squared.
  auto input = MakeImage<Image3D>(Image3D::SizeType{ { 8, 8, 8 } }, Image3D::SpacingType(1.0), 5.0f);
  auto filter = itk::ResampleToCubicVoxelsImageFilter<Image3D>::New();
  filter->SetInput(input);
  filter->SetVoxelSize(100.0);
  const std::string message = itk::TsallisTest::ThrownMessage([&] { filter->Update(); });
  EXPECT_NE(message.find("ResampleToCubicVoxelsImageFilter: resampling to 100 mm cubic voxels needs a Gaussian blur "
                         "of sigma 42.464 mm"),
            std::string::npos)
    << message;
  EXPECT_NE(message.find("along axis 0, 42.464 voxels of 1 mm"), std::string::npos) << message;
  EXPECT_NE(message.find("beyond what DiscreteGaussianImageFilter can compute"), std::string::npos) << message;

  // 25 voxels of sigma (variance 625) are within it: the constant image stays constant, no NaN.
  filter->SetVoxelSize(std::sqrt(1.0 + std::pow(25.0 * 2.354820045030949, 2)));
  filter->SetMaximumKernelWidth(4096);
  ASSERT_EQ(itk::TsallisTest::ThrownMessage([&] { filter->Update(); }), "");
  for (itk::ImageRegionConstIterator<Image3D> it(filter->GetOutput(), filter->GetOutput()->GetLargestPossibleRegion());
       !it.IsAtEnd();
       ++it)
  {
    ASSERT_NEAR(it.Get(), 5.0, 1e-3);
  }
}

TEST(GaussianResolutionMatching, RefusesABlurBeyondTheFiltersRange)
{
  Image3D::SpacingType spacing(1.0);
  spacing[2] = 4.0;
  auto input = MakeImage<Image3D>(Image3D::SizeType{ { 8, 8, 8 } }, spacing, 1.0f);
  auto filter = itk::GaussianResolutionMatchingImageFilter<Image3D>::New();
  filter->SetInput(input);
  itk::FixedArray<double, 3> source(1.0), target(1.0);
  target[2] = 1000.0; // sigma 424.7 mm along z, 106.2 voxels of 4 mm
  filter->SetSourceFWHM(source);
  filter->SetTargetFWHM(target);
  const std::string message = itk::TsallisTest::ThrownMessage([&] { filter->Update(); });
  EXPECT_NE(message.find("GaussianResolutionMatchingImageFilter: matching a resolution of 1 mm to one of 1000 mm "
                         "(FWHM) needs a Gaussian blur of sigma 424.661 mm"),
            std::string::npos)
    << message;
  EXPECT_NE(message.find("along axis 2, 106.165 voxels of 4 mm"), std::string::npos) << message;
}
