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
#ifndef itkResampleToCubicVoxelsImageFilter_hxx
#define itkResampleToCubicVoxelsImageFilter_hxx

#include "itkResampleToCubicVoxelsImageFilter.h"

#include "itkDiscreteGaussianImageFilter.h"
#include "itkDiscreteGaussianVarianceCheck.h"
#include "itkIdentityTransform.h"
#include "itkLinearInterpolateImageFunction.h"
#include "itkResampleImageFilter.h"
#include "itkStreamingImageFilter.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace itk
{
template <typename TInputImage, typename TOutputImage>
auto
ResampleToCubicVoxelsImageFilter<TInputImage, TOutputImage>::ComputeBlurSigmas(const SpacingType & inputSpacing,
                                                                               double voxelSize) -> SigmaArrayType
{
  constexpr double fwhmPerSigma = 2.354820045030949; // 2 sqrt(2 ln 2)
  SigmaArrayType   sigmas;
  for (unsigned int d = 0; d < ImageDimension; ++d)
  {
    const double s = inputSpacing[d];
    sigmas[d] = voxelSize > s ? std::sqrt(voxelSize * voxelSize - s * s) / fwhmPerSigma : 0.0;
  }
  return sigmas;
}

template <typename TInputImage, typename TOutputImage>
auto
ResampleToCubicVoxelsImageFilter<TInputImage, TOutputImage>::ComputeOutputSize(
  const typename InputImageType::SizeType & inputSize, const typename InputImageType::SpacingType & inputSpacing,
  double voxelSize) -> SizeType
{
  if (!(voxelSize > 0.0) || !std::isfinite(voxelSize))
  {
    itkGenericExceptionMacro("ResampleToCubicVoxelsImageFilter: the voxel size must be positive and finite, not "
                             << voxelSize);
  }
  // Counted in double first: an input of an implausible extent (a spacing of kilometres in a corrupt header) must
  // not overflow std::lround or the number of pixels.
  constexpr double largest = static_cast<double>(NumericTraits<SizeValueType>::max() / 2);
  SizeType         size;
  double           voxels = 1.0;
  for (unsigned int d = 0; d < ImageDimension; ++d)
  {
    const double n = std::max(1.0, std::round(inputSize[d] * inputSpacing[d] / voxelSize));
    voxels *= n;
    if (!std::isfinite(n) || !(voxels <= largest))
    {
      itkGenericExceptionMacro("ResampleToCubicVoxelsImageFilter: an image of "
                               << inputSize << " voxels of " << inputSpacing << " mm would need " << voxels
                               << " voxels of " << voxelSize << " mm, too many");
    }
    size[d] = static_cast<SizeValueType>(n);
  }
  return size;
}

template <typename TInputImage, typename TOutputImage>
void
ResampleToCubicVoxelsImageFilter<TInputImage, TOutputImage>::VerifyPreconditions() const
{
  Superclass::VerifyPreconditions();
  if (!(m_VoxelSize > 0.0) || !std::isfinite(m_VoxelSize))
  {
    itkExceptionMacro("The voxel size must be positive and finite, not " << m_VoxelSize);
  }
}

template <typename TInputImage, typename TOutputImage>
void
ResampleToCubicVoxelsImageFilter<TInputImage, TOutputImage>::GenerateOutputInformation()
{
  // Do not call the superclass: the output grid differs from the input's.
  const InputImageType * input = this->GetInput();
  OutputImageType *      output = this->GetOutput();
  if (input == nullptr || output == nullptr)
  {
    return;
  }
  if (!(m_VoxelSize > 0.0) || !std::isfinite(m_VoxelSize))
  {
    itkExceptionMacro("The voxel size must be positive and finite, not " << m_VoxelSize);
  }
  const auto & inRegion = input->GetLargestPossibleRegion();

  const SizeType outSize = ComputeOutputSize(inRegion.GetSize(), input->GetSpacing(), m_VoxelSize);
  ContinuousIndex<double, ImageDimension> centreIndex;
  typename OutputImageType::SpacingType   outSpacing;
  for (unsigned int d = 0; d < ImageDimension; ++d)
  {
    outSpacing[d] = m_VoxelSize;
    centreIndex[d] = inRegion.GetIndex(d) + 0.5 * (static_cast<double>(inRegion.GetSize(d)) - 1.0);
  }
  PointType centre;
  input->TransformContinuousIndexToPhysicalPoint(centreIndex, centre);

  // origin = centre - D * diag(v) * (n - 1) / 2
  const auto & direction = input->GetDirection();
  PointType    origin;
  for (unsigned int i = 0; i < ImageDimension; ++i)
  {
    double shift = 0.0;
    for (unsigned int j = 0; j < ImageDimension; ++j)
    {
      shift += direction[i][j] * m_VoxelSize * 0.5 * (static_cast<double>(outSize[j]) - 1.0);
    }
    origin[i] = centre[i] - shift;
  }

  typename OutputImageType::RegionType outRegion;
  outRegion.SetSize(outSize);
  output->SetLargestPossibleRegion(outRegion);
  output->SetSpacing(outSpacing);
  output->SetOrigin(origin);
  output->SetDirection(direction);
  output->SetNumberOfComponentsPerPixel(input->GetNumberOfComponentsPerPixel());
}

template <typename TInputImage, typename TOutputImage>
void
ResampleToCubicVoxelsImageFilter<TInputImage, TOutputImage>::GenerateInputRequestedRegion()
{
  Superclass::GenerateInputRequestedRegion();
  if (auto * input = const_cast<InputImageType *>(this->GetInput()))
  {
    input->SetRequestedRegionToLargestPossibleRegion();
  }
}

template <typename TInputImage, typename TOutputImage>
void
ResampleToCubicVoxelsImageFilter<TInputImage, TOutputImage>::EnlargeOutputRequestedRegion(DataObject * output)
{
  Superclass::EnlargeOutputRequestedRegion(output);
  output->SetRequestedRegionToLargestPossibleRegion();
}

template <typename TInputImage, typename TOutputImage>
void
ResampleToCubicVoxelsImageFilter<TInputImage, TOutputImage>::GenerateData()
{
  using RealImageType = Image<float, ImageDimension>;
  using BlurType = DiscreteGaussianImageFilter<InputImageType, RealImageType>;
  using ResampleType = ResampleImageFilter<RealImageType, OutputImageType, double, double>;
  using InterpolatorType = LinearInterpolateImageFunction<RealImageType, double>;

  const InputImageType * input = this->GetInput();
  OutputImageType *      output = this->GetOutput();

  const SigmaArrayType         sigmas = ComputeBlurSigmas(input->GetSpacing(), m_VoxelSize);
  typename BlurType::ArrayType variance;
  for (unsigned int d = 0; d < ImageDimension; ++d)
  {
    if (sigmas[d] > 0.0)
    {
      std::ostringstream what;
      what << "ResampleToCubicVoxelsImageFilter: resampling to " << m_VoxelSize << " mm cubic voxels";
      VerifyDiscreteGaussianBlur(what.str(), d, sigmas[d], input->GetSpacing()[d]);
    }
    variance[d] = sigmas[d] * sigmas[d];
  }

  auto blur = BlurType::New();
  blur->SetInput(input);
  blur->SetVariance(variance);
  blur->SetUseImageSpacing(true);
  blur->SetMaximumKernelWidth(m_MaximumKernelWidth);
  blur->SetMaximumError(m_MaximumError);
  blur->SetNumberOfWorkUnits(this->GetNumberOfWorkUnits());

  auto resample = ResampleType::New();
  resample->SetInput(blur->GetOutput());
  resample->SetInterpolator(InterpolatorType::New());
  resample->SetTransform(IdentityTransform<double, ImageDimension>::New());
  resample->SetOutputParametersFromImage(output);
  resample->SetDefaultPixelValue(0);
  resample->SetNumberOfWorkUnits(this->GetNumberOfWorkUnits());

  // The output is computed in slabs along its slowest axis, each from the slab of the blurred input it needs (the
  // resampler and the blur request only that, padded by their kernels), so the blurred input and the blur's
  // intermediate images are never held whole: for a 512x512x300 float CT that saves two 300 MiB images. Every output
  // voxel is computed exactly as in one piece (the same kernel and interpolation weights on the same input voxels).
  auto stream = StreamingImageFilter<OutputImageType, OutputImageType>::New();
  stream->SetInput(resample->GetOutput());
  stream->SetNumberOfStreamDivisions(ComputeNumberOfStreamDivisions(input, output));
  stream->Update();
  this->GraftOutput(stream->GetOutput());
}

template <typename TInputImage, typename TOutputImage>
unsigned int
ResampleToCubicVoxelsImageFilter<TInputImage, TOutputImage>::ComputeNumberOfStreamDivisions(
  const InputImageType * input, const OutputImageType * output)
{
  // About 16 MiB of blurred input per slab; at most one slab per output slice.
  constexpr double bytesPerSlab = 16.0 * 1024.0 * 1024.0;
  const double     bytes = static_cast<double>(input->GetLargestPossibleRegion().GetNumberOfPixels()) *
                       input->GetNumberOfComponentsPerPixel() *
                       sizeof(typename NumericTraits<InputPixelType>::ValueType);
  const auto slices = output->GetLargestPossibleRegion().GetSize(ImageDimension - 1);
  return static_cast<unsigned int>(std::max<double>(1.0, std::min<double>(slices, std::ceil(bytes / bytesPerSlab))));
}

template <typename TInputImage, typename TOutputImage>
void
ResampleToCubicVoxelsImageFilter<TInputImage, TOutputImage>::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "VoxelSize: " << m_VoxelSize << std::endl;
  os << indent << "MaximumKernelWidth: " << m_MaximumKernelWidth << std::endl;
  os << indent << "MaximumError: " << m_MaximumError << std::endl;
}
} // namespace itk

#endif
