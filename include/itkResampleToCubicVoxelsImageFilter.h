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
#ifndef itkResampleToCubicVoxelsImageFilter_h
#define itkResampleToCubicVoxelsImageFilter_h

#include "itkImageToImageFilter.h"
#include "itkTsallisRegistrationMacro.h"

namespace itk
{
/** \class ResampleToCubicVoxelsImageFilter
 * \brief Resamples an image to cubic (isotropic) voxels of a given edge length, as the paper's pre-processing does.
 *
 * Along every axis d with input spacing \f$s_d\f$ and output voxel size \f$v\f$:
 * - if \f$v > s_d\f$ (fewer samples), the image is first blurred along that axis by a Gaussian of standard deviation
 *   \f[ \sigma_d = \frac{\sqrt{v^2 - s_d^2}}{2\sqrt{2\ln 2}} \f]
 *   (in mm), so that a voxel of FWHM \f$s_d\f$ becomes one of FWHM \f$v\f$ and the new sampling does not alias;
 * - if \f$v \le s_d\f$ (more samples), nothing is blurred.
 * The (blurred) image is then sampled with trilinear (multilinear) interpolation on the output grid.
 *
 * The output grid keeps the input's direction cosines and its physical extent: the number of voxels along axis d is
 * \f$n_d = \max(1, \mathrm{round}(N_d s_d / v))\f$ and the grid is centred on the centre of the input's field of view
 * (the box from the first voxel's outer edge to the last voxel's outer edge), so the geometric centre of the image,
 * which CenteredTransformInitializer uses, is unchanged. The origin keeps ITK's convention (centre of the first
 * voxel).
 *
 * The blur is a DiscreteGaussianImageFilter (accurate also for sigmas below one voxel, zero-flux Neumann boundary,
 * normalised kernel: the mean intensity is preserved). The voxel size must be positive and finite, otherwise the
 * filter throws an itk::ExceptionObject. It also throws, naming the axis and the sigma, when a blur is beyond what
 * DiscreteGaussianImageFilter can compute (a sigma above about 26.6 input voxels, VerifyDiscreteGaussianBlur()), where
 * the kernel would overflow and the output would be NaN.
 *
 * Memory: the output is computed in slabs along its slowest axis (ComputeNumberOfStreamDivisions()), each from the
 * part of the blurred input it needs, so that beyond its input and output the filter holds about 16 MiB per blur pass
 * rather than whole blurred copies of the input; the output is the same as in one piece.
 *
 * \par References
 * H. T. Amaral-Silva et al., "Validation of Tsallis Entropy In Inter-Modality Neuroimage Registration",
 * section "Registration algorithm": images are "resampled to a common cubic sampling resolution using tri-linear
 * intensity interpolation to increase the sampling rate and Gaussian blurring to reduce the sampling rate as
 * necessary in each dimension".
 *
 * \sa GaussianResolutionMatchingImageFilter
 * \ingroup TsallisRegistration
 */
template <typename TInputImage, typename TOutputImage = TInputImage>
class ITK_TEMPLATE_EXPORT ResampleToCubicVoxelsImageFilter : public ImageToImageFilter<TInputImage, TOutputImage>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(ResampleToCubicVoxelsImageFilter);

  using Self = ResampleToCubicVoxelsImageFilter;
  using Superclass = ImageToImageFilter<TInputImage, TOutputImage>;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkOverrideGetNameOfClassMacro(ResampleToCubicVoxelsImageFilter);

  static constexpr unsigned int ImageDimension = TInputImage::ImageDimension;

  using InputImageType = TInputImage;
  using OutputImageType = TOutputImage;
  using SpacingType = typename OutputImageType::SpacingType;
  using SizeType = typename OutputImageType::SizeType;
  using PointType = typename OutputImageType::PointType;
  using SigmaArrayType = FixedArray<double, ImageDimension>;
  using InputPixelType = typename InputImageType::PixelType;

  /** Edge length of the output's cubic voxels, in physical units (mm). Default 1. */
  itkSetMacro(VoxelSize, double);
  itkGetConstMacro(VoxelSize, double);

  /** Largest Gaussian kernel, in voxels, of the anti-aliasing blur. Default 256. */
  itkSetMacro(MaximumKernelWidth, unsigned int);
  itkGetConstMacro(MaximumKernelWidth, unsigned int);

  /** Largest truncation error of the discrete Gaussian kernel. Default 0.001. */
  itkSetMacro(MaximumError, double);
  itkGetConstMacro(MaximumError, double);

  /** Per-axis standard deviation (mm) of the blur applied before resampling an image of this spacing. */
  static SigmaArrayType
  ComputeBlurSigmas(const SpacingType & inputSpacing, double voxelSize);

  /** The size of the output grid for an input of this size and spacing:
   * \f$n_d = \max(1, \mathrm{round}(N_d s_d / v))\f$ along every axis d. It depends on the geometry only, so a
   * caller can know the output's size (and memory) before the filter runs; GenerateOutputInformation() uses it.
   * Throws an itk::ExceptionObject when the voxel size is not positive and finite, or when the grid would have more
   * voxels than a SizeValueType can count (an input of an implausible extent). */
  static SizeType
  ComputeOutputSize(const typename InputImageType::SizeType &    inputSize,
                    const typename InputImageType::SpacingType & inputSpacing, double voxelSize);

  /** The number of slabs along the output's slowest axis that GenerateData() computes one after the other: about one
   * per 16 MiB of input, at most one per output slice. The output does not depend on it; the memory does (the
   * blurred input is held one slab at a time). */
  static unsigned int
  ComputeNumberOfStreamDivisions(const InputImageType * input, const OutputImageType * output);

protected:
  ResampleToCubicVoxelsImageFilter() = default;
  ~ResampleToCubicVoxelsImageFilter() override = default;

  void
  VerifyPreconditions() const override;

  void
  GenerateOutputInformation() override;

  void
  GenerateInputRequestedRegion() override;

  void
  EnlargeOutputRequestedRegion(DataObject * output) override;

  void
  GenerateData() override;

  void
  PrintSelf(std::ostream & os, Indent indent) const override;

private:
  double       m_VoxelSize{ 1.0 };
  unsigned int m_MaximumKernelWidth{ 256 };
  double       m_MaximumError{ 0.001 };
};
} // namespace itk

#ifndef ITK_MANUAL_INSTANTIATION
#  include "itkResampleToCubicVoxelsImageFilter.hxx"
#endif

#endif
