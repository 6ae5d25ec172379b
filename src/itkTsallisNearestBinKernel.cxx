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

#include <algorithm>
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

/** The multilinear moving values of four consecutive interior samples of a row. */
template <unsigned int D>
class InteriorValues
{
public:
  static constexpr unsigned int C = 1u << D;

  __attribute__((target("avx2"))) explicit InteriorValues(const NearestBinInteriorRow & r)
  {
    for (unsigned int d = 0; d < D; ++d)
    {
      m_RowStart[d] = _mm256_set1_pd(r.rowStart[d]);
      m_Step[d] = _mm256_set1_pd(r.step[d]);
      m_Stride[d] = _mm_set1_epi32(static_cast<std::int32_t>(r.movingStride[d]));
    }
    for (unsigned int k = 0; k < C; ++k)
    {
      m_Corner[k] = r.moving + r.corner[k];
    }
  }

  /** The values of samples x .. x + 3. */
  __attribute__((target("avx2"))) __m256d
  operator()(IndexValueType x) const
  {
    const __m256d dx =
      _mm256_cvtepi32_pd(_mm_add_epi32(_mm_set1_epi32(static_cast<std::int32_t>(x)), _mm_setr_epi32(0, 1, 2, 3)));
    __m256d frac[D];
    __m128i offset = _mm_setzero_si128();
    for (unsigned int d = 0; d < D; ++d)
    {
      const __m256d c = _mm256_add_pd(m_RowStart[d], _mm256_mul_pd(m_Step[d], dx));
      const __m128i base = _mm256_cvttpd_epi32(c);
      frac[d] = _mm256_sub_pd(c, _mm256_cvtepi32_pd(base));
      offset = _mm_add_epi32(offset, _mm_mullo_epi32(base, m_Stride[d]));
    }
    // The two corners of each x pair are adjacent in memory (the interior has at least two voxels along x): one
    // 64-bit load per pair and sample, then a shuffle to one vector per corner. Hardware gathers are slower than
    // this on several processors.
    alignas(16) std::int32_t o[4];
    _mm_store_si128(reinterpret_cast<__m128i *>(o), offset);
    __m256d v[C];
    for (unsigned int k = 0; k < C; k += 2)
    {
      const float * p = m_Corner[k];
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
    return v[0];
  }

  /** The values of the samples x .. x + n - 1 (n a multiple of four) into m. */
  __attribute__((target("avx2"))) void
  Fill(IndexValueType x, IndexValueType n, double * m) const
  {
    for (IndexValueType i = 0; i < n; i += 4)
    {
      _mm256_store_pd(m + i, (*this)(x + i));
    }
  }

private:
  __m256d       m_RowStart[D];
  __m256d       m_Step[D];
  __m128i       m_Stride[D];
  const float * m_Corner[C];
};

/** The kernels interpolate a chunk of samples first and bin it after. The work of one sample is a long chain of
 * dependent operations; two short loops, each of independent iterations, keep more samples in flight than one long
 * loop does (the same operations, so the same values). */
constexpr IndexValueType ChunkSamples = 128;

/** The samples of the next chunk from x: a multiple of four, at most ChunkSamples, 0 when fewer than four are left. */
inline IndexValueType
ChunkLength(IndexValueType x, IndexValueType end)
{
  return std::min(ChunkSamples, (end - x) & ~IndexValueType{ 3 });
}

/** The fixed bins of samples x .. x + 3, as 32-bit integers. */
__attribute__((target("avx2"))) inline __m128i
FixedBins(const NearestBinInteriorRow & r, IndexValueType x)
{
  return _mm_cvtepu16_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i *>(r.fixedBins + x)));
}

template <unsigned int D>
__attribute__((target("avx2"))) IndexValueType
CountInterior(const NearestBinInteriorRow & r, IndexValueType begin, IndexValueType end)
{
  if (r.corner[1] != 1)
  {
    return begin; // x pairs not adjacent: the caller counts every sample
  }
  const InteriorValues<D>  values(r);
  const __m256d            minimum = _mm256_set1_pd(r.movingMinimum);
  const __m256d            scale = _mm256_set1_pd(r.movingScale);
  const __m128i            zero = _mm_setzero_si128();
  const __m128i            lastBin = _mm_set1_epi32(r.lastBin);
  const __m128i            bins = _mm_set1_epi32(r.bins);
  alignas(16) std::int32_t cell[4];
  alignas(32) double       m[ChunkSamples];

  IndexValueType x = begin;
  for (IndexValueType n = ChunkLength(x, end); n > 0; x += n, n = ChunkLength(x, end))
  {
    values.Fill(x, n, m);
    for (IndexValueType i = 0; i < n; i += 4)
    {
      __m128i b = _mm256_cvttpd_epi32(_mm256_mul_pd(_mm256_sub_pd(_mm256_load_pd(m + i), minimum), scale));
      b = _mm_min_epi32(_mm_max_epi32(b, zero), lastBin);
      _mm_store_si128(reinterpret_cast<__m128i *>(cell), _mm_add_epi32(_mm_mullo_epi32(FixedBins(r, x + i), bins), b));
      ++r.counts[cell[0]];
      ++r.counts[cell[1]];
      ++r.counts[cell[2]];
      ++r.counts[cell[3]];
    }
  }
  return x;
}

/** 2^32 w as a 64-bit integer, truncated, for 0 <= 2^32 w < 2^52 (and 0 for -1 < 2^32 w < 0, as the scalar cast):
 * the truncation is exact in double, and adding 2^52 to an integer below 2^52 puts it in the mantissa's bits. */
__attribute__((target("avx2"))) inline __m256i
FixedPointWeight(__m256d w, __m256d unit)
{
  const __m256d two52 = _mm256_set1_pd(4503599627370496.0);
  const __m256d truncated = _mm256_round_pd(_mm256_mul_pd(w, unit), _MM_FROUND_TO_ZERO | _MM_FROUND_NO_EXC);
  return _mm256_sub_epi64(_mm256_castpd_si256(_mm256_add_pd(truncated, two52)), _mm256_castpd_si256(two52));
}

/** h[k] += q_k for k = 0 .. 3, as four 64-bit additions. Neighbouring samples mostly fall in the same or the next
 * bins, so a window often overlaps the previous sample's shifted by a bin. Compilers merge the four additions into
 * one 256-bit load and store, and a load that overlaps an earlier store only in part cannot take its value from the
 * store buffer: it waits until the store is written. 64-bit loads of 64-bit stores are forwarded. The empty asm
 * statements keep the additions apart. */
inline void
AddWindow(std::uint64_t * h, std::uint64_t q0, std::uint64_t q1, std::uint64_t q2, std::uint64_t q3)
{
  h[0] += q0;
  asm volatile("" ::: "memory");
  h[1] += q1;
  asm volatile("" ::: "memory");
  h[2] += q2;
  asm volatile("" ::: "memory");
  h[3] += q3;
}

template <unsigned int D>
__attribute__((target("avx2"))) IndexValueType
AddParzenInterior(const NearestBinInteriorRow & r, IndexValueType begin, IndexValueType end)
{
  if (r.corner[1] != 1)
  {
    return begin;
  }
  const InteriorValues<D>   values(r);
  const __m256d             minimum = _mm256_set1_pd(r.movingMinimum);
  const __m256d             scale = _mm256_set1_pd(r.movingScale);
  const __m256d             half = _mm256_set1_pd(0.5);
  const __m256d             lowest = _mm256_set1_pd(-0.5);
  const __m256d             highest = _mm256_set1_pd(static_cast<double>(r.lastBin) + 0.5);
  const __m256d             one = _mm256_set1_pd(1.0);
  const __m256d             sixth = _mm256_set1_pd(6.0);
  const __m256d             twoThirds = _mm256_set1_pd(2.0 / 3.0);
  const __m256d             unit = _mm256_set1_pd(4294967296.0);
  const __m256i             unitInteger = _mm256_set1_epi64x(std::int64_t{ 1 } << 32);
  const __m128i             movingBins = _mm_set1_epi32(r.movingBins);
  const __m128i             oneInteger = _mm_set1_epi32(1);
  alignas(32) std::uint64_t q[4][4]; // q[k][lane]
  alignas(16) std::int32_t  cell[4];

  alignas(32) double m[ChunkSamples];
  IndexValueType     x = begin;
  for (IndexValueType n = ChunkLength(x, end); n > 0; x += n, n = ChunkLength(x, end))
  {
    values.Fill(x, n, m);
    for (IndexValueType i = 0; i < n; i += 4)
    {
      // BinMapping::ParzenBin: c clamped, floor(c) by truncation of c + 1, t = c - floor(c), first = floor(c) + 1.
      __m256d c = _mm256_sub_pd(_mm256_mul_pd(_mm256_sub_pd(_mm256_load_pd(m + i), minimum), scale), half);
      c = _mm256_min_pd(_mm256_max_pd(c, lowest), highest);
      const __m128i fl = _mm_sub_epi32(_mm256_cvttpd_epi32(_mm256_add_pd(c, one)), oneInteger);
      const __m256d t = _mm256_sub_pd(c, _mm256_cvtepi32_pd(fl));
      // CubicBSplineWeights (w[2] is not needed: its fixed-point weight is the remainder).
      const __m256d s = _mm256_sub_pd(one, t);
      const __m256d t2 = _mm256_mul_pd(t, t);
      const __m256d s2 = _mm256_mul_pd(s, s);
      const __m256d w0 = _mm256_div_pd(_mm256_mul_pd(s2, s), sixth);
      const __m256d w1 = _mm256_add_pd(_mm256_sub_pd(twoThirds, t2), _mm256_mul_pd(_mm256_mul_pd(half, t2), t));
      const __m256d w3 = _mm256_div_pd(_mm256_mul_pd(t2, t), sixth);
      const __m256i q0 = FixedPointWeight(w0, unit);
      const __m256i q1 = FixedPointWeight(w1, unit);
      const __m256i q3 = FixedPointWeight(w3, unit);
      const __m256i q2 = _mm256_sub_epi64(_mm256_sub_epi64(_mm256_sub_epi64(unitInteger, q0), q1), q3);
      _mm256_store_si256(reinterpret_cast<__m256i *>(q[0]), q0);
      _mm256_store_si256(reinterpret_cast<__m256i *>(q[1]), q1);
      _mm256_store_si256(reinterpret_cast<__m256i *>(q[2]), q2);
      _mm256_store_si256(reinterpret_cast<__m256i *>(q[3]), q3);
      const __m128i first = _mm_add_epi32(fl, oneInteger);
      _mm_store_si128(reinterpret_cast<__m128i *>(cell),
                      _mm_add_epi32(_mm_mullo_epi32(FixedBins(r, x + i), movingBins), first));
      for (int lane = 0; lane < 4; ++lane)
      {
        AddWindow(r.parzenCounts + cell[lane], q[0][lane], q[1][lane], q[2][lane], q[3][lane]);
      }
    }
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

IndexValueType
AddParzenWindowInteriorAVX2(unsigned int dimension, const NearestBinInteriorRow & row, IndexValueType begin,
                            IndexValueType end)
{
  if (!NearestBinKernelAVX2Supported())
  {
    return begin;
  }
  switch (dimension)
  {
    case 2:
      return AddParzenInterior<2>(row, begin, end);
    case 3:
      return AddParzenInterior<3>(row, begin, end);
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

IndexValueType
AddParzenWindowInteriorAVX2(unsigned int, const NearestBinInteriorRow &, IndexValueType begin, IndexValueType)
{
  return begin;
}
#endif
} // namespace TsallisMetricDetail
} // end namespace itk
