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
#ifndef itkDiscreteGaussianVarianceCheck_h
#define itkDiscreteGaussianVarianceCheck_h

#include "itkGaussianOperator.h"
#include "itkMacro.h"

#include <cmath>
#include <string>

namespace itk
{
/** Whether ITK's DiscreteGaussianImageFilter can blur with a variance of \p varianceInVoxels (voxels squared, along
 * one axis): its GaussianOperator computes the kernel as \f$e^{-v} I_k(v)\f$, the modified Bessel functions of the
 * first kind, and for \f$v\f$ beyond about 709 \f$I_0(v)\f$ overflows, so that every coefficient and every blurred
 * voxel is NaN. The test evaluates the first two coefficients with ITK's own functions, so it follows the ITK it is
 * built against. A variance of 0 (no blur along the axis) is always computable. */
inline bool
IsDiscreteGaussianVarianceComputable(double varianceInVoxels)
{
  if (varianceInVoxels == 0.0)
  {
    return true;
  }
  if (!(varianceInVoxels > 0.0) || !std::isfinite(varianceInVoxels))
  {
    return false;
  }
  GaussianOperator<double, 1> kernel;
  const double                scale = std::exp(-varianceInVoxels);
  const double                c0 = scale * kernel.ModifiedBesselI0(varianceInVoxels);
  const double                c1 = scale * kernel.ModifiedBesselI1(varianceInVoxels);
  return std::isfinite(c0) && std::isfinite(c1) && c0 > 0.0 && c1 > 0.0;
}

/** Throws an itk::ExceptionObject saying what was asked when a blur of standard deviation \p sigma mm along \p axis of
 * an image of spacing \p spacing mm is beyond what DiscreteGaussianImageFilter can compute
 * (IsDiscreteGaussianVarianceComputable()). \p what names the blur for the message (e.g. "resampling to 1000 mm
 * cubic voxels"). Filters call it before blurring, so that the caller gets this message rather than an image of NaN
 * that a later step would blame on the input. */
inline void
VerifyDiscreteGaussianBlur(const std::string & what, unsigned int axis, double sigma, double spacing)
{
  const double sigmaInVoxels = sigma / spacing;
  if (!IsDiscreteGaussianVarianceComputable(sigmaInVoxels * sigmaInVoxels))
  {
    itkGenericExceptionMacro(<< what << " needs a Gaussian blur of sigma " << sigma << " mm along axis " << axis << ", "
                             << sigmaInVoxels << " voxels of " << spacing
                             << " mm: beyond what DiscreteGaussianImageFilter can compute (its kernel overflows to "
                                "NaN beyond a variance of about 709 voxels squared, a sigma of 26.6 voxels)");
  }
}

} // namespace itk

#endif
