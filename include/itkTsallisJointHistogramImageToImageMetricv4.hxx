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

#include "itkCompositeTransform.h"
#include "itkIdentityTransform.h"
#include "itkLinearInterpolateImageFunction.h"
#include "itkMatrixOffsetTransformBase.h"
#include "itkTranslationTransform.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <exception>
#include <utility>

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

/** Per-evaluation description of the sampling geometry (index spaces, buffers, the affine index map). */
itkTsallisMetricTemplate struct itkTsallisMetricClass::Geometry
{
  static constexpr unsigned int D = VirtualImageDimension;

  // Virtual domain (dense sampling): region start and size; rows are all index lines along axis 0.
  IndexValueType regionStart[D];
  SizeValueType  regionSize[D];
  SizeValueType  numberOfRows;

  // Fixed buffer (fast path). When fixedAligned, virtual index == fixed index; otherwise the fixed continuous
  // index (relative to the buffered region) is KF * virtualIndex + kf0 and the fixed value is interpolated.
  const FixedImagePixelType * fixedBuffer;
  IndexValueType              fixedStart[D];
  IndexValueType              fixedSize[D];
  OffsetValueType             fixedStride[D];
  bool                        fixedAligned;
  double                      KF[D][D];
  double                      kf0[D];

  // Moving buffer, addressed relative to its buffered region.
  const MovingImagePixelType * movingBuffer;
  IndexValueType               movingStart[D];
  IndexValueType               movingSize[D];
  OffsetValueType              movingStride[D];
  double                       movingPhysicalToIndex[D][D]; // continuous index = P (x - origin)
  double                       movingOrigin[D];

  // Fast path: moving continuous index (relative to the buffered region) = K * virtualIndex + k0.
  double K[D][D];
  double k0[D];

  /** First sample of a row (all index lines along axis 0): its virtual index, its moving and fixed continuous
   * indices; returns the row's first fixed pixel when the grids are aligned. */
  const FixedImagePixelType *
  StartRow(SizeValueType row, double * index, double * movingStart, double * fixedRowStart) const
  {
    OffsetValueType fixedOffset = (regionStart[0] - fixedStart[0]) * fixedStride[0];
    SizeValueType   r = row;
    index[0] = static_cast<double>(regionStart[0]);
    for (unsigned int d = 1; d < D; ++d)
    {
      const IndexValueType i = regionStart[d] + static_cast<IndexValueType>(r % regionSize[d]);
      r /= regionSize[d];
      index[d] = static_cast<double>(i);
      fixedOffset += (i - fixedStart[d]) * fixedStride[d];
    }
    for (unsigned int k = 0; k < D; ++k)
    {
      double c = k0[k];
      double cf = kf0[k];
      for (unsigned int j = 0; j < D; ++j)
      {
        c += K[k][j] * index[j];
        cf += KF[k][j] * index[j];
      }
      movingStart[k] = c;
      fixedRowStart[k] = cf;
    }
    return fixedAligned ? fixedBuffer + fixedOffset : fixedBuffer;
  }

  /** Fixed value of sample x of a row: read when the grids are aligned, interpolated otherwise (false outside). */
  bool
  FixedValue(const FixedImagePixelType * fixedRow, const double * fixedRowStart, double x, double & value) const;
};

/** Per-work-unit partial results. */
itkTsallisMetricTemplate struct itkTsallisMetricClass::WorkUnitAccumulator
{
  static constexpr unsigned int D = VirtualImageDimension;
  std::vector<std::uint64_t>    counts;  // NearestBin histogram
  std::vector<double>           weights; // ParzenWindow histogram
  SizeValueType                 validPoints{ 0 };
  double                        A[D]{};     // sum s * dm/dci_k             (fast path)
  double                        B[D][D]{};  // sum s * dm/dci_k * index_j  (fast path)
  std::vector<double>           derivative; // general path
};

namespace TsallisMetricDetail
{
/** Interpolates the moving image (multilinear, edge-clamped like ITK's LinearInterpolateImageFunction) at a
 * continuous index relative to the buffered region. Returns false outside [-0.5, size - 0.5). When gradient is
 * not null it receives d value / d continuous index, zero along an axis where the index was clamped. */
template <unsigned int D, typename TPixel>
inline bool
InterpolateMoving(const TPixel * buffer, const IndexValueType * size, const OffsetValueType * stride,
                  const double * continuousIndex, double & value, double * gradient)
{
  double          frac[D];
  OffsetValueType neighbour[D];
  bool            active[D];
  OffsetValueType offset = 0;
  for (unsigned int d = 0; d < D; ++d)
  {
    double       c = continuousIndex[d];
    const double upper = static_cast<double>(size[d] - 1);
    if (!(c >= -0.5 && c < upper + 0.5))
    {
      return false;
    }
    active[d] = true;
    if (c < 0.0)
    {
      c = 0.0;
      active[d] = false;
    }
    else if (c > upper)
    {
      c = upper;
      active[d] = false;
    }
    IndexValueType base = static_cast<IndexValueType>(c);
    if (size[d] < 2)
    {
      base = 0;
      neighbour[d] = 0;
      active[d] = false;
    }
    else
    {
      if (base > size[d] - 2)
      {
        base = size[d] - 2;
      }
      neighbour[d] = stride[d];
    }
    frac[d] = c - static_cast<double>(base);
    offset += base * stride[d];
  }

  constexpr unsigned int numberOfCorners = 1u << D;
  double                 corner[numberOfCorners];
  for (unsigned int k = 0; k < numberOfCorners; ++k)
  {
    OffsetValueType o = offset;
    for (unsigned int d = 0; d < D; ++d)
    {
      if (k & (1u << d))
      {
        o += neighbour[d];
      }
    }
    corner[k] = static_cast<double>(buffer[o]);
  }

  if (gradient)
  {
    for (unsigned int g = 0; g < D; ++g)
    {
      double sum = 0.0;
      if (active[g])
      {
        for (unsigned int k = 0; k < numberOfCorners; ++k)
        {
          double w = (k & (1u << g)) ? 1.0 : -1.0;
          for (unsigned int d = 0; d < D; ++d)
          {
            if (d != g)
            {
              w *= (k & (1u << d)) ? frac[d] : 1.0 - frac[d];
            }
          }
          sum += w * corner[k];
        }
      }
      gradient[g] = sum;
    }
  }

  // Successive linear interpolation along axis 0, 1, ...
  unsigned int n = numberOfCorners;
  for (unsigned int d = 0; d < D; ++d)
  {
    n >>= 1;
    const double f = frac[d];
    for (unsigned int i = 0; i < n; ++i)
    {
      corner[i] = corner[2 * i] + f * (corner[2 * i + 1] - corner[2 * i]);
    }
  }
  value = corner[0];
  return true;
}

/** The affine map x -> A x + t of a transform that is affine: a MatrixOffsetTransformBase, a TranslationTransform,
 * an IdentityTransform, or a CompositeTransform of these (as ImageRegistrationMethodv4 builds). Returns false for
 * any other transform. */
template <typename T, unsigned int D>
bool
GetAffineMap(const Transform<T, D, D> * transform, double A[D][D], double t[D])
{
  for (unsigned int i = 0; i < D; ++i)
  {
    t[i] = 0.0;
    for (unsigned int j = 0; j < D; ++j)
    {
      A[i][j] = (i == j) ? 1.0 : 0.0;
    }
  }
  if (transform == nullptr)
  {
    return false;
  }
  if (dynamic_cast<const IdentityTransform<T, D> *>(transform))
  {
    return true;
  }
  if (const auto * translation = dynamic_cast<const TranslationTransform<T, D> *>(transform))
  {
    for (unsigned int i = 0; i < D; ++i)
    {
      t[i] = translation->GetOffset()[i];
    }
    return true;
  }
  if (const auto * matrixOffset = dynamic_cast<const MatrixOffsetTransformBase<T, D, D> *>(transform))
  {
    for (unsigned int i = 0; i < D; ++i)
    {
      t[i] = matrixOffset->GetOffset()[i];
      for (unsigned int j = 0; j < D; ++j)
      {
        A[i][j] = matrixOffset->GetMatrix()[i][j];
      }
    }
    return true;
  }
  if (const auto * composite = dynamic_cast<const CompositeTransform<T, D> *>(transform))
  {
    // The last transform added is applied first: T = T_0 o T_1 o ... o T_{n-1}.
    for (SizeValueType n = composite->GetNumberOfTransforms(); n-- > 0;)
    {
      double Ai[D][D];
      double ti[D];
      if (!GetAffineMap<T, D>(composite->GetNthTransformConstPointer(n), Ai, ti))
      {
        return false;
      }
      double newA[D][D];
      double newT[D];
      for (unsigned int i = 0; i < D; ++i)
      {
        newT[i] = ti[i];
        for (unsigned int j = 0; j < D; ++j)
        {
          double sum = 0.0;
          for (unsigned int k = 0; k < D; ++k)
          {
            sum += Ai[i][k] * A[k][j];
          }
          newA[i][j] = sum;
          newT[i] += Ai[i][j] * t[j];
        }
      }
      for (unsigned int i = 0; i < D; ++i)
      {
        t[i] = newT[i];
        for (unsigned int j = 0; j < D; ++j)
        {
          A[i][j] = newA[i][j];
        }
      }
    }
    return true;
  }
  return false;
}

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

itkTsallisMetricTemplate bool
itkTsallisMetricClass::Geometry::FixedValue(const FixedImagePixelType * fixedRow, const double * fixedRowStart,
                                            double x, double & value) const
{
  if (fixedAligned)
  {
    value = static_cast<double>(fixedRow[static_cast<OffsetValueType>(x) * fixedStride[0]]);
    return true;
  }
  double fci[D];
  for (unsigned int k = 0; k < D; ++k)
  {
    fci[k] = fixedRowStart[k] + KF[k][0] * x;
  }
  return TsallisMetricDetail::InterpolateMoving<D>(fixedBuffer, fixedSize, fixedStride, fci, value, nullptr);
}

itkTsallisMetricTemplate
itkTsallisMetricClass::TsallisJointHistogramImageToImageMetricv4()
  : m_MaximumNumberOfWorkUnits(MultiThreaderBase::GetGlobalDefaultNumberOfThreads())
  , m_Threader(MultiThreaderBase::New())
{
  // The metric computes its own moving-image gradient (the exact gradient of the trilinear interpolant); the base
  // class must not build gradient images.
  this->m_UseFixedImageGradientFilter = false;
  this->m_UseMovingImageGradientFilter = false;
}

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

itkTsallisMetricTemplate void
itkTsallisMetricClass::SetMaximumNumberOfWorkUnits(const ThreadIdType number)
{
  const ThreadIdType n = std::max<ThreadIdType>(1, number);
  if (n != m_MaximumNumberOfWorkUnits)
  {
    m_MaximumNumberOfWorkUnits = n;
    this->Modified();
  }
}

itkTsallisMetricTemplate ThreadIdType
itkTsallisMetricClass::GetMaximumNumberOfWorkUnits() const
{
  return m_MaximumNumberOfWorkUnits;
}

itkTsallisMetricTemplate ThreadIdType
itkTsallisMetricClass::GetNumberOfWorkUnitsUsed() const
{
  return m_NumberOfWorkUnitsUsed;
}

itkTsallisMetricTemplate void
itkTsallisMetricClass::ComputeIntensityRange(const ImageBase<FixedImageDimension> * image, const void * buffer,
                                             bool isFixed, double & minimum, double & maximum) const
{
  const char *        name = isFixed ? "fixed" : "moving";
  const SizeValueType n = image->GetBufferedRegion().GetNumberOfPixels();
  if (n == 0 || buffer == nullptr)
  {
    itkExceptionMacro("The " << name << " image is empty (its buffered region has no pixels).");
  }
  auto scan = [&](auto * pixels) {
    double lo = static_cast<double>(pixels[0]);
    double hi = lo;
    for (SizeValueType i = 0; i < n; ++i)
    {
      const double v = static_cast<double>(pixels[i]);
      if (!std::isfinite(v))
      {
        itkExceptionMacro("The " << name << " image contains a NaN or infinite intensity (at index "
                                 << image->ComputeIndex(static_cast<OffsetValueType>(i))
                                 << "); the joint histogram is undefined.");
      }
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    minimum = lo;
    maximum = hi;
  };
  if (isFixed)
  {
    scan(static_cast<const FixedImagePixelType *>(buffer));
  }
  else
  {
    scan(static_cast<const MovingImagePixelType *>(buffer));
  }
  if (!(maximum > minimum))
  {
    itkExceptionMacro("The " << name << " image is constant (every voxel is " << minimum
                             << "): its entropy is zero, so information measures, and NMI in particular, are "
                                "undefined and cannot drive a registration.");
  }
}

itkTsallisMetricTemplate void
itkTsallisMetricClass::Initialize()
{
  Superclass::Initialize();

  using LinearInterpolatorType =
    LinearInterpolateImageFunction<MovingImageType, typename Superclass::CoordinateRepresentationType>;
  if (dynamic_cast<const LinearInterpolatorType *>(this->m_MovingInterpolator.GetPointer()) == nullptr)
  {
    itkExceptionMacro("This metric samples the moving image by trilinear interpolation (the paper's choice, with an "
                      "exact gradient); set a LinearInterpolateImageFunction as moving interpolator, not a "
                      << this->m_MovingInterpolator->GetNameOfClass() << '.');
  }
  ComputeIntensityRange(this->m_FixedImage.GetPointer(),
                        this->m_FixedImage->GetBufferPointer(),
                        true,
                        m_FixedIntensityMinimum,
                        m_FixedIntensityMaximum);
  // The fixed bin of every fixed voxel, used by the nearest-bin fast path when the virtual grid is the fixed grid.
  m_FixedBins.clear();
  if (m_NumberOfHistogramBins <= 65536)
  {
    const SizeValueType         n = this->m_FixedImage->GetBufferedRegion().GetNumberOfPixels();
    const FixedImagePixelType * pixels = this->m_FixedImage->GetBufferPointer();
    const double                scale =
      static_cast<double>(m_NumberOfHistogramBins) / (m_FixedIntensityMaximum - m_FixedIntensityMinimum);
    const auto lastBin = static_cast<IndexValueType>(m_NumberOfHistogramBins - 1);
    m_FixedBins.resize(n);
    m_FixedBinsNumberOfBins = m_NumberOfHistogramBins;
    for (SizeValueType i = 0; i < n; ++i)
    {
      const auto a = static_cast<IndexValueType>((static_cast<double>(pixels[i]) - m_FixedIntensityMinimum) * scale);
      m_FixedBins[i] = static_cast<std::uint16_t>(std::min(std::max<IndexValueType>(a, 0), lastBin));
    }
  }
  ComputeIntensityRange(this->m_MovingImage.GetPointer(),
                        this->m_MovingImage->GetBufferPointer(),
                        false,
                        m_MovingIntensityMinimum,
                        m_MovingIntensityMaximum);
}

itkTsallisMetricTemplate bool
itkTsallisMetricClass::CanUseFastPath() const
{
  constexpr unsigned int D = VirtualImageDimension;
  if (this->m_UseSampledPointSet || this->m_FixedImageMask || this->m_MovingImageMask)
  {
    return false;
  }
  double A[D][D];
  double t[D];
  if (!TsallisMetricDetail::GetAffineMap<TInternalComputationValueType, D>(this->m_MovingTransform.GetPointer(), A, t))
  {
    return false;
  }
  if (!TsallisMetricDetail::GetAffineMap<TInternalComputationValueType, D>(this->m_FixedTransform.GetPointer(), A, t))
  {
    return false;
  }
  // Fixed values off the fixed grid are interpolated linearly, as the default fixed interpolator does.
  using FixedLinearInterpolatorType =
    LinearInterpolateImageFunction<FixedImageType, typename Superclass::CoordinateRepresentationType>;
  return dynamic_cast<const FixedLinearInterpolatorType *>(this->m_FixedInterpolator.GetPointer()) != nullptr ||
         IsFixedGridAligned();
}

itkTsallisMetricTemplate bool
itkTsallisMetricClass::IsFixedGridAligned() const
{
  constexpr unsigned int D = VirtualImageDimension;
  double                 A[D][D];
  double                 t[D];
  if (!TsallisMetricDetail::GetAffineMap<TInternalComputationValueType, D>(this->m_FixedTransform.GetPointer(), A, t))
  {
    return false;
  }
  const VirtualImageType * virtualImage = this->m_VirtualImage.GetPointer();
  const FixedImageType *   fixedImage = this->m_FixedImage.GetPointer();
  for (unsigned int i = 0; i < D; ++i)
  {
    if (t[i] != 0.0 || virtualImage->GetOrigin()[i] != fixedImage->GetOrigin()[i] ||
        virtualImage->GetSpacing()[i] != fixedImage->GetSpacing()[i])
    {
      return false;
    }
    for (unsigned int j = 0; j < D; ++j)
    {
      if (A[i][j] != (i == j ? 1.0 : 0.0) || virtualImage->GetDirection()[i][j] != fixedImage->GetDirection()[i][j])
      {
        return false;
      }
    }
  }
  return fixedImage->GetBufferedRegion().IsInside(this->GetVirtualRegion());
}

itkTsallisMetricTemplate template <typename TFunction>
void
itkTsallisMetricClass::ParallelizeWorkUnits(ThreadIdType numberOfWorkUnits, TFunction && function) const
{
  if (numberOfWorkUnits <= 1)
  {
    function(0);
    return;
  }
  std::vector<std::exception_ptr> errors(numberOfWorkUnits);
  struct Trampoline
  {
    static ITK_THREAD_RETURN_FUNCTION_CALL_CONVENTION
    Run(void * arg)
    {
      auto * info = static_cast<MultiThreaderBase::WorkUnitInfo *>(arg);
      auto * pair = static_cast<std::pair<TFunction *, std::vector<std::exception_ptr> *> *>(info->UserData);
      try
      {
        (*pair->first)(info->WorkUnitID);
      }
      catch (...)
      {
        (*pair->second)[info->WorkUnitID] = std::current_exception();
      }
      return ITK_THREAD_RETURN_DEFAULT_VALUE;
    }
  };
  std::pair<TFunction *, std::vector<std::exception_ptr> *> userData(&function, &errors);
  m_Threader->SetNumberOfWorkUnits(numberOfWorkUnits);
  m_Threader->SetSingleMethod(&Trampoline::Run, &userData);
  m_Threader->SingleMethodExecute();
  for (auto & e : errors)
  {
    if (e)
    {
      std::rethrow_exception(e);
    }
  }
}

itkTsallisMetricTemplate template <typename TVisitor>
void
itkTsallisMetricClass::VisitSamplesFast(const Geometry & g, ThreadIdType workUnit, ThreadIdType numberOfWorkUnits,
                                        bool needGradient, TVisitor & visitor) const
{
  constexpr unsigned int D = VirtualImageDimension;
  const SizeValueType    rowBegin = g.numberOfRows * workUnit / numberOfWorkUnits;
  const SizeValueType    rowEnd = g.numberOfRows * (workUnit + 1) / numberOfWorkUnits;
  const SizeValueType    nx = g.regionSize[0];
  WorkUnitAccumulator &  acc = visitor.accumulator;

  for (SizeValueType row = rowBegin; row < rowEnd; ++row)
  {
    double                      index[D];
    double                      rowStart[D];
    double                      fixedRowStart[D];
    const FixedImagePixelType * fixedRow = g.StartRow(row, index, rowStart, fixedRowStart);
    for (SizeValueType x = 0; x < nx; ++x)
    {
      double       ci[D];
      const double dx = static_cast<double>(x);
      double       fixedValue;
      if (!g.FixedValue(fixedRow, fixedRowStart, dx, fixedValue))
      {
        continue;
      }
      for (unsigned int k = 0; k < D; ++k)
      {
        ci[k] = rowStart[k] + g.K[k][0] * dx;
      }
      double movingValue;
      double gradient[D];
      if (!TsallisMetricDetail::InterpolateMoving<D>(
            g.movingBuffer, g.movingSize, g.movingStride, ci, movingValue, needGradient ? gradient : nullptr))
      {
        continue;
      }
      ++acc.validPoints;
      const double s = visitor(fixedValue, movingValue);
      if (needGradient && s != 0.0)
      {
        index[0] = static_cast<double>(g.regionStart[0]) + dx;
        for (unsigned int k = 0; k < D; ++k)
        {
          const double sg = s * gradient[k];
          acc.A[k] += sg;
          for (unsigned int j = 0; j < D; ++j)
          {
            acc.B[k][j] += sg * index[j];
          }
        }
      }
    }
  }
}

itkTsallisMetricTemplate template <bool VMoments>
void
itkTsallisMetricClass::AccumulateNearestBinFast(const Geometry & g, ThreadIdType workUnit,
                                                ThreadIdType numberOfWorkUnits, double fixedOrigin, double fixedScale,
                                                double movingOrigin, double movingScale, std::uint64_t * counts,
                                                SampleMoments * moments, SizeValueType & validPoints) const
{
  // The paper's estimate on the fast path: trilinear value, one bin pair per sample (or, with VMoments, the sums
  // of SampleMoments, measured from fixedOrigin and movingOrigin). Specialised for speed: the corner offsets are
  // fixed per evaluation and each row is clipped to the x range that maps inside the moving image before the
  // (still exact) per-sample test.
  constexpr unsigned int D = VirtualImageDimension;
  constexpr unsigned int C = 1u << D;
  OffsetValueType        corner[C];
  for (unsigned int k = 0; k < C; ++k)
  {
    corner[k] = 0;
    for (unsigned int d = 0; d < D; ++d)
    {
      if (((k >> d) & 1u) && g.movingSize[d] > 1)
      {
        corner[k] += g.movingStride[d];
      }
    }
  }
  double         upper[D];
  double         limit[D];
  IndexValueType maxBase[D];
  for (unsigned int d = 0; d < D; ++d)
  {
    upper[d] = static_cast<double>(g.movingSize[d] - 1);
    limit[d] = static_cast<double>(g.movingSize[d]) - 0.5;
    maxBase[d] = std::max<IndexValueType>(g.movingSize[d] - 2, 0);
  }
  const auto                   bins = static_cast<IndexValueType>(m_NumberOfHistogramBins);
  const IndexValueType         lastBin = bins - 1;
  const SizeValueType          rowBegin = g.numberOfRows * workUnit / numberOfWorkUnits;
  const SizeValueType          rowEnd = g.numberOfRows * (workUnit + 1) / numberOfWorkUnits;
  const auto                   nx = static_cast<IndexValueType>(g.regionSize[0]);
  const MovingImagePixelType * buffer = g.movingBuffer;
  SizeValueType                valid = 0;
  // 32-bit counts keep the histogram in the first-level cache; they are added to the 64-bit totals before they
  // could overflow (every chunk of rows holds fewer than 2^32 samples).
  std::vector<std::uint32_t> local(VMoments ? 0 : static_cast<SizeValueType>(bins * bins), 0);
  const SizeValueType        rowsPerChunk =
    std::max<SizeValueType>(1, (SizeValueType{ 1 } << 31) / std::max<SizeValueType>(1, g.regionSize[0]));
  auto flush = [&]() {
    if constexpr (!VMoments)
    {
      for (SizeValueType i = 0; i < local.size(); ++i)
      {
        counts[i] += local[i];
        local[i] = 0;
      }
    }
  };
  SampleMoments sums;
  auto          addMoments = [&](double f, double m) { sums.Add(f - fixedOrigin, m - movingOrigin); };
  bool          movingAtLeastTwo = true;
  for (unsigned int d = 0; d < D; ++d)
  {
    movingAtLeastTwo = movingAtLeastTwo && g.movingSize[d] > 1;
  }
  // Interior samples read the fixed bins precomputed by Initialize() (or, for moments, the fixed values) directly
  // when the virtual grid is the fixed grid.
  const bool useFixedBins =
    g.fixedAligned && (VMoments || (!m_FixedBins.empty() && m_FixedBinsNumberOfBins == m_NumberOfHistogramBins));

  for (SizeValueType row = rowBegin; row < rowEnd; ++row)
  {
    if ((row - rowBegin) % rowsPerChunk == rowsPerChunk - 1)
    {
      flush();
    }
    double                      index[D];
    double                      rowStart[D];
    double                      fixedRowStart[D];
    double                      step[D];
    const FixedImagePixelType * fixedRow = g.StartRow(row, index, rowStart, fixedRowStart);
    const std::uint16_t *       fixedBinRow =
      useFixedBins && !VMoments ? m_FixedBins.data() + (fixedRow - g.fixedBuffer) : nullptr;
    double xLow = 0.0;
    double xHigh = static_cast<double>(nx - 1);
    // Clip the row to the x range where c(x) = c + step x lies in [-0.5, lim).
    auto clip = [&](double c, double st, double lim) {
      if (st == 0.0)
      {
        if (!(c >= -0.5 && c < lim))
        {
          xHigh = -1.0;
        }
        return;
      }
      double t0 = (-0.5 - c) / st;
      double t1 = (lim - c) / st;
      if (t0 > t1)
      {
        std::swap(t0, t1);
      }
      xLow = std::max(xLow, t0);
      xHigh = std::min(xHigh, t1);
    };
    for (unsigned int k = 0; k < D; ++k)
    {
      step[k] = g.K[k][0];
      clip(rowStart[k], step[k], limit[k]);
      if (!g.fixedAligned)
      {
        clip(fixedRowStart[k], g.KF[k][0], static_cast<double>(g.fixedSize[k]) - 0.5);
      }
    }
    if (xHigh < xLow)
    {
      continue;
    }
    // Widen by one sample on each side; the exact test below decides.
    const IndexValueType xBegin = std::max<IndexValueType>(0, static_cast<IndexValueType>(std::ceil(xLow)) - 1);
    const IndexValueType xEnd = std::min<IndexValueType>(nx, static_cast<IndexValueType>(std::floor(xHigh)) + 2);

    auto lerp = [&](const double * frac, OffsetValueType offset) {
      double v[C];
      for (unsigned int k = 0; k < C; ++k)
      {
        v[k] = static_cast<double>(buffer[offset + corner[k]]);
      }
      unsigned int n = C;
      for (unsigned int d = 0; d < D; ++d)
      {
        n >>= 1;
        for (unsigned int i = 0; i < n; ++i)
        {
          v[i] = v[2 * i] + frac[d] * (v[2 * i + 1] - v[2 * i]);
        }
      }
      return v[0];
    };
    auto count = [&](IndexValueType a, double m) {
      auto b = static_cast<IndexValueType>((m - movingOrigin) * movingScale);
      b = std::min(std::max<IndexValueType>(b, 0), lastBin);
      ++local[a * bins + b];
      ++valid;
    };
    // Any sample: exact overlap test, edge clamping, fixed value read or interpolated.
    auto exactSample = [&](IndexValueType x) {
      const double    dx = static_cast<double>(x);
      double          frac[D];
      OffsetValueType offset = 0;
      bool            inside = true;
      for (unsigned int d = 0; d < D; ++d)
      {
        double c = rowStart[d] + step[d] * dx;
        inside = inside && (c >= -0.5 && c < limit[d]);
        c = std::min(std::max(c, 0.0), upper[d]);
        const IndexValueType base = std::min(static_cast<IndexValueType>(c), maxBase[d]);
        frac[d] = c - static_cast<double>(base);
        offset += base * g.movingStride[d];
      }
      if (!inside)
      {
        return;
      }
      if constexpr (VMoments)
      {
        double fixedValue;
        if (!g.FixedValue(fixedRow, fixedRowStart, dx, fixedValue))
        {
          return;
        }
        addMoments(fixedValue, lerp(frac, offset));
        ++valid;
      }
      else
      {
        IndexValueType a;
        if (useFixedBins)
        {
          a = fixedBinRow[x * g.fixedStride[0]];
        }
        else
        {
          double fixedValue;
          if (!g.FixedValue(fixedRow, fixedRowStart, dx, fixedValue))
          {
            return;
          }
          a = std::min(
            std::max<IndexValueType>(static_cast<IndexValueType>((fixedValue - fixedOrigin) * fixedScale), 0), lastBin);
        }
        count(a, lerp(frac, offset));
      }
    };
    // Interior samples (0 <= c < size - 1 along every axis, fixed bins precomputed) need no test and no clamping.
    // Floating-point evaluation of c(x) = c0 + step x is monotone in x, so checking the two ends of the interior
    // range is enough.
    auto interior = [&](IndexValueType x) {
      const double dx = static_cast<double>(x);
      for (unsigned int d = 0; d < D; ++d)
      {
        const double c = rowStart[d] + step[d] * dx;
        if (!(c >= 0.0 && c < upper[d]))
        {
          return false;
        }
      }
      return true;
    };
    IndexValueType innerBegin = xEnd;
    IndexValueType innerEnd = xEnd;
    if (useFixedBins && movingAtLeastTwo)
    {
      double iLow = static_cast<double>(xBegin);
      double iHigh = static_cast<double>(xEnd - 1);
      for (unsigned int d = 0; d < D && iHigh >= iLow; ++d)
      {
        if (step[d] == 0.0)
        {
          if (!(rowStart[d] >= 0.0 && rowStart[d] < upper[d]))
          {
            iHigh = iLow - 1.0;
          }
          continue;
        }
        double t0 = (0.0 - rowStart[d]) / step[d];
        double t1 = (upper[d] - rowStart[d]) / step[d];
        if (t0 > t1)
        {
          std::swap(t0, t1);
        }
        iLow = std::max(iLow, t0);
        iHigh = std::min(iHigh, t1);
      }
      if (iHigh >= iLow)
      {
        innerBegin = std::max(xBegin, static_cast<IndexValueType>(std::ceil(iLow)));
        innerEnd = std::min(xEnd, static_cast<IndexValueType>(std::floor(iHigh)) + 1);
        while (innerBegin < innerEnd && !interior(innerBegin))
        {
          ++innerBegin;
        }
        while (innerEnd > innerBegin && !interior(innerEnd - 1))
        {
          --innerEnd;
        }
      }
      if (innerBegin >= innerEnd)
      {
        innerBegin = innerEnd = xEnd;
      }
    }
    for (IndexValueType x = xBegin; x < innerBegin; ++x)
    {
      exactSample(x);
    }
    for (IndexValueType x = innerBegin; x < innerEnd; ++x)
    {
      const double    dx = static_cast<double>(x);
      double          frac[D];
      OffsetValueType offset = 0;
      for (unsigned int d = 0; d < D; ++d)
      {
        const double         c = rowStart[d] + step[d] * dx;
        const IndexValueType base = static_cast<IndexValueType>(c);
        frac[d] = c - static_cast<double>(base);
        offset += base * g.movingStride[d];
      }
      if constexpr (VMoments)
      {
        addMoments(static_cast<double>(fixedRow[x * g.fixedStride[0]]), lerp(frac, offset));
      }
      else
      {
        count(fixedBinRow[x * g.fixedStride[0]], lerp(frac, offset));
      }
    }
    if constexpr (VMoments)
    {
      valid += static_cast<SizeValueType>(innerEnd - innerBegin);
    }
    for (IndexValueType x = innerEnd; x < xEnd; ++x)
    {
      exactSample(x);
    }
  }
  flush();
  if constexpr (VMoments)
  {
    *moments = sums;
  }
  validPoints += valid;
}

itkTsallisMetricTemplate template <typename TVisitor>
void
itkTsallisMetricClass::VisitSamplesGeneric(const Geometry & g, ThreadIdType workUnit, ThreadIdType numberOfWorkUnits,
                                           bool needGradient, TVisitor & visitor) const
{
  constexpr unsigned int       D = VirtualImageDimension;
  WorkUnitAccumulator &        acc = visitor.accumulator;
  const NumberOfParametersType numberOfLocalParameters = this->GetNumberOfLocalParameters();
  const bool                   localSupport =
    this->m_MovingTransform->GetTransformCategory() == MovingTransformType::TransformCategoryEnum::DisplacementField;
  JacobianType jacobian(D, numberOfLocalParameters);

  auto processPoint = [&](const VirtualPointType & virtualPoint, const VirtualIndexType * virtualIndex) {
    FixedImagePointType mappedFixedPoint;
    FixedImagePixelType fixedValue;
    if (!this->TransformAndEvaluateFixedPoint(virtualPoint, mappedFixedPoint, fixedValue))
    {
      return;
    }
    const MovingImagePointType mappedMovingPoint = this->m_MovingTransform->TransformPoint(virtualPoint);
    if (this->m_MovingImageMask && !this->m_MovingImageMask->IsInsideInWorldSpace(mappedMovingPoint))
    {
      return;
    }
    double ci[D];
    for (unsigned int k = 0; k < D; ++k)
    {
      double c = 0.0;
      for (unsigned int j = 0; j < D; ++j)
      {
        c += g.movingPhysicalToIndex[k][j] * (mappedMovingPoint[j] - g.movingOrigin[j]);
      }
      ci[k] = c - static_cast<double>(g.movingStart[k]);
    }
    double movingValue;
    double gradient[D];
    if (!TsallisMetricDetail::InterpolateMoving<D>(
          g.movingBuffer, g.movingSize, g.movingStride, ci, movingValue, needGradient ? gradient : nullptr))
    {
      return;
    }
    ++acc.validPoints;
    const double s = visitor(static_cast<double>(fixedValue), movingValue);
    if (!needGradient || s == 0.0)
    {
      return;
    }
    // d m / d x (physical) = P^T d m / d ci
    double physicalGradient[D];
    for (unsigned int j = 0; j < D; ++j)
    {
      double v = 0.0;
      for (unsigned int k = 0; k < D; ++k)
      {
        v += g.movingPhysicalToIndex[k][j] * gradient[k];
      }
      physicalGradient[j] = s * v;
    }
    this->m_MovingTransform->ComputeJacobianWithRespectToParameters(virtualPoint, jacobian);
    OffsetValueType offset = 0;
    if (localSupport)
    {
      VirtualIndexType index;
      if (virtualIndex)
      {
        index = *virtualIndex;
      }
      else
      {
        this->m_VirtualImage->TransformPhysicalPointToIndex(virtualPoint, index);
      }
      offset = this->ComputeParameterOffsetFromVirtualIndex(index, numberOfLocalParameters);
    }
    for (NumberOfParametersType p = 0; p < numberOfLocalParameters; ++p)
    {
      double v = 0.0;
      for (unsigned int k = 0; k < D; ++k)
      {
        v += physicalGradient[k] * jacobian(k, p);
      }
      acc.derivative[offset + p] += v;
    }
  };

  if (this->m_UseSampledPointSet)
  {
    const auto &        points = *this->m_VirtualSampledPointSet->GetPoints();
    const SizeValueType n = points.Size();
    const SizeValueType begin = n * workUnit / numberOfWorkUnits;
    const SizeValueType end = n * (workUnit + 1) / numberOfWorkUnits;
    for (SizeValueType i = begin; i < end; ++i)
    {
      VirtualPointType virtualPoint;
      virtualPoint.CastFrom(points.ElementAt(i));
      processPoint(virtualPoint, nullptr);
    }
    return;
  }

  const SizeValueType rowBegin = g.numberOfRows * workUnit / numberOfWorkUnits;
  const SizeValueType rowEnd = g.numberOfRows * (workUnit + 1) / numberOfWorkUnits;
  for (SizeValueType row = rowBegin; row < rowEnd; ++row)
  {
    VirtualIndexType index;
    SizeValueType    r = row;
    for (unsigned int d = 1; d < D; ++d)
    {
      index[d] = g.regionStart[d] + static_cast<IndexValueType>(r % g.regionSize[d]);
      r /= g.regionSize[d];
    }
    for (SizeValueType x = 0; x < g.regionSize[0]; ++x)
    {
      index[0] = g.regionStart[0] + static_cast<IndexValueType>(x);
      VirtualPointType virtualPoint;
      this->m_VirtualImage->TransformIndexToPhysicalPoint(index, virtualPoint);
      processPoint(virtualPoint, &index);
    }
  }
}

itkTsallisMetricTemplate double
itkTsallisMetricClass::Evaluate(DerivativeType * derivative) const
{
  constexpr unsigned int D = VirtualImageDimension;
  if (!this->m_FixedImage || !this->m_MovingImage || !this->m_MovingTransform || !this->m_VirtualImage)
  {
    itkExceptionMacro("The metric is not initialized: set the fixed and moving images and call Initialize().");
  }
  const bool moments = this->UsesSampleMoments();
  if (derivative && moments)
  {
    itkExceptionMacro("This measure is computed for its value only (use it with a value-only optimiser such as "
                      "HillClimbingOptimizerv4): it has no derivative.");
  }
  const bool parzen = !moments && (m_HistogramEstimation == HistogramEstimationEnum::ParzenWindow);
  if (derivative && !parzen)
  {
    itkExceptionMacro("The derivative needs HistogramEstimation::ParzenWindow: with NearestBin (the paper's "
                      "estimate, for value-only optimisers such as HillClimbingOptimizerv4) the value is piecewise "
                      "constant in the transform parameters and has no useful derivative.");
  }
  if (m_FixedIntensityMaximum <= m_FixedIntensityMinimum || m_MovingIntensityMaximum <= m_MovingIntensityMinimum)
  {
    itkExceptionMacro("Initialize() must be called (successfully) before the metric is evaluated.");
  }

  // Geometry of this evaluation.
  Geometry                  g{};
  const VirtualRegionType & region = this->GetVirtualRegion();
  g.numberOfRows = 1;
  for (unsigned int d = 0; d < D; ++d)
  {
    g.regionStart[d] = region.GetIndex()[d];
    g.regionSize[d] = region.GetSize()[d];
    if (d > 0)
    {
      g.numberOfRows *= g.regionSize[d];
    }
  }
  const MovingImageType * moving = this->m_MovingImage.GetPointer();
  const auto &            movingRegion = moving->GetBufferedRegion();
  const auto &            movingStrides = moving->GetOffsetTable();
  g.movingBuffer = moving->GetBufferPointer();
  for (unsigned int d = 0; d < D; ++d)
  {
    g.movingStart[d] = movingRegion.GetIndex()[d];
    g.movingSize[d] = static_cast<IndexValueType>(movingRegion.GetSize()[d]);
    g.movingStride[d] = movingStrides[d];
    g.movingOrigin[d] = moving->GetOrigin()[d];
    for (unsigned int j = 0; j < D; ++j)
    {
      g.movingPhysicalToIndex[d][j] = moving->GetInverseDirection()[d][j] / moving->GetSpacing()[d];
    }
  }

  const bool fast = CanUseFastPath();
  m_UsedFastPath = fast;
  const NumberOfParametersType numberOfParameters = this->GetNumberOfParameters();
  std::vector<JacobianType>    jacobianAtIndex;
  if (fast)
  {
    const FixedImageType * fixed = this->m_FixedImage.GetPointer();
    g.fixedBuffer = fixed->GetBufferPointer();
    g.fixedAligned = IsFixedGridAligned();
    double fixedPhysicalToIndex[D][D];
    for (unsigned int d = 0; d < D; ++d)
    {
      g.fixedStart[d] = fixed->GetBufferedRegion().GetIndex()[d];
      g.fixedSize[d] = static_cast<IndexValueType>(fixed->GetBufferedRegion().GetSize()[d]);
      g.fixedStride[d] = fixed->GetOffsetTable()[d];
      for (unsigned int j = 0; j < D; ++j)
      {
        fixedPhysicalToIndex[d][j] = fixed->GetInverseDirection()[d][j] / fixed->GetSpacing()[d];
      }
    }
    const VirtualImageType * virtualImage = this->m_VirtualImage.GetPointer();
    // Virtual index -> physical: x = O + V i with V = direction * diag(spacing).
    double V[D][D];
    double O[D];
    for (unsigned int i = 0; i < D; ++i)
    {
      O[i] = virtualImage->GetOrigin()[i];
      for (unsigned int j = 0; j < D; ++j)
      {
        V[i][j] = virtualImage->GetDirection()[i][j] * virtualImage->GetSpacing()[j];
      }
    }
    // Continuous index (relative to a buffer) of an affine map x -> A x + t: K = P A V, k0 = P (A O + t - Ob) - start.
    auto indexMap = [&](const double(&A)[D][D],
                        const double(&t)[D],
                        const double(&P)[D][D],
                        const auto &           origin,
                        const IndexValueType * start,
                        double(&K)[D][D],
                        double(&k0)[D]) {
      for (unsigned int k = 0; k < D; ++k)
      {
        for (unsigned int j = 0; j < D; ++j)
        {
          double sum = 0.0;
          for (unsigned int l = 0; l < D; ++l)
          {
            double av = 0.0;
            for (unsigned int m = 0; m < D; ++m)
            {
              av += A[l][m] * V[m][j];
            }
            sum += P[k][l] * av;
          }
          K[k][j] = sum;
        }
        double sum = 0.0;
        for (unsigned int l = 0; l < D; ++l)
        {
          double ao = t[l] - origin[l];
          for (unsigned int m = 0; m < D; ++m)
          {
            ao += A[l][m] * O[m];
          }
          sum += P[k][l] * ao;
        }
        k0[k] = sum - static_cast<double>(start[k]);
      }
    };
    double A[D][D];
    double t[D];
    TsallisMetricDetail::GetAffineMap<TInternalComputationValueType, D>(this->m_MovingTransform.GetPointer(), A, t);
    indexMap(A, t, g.movingPhysicalToIndex, moving->GetOrigin(), g.movingStart, g.K, g.k0);
    TsallisMetricDetail::GetAffineMap<TInternalComputationValueType, D>(this->m_FixedTransform.GetPointer(), A, t);
    indexMap(A, t, fixedPhysicalToIndex, fixed->GetOrigin(), g.fixedStart, g.KF, g.kf0);
    if (derivative)
    {
      // The Jacobian of an affine map is affine in the point: J(index) = J0 + sum_j index_j Jj.
      jacobianAtIndex.resize(D + 1);
      VirtualIndexType zero;
      zero.Fill(0);
      VirtualPointType p0;
      virtualImage->TransformIndexToPhysicalPoint(zero, p0);
      this->m_MovingTransform->ComputeJacobianWithRespectToParameters(p0, jacobianAtIndex[0]);
      for (unsigned int j = 0; j < D; ++j)
      {
        VirtualIndexType e = zero;
        e[j] = 1;
        VirtualPointType pj;
        virtualImage->TransformIndexToPhysicalPoint(e, pj);
        this->m_MovingTransform->ComputeJacobianWithRespectToParameters(pj, jacobianAtIndex[j + 1]);
        jacobianAtIndex[j + 1] -= jacobianAtIndex[0];
      }
    }
  }

  const SizeValueType numberOfSamples =
    this->m_UseSampledPointSet ? this->m_VirtualSampledPointSet->GetNumberOfPoints() : region.GetNumberOfPixels();
  ThreadIdType        numberOfWorkUnits = m_MaximumNumberOfWorkUnits;
  const SizeValueType units = this->m_UseSampledPointSet ? numberOfSamples : g.numberOfRows;
  if (units < numberOfWorkUnits)
  {
    numberOfWorkUnits = static_cast<ThreadIdType>(std::max<SizeValueType>(1, units));
  }
  m_NumberOfWorkUnitsUsed = numberOfWorkUnits;

  auto throwIfNoOverlap = [&](SizeValueType validPoints) {
    if (validPoints == 0)
    {
      itkExceptionMacro("No sample lies in the overlap of the images: none of the "
                        << numberOfSamples
                        << " virtual-domain samples maps inside the moving image (and the masks, if set) under the "
                           "current transform, so the measure is undefined. Check the initial transform, the "
                           "images' origins and directions, and that the masks are not empty.");
    }
  };

  if (moments)
  {
    // One pass of sums on the same sampling as the histogram, per work unit, added in work-unit order.
    std::vector<WorkUnitAccumulator> accumulators(numberOfWorkUnits);
    std::vector<SampleMoments>       sums(numberOfWorkUnits);
    struct MomentVisitor
    {
      WorkUnitAccumulator & accumulator;
      SampleMoments &       sums;
      double                fixedCentre;
      double                movingCentre;
      double
      operator()(double f, double m)
      {
        sums.Add(f - fixedCentre, m - movingCentre);
        return 0.0;
      }
    };
    const double fixedCentre = 0.5 * (m_FixedIntensityMinimum + m_FixedIntensityMaximum);
    const double movingCentre = 0.5 * (m_MovingIntensityMinimum + m_MovingIntensityMaximum);
    ParallelizeWorkUnits(numberOfWorkUnits, [&](ThreadIdType w) {
      if (fast)
      {
        AccumulateNearestBinFast<true>(
          g, w, numberOfWorkUnits, fixedCentre, 0.0, movingCentre, 0.0, nullptr, &sums[w], accumulators[w].validPoints);
        return;
      }
      MomentVisitor visitor{ accumulators[w], sums[w], fixedCentre, movingCentre };
      VisitSamplesGeneric(g, w, numberOfWorkUnits, false, visitor);
    });
    SampleMoments total;
    for (ThreadIdType w = 0; w < numberOfWorkUnits; ++w)
    {
      sums[w].count = accumulators[w].validPoints;
      total.Add(sums[w]);
    }
    this->m_NumberOfValidPoints = total.count;
    throwIfNoOverlap(total.count);
    const double similarity = this->ComputeSimilarityFromMoments(total);
    this->m_Value = -similarity;
    return similarity;
  }

  const SizeValueType fixedBins = m_NumberOfHistogramBins;
  const SizeValueType movingBins = GetNumberOfMovingHistogramBins();
  const double        fixedScale =
    static_cast<double>(m_NumberOfHistogramBins) / (m_FixedIntensityMaximum - m_FixedIntensityMinimum);
  const double movingScale =
    static_cast<double>(m_NumberOfHistogramBins) / (m_MovingIntensityMaximum - m_MovingIntensityMinimum);
  const double fixedMinimum = m_FixedIntensityMinimum;
  const double movingMinimum = m_MovingIntensityMinimum;
  const auto   lastBin = static_cast<IndexValueType>(m_NumberOfHistogramBins - 1);
  auto         fixedBin = [=](double f) -> SizeValueType {
    auto a = static_cast<IndexValueType>((f - fixedMinimum) * fixedScale);
    return static_cast<SizeValueType>(std::min(std::max<IndexValueType>(a, 0), lastBin));
  };
  // Parzen: continuous moving bin coordinate c, first of the four bins (padded index) and fraction.
  auto parzenBin = [=](double m, SizeValueType & first, double & t) {
    double c = (m - movingMinimum) * movingScale - 0.5;
    c = std::min(std::max(c, -0.5), static_cast<double>(lastBin) + 0.5);
    const double fl = std::floor(c);
    t = c - fl;
    first = static_cast<SizeValueType>(static_cast<IndexValueType>(fl) + 1); // (floor(c) - 1) + 2 padding bins
  };

  std::vector<WorkUnitAccumulator> accumulators(numberOfWorkUnits);

  // Pass 1: the joint histogram.
  struct HistogramVisitor
  {
    WorkUnitAccumulator &       accumulator;
    const decltype(fixedBin) &  toFixedBin;
    const decltype(parzenBin) & toParzenBin;
    bool                        parzen;
    SizeValueType               movingBins;
    double                      movingMinimum;
    double                      movingScale;
    IndexValueType              lastBin;
    double
    operator()(double f, double m)
    {
      const SizeValueType a = toFixedBin(f);
      if (parzen)
      {
        SizeValueType first;
        double        t;
        toParzenBin(m, first, t);
        double w[4];
        TsallisMetricDetail::CubicBSplineWeights(t, w, nullptr);
        double * h = accumulator.weights.data() + a * movingBins + first;
        h[0] += w[0];
        h[1] += w[1];
        h[2] += w[2];
        h[3] += w[3];
      }
      else
      {
        auto b = static_cast<IndexValueType>((m - movingMinimum) * movingScale);
        b = std::min(std::max<IndexValueType>(b, 0), lastBin);
        ++accumulator.counts[a * movingBins + static_cast<SizeValueType>(b)];
      }
      return 0.0;
    }
  };
  ParallelizeWorkUnits(numberOfWorkUnits, [&](ThreadIdType w) {
    WorkUnitAccumulator & acc = accumulators[w];
    if (parzen)
    {
      acc.weights.assign(fixedBins * movingBins, 0.0);
    }
    else
    {
      acc.counts.assign(fixedBins * movingBins, 0);
    }
    if (fast && !parzen)
    {
      AccumulateNearestBinFast<false>(g,
                                      w,
                                      numberOfWorkUnits,
                                      fixedMinimum,
                                      fixedScale,
                                      movingMinimum,
                                      movingScale,
                                      acc.counts.data(),
                                      nullptr,
                                      acc.validPoints);
      return;
    }
    HistogramVisitor visitor{ acc, fixedBin, parzenBin, parzen, movingBins, movingMinimum, movingScale, lastBin };
    if (fast)
    {
      VisitSamplesFast(g, w, numberOfWorkUnits, false, visitor);
    }
    else
    {
      VisitSamplesGeneric(g, w, numberOfWorkUnits, false, visitor);
    }
  });

  SizeValueType validPoints = 0;
  m_JointHistogram.assign(fixedBins * movingBins, 0.0);
  if (parzen)
  {
    for (const auto & acc : accumulators)
    {
      validPoints += acc.validPoints;
      for (SizeValueType i = 0; i < m_JointHistogram.size(); ++i)
      {
        m_JointHistogram[i] += acc.weights[i];
      }
    }
  }
  else
  {
    std::vector<std::uint64_t> counts(fixedBins * movingBins, 0);
    for (const auto & acc : accumulators)
    {
      validPoints += acc.validPoints;
      for (SizeValueType i = 0; i < counts.size(); ++i)
      {
        counts[i] += acc.counts[i];
      }
    }
    for (SizeValueType i = 0; i < counts.size(); ++i)
    {
      m_JointHistogram[i] = static_cast<double>(counts[i]);
    }
  }
  m_ParzenHistogram = parzen;
  this->m_NumberOfValidPoints = validPoints;
  throwIfNoOverlap(validPoints);

  // Marginals and entropies. The total weight is the number of valid points (B-spline weights sum to one).
  m_TotalWeight = static_cast<double>(validPoints);
  m_FixedMarginal.assign(fixedBins, 0.0);
  m_MovingMarginal.assign(movingBins, 0.0);
  for (SizeValueType a = 0; a < fixedBins; ++a)
  {
    for (SizeValueType b = 0; b < movingBins; ++b)
    {
      const double h = m_JointHistogram[a * movingBins + b];
      m_FixedMarginal[a] += h;
      m_MovingMarginal[b] += h;
    }
  }
  const double q = m_EntropicIndex;
  m_FixedEntropy = TsallisEntropy::FromWeights(m_FixedMarginal.data(), fixedBins, m_TotalWeight, q);
  m_MovingEntropy = TsallisEntropy::FromWeights(m_MovingMarginal.data(), movingBins, m_TotalWeight, q);
  m_JointEntropy = TsallisEntropy::FromWeights(m_JointHistogram.data(), m_JointHistogram.size(), m_TotalWeight, q);

  const double similarity = this->ComputeSimilarity();
  this->m_Value = -similarity;
  if (!derivative)
  {
    return similarity;
  }

  // Pass 2: dF/dmu = (1/N) sum_x sum_b dF/dp(a_x, b) dbeta/dm grad m . dT/dmu.
  std::vector<double> gradientWeights(m_JointHistogram.size(), 0.0);
  this->ComputeSimilarityGradient(gradientWeights);
  const double inverseTotal = 1.0 / m_TotalWeight;

  struct DerivativeVisitor
  {
    WorkUnitAccumulator &       accumulator;
    const decltype(fixedBin) &  toFixedBin;
    const decltype(parzenBin) & toParzenBin;
    const double *              weights;
    SizeValueType               movingBins;
    double                      factor; // movingScale / N
    double
    operator()(double f, double m)
    {
      const SizeValueType a = toFixedBin(f);
      SizeValueType       first;
      double              t;
      toParzenBin(m, first, t);
      double w[4];
      double dw[4];
      TsallisMetricDetail::CubicBSplineWeights(t, w, dw);
      const double * G = weights + a * movingBins + first;
      return factor * (G[0] * dw[0] + G[1] * dw[1] + G[2] * dw[2] + G[3] * dw[3]);
    }
  };
  const SizeValueType derivativeSize = this->m_UseSampledPointSet || !fast ? numberOfParameters : 0;
  ParallelizeWorkUnits(numberOfWorkUnits, [&](ThreadIdType w) {
    WorkUnitAccumulator & acc = accumulators[w];
    acc.validPoints = 0;
    acc.derivative.assign(derivativeSize, 0.0);
    DerivativeVisitor visitor{
      acc, fixedBin, parzenBin, gradientWeights.data(), movingBins, movingScale * inverseTotal
    };
    if (fast)
    {
      VisitSamplesFast(g, w, numberOfWorkUnits, true, visitor);
    }
    else
    {
      VisitSamplesGeneric(g, w, numberOfWorkUnits, true, visitor);
    }
  });

  derivative->SetSize(numberOfParameters);
  derivative->Fill(NumericTraits<DerivativeValueType>::ZeroValue());
  if (fast)
  {
    double A[D]{};
    double B[D][D]{};
    for (const auto & acc : accumulators)
    {
      for (unsigned int k = 0; k < D; ++k)
      {
        A[k] += acc.A[k];
        for (unsigned int j = 0; j < D; ++j)
        {
          B[k][j] += acc.B[k][j];
        }
      }
    }
    // Physical gradient sums: a = P^T A, b_j = P^T B(:, j).
    for (NumberOfParametersType p = 0; p < numberOfParameters; ++p)
    {
      double sum = 0.0;
      for (unsigned int l = 0; l < D; ++l)
      {
        double al = 0.0;
        for (unsigned int k = 0; k < D; ++k)
        {
          al += g.movingPhysicalToIndex[k][l] * A[k];
        }
        sum += al * jacobianAtIndex[0](l, p);
        for (unsigned int j = 0; j < D; ++j)
        {
          double bl = 0.0;
          for (unsigned int k = 0; k < D; ++k)
          {
            bl += g.movingPhysicalToIndex[k][l] * B[k][j];
          }
          sum += bl * jacobianAtIndex[j + 1](l, p);
        }
      }
      (*derivative)[p] = static_cast<DerivativeValueType>(sum);
    }
  }
  else
  {
    for (const auto & acc : accumulators)
    {
      for (NumberOfParametersType p = 0; p < numberOfParameters; ++p)
      {
        (*derivative)[p] += static_cast<DerivativeValueType>(acc.derivative[p]);
      }
    }
  }
  return similarity;
}

itkTsallisMetricTemplate double
itkTsallisMetricClass::ComputeSimilarityFromMoments(const SampleMoments &) const
{
  itkExceptionMacro("UsesSampleMoments() is true but ComputeSimilarityFromMoments() is not overridden.");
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
itkTsallisMetricClass::AddEntropyGradient(double cA, double cB, double cAB, std::vector<double> & gradient) const
{
  const double        q = m_EntropicIndex;
  const double        inverseTotal = 1.0 / m_TotalWeight;
  const SizeValueType fixedBins = m_FixedMarginal.size();
  const SizeValueType movingBins = m_MovingMarginal.size();
  std::vector<double> dB(movingBins);
  for (SizeValueType b = 0; b < movingBins; ++b)
  {
    dB[b] = cB * TsallisEntropy::TermDerivative(m_MovingMarginal[b] * inverseTotal, q);
  }
  for (SizeValueType a = 0; a < fixedBins; ++a)
  {
    const double dA = cA * TsallisEntropy::TermDerivative(m_FixedMarginal[a] * inverseTotal, q);
    for (SizeValueType b = 0; b < movingBins; ++b)
    {
      const SizeValueType i = a * movingBins + b;
      if (m_JointHistogram[i] > 0.0)
      {
        gradient[i] += dA + dB[b] + cAB * TsallisEntropy::TermDerivative(m_JointHistogram[i] * inverseTotal, q);
      }
    }
  }
}

itkTsallisMetricTemplate double
itkTsallisMetricClass::GetMutualInformation(MutualInformationDefinitionEnum definition) const
{
  const double q = m_EntropicIndex;
  switch (definition)
  {
    case MutualInformationDefinitionEnum::PseudoAdditive:
      return TsallisEntropy::PseudoAdditiveSum(m_FixedEntropy, m_MovingEntropy, q) - m_JointEntropy;
    case MutualInformationDefinitionEnum::Additive:
      return m_FixedEntropy + m_MovingEntropy - m_JointEntropy;
    case MutualInformationDefinitionEnum::RelativeEntropy: {
      // D_q = sum p ln r phi((q-1) ln r), r = p / (pA pB) = n N / (nA nB).
      const double        d = q - 1.0;
      const double        N = m_TotalWeight;
      const SizeValueType movingBins = m_MovingMarginal.size();
      double              sum = 0.0;
      for (SizeValueType a = 0; a < m_FixedMarginal.size(); ++a)
      {
        for (SizeValueType b = 0; b < movingBins; ++b)
        {
          const double n = m_JointHistogram[a * movingBins + b];
          if (n > 0.0)
          {
            const double logR = std::log(n * N / (m_FixedMarginal[a] * m_MovingMarginal[b]));
            sum += (n / N) * logR * TsallisEntropy::ExpM1OverX(d * logR);
          }
        }
      }
      return sum;
    }
  }
  return 0.0;
}

itkTsallisMetricTemplate void
itkTsallisMetricClass::AddMutualInformationGradient(MutualInformationDefinitionEnum definition, double scale,
                                                    std::vector<double> & gradient) const
{
  const double q = m_EntropicIndex;
  switch (definition)
  {
    case MutualInformationDefinitionEnum::PseudoAdditive:
      this->AddEntropyGradient(
        scale * (1.0 + (1.0 - q) * m_MovingEntropy), scale * (1.0 + (1.0 - q) * m_FixedEntropy), -scale, gradient);
      return;
    case MutualInformationDefinitionEnum::Additive:
      this->AddEntropyGradient(scale, scale, -scale, gradient);
      return;
    case MutualInformationDefinitionEnum::RelativeEntropy: {
      // dD/dp(a,b) = q ln r phi(d ln r) - U_A(a) - U_B(b) (+ a constant), U_B(b) = sum_a p r^d / p_B(b).
      const double        d = q - 1.0;
      const double        N = m_TotalWeight;
      const SizeValueType fixedBins = m_FixedMarginal.size();
      const SizeValueType movingBins = m_MovingMarginal.size();
      std::vector<double> rd(m_JointHistogram.size(), 0.0);
      std::vector<double> UA(fixedBins, 0.0);
      std::vector<double> UB(movingBins, 0.0);
      for (SizeValueType a = 0; a < fixedBins; ++a)
      {
        for (SizeValueType b = 0; b < movingBins; ++b)
        {
          const SizeValueType i = a * movingBins + b;
          const double        n = m_JointHistogram[i];
          if (n > 0.0)
          {
            const double logR = std::log(n * N / (m_FixedMarginal[a] * m_MovingMarginal[b]));
            rd[i] = std::exp(d * logR);
            UA[a] += n * rd[i];
            UB[b] += n * rd[i];
          }
        }
      }
      for (SizeValueType a = 0; a < fixedBins; ++a)
      {
        UA[a] = m_FixedMarginal[a] > 0.0 ? UA[a] / m_FixedMarginal[a] : 0.0;
      }
      for (SizeValueType b = 0; b < movingBins; ++b)
      {
        UB[b] = m_MovingMarginal[b] > 0.0 ? UB[b] / m_MovingMarginal[b] : 0.0;
      }
      for (SizeValueType a = 0; a < fixedBins; ++a)
      {
        for (SizeValueType b = 0; b < movingBins; ++b)
        {
          const SizeValueType i = a * movingBins + b;
          const double        n = m_JointHistogram[i];
          if (n > 0.0)
          {
            const double logR = std::log(n * N / (m_FixedMarginal[a] * m_MovingMarginal[b]));
            gradient[i] += scale * (q * logR * TsallisEntropy::ExpM1OverX(d * logR) - UA[a] - UB[b]);
          }
        }
      }
      return;
    }
  }
}

itkTsallisMetricTemplate void
itkTsallisMetricClass::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "EntropicIndex: " << m_EntropicIndex << std::endl;
  os << indent << "NumberOfHistogramBins: " << m_NumberOfHistogramBins << std::endl;
  os << indent << "HistogramEstimation: " << m_HistogramEstimation << std::endl;
  os << indent << "MaximumNumberOfWorkUnits: " << m_MaximumNumberOfWorkUnits << std::endl;
  os << indent << "NumberOfWorkUnitsUsed: " << m_NumberOfWorkUnitsUsed << std::endl;
  os << indent << "FixedIntensityRange: [" << m_FixedIntensityMinimum << ", " << m_FixedIntensityMaximum << ']'
     << std::endl;
  os << indent << "MovingIntensityRange: [" << m_MovingIntensityMinimum << ", " << m_MovingIntensityMaximum << ']'
     << std::endl;
  os << indent << "TotalWeight: " << m_TotalWeight << std::endl;
  os << indent << "FixedEntropy: " << m_FixedEntropy << std::endl;
  os << indent << "MovingEntropy: " << m_MovingEntropy << std::endl;
  os << indent << "JointEntropy: " << m_JointEntropy << std::endl;
  os << indent << "UsedFastPath: " << m_UsedFastPath << std::endl;
  os << indent << "ParzenHistogram: " << m_ParzenHistogram << std::endl;
  os << indent << "JointHistogram size: " << m_JointHistogram.size() << std::endl;
}

#undef itkTsallisMetricTemplate
#undef itkTsallisMetricClass

} // end namespace itk

#endif
