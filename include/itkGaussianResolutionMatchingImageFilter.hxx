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
#ifndef itkGaussianResolutionMatchingImageFilter_hxx
#define itkGaussianResolutionMatchingImageFilter_hxx

#include "itkGaussianResolutionMatchingImageFilter.h"

#include "itkDiscreteGaussianImageFilter.h"
#include "itkDiscreteGaussianVarianceCheck.h"

#include <cmath>
#include <sstream>

namespace itk
{
template <typename TInputImage, typename TOutputImage>
GaussianResolutionMatchingImageFilter<TInputImage, TOutputImage>::GaussianResolutionMatchingImageFilter()
{
  m_SourceFWHM.Fill(0.0);
  m_TargetFWHM.Fill(0.0);
}

template <typename TInputImage, typename TOutputImage>
auto
GaussianResolutionMatchingImageFilter<TInputImage, TOutputImage>::ComputeSigmas(const ArrayType & sourceFWHM,
                                                                                const ArrayType & targetFWHM)
  -> ArrayType
{
  constexpr double fwhmPerSigma = 2.354820045030949; // 2 sqrt(2 ln 2)
  ArrayType        sigmas;
  for (unsigned int d = 0; d < ImageDimension; ++d)
  {
    const double s = sourceFWHM[d];
    const double t = targetFWHM[d];
    if (!std::isfinite(s) || !std::isfinite(t) || s < 0.0 || t < 0.0)
    {
      itkGenericExceptionMacro("GaussianResolutionMatchingImageFilter: resolutions must be finite and non-negative "
                               "(axis "
                               << d << ": source " << s << " mm, target " << t << " mm)");
    }
    if (t < s)
    {
      itkGenericExceptionMacro("GaussianResolutionMatchingImageFilter: the target resolution " << t << " mm of axis "
                                                                                               << d
                                                                                               << " is sharper than "
                                                                                                  "the source's "
                                                                                               << s
                                                                                               << " mm; blurring "
                                                                                                  "cannot sharpen");
    }
    sigmas[d] = std::sqrt(t * t - s * s) / fwhmPerSigma;
  }
  return sigmas;
}

template <typename TInputImage, typename TOutputImage>
void
GaussianResolutionMatchingImageFilter<TInputImage, TOutputImage>::VerifyPreconditions() const
{
  Superclass::VerifyPreconditions();
  ComputeSigmas(m_SourceFWHM, m_TargetFWHM);
}

template <typename TInputImage, typename TOutputImage>
void
GaussianResolutionMatchingImageFilter<TInputImage, TOutputImage>::GenerateInputRequestedRegion()
{
  Superclass::GenerateInputRequestedRegion();
  if (auto * input = const_cast<InputImageType *>(this->GetInput()))
  {
    input->SetRequestedRegionToLargestPossibleRegion();
  }
}

template <typename TInputImage, typename TOutputImage>
void
GaussianResolutionMatchingImageFilter<TInputImage, TOutputImage>::EnlargeOutputRequestedRegion(DataObject * output)
{
  Superclass::EnlargeOutputRequestedRegion(output);
  output->SetRequestedRegionToLargestPossibleRegion();
}

template <typename TInputImage, typename TOutputImage>
void
GaussianResolutionMatchingImageFilter<TInputImage, TOutputImage>::GenerateData()
{
  using BlurType = DiscreteGaussianImageFilter<InputImageType, OutputImageType>;
  const ArrayType              sigmas = ComputeSigmas(m_SourceFWHM, m_TargetFWHM);
  typename BlurType::ArrayType variance;
  for (unsigned int d = 0; d < ImageDimension; ++d)
  {
    if (sigmas[d] > 0.0)
    {
      std::ostringstream what;
      what << "GaussianResolutionMatchingImageFilter: matching a resolution of " << m_SourceFWHM[d] << " mm to one of "
           << m_TargetFWHM[d] << " mm (FWHM)";
      VerifyDiscreteGaussianBlur(what.str(), d, sigmas[d], this->GetInput()->GetSpacing()[d]);
    }
    variance[d] = sigmas[d] * sigmas[d];
  }
  auto blur = BlurType::New();
  blur->SetInput(this->GetInput());
  blur->SetVariance(variance);
  blur->SetUseImageSpacing(true);
  blur->SetMaximumKernelWidth(m_MaximumKernelWidth);
  blur->SetMaximumError(m_MaximumError);
  blur->SetNumberOfWorkUnits(this->GetNumberOfWorkUnits());
  blur->GraftOutput(this->GetOutput());
  blur->Update();
  this->GraftOutput(blur->GetOutput());
}

template <typename TInputImage, typename TOutputImage>
void
GaussianResolutionMatchingImageFilter<TInputImage, TOutputImage>::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "SourceFWHM: " << m_SourceFWHM << std::endl;
  os << indent << "TargetFWHM: " << m_TargetFWHM << std::endl;
  os << indent << "MaximumKernelWidth: " << m_MaximumKernelWidth << std::endl;
  os << indent << "MaximumError: " << m_MaximumError << std::endl;
}
} // namespace itk

#endif
