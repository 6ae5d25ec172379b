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
#ifndef itkGaussianResolutionMatchingImageFilter_h
#define itkGaussianResolutionMatchingImageFilter_h

#include "itkImageToImageFilter.h"
#include "itkTsallisRegistrationMacro.h"

namespace itk
{
/** \class GaussianResolutionMatchingImageFilter
 * \brief Blurs an image of known resolution (impulse-response FWHM) so that it has a coarser target resolution.
 *
 * Gaussian impulse responses add in quadrature, so an image whose point-spread function has full width at half
 * maximum \f$F_{\mathrm{source},d}\f$ along axis d reaches \f$F_{\mathrm{target},d}\f$ after a Gaussian blur of
 * standard deviation
 * \f[
 *   \sigma_d = \frac{\sqrt{F_{\mathrm{target},d}^2 - F_{\mathrm{source},d}^2}}{2\sqrt{2\ln 2}}
 *   \approx \frac{\sqrt{F_{\mathrm{target},d}^2 - F_{\mathrm{source},d}^2}}{2.3548} .
 * \f]
 * All widths are in physical units (mm). A target narrower than the source on any axis cannot be reached by blurring
 * and makes the filter throw an itk::ExceptionObject, as do negative or non-finite widths and a blur beyond what
 * DiscreteGaussianImageFilter can compute (a sigma above about 26.6 voxels, VerifyDiscreteGaussianBlur()), whose
 * kernel would overflow to NaN. The output has the input's grid; the kernel is normalised and the boundary
 * zero-flux, so the mean intensity is preserved.
 *
 * Typical resolutions (FWHM) used by the tsallis tool when the user gives a modality instead of a number:
 * MR about 1 mm, CT about 1 mm (or its voxel size), PET about 8.5 mm (RIRE's PET, 8-9 mm).
 *
 * \par References
 * H. T. Amaral-Silva et al., "Validation of Tsallis Entropy In Inter-Modality Neuroimage Registration", section
 * "Registration algorithm": "This filtering is achieved using a Gaussian kernel to decrease the spatial resolution of
 * the higher resolution modality to that of the lower resolution modality."
 *
 * \sa ResampleToCubicVoxelsImageFilter
 * \ingroup TsallisRegistration
 */
template <typename TInputImage, typename TOutputImage = TInputImage>
class ITK_TEMPLATE_EXPORT GaussianResolutionMatchingImageFilter : public ImageToImageFilter<TInputImage, TOutputImage>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(GaussianResolutionMatchingImageFilter);

  using Self = GaussianResolutionMatchingImageFilter;
  using Superclass = ImageToImageFilter<TInputImage, TOutputImage>;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkOverrideGetNameOfClassMacro(GaussianResolutionMatchingImageFilter);

  static constexpr unsigned int ImageDimension = TInputImage::ImageDimension;

  using InputImageType = TInputImage;
  using OutputImageType = TOutputImage;
  using ArrayType = FixedArray<double, ImageDimension>;

  /** Resolution (FWHM, mm) of the input along each axis. Default 0 (ideal sampling). */
  itkSetMacro(SourceFWHM, ArrayType);
  itkGetConstReferenceMacro(SourceFWHM, ArrayType);
  void
  SetSourceFWHM(double fwhm)
  {
    ArrayType a;
    a.Fill(fwhm);
    this->SetSourceFWHM(a);
  }

  /** Resolution (FWHM, mm) the output must have along each axis. Default 0. */
  itkSetMacro(TargetFWHM, ArrayType);
  itkGetConstReferenceMacro(TargetFWHM, ArrayType);
  void
  SetTargetFWHM(double fwhm)
  {
    ArrayType a;
    a.Fill(fwhm);
    this->SetTargetFWHM(a);
  }

  /** Largest Gaussian kernel, in voxels. Default 256. */
  itkSetMacro(MaximumKernelWidth, unsigned int);
  itkGetConstMacro(MaximumKernelWidth, unsigned int);

  /** Largest truncation error of the discrete Gaussian kernel. Default 0.001. */
  itkSetMacro(MaximumError, double);
  itkGetConstMacro(MaximumError, double);

  /** The per-axis standard deviation (mm) of the blur; throws if the target is narrower than the source. */
  static ArrayType
  ComputeSigmas(const ArrayType & sourceFWHM, const ArrayType & targetFWHM);

protected:
  GaussianResolutionMatchingImageFilter();
  ~GaussianResolutionMatchingImageFilter() override = default;

  void
  VerifyPreconditions() const override;

  void
  GenerateInputRequestedRegion() override;

  void
  EnlargeOutputRequestedRegion(DataObject * output) override;

  void
  GenerateData() override;

  void
  PrintSelf(std::ostream & os, Indent indent) const override;

private:
  ArrayType    m_SourceFWHM;
  ArrayType    m_TargetFWHM;
  unsigned int m_MaximumKernelWidth{ 256 };
  double       m_MaximumError{ 0.001 };
};
} // namespace itk

#ifndef ITK_MANUAL_INSTANTIATION
#  include "itkGaussianResolutionMatchingImageFilter.hxx"
#endif

#endif
