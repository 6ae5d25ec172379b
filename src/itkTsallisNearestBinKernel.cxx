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
#include "itkTsallisNearestBinKernel.h"

#include <cstring>

#if (defined(__x86_64__) || defined(__i386__)) && (defined(__GNUC__) || defined(__clang__))
#  define TSALLIS_NEAREST_BIN_AVX2 1
#  include <immintrin.h>
#endif

namespace itk
{
namespace TsallisMetricDetail
{
#ifdef TSALLIS_NEAREST_BIN_AVX2
namespace
{
// Every operation is the scalar kernel's, in the same order, one sample per lane: the products and sums of double
// values are rounded as in scalar code (the "avx2" target has no FMA, so nothing is contracted), truncations of
// non-negative values equal the scalar casts, and float -> double conversions are exact.
template <unsigned int D>
__attribute__((target("avx2"))) IndexValueType
CountInterior(const NearestBinInteriorRow & r, IndexValueType begin, IndexValueType end)
{
  constexpr unsigned int C = 1u << D;
  __m256d                rowStart[D];
  __m256d                step[D];
  __m128i                stride[D];
  for (unsigned int d = 0; d < D; ++d)
  {
    rowStart[d] = _mm256_set1_pd(r.rowStart[d]);
    step[d] = _mm256_set1_pd(r.step[d]);
    stride[d] = _mm_set1_epi32(static_cast<std::int32_t>(r.movingStride[d]));
  }
  const float * corner[C];
  for (unsigned int k = 0; k < C; ++k)
  {
    corner[k] = r.moving + r.corner[k];
  }
  if (r.corner[1] != 1)
  {
    return begin; // x pairs not adjacent: the caller counts every sample
  }
  const __m256d            minimum = _mm256_set1_pd(r.movingMinimum);
  const __m256d            scale = _mm256_set1_pd(r.movingScale);
  const __m128i            zero = _mm_setzero_si128();
  const __m128i            lastBin = _mm_set1_epi32(r.lastBin);
  const __m128i            bins = _mm_set1_epi32(r.bins);
  const __m128i            lanes = _mm_setr_epi32(0, 1, 2, 3);
  alignas(16) std::int32_t cell[4];

  IndexValueType x = begin;
  for (; x + 4 <= end; x += 4)
  {
    const __m256d dx = _mm256_cvtepi32_pd(_mm_add_epi32(_mm_set1_epi32(static_cast<std::int32_t>(x)), lanes));
    __m256d       frac[D];
    __m128i       offset = zero;
    for (unsigned int d = 0; d < D; ++d)
    {
      const __m256d c = _mm256_add_pd(rowStart[d], _mm256_mul_pd(step[d], dx));
      const __m128i base = _mm256_cvttpd_epi32(c);
      frac[d] = _mm256_sub_pd(c, _mm256_cvtepi32_pd(base));
      offset = _mm_add_epi32(offset, _mm_mullo_epi32(base, stride[d]));
    }
    // The two corners of each x pair are adjacent in memory (the interior has at least two voxels along x): one
    // 64-bit load per pair and sample, then a shuffle to one vector per corner. Hardware gathers are slower than
    // this on several processors.
    alignas(16) std::int32_t o[4];
    _mm_store_si128(reinterpret_cast<__m128i *>(o), offset);
    __m256d v[C];
    for (unsigned int k = 0; k < C; k += 2)
    {
      const float * p = corner[k];
      // memcpy: the pairs are only float-aligned (a plain 64-bit load through a double pointer would be undefined).
      std::uint64_t pair[4];
      for (int lane = 0; lane < 4; ++lane)
      {
        std::memcpy(&pair[lane], p + o[lane], sizeof(std::uint64_t));
      }
      const __m128 s01 =
        _mm_castsi128_ps(_mm_set_epi64x(static_cast<long long>(pair[1]), static_cast<long long>(pair[0])));
      const __m128 s23 =
        _mm_castsi128_ps(_mm_set_epi64x(static_cast<long long>(pair[3]), static_cast<long long>(pair[2])));
      v[k] = _mm256_cvtps_pd(_mm_shuffle_ps(s01, s23, _MM_SHUFFLE(2, 0, 2, 0)));
      v[k + 1] = _mm256_cvtps_pd(_mm_shuffle_ps(s01, s23, _MM_SHUFFLE(3, 1, 3, 1)));
    }
    unsigned int n = C;
    for (unsigned int d = 0; d < D; ++d)
    {
      n >>= 1;
      for (unsigned int i = 0; i < n; ++i)
      {
        v[i] = _mm256_add_pd(v[2 * i], _mm256_mul_pd(frac[d], _mm256_sub_pd(v[2 * i + 1], v[2 * i])));
      }
    }
    __m128i b = _mm256_cvttpd_epi32(_mm256_mul_pd(_mm256_sub_pd(v[0], minimum), scale));
    b = _mm_min_epi32(_mm_max_epi32(b, zero), lastBin);
    const __m128i a = _mm_cvtepu16_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i *>(r.fixedBins + x)));
    _mm_store_si128(reinterpret_cast<__m128i *>(cell), _mm_add_epi32(_mm_mullo_epi32(a, bins), b));
    ++r.counts[cell[0]];
    ++r.counts[cell[1]];
    ++r.counts[cell[2]];
    ++r.counts[cell[3]];
  }
  return x;
}
} // namespace

bool
NearestBinKernelAVX2Supported()
{
  static const bool supported = __builtin_cpu_supports("avx2");
  return supported;
}

IndexValueType
CountNearestBinInteriorAVX2(unsigned int dimension, const NearestBinInteriorRow & row, IndexValueType begin,
                            IndexValueType end)
{
  if (!NearestBinKernelAVX2Supported())
  {
    return begin;
  }
  switch (dimension)
  {
    case 2:
      return CountInterior<2>(row, begin, end);
    case 3:
      return CountInterior<3>(row, begin, end);
    default:
      return begin;
  }
}
#else
bool
NearestBinKernelAVX2Supported()
{
  return false;
}

IndexValueType
CountNearestBinInteriorAVX2(unsigned int, const NearestBinInteriorRow &, IndexValueType begin, IndexValueType)
{
  return begin;
}
#endif
} // namespace TsallisMetricDetail
} // end namespace itk
