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
#ifndef itkTsallisNearestBinKernel_h
#define itkTsallisNearestBinKernel_h

#include "TsallisRegistrationExport.h"
#include "itkIntTypes.h"

#include <cstdint>

namespace itk
{
namespace TsallisMetricDetail
{
/** \class NearestBinInteriorRow
 * \brief The interior of one row of the nearest-bin fast path (TsallisJointHistogramImageToImageMetricv4), as the
 * vectorised kernel reads it.
 *
 * Sample x of the row has the moving continuous index \f$c_d = \mathrm{rowStart}_d + \mathrm{step}_d\, x\f$, inside
 * \f$[0, N_d - 1)\f$ along every axis (no test, no clamping); its moving value \f$m\f$ is the multilinear interpolant
 * of the 2^D corners (successive linear interpolation along axis 0, 1, ...), its moving bin is
 * \f$\lfloor (m - m_{min})\, \mathrm{scale} \rfloor\f$ clamped to [0, lastBin], its fixed bin is fixedBins[x], and
 * the kernel adds 1 to counts[a * bins + b].
 *
 * \ingroup TsallisRegistration
 */
struct NearestBinInteriorRow
{
  const float *           moving{ nullptr };       // the moving buffer
  const OffsetValueType * corner{ nullptr };       // the 2^D corner offsets
  const OffsetValueType * movingStride{ nullptr }; // D strides of the moving buffer
  const double *          rowStart{ nullptr };     // D: continuous index of sample 0
  const double *          step{ nullptr };         // D: its increment per sample
  const std::uint16_t *   fixedBins{ nullptr };    // the fixed bin of sample x is fixedBins[x]
  double                  movingMinimum{ 0.0 };
  double                  movingScale{ 0.0 };
  std::int32_t            bins{ 0 };
  std::int32_t            lastBin{ 0 };
  std::uint32_t *         counts{ nullptr };
  // Parzen-window kernel only (AddParzenWindowInteriorAVX2): the moving bins of a histogram row, padding included
  // (bins + 4), and the histogram of fixed-point weights, counts[a * movingBins + b] in units of 2^-32.
  std::int32_t    movingBins{ 0 };
  std::uint64_t * parzenCounts{ nullptr };
};

/** True when the processor has AVX2 (this build's x86-64 kernel can run). */
TsallisRegistration_EXPORT bool
NearestBinKernelAVX2Supported();

/** Counts the samples begin, begin + 4, ... in groups of four with AVX2 and without FMA, so that every value is
 * the scalar kernel's bit for bit; returns the first sample not counted (the caller counts the rest). dimension
 * is 2 or 3; every offset must fit in 32 bits. Counts nothing when AVX2 is not supported. */
TsallisRegistration_EXPORT IndexValueType
CountNearestBinInteriorAVX2(unsigned int dimension, const NearestBinInteriorRow & row, IndexValueType begin,
                            IndexValueType end);

/** The Parzen-window estimate of the same interior samples: for the moving value \f$m\f$ (computed as above) the
 * continuous bin \f$c = (m - m_{min})\, \mathrm{scale} - 1/2\f$, clamped to [-1/2, lastBin + 1/2], has the cubic
 * B-spline weights \f$w_0 .. w_3\f$ of the bins \f$\lfloor c \rfloor - 1 .. \lfloor c \rfloor + 2\f$ (padded index
 * \f$\lfloor c \rfloor + 1\f$ first); each weight is added in fixed point, \f$q_k = \lfloor 2^{32} w_k \rfloor\f$ for
 * k = 0, 1, 3 and \f$q_2 = 2^{32} - q_0 - q_1 - q_3\f$, to parzenCounts[a * movingBins + first + k]. Every operation
 * is the scalar one's (TsallisJointHistogramImageToImageMetricv4::AddParzenWindow), in the same order, so the
 * histogram is the scalar kernel's bit for bit. Same contract as CountNearestBinInteriorAVX2 otherwise. */
TsallisRegistration_EXPORT IndexValueType
AddParzenWindowInteriorAVX2(unsigned int dimension, const NearestBinInteriorRow & row, IndexValueType begin,
                            IndexValueType end);
} // namespace TsallisMetricDetail
} // end namespace itk

#endif
