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
#ifndef itkTsallisJointHistogramImageToImageMetricv4_hxx
#define itkTsallisJointHistogramImageToImageMetricv4_hxx

#include "itkTsallisJointHistogramImageToImageMetricv4.h"
#include "itkTsallisNearestBinKernel.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>

namespace itk
{

#define itkTsallisMetricTemplate                                                                                       \
  template <typename TFixedImage,                                                                                      \
            typename TMovingImage,                                                                                     \
            typename TVirtualImage,                                                                                    \
            typename TInternalComputationValueType,                                                                    \
            typename TMetricTraits>
#define itkTsallisMetricClass                                                                                          \
  TsallisJointHistogramImageToImageMetricv4<TFixedImage,                                                               \
                                            TMovingImage,                                                              \
                                            TVirtualImage,                                                             \
                                            TInternalComputationValueType,                                             \
                                            TMetricTraits>

namespace TsallisMetricDetail
{
/** Cubic B-spline weights and their derivatives for the four bins floor(c)-1 .. floor(c)+2. */
inline void
CubicBSplineWeights(double t, double * w, double * dw)
{
  const double s = 1.0 - t;
  const double t2 = t * t;
  const double s2 = s * s;
  w[0] = s2 * s / 6.0;
  w[1] = 2.0 / 3.0 - t2 + 0.5 * t2 * t;
  w[2] = 2.0 / 3.0 - s2 + 0.5 * s2 * s;
  w[3] = t2 * t / 6.0;
  if (dw)
  {
    dw[0] = -0.5 * s2;
    dw[1] = -2.0 * t + 1.5 * t2;
    dw[2] = 2.0 * s - 1.5 * s2;
    dw[3] = 0.5 * t2;
  }
}
} // namespace TsallisMetricDetail

/** The bin mapping of one evaluation: fixed and moving bins (nearest) and the Parzen window of a moving value. */
itkTsallisMetricTemplate struct itkTsallisMetricClass::BinMapping
{
  bool           parzen;
  SizeValueType  fixedBins;
  SizeValueType  movingBins; // including the 4 padding bins in Parzen mode
  IndexValueType lastBin;
  double         fixedMinimum;
  double         fixedScale;
  double         movingMinimum;
  double         movingScale;

  SizeValueType
  FixedBin(double f) const
  {
    auto a = static_cast<IndexValueType>((f - fixedMinimum) * fixedScale);
    return static_cast<SizeValueType>(std::min(std::max<IndexValueType>(a, 0), lastBin));
  }
  SizeValueType
  MovingBin(double m) const
  {
    auto b = static_cast<IndexValueType>((m - movingMinimum) * movingScale);
    return static_cast<SizeValueType>(std::min(std::max<IndexValueType>(b, 0), lastBin));
  }
  /** Parzen: the first of the four bins (padded index) and the fraction of the continuous moving bin c. */
  void
  ParzenBin(double m, SizeValueType & first, double & t) const
  {
    double c = (m - movingMinimum) * movingScale - 0.5;
    c = std::min(std::max(c, -0.5), static_cast<double>(lastBin) + 0.5);
    // floor(c) by truncation, c + 1 being positive (a call to floor would cost more than the rest of the window).
    const IndexValueType fl = static_cast<IndexValueType>(c + 1.0) - 1;
    t = c - static_cast<double>(fl);
    first = static_cast<SizeValueType>(fl + 1); // (floor(c) - 1) + 2 padding bins
  }
};

/** Per-work-unit histogram of pass 1 (cache-line aligned: work units never share a line). */
itkTsallisMetricTemplate struct alignas(64) itkTsallisMetricClass::HistogramSums
{
  std::vector<std::uint64_t> counts; // NearestBin: samples; ParzenWindow: weights in units of 1 / ParzenUnit
  GradientSums               sums;   // valid samples
  bool                       usedSIMD{ false };
};

itkTsallisMetricTemplate void
itkTsallisMetricClass::SetEntropicIndex(double q)
{
  TsallisEntropy::VerifyEntropicIndex(q);
  if (q != m_EntropicIndex)
  {
    m_EntropicIndex = q;
    this->Modified();
  }
}

itkTsallisMetricTemplate void
itkTsallisMetricClass::SetNumberOfHistogramBins(SizeValueType numberOfBins)
{
  if (numberOfBins < 2)
  {
    itkExceptionMacro("The number of histogram bins must be at least 2, got " << numberOfBins << '.');
  }
  if (numberOfBins != m_NumberOfHistogramBins)
  {
    m_NumberOfHistogramBins = numberOfBins;
    this->Modified();
  }
}

itkTsallisMetricTemplate SizeValueType
itkTsallisMetricClass::GetNumberOfMovingHistogramBins() const
{
  return m_NumberOfHistogramBins + (m_HistogramEstimation == HistogramEstimationEnum::ParzenWindow ? 4 : 0);
}

itkTsallisMetricTemplate bool
itkTsallisMetricClass::IsSIMDAvailable()
{
  const char * setting = std::getenv("TSALLIS_REGISTRATION_SIMD");
  if (setting != nullptr && (std::strcmp(setting, "0") == 0 || std::strcmp(setting, "off") == 0 ||
                             std::strcmp(setting, "OFF") == 0 || std::strcmp(setting, "scalar") == 0))
  {
    return false;
  }
  return TsallisMetricDetail::NearestBinKernelAVX2Supported();
}

itkTsallisMetricTemplate void
itkTsallisMetricClass::Initialize()
{
  Superclass::Initialize();
  // The fixed bin of every fixed voxel, used by the fast path when the virtual grid is the fixed grid.
  m_FixedBins.clear();
  m_VirtualFixedBins.clear();
  m_VirtualFixedRange.clear();
  m_VirtualFixedBinsKey.clear();
  m_LastFixedSamplingKey.clear();
  if (m_NumberOfHistogramBins <= 65536)
  {
    const SizeValueType         n = this->m_FixedImage->GetBufferedRegion().GetNumberOfPixels();
    const FixedImagePixelType * pixels = this->m_FixedImage->GetBufferPointer();
    const double                minimum = this->GetFixedIntensityMinimum();
    const double scale = static_cast<double>(m_NumberOfHistogramBins) / (this->GetFixedIntensityMaximum() - minimum);
    const auto   lastBin = static_cast<IndexValueType>(m_NumberOfHistogramBins - 1);
    m_FixedBins.resize(n);
    m_FixedBinsNumberOfBins = m_NumberOfHistogramBins;
    for (SizeValueType i = 0; i < n; ++i)
    {
      const auto a = static_cast<IndexValueType>((static_cast<double>(pixels[i]) - minimum) * scale);
      m_FixedBins[i] = static_cast<std::uint16_t>(std::min(std::max<IndexValueType>(a, 0), lastBin));
    }
  }
}

itkTsallisMetricTemplate template <typename TRowBegin, typename TInterior, typename TSample>
void
itkTsallisMetricClass::VisitBinnedRows(const SamplingGeometry & g, ThreadIdType workUnit, const BinMapping & map,
                                       FixedBinSource source, TRowBegin && rowBegin, TInterior && interior,
                                       TSample && sample) const
{
  // Any sample: exact overlap test, edge clamping, fixed bin read or fixed value interpolated.
  auto exactSample = [&](const FastRow & r, const std::uint16_t * fixedBinRow, IndexValueType x) {
    double          frac[Superclass::Dimension];
    OffsetValueType offset;
    if (!r.MovingSample(x, frac, offset))
    {
      return;
    }
    if (source == FixedBinSource::FixedGrid)
    {
      sample(fixedBinRow[x], g.Lerp(frac, offset));
      return;
    }
    if (source == FixedBinSource::VirtualGrid)
    {
      if (fixedBinRow[x] != NoFixedBin)
      {
        sample(fixedBinRow[x], g.Lerp(frac, offset));
      }
      return;
    }
    double fixedValue;
    if (r.FixedValue(x, fixedValue))
    {
      sample(map.FixedBin(fixedValue), g.Lerp(frac, offset));
    }
  };
  auto visitRow = [&](FastRow & r) {
    rowBegin(static_cast<SizeValueType>(r.end - r.begin));
    const std::uint16_t * fixedBinRow = this->FixedBinRow(g, source, r);
    for (IndexValueType head = r.begin; head < r.innerBegin; ++head)
    {
      exactSample(r, fixedBinRow, head);
    }
    IndexValueType x = r.innerEnd > r.innerBegin ? interior(r, fixedBinRow) : r.innerBegin;
    for (; x < r.innerEnd; ++x)
    {
      double          frac[Superclass::Dimension];
      OffsetValueType offset;
      r.InteriorSample(x, frac, offset);
      sample(fixedBinRow[x], g.Lerp(frac, offset));
    }
    for (IndexValueType tail = r.innerEnd; tail < r.end; ++tail)
    {
      exactSample(r, fixedBinRow, tail);
    }
  };
  this->VisitRows(g, workUnit, source != FixedBinSource::None, visitRow, source == FixedBinSource::VirtualGrid);
}

itkTsallisMetricTemplate const std::uint16_t *
itkTsallisMetricClass::FixedBinRow(const SamplingGeometry & g, FixedBinSource source, FastRow & r) const
{
  switch (source)
  {
    case FixedBinSource::FixedGrid:
      return m_FixedBins.data() + (r.fixedRow - g.fixedBuffer); // the fixed buffer's x stride is 1
    case FixedBinSource::VirtualGrid: {
      // The interior (of the moving image only, from ClipRow) narrowed to the samples with a fixed bin.
      r.innerBegin = std::max(r.innerBegin, m_VirtualFixedRange[2 * r.row]);
      r.innerEnd = std::min(r.innerEnd, m_VirtualFixedRange[2 * r.row + 1]);
      if (r.innerBegin >= r.innerEnd)
      {
        r.innerBegin = r.end;
        r.innerEnd = r.end;
      }
      return m_VirtualFixedBins.data() + r.row * g.regionSize[0];
    }
    default:
      return nullptr;
  }
}

itkTsallisMetricTemplate auto
itkTsallisMetricClass::ChooseFixedBins(const SamplingGeometry & g, const BinMapping & map) const -> FixedBinSource
{
  constexpr unsigned int D = Superclass::Dimension;
  if (!g.fast)
  {
    return FixedBinSource::None;
  }
  if (g.fixedAligned)
  {
    return !m_FixedBins.empty() && m_FixedBinsNumberOfBins == m_NumberOfHistogramBins ? FixedBinSource::FixedGrid
                                                                                      : FixedBinSource::None;
  }
  // A table of at most as many samples as the fixed image has voxels (or 2^24), whose bins leave NoFixedBin free.
  const SizeValueType samples = g.numberOfRows * g.regionSize[0];
  const SizeValueType limit =
    std::max<SizeValueType>(this->m_FixedImage->GetBufferedRegion().GetNumberOfPixels(), SizeValueType{ 1 } << 24);
  if (m_NumberOfHistogramBins >= NoFixedBin || samples > limit || g.regionSize[0] >= (SizeValueType{ 1 } << 31))
  {
    return FixedBinSource::None;
  }
  std::vector<double> key;
  key.reserve(D * D + 3 * D + 4);
  for (unsigned int k = 0; k < D; ++k)
  {
    for (unsigned int j = 0; j < D; ++j)
    {
      key.push_back(g.KF[k][j]);
    }
    key.push_back(g.kf0[k]);
    key.push_back(static_cast<double>(g.regionStart[k]));
    key.push_back(static_cast<double>(g.regionSize[k]));
  }
  key.push_back(static_cast<double>(reinterpret_cast<std::uintptr_t>(g.fixedBuffer)));
  key.push_back(static_cast<double>(map.fixedBins));
  key.push_back(map.fixedMinimum);
  key.push_back(map.fixedScale);
  if (!m_VirtualFixedBins.empty() && key == m_VirtualFixedBinsKey)
  {
    return FixedBinSource::VirtualGrid;
  }
  if (key != m_LastFixedSamplingKey)
  {
    m_LastFixedSamplingKey = std::move(key);
    return FixedBinSource::None;
  }

  // The second evaluation in a row with this sampling: tabulate, row by row in parallel, with the interpolation
  // that SamplingGeometry::FixedValue does for each sample.
  const auto nx = static_cast<IndexValueType>(g.regionSize[0]);
  m_VirtualFixedBins.assign(samples, NoFixedBin);
  m_VirtualFixedRange.assign(2 * g.numberOfRows, 0);
  this->ParallelizeWorkUnits(g, [&](ThreadIdType w) {
    const SizeValueType rowBegin = g.numberOfRows * w / g.numberOfWorkUnits;
    const SizeValueType rowEnd = g.numberOfRows * (w + 1) / g.numberOfWorkUnits;
    for (SizeValueType row = rowBegin; row < rowEnd; ++row)
    {
      double                      index[D];
      double                      movingRowStart[D];
      double                      fixedRowStart[D];
      const FixedImagePixelType * fixedRow = g.StartRow(row, index, movingRowStart, fixedRowStart);
      std::uint16_t *             bins = m_VirtualFixedBins.data() + row * g.regionSize[0];
      IndexValueType              first = nx;
      IndexValueType              last = 0;
      SizeValueType               defined = 0;
      for (IndexValueType x = 0; x < nx; ++x)
      {
        double value;
        if (g.FixedValue(fixedRow, fixedRowStart, static_cast<double>(x), value))
        {
          bins[x] = static_cast<std::uint16_t>(map.FixedBin(value));
          first = std::min(first, x);
          last = x + 1;
          ++defined;
        }
      }
      // The interior may only hold samples with a bin: a row whose samples with a bin have a gap (never for a box
      // and a line, but rounding decides) gets no interior, and its samples take the exact test.
      if (defined > 0 && static_cast<SizeValueType>(last - first) == defined)
      {
        m_VirtualFixedRange[2 * row] = first;
        m_VirtualFixedRange[2 * row + 1] = last;
      }
    }
  });
  m_VirtualFixedBinsKey = m_LastFixedSamplingKey;
  return FixedBinSource::VirtualGrid;
}

itkTsallisMetricTemplate void
itkTsallisMetricClass::CountNearestBinFast(const SamplingGeometry & g, ThreadIdType workUnit, const BinMapping & map,
                                           FixedBinSource source, std::uint64_t * counts, SizeValueType & validPoints,
                                           bool simd, bool & usedSIMD) const
{
  // The paper's estimate on the fast path: trilinear value, one bin pair per sample. 32-bit counts keep the
  // histogram in the first-level cache; they are added to the 64-bit totals before they could overflow.
  const auto                 bins = static_cast<IndexValueType>(m_NumberOfHistogramBins);
  std::vector<std::uint32_t> local(static_cast<SizeValueType>(bins * bins), 0);
  SizeValueType              sinceFlush = 0;
  SizeValueType              valid = 0;
  auto                       flush = [&]() {
    for (SizeValueType i = 0; i < local.size(); ++i)
    {
      counts[i] += local[i];
      local[i] = 0;
    }
    sinceFlush = 0;
  };
  // Interior samples read precomputed fixed bins (ChooseFixedBins).
  TsallisMetricDetail::NearestBinInteriorRow kernel;
  simd = simd && this->PrepareInteriorKernel(g, map, source, kernel);
  kernel.counts = local.data();

  auto rowBegin = [&](SizeValueType samples) {
    if (sinceFlush + samples >= std::numeric_limits<std::uint32_t>::max())
    {
      flush();
    }
    sinceFlush += samples;
  };
  auto interior = [&](const FastRow & r, const std::uint16_t * fixedBinRow) {
    return RunInteriorKernel(
      &TsallisMetricDetail::CountNearestBinInteriorAVX2, simd, r, fixedBinRow, kernel, valid, usedSIMD);
  };
  auto count = [&](SizeValueType a, double m) {
    ++local[a * bins + map.MovingBin(m)];
    ++valid;
  };
  this->VisitBinnedRows(g, workUnit, map, source, rowBegin, interior, count);
  flush();
  validPoints += valid;
}

itkTsallisMetricTemplate IndexValueType
itkTsallisMetricClass::RunInteriorKernel(InteriorKernelFunction function, bool simd, const FastRow & r,
                                         const std::uint16_t *                        fixedBinRow,
                                         TsallisMetricDetail::NearestBinInteriorRow & kernel, SizeValueType & valid,
                                         bool & usedSIMD)
{
  if (!simd)
  {
    return r.innerBegin;
  }
  kernel.rowStart = r.rowStart;
  kernel.step = r.step;
  kernel.fixedBins = fixedBinRow;
  const IndexValueType x = function(Superclass::Dimension, kernel, r.innerBegin, r.innerEnd);
  valid += static_cast<SizeValueType>(x - r.innerBegin);
  usedSIMD = usedSIMD || x > r.innerBegin;
  return x;
}

itkTsallisMetricTemplate bool
itkTsallisMetricClass::PrepareInteriorKernel(const SamplingGeometry & g, const BinMapping & map, FixedBinSource source,
                                             TsallisMetricDetail::NearestBinInteriorRow & kernel) const
{
  if constexpr (std::is_same<MovingImagePixelType, float>::value)
  {
    kernel.moving = g.movingBuffer;
  }
  kernel.corner = g.corner;
  kernel.movingStride = g.movingStride;
  kernel.movingMinimum = map.movingMinimum;
  kernel.movingScale = map.movingScale;
  kernel.bins = static_cast<std::int32_t>(m_NumberOfHistogramBins);
  kernel.lastBin = static_cast<std::int32_t>(map.lastBin);
  kernel.movingBins = static_cast<std::int32_t>(map.movingBins);
  return kernel.moving != nullptr && source != FixedBinSource::None && g.fixedStride[0] == 1 &&
         this->m_MovingImage->GetBufferedRegion().GetNumberOfPixels() < (SizeValueType{ 1 } << 31) &&
         g.regionSize[0] < (SizeValueType{ 1 } << 31) && map.fixedBins * map.movingBins < (SizeValueType{ 1 } << 31);
}

itkTsallisMetricTemplate void
itkTsallisMetricClass::AddParzenWindowFast(const SamplingGeometry & g, ThreadIdType workUnit, const BinMapping & map,
                                           FixedBinSource source, std::uint64_t * counts, SizeValueType & validPoints,
                                           bool simd, bool & usedSIMD) const
{
  TsallisMetricDetail::NearestBinInteriorRow kernel;
  simd = simd && this->PrepareInteriorKernel(g, map, source, kernel);
  kernel.parzenCounts = counts;
  SizeValueType valid = 0;
  auto          interior = [&](const FastRow & r, const std::uint16_t * fixedBinRow) {
    return RunInteriorKernel(
      &TsallisMetricDetail::AddParzenWindowInteriorAVX2, simd, r, fixedBinRow, kernel, valid, usedSIMD);
  };
  auto add = [&](SizeValueType a, double m) {
    AddParzenWindow(map, a, m, counts);
    ++valid;
  };
  this->VisitBinnedRows(
    g, workUnit, map, source, [](SizeValueType) {}, interior, add);
  validPoints += valid;
}

itkTsallisMetricTemplate void
itkTsallisMetricClass::AddParzenWindow(const BinMapping & map, SizeValueType fixedBin, double m, std::uint64_t * counts)
{
  SizeValueType first;
  double        t;
  map.ParzenBin(m, first, t);
  double w[4];
  TsallisMetricDetail::CubicBSplineWeights(t, w, nullptr);
  // Fixed point, ParzenUnit per sample: w[1] and w[2] are at least 1/6, so the remainder given to w[2] is never
  // negative and every sample adds exactly one unit.
  // (Signed conversions: x86 converts a double to a signed integer in one instruction, to an unsigned one in several.)
  const auto      unit = static_cast<double>(ParzenUnit);
  const auto      q0 = static_cast<std::uint64_t>(static_cast<std::int64_t>(w[0] * unit));
  const auto      q1 = static_cast<std::uint64_t>(static_cast<std::int64_t>(w[1] * unit));
  const auto      q3 = static_cast<std::uint64_t>(static_cast<std::int64_t>(w[3] * unit));
  std::uint64_t * h = counts + fixedBin * map.movingBins + first;
  h[0] += q0;
  h[1] += q1;
  h[2] += ParzenUnit - q0 - q1 - q3;
  h[3] += q3;
}

itkTsallisMetricTemplate SizeValueType
itkTsallisMetricClass::BuildJointHistogram(const SamplingGeometry & g, const BinMapping & map) const
{
  if (map.parzen && g.numberOfSamples >= (SizeValueType{ 1 } << 32))
  {
    itkExceptionMacro("ParzenWindow histograms hold at most 2^32 - 1 samples, and the sampling has "
                      << g.numberOfSamples << ": sample fewer points (a sampled point set or a shrunk level).");
  }
  const SizeValueType        cells = map.fixedBins * map.movingBins;
  std::vector<HistogramSums> units(g.numberOfWorkUnits);
  const bool                 simd = m_UseSIMD && g.fast && IsSIMDAvailable();
  const FixedBinSource       source = this->ChooseFixedBins(g, map);
  m_UsedSIMD = false;
  this->ParallelizeWorkUnits(g, [&](ThreadIdType w) {
    HistogramSums & unit = units[w];
    unit.counts.assign(cells, 0);
    if (g.fast && !map.parzen)
    {
      CountNearestBinFast(g, w, map, source, unit.counts.data(), unit.sums.validPoints, simd, unit.usedSIMD);
      return;
    }
    if (g.fast)
    {
      AddParzenWindowFast(g, w, map, source, unit.counts.data(), unit.sums.validPoints, simd, unit.usedSIMD);
      return;
    }
    auto visitor = [&](double f, double m) {
      const SizeValueType a = map.FixedBin(f);
      if (map.parzen)
      {
        AddParzenWindow(map, a, m, unit.counts.data());
      }
      else
      {
        ++unit.counts[a * map.movingBins + map.MovingBin(m)];
      }
      return 0.0;
    };
    this->VisitSamples(g, w, false, visitor, unit.sums);
  });

  // Reduction in work-unit order (integer counts, also the fixed-point Parzen weights: exact for any number of work
  // units).
  SizeValueType              validPoints = 0;
  std::vector<std::uint64_t> counts(cells, 0);
  for (const auto & unit : units)
  {
    m_UsedSIMD = m_UsedSIMD || unit.usedSIMD;
    validPoints += unit.sums.validPoints;
    for (SizeValueType i = 0; i < cells; ++i)
    {
      counts[i] += unit.counts[i];
    }
  }
  m_Measures.Reset(map.fixedBins, map.movingBins);
  std::vector<double> & joint = m_Measures.GetModifiableJointHistogram();
  const double          scale = map.parzen ? 1.0 / static_cast<double>(ParzenUnit) : 1.0;
  for (SizeValueType i = 0; i < cells; ++i)
  {
    joint[i] = static_cast<double>(counts[i]) * scale;
  }
  return validPoints;
}

itkTsallisMetricTemplate void
itkTsallisMetricClass::ComputeDerivative(const SamplingGeometry & g, const BinMapping & map,
                                         DerivativeType & derivative) const
{
  // dF/dmu = (1/N) sum_x sum_b dF/dp(a_x, b) dbeta/dm grad m . dT/dmu.
  std::vector<double> gradientWeights(m_Measures.GetJointHistogram().size(), 0.0);
  this->ComputeSimilarityGradient(gradientWeights);
  const double              factor = map.movingScale * (1.0 / m_Measures.GetTotalWeight());
  std::vector<GradientSums> sums(g.numberOfWorkUnits);
  const SizeValueType       derivativeSize = g.fast ? 0 : this->GetNumberOfParameters();
  this->ParallelizeWorkUnits(g, [&](ThreadIdType w) {
    sums[w].derivative.assign(derivativeSize, 0.0);
    auto visitor = [&](double f, double m) {
      const SizeValueType a = map.FixedBin(f);
      SizeValueType       first;
      double              t;
      map.ParzenBin(m, first, t);
      double w4[4];
      double dw[4];
      TsallisMetricDetail::CubicBSplineWeights(t, w4, dw);
      const double * G = gradientWeights.data() + a * map.movingBins + first;
      return factor * (G[0] * dw[0] + G[1] * dw[1] + G[2] * dw[2] + G[3] * dw[3]);
    };
    this->VisitSamples(g, w, true, visitor, sums[w]);
  });
  this->AssembleDerivative(g, sums, derivative);
}

itkTsallisMetricTemplate double
itkTsallisMetricClass::Evaluate(DerivativeType * derivative) const
{
  this->VerifyInputsSet();
  const bool parzen = m_HistogramEstimation == HistogramEstimationEnum::ParzenWindow;
  if (derivative && !parzen)
  {
    itkExceptionMacro("The derivative needs HistogramEstimation::ParzenWindow: with NearestBin (the paper's "
                      "estimate, for value-only optimisers such as HillClimbingOptimizerv4) the value is piecewise "
                      "constant in the transform parameters and has no useful derivative.");
  }
  this->VerifyInitialized();

  SamplingGeometry g;
  this->PrepareSampling(g, derivative != nullptr);
  BinMapping map;
  map.parzen = parzen;
  map.fixedBins = m_NumberOfHistogramBins;
  map.movingBins = GetNumberOfMovingHistogramBins();
  map.lastBin = static_cast<IndexValueType>(m_NumberOfHistogramBins - 1);
  map.fixedMinimum = this->GetFixedIntensityMinimum();
  map.fixedScale = static_cast<double>(m_NumberOfHistogramBins) / (this->GetFixedIntensityMaximum() - map.fixedMinimum);
  map.movingMinimum = this->GetMovingIntensityMinimum();
  map.movingScale =
    static_cast<double>(m_NumberOfHistogramBins) / (this->GetMovingIntensityMaximum() - map.movingMinimum);

  // The histogram, its entropies (the total weight is the number of samples: B-spline weights sum to one), F.
  const SizeValueType validPoints = BuildJointHistogram(g, map);
  m_ParzenHistogram = parzen;
  this->m_NumberOfValidPoints = validPoints;
  this->ThrowIfNoOverlap(g, validPoints);
  m_Measures.Update(static_cast<double>(validPoints), m_EntropicIndex);
  const double similarity = this->ComputeSimilarity();
  this->m_Value = -similarity;
  if (derivative)
  {
    ComputeDerivative(g, map, *derivative);
  }
  return similarity;
}

itkTsallisMetricTemplate typename itkTsallisMetricClass::MeasureType
itkTsallisMetricClass::GetValue() const
{
  return static_cast<MeasureType>(-this->Evaluate(nullptr));
}

itkTsallisMetricTemplate void
itkTsallisMetricClass::GetDerivative(DerivativeType & derivative) const
{
  MeasureType value;
  this->GetValueAndDerivative(value, derivative);
}

itkTsallisMetricTemplate void
itkTsallisMetricClass::GetValueAndDerivative(MeasureType & value, DerivativeType & derivative) const
{
  value = static_cast<MeasureType>(-this->Evaluate(&derivative));
}

itkTsallisMetricTemplate void
itkTsallisMetricClass::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "EntropicIndex: " << m_EntropicIndex << std::endl;
  os << indent << "NumberOfHistogramBins: " << m_NumberOfHistogramBins << std::endl;
  os << indent << "HistogramEstimation: " << m_HistogramEstimation << std::endl;
  os << indent << "UseSIMD: " << m_UseSIMD << std::endl;
  os << indent << "UsedSIMD: " << m_UsedSIMD << std::endl;
  os << indent << "TotalWeight: " << m_Measures.GetTotalWeight() << std::endl;
  os << indent << "FixedEntropy: " << m_Measures.GetFixedEntropy() << std::endl;
  os << indent << "MovingEntropy: " << m_Measures.GetMovingEntropy() << std::endl;
  os << indent << "JointEntropy: " << m_Measures.GetJointEntropy() << std::endl;
  os << indent << "ParzenHistogram: " << m_ParzenHistogram << std::endl;
  os << indent << "JointHistogram size: " << m_Measures.GetJointHistogram().size() << std::endl;
}

#undef itkTsallisMetricTemplate
#undef itkTsallisMetricClass

} // end namespace itk

#endif
