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
#ifndef itkOverlapSamplingImageToImageMetricv4_hxx
#define itkOverlapSamplingImageToImageMetricv4_hxx

#include "itkOverlapSamplingImageToImageMetricv4.h"

#include "itkCompositeTransform.h"
#include "itkIdentityTransform.h"
#include "itkLinearInterpolateImageFunction.h"
#include "itkMatrixOffsetTransformBase.h"
#include "itkTranslationTransform.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <utility>

namespace itk
{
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

} // namespace TsallisMetricDetail

#define itkOverlapSamplingTemplate                                                                                     \
  template <typename TFixedImage,                                                                                      \
            typename TMovingImage,                                                                                     \
            typename TVirtualImage,                                                                                    \
            typename TInternalComputationValueType,                                                                    \
            typename TMetricTraits>
#define itkOverlapSamplingClass                                                                                        \
  OverlapSamplingImageToImageMetricv4<TFixedImage,                                                                     \
                                      TMovingImage,                                                                    \
                                      TVirtualImage,                                                                   \
                                      TInternalComputationValueType,                                                   \
                                      TMetricTraits>

itkOverlapSamplingTemplate const typename itkOverlapSamplingClass::FixedImagePixelType *
itkOverlapSamplingClass::SamplingGeometry::StartRow(SizeValueType row, double * index, double * movingRowStart,
                                                    double * fixedRowStart) const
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
    movingRowStart[k] = c;
    fixedRowStart[k] = cf;
  }
  return fixedAligned ? fixedBuffer + fixedOffset : fixedBuffer;
}

itkOverlapSamplingTemplate bool
itkOverlapSamplingClass::SamplingGeometry::FixedValue(const FixedImagePixelType * fixedRow,
                                                      const double * fixedRowStart, double x, double & value) const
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

itkOverlapSamplingTemplate double
itkOverlapSamplingClass::SamplingGeometry::Lerp(const double * frac, OffsetValueType offset) const
{
  double v[NumberOfCorners];
  for (unsigned int k = 0; k < NumberOfCorners; ++k)
  {
    v[k] = static_cast<double>(movingBuffer[offset + corner[k]]);
  }
  unsigned int n = NumberOfCorners;
  for (unsigned int d = 0; d < D; ++d)
  {
    n >>= 1;
    for (unsigned int i = 0; i < n; ++i)
    {
      v[i] = v[2 * i] + frac[d] * (v[2 * i + 1] - v[2 * i]);
    }
  }
  return v[0];
}

itkOverlapSamplingTemplate bool
itkOverlapSamplingClass::FastRow::MovingSample(IndexValueType x, double * frac, OffsetValueType & offset) const
{
  const SamplingGeometry & g = *geometry;
  const double             dx = static_cast<double>(x);
  bool                     inside = true;
  offset = 0;
  for (unsigned int d = 0; d < D; ++d)
  {
    double c = rowStart[d] + step[d] * dx;
    inside = inside && (c >= -0.5 && c < g.limit[d]);
    c = std::min(std::max(c, 0.0), g.upper[d]);
    const IndexValueType base = std::min(static_cast<IndexValueType>(c), g.maxBase[d]);
    frac[d] = c - static_cast<double>(base);
    offset += base * g.movingStride[d];
  }
  return inside;
}

itkOverlapSamplingTemplate
itkOverlapSamplingClass::OverlapSamplingImageToImageMetricv4()
  : m_MaximumNumberOfWorkUnits(MultiThreaderBase::GetGlobalDefaultNumberOfThreads())
  , m_Threader(MultiThreaderBase::New())
{
  // The metric computes its own moving-image gradient (the exact gradient of the trilinear interpolant); the base
  // class must not build gradient images.
  this->m_UseFixedImageGradientFilter = false;
  this->m_UseMovingImageGradientFilter = false;
}

itkOverlapSamplingTemplate void
itkOverlapSamplingClass::SetMaximumNumberOfWorkUnits(const ThreadIdType number)
{
  const ThreadIdType n = std::max<ThreadIdType>(1, number);
  if (n != m_MaximumNumberOfWorkUnits)
  {
    m_MaximumNumberOfWorkUnits = n;
    this->Modified();
  }
}

itkOverlapSamplingTemplate ThreadIdType
itkOverlapSamplingClass::GetMaximumNumberOfWorkUnits() const
{
  return m_MaximumNumberOfWorkUnits;
}

itkOverlapSamplingTemplate ThreadIdType
itkOverlapSamplingClass::GetNumberOfWorkUnitsUsed() const
{
  return m_NumberOfWorkUnitsUsed;
}

itkOverlapSamplingTemplate void
itkOverlapSamplingClass::ComputeIntensityRange(const ImageBase<FixedImageDimension> * image, const void * buffer,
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

itkOverlapSamplingTemplate void
itkOverlapSamplingClass::Initialize()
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
  ComputeIntensityRange(this->m_MovingImage.GetPointer(),
                        this->m_MovingImage->GetBufferPointer(),
                        false,
                        m_MovingIntensityMinimum,
                        m_MovingIntensityMaximum);
}

itkOverlapSamplingTemplate void
itkOverlapSamplingClass::VerifyInputsSet() const
{
  if (!this->m_FixedImage || !this->m_MovingImage || !this->m_MovingTransform || !this->m_VirtualImage)
  {
    itkExceptionMacro("The metric is not initialized: set the fixed and moving images and call Initialize().");
  }
}

itkOverlapSamplingTemplate void
itkOverlapSamplingClass::VerifyInitialized() const
{
  if (m_FixedIntensityMaximum <= m_FixedIntensityMinimum || m_MovingIntensityMaximum <= m_MovingIntensityMinimum)
  {
    itkExceptionMacro("Initialize() must be called (successfully) before the metric is evaluated.");
  }
}

itkOverlapSamplingTemplate bool
itkOverlapSamplingClass::IsFixedGridAligned(const AffineMap & fixedMap) const
{
  constexpr unsigned int   D = Dimension;
  const auto &             A = fixedMap.A;
  const auto &             t = fixedMap.t;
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

itkOverlapSamplingTemplate void
itkOverlapSamplingClass::PrepareSampling(SamplingGeometry & g, bool needJacobian) const
{
  constexpr unsigned int    D = Dimension;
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

  // The fast path: a dense virtual domain, no masks, affine moving and fixed transforms, and fixed values on the
  // fixed grid or interpolated linearly (as the default fixed interpolator does).
  AffineMap movingMap;
  AffineMap fixedMap;
  g.fast = !this->m_UseSampledPointSet && !this->m_FixedImageMask && !this->m_MovingImageMask &&
           TsallisMetricDetail::GetAffineMap<TInternalComputationValueType, D>(
             this->m_MovingTransform.GetPointer(), movingMap.A, movingMap.t) &&
           TsallisMetricDetail::GetAffineMap<TInternalComputationValueType, D>(
             this->m_FixedTransform.GetPointer(), fixedMap.A, fixedMap.t);
  if (g.fast)
  {
    using FixedLinearInterpolatorType =
      LinearInterpolateImageFunction<FixedImageType, typename Superclass::CoordinateRepresentationType>;
    g.fixedAligned = IsFixedGridAligned(fixedMap);
    g.fast = g.fixedAligned ||
             dynamic_cast<const FixedLinearInterpolatorType *>(this->m_FixedInterpolator.GetPointer()) != nullptr;
  }
  m_UsedFastPath = g.fast;
  if (g.fast)
  {
    PrepareFastPath(g, movingMap, fixedMap, needJacobian);
  }

  g.numberOfSamples =
    this->m_UseSampledPointSet ? this->m_VirtualSampledPointSet->GetNumberOfPoints() : region.GetNumberOfPixels();
  g.numberOfWorkUnits = m_MaximumNumberOfWorkUnits;
  const SizeValueType units = this->m_UseSampledPointSet ? g.numberOfSamples : g.numberOfRows;
  if (units < g.numberOfWorkUnits)
  {
    g.numberOfWorkUnits = static_cast<ThreadIdType>(std::max<SizeValueType>(1, units));
  }
  m_NumberOfWorkUnitsUsed = g.numberOfWorkUnits;
}

itkOverlapSamplingTemplate void
itkOverlapSamplingClass::PrepareFastPath(SamplingGeometry & g, const AffineMap & movingMap, const AffineMap & fixedMap,
                                         bool needJacobian) const
{
  constexpr unsigned int D = Dimension;
  const FixedImageType * fixed = this->m_FixedImage.GetPointer();
  g.fixedBuffer = fixed->GetBufferPointer();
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
  indexMap(
    movingMap.A, movingMap.t, g.movingPhysicalToIndex, this->m_MovingImage->GetOrigin(), g.movingStart, g.K, g.k0);
  indexMap(fixedMap.A, fixedMap.t, fixedPhysicalToIndex, fixed->GetOrigin(), g.fixedStart, g.KF, g.kf0);

  // Edge handling of the moving interpolant.
  g.movingAtLeastTwo = true;
  for (unsigned int k = 0; k < NumberOfCorners; ++k)
  {
    g.corner[k] = 0;
    for (unsigned int d = 0; d < D; ++d)
    {
      if (((k >> d) & 1u) && g.movingSize[d] > 1)
      {
        g.corner[k] += g.movingStride[d];
      }
    }
  }
  for (unsigned int d = 0; d < D; ++d)
  {
    g.upper[d] = static_cast<double>(g.movingSize[d] - 1);
    g.limit[d] = static_cast<double>(g.movingSize[d]) - 0.5;
    g.maxBase[d] = std::max<IndexValueType>(g.movingSize[d] - 2, 0);
    g.movingAtLeastTwo = g.movingAtLeastTwo && g.movingSize[d] > 1;
  }

  if (needJacobian)
  {
    // The Jacobian of an affine map is affine in the point: J(index) = J0 + sum_j index_j Jj.
    g.jacobianAtIndex.resize(D + 1);
    VirtualIndexType zero;
    zero.Fill(0);
    VirtualPointType p0;
    virtualImage->TransformIndexToPhysicalPoint(zero, p0);
    this->m_MovingTransform->ComputeJacobianWithRespectToParameters(p0, g.jacobianAtIndex[0]);
    for (unsigned int j = 0; j < D; ++j)
    {
      VirtualIndexType e = zero;
      e[j] = 1;
      VirtualPointType pj;
      virtualImage->TransformIndexToPhysicalPoint(e, pj);
      this->m_MovingTransform->ComputeJacobianWithRespectToParameters(pj, g.jacobianAtIndex[j + 1]);
      g.jacobianAtIndex[j + 1] -= g.jacobianAtIndex[0];
    }
  }
}

itkOverlapSamplingTemplate void
itkOverlapSamplingClass::ThrowIfNoOverlap(const SamplingGeometry & g, SizeValueType validPoints) const
{
  if (validPoints == 0)
  {
    itkExceptionMacro("No sample lies in the overlap of the images: none of the "
                      << g.numberOfSamples
                      << " virtual-domain samples maps inside the moving image (and the masks, if set) under the "
                         "current transform, so the measure is undefined. Check the initial transform, the "
                         "images' origins and directions, and that the masks are not empty.");
  }
}

itkOverlapSamplingTemplate template <typename TFunction>
void
itkOverlapSamplingClass::ParallelizeWorkUnits(const SamplingGeometry & g, TFunction && function) const
{
  const ThreadIdType numberOfWorkUnits = g.numberOfWorkUnits;
  if (numberOfWorkUnits <= 1)
  {
    function(0);
    return;
  }
  using FunctionType = std::remove_reference_t<TFunction>;
  std::vector<std::exception_ptr> errors(numberOfWorkUnits);
  struct Trampoline
  {
    static ITK_THREAD_RETURN_FUNCTION_CALL_CONVENTION
    Run(void * arg)
    {
      auto * info = static_cast<MultiThreaderBase::WorkUnitInfo *>(arg);
      auto * pair = static_cast<std::pair<FunctionType *, std::vector<std::exception_ptr> *> *>(info->UserData);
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
  std::pair<FunctionType *, std::vector<std::exception_ptr> *> userData(&function, &errors);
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

itkOverlapSamplingTemplate template <typename TVisitor>
void
itkOverlapSamplingClass::VisitSamples(const SamplingGeometry & g, ThreadIdType workUnit, bool needGradient,
                                      TVisitor & visitor, GradientSums & sums) const
{
  if (g.fast)
  {
    VisitSamplesFast(g, workUnit, needGradient, visitor, sums);
  }
  else
  {
    VisitSamplesGeneric(g, workUnit, needGradient, visitor, sums);
  }
}

itkOverlapSamplingTemplate template <typename TVisitor>
void
itkOverlapSamplingClass::VisitSamplesFast(const SamplingGeometry & g, ThreadIdType workUnit, bool needGradient,
                                          TVisitor & visitor, GradientSums & sums) const
{
  constexpr unsigned int D = Dimension;
  const SizeValueType    rowBegin = g.numberOfRows * workUnit / g.numberOfWorkUnits;
  const SizeValueType    rowEnd = g.numberOfRows * (workUnit + 1) / g.numberOfWorkUnits;
  const SizeValueType    nx = g.regionSize[0];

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
      ++sums.validPoints;
      const double s = visitor(fixedValue, movingValue);
      if (needGradient && s != 0.0)
      {
        index[0] = static_cast<double>(g.regionStart[0]) + dx;
        for (unsigned int k = 0; k < D; ++k)
        {
          const double sg = s * gradient[k];
          sums.A[k] += sg;
          for (unsigned int j = 0; j < D; ++j)
          {
            sums.B[k][j] += sg * index[j];
          }
        }
      }
    }
  }
}

itkOverlapSamplingTemplate template <typename TVisitor>
void
itkOverlapSamplingClass::VisitSamplesGeneric(const SamplingGeometry & g, ThreadIdType workUnit, bool needGradient,
                                             TVisitor & visitor, GradientSums & sums) const
{
  constexpr unsigned int       D = Dimension;
  const ThreadIdType           numberOfWorkUnits = g.numberOfWorkUnits;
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
    ++sums.validPoints;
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
        index = this->m_VirtualImage->TransformPhysicalPointToIndex(virtualPoint);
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
      sums.derivative[offset + p] += v;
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

namespace TsallisMetricDetail
{
/** Narrows [low, high] to the x where lo <= c + step x < hi (c + step x evaluated in floating point is monotone in
 * x); an empty result has high < low. */
inline void
ClipToRange(double c, double step, double lo, double hi, double & low, double & high)
{
  if (step == 0.0)
  {
    if (!(c >= lo && c < hi))
    {
      high = low - 1.0;
    }
    return;
  }
  double t0 = (lo - c) / step;
  double t1 = (hi - c) / step;
  if (t0 > t1)
  {
    std::swap(t0, t1);
  }
  low = std::max(low, t0);
  high = std::min(high, t1);
}
} // namespace TsallisMetricDetail

itkOverlapSamplingTemplate bool
itkOverlapSamplingClass::ClipRow(const SamplingGeometry & g, SizeValueType row, bool withInterior,
                                 bool movingInteriorOnly, FastRow & r) const
{
  constexpr unsigned int D = Dimension;
  const auto             nx = static_cast<IndexValueType>(g.regionSize[0]);
  double                 index[D];
  r.geometry = &g;
  r.row = row;
  r.fixedRow = g.StartRow(row, index, r.rowStart, r.fixedRowStart);
  // The x range where every moving (and, when interpolated, fixed) continuous index lies in [-0.5, size - 0.5).
  double xLow = 0.0;
  double xHigh = static_cast<double>(nx - 1);
  for (unsigned int k = 0; k < D; ++k)
  {
    r.step[k] = g.K[k][0];
    TsallisMetricDetail::ClipToRange(r.rowStart[k], r.step[k], -0.5, g.limit[k], xLow, xHigh);
    if (!g.fixedAligned)
    {
      TsallisMetricDetail::ClipToRange(
        r.fixedRowStart[k], g.KF[k][0], -0.5, static_cast<double>(g.fixedSize[k]) - 0.5, xLow, xHigh);
    }
  }
  if (xHigh < xLow)
  {
    return false;
  }
  // Widen by one sample on each side; the exact test decides.
  r.begin = std::max<IndexValueType>(0, static_cast<IndexValueType>(std::ceil(xLow)) - 1);
  r.end = std::min<IndexValueType>(nx, static_cast<IndexValueType>(std::floor(xHigh)) + 2);
  r.innerBegin = r.end;
  r.innerEnd = r.end;
  if (!withInterior || !(g.fixedAligned || movingInteriorOnly) || !g.movingAtLeastTwo)
  {
    return true;
  }
  // The interior: 0 <= c < size - 1 along every axis. Checking the two ends is enough (monotone in x).
  auto interior = [&](IndexValueType x) {
    const double dx = static_cast<double>(x);
    for (unsigned int d = 0; d < D; ++d)
    {
      const double c = r.rowStart[d] + r.step[d] * dx;
      if (!(c >= 0.0 && c < g.upper[d]))
      {
        return false;
      }
    }
    return true;
  };
  double iLow = static_cast<double>(r.begin);
  double iHigh = static_cast<double>(r.end - 1);
  for (unsigned int d = 0; d < D && iHigh >= iLow; ++d)
  {
    TsallisMetricDetail::ClipToRange(r.rowStart[d], r.step[d], 0.0, g.upper[d], iLow, iHigh);
  }
  IndexValueType innerBegin = r.end;
  IndexValueType innerEnd = r.end;
  if (iHigh >= iLow)
  {
    innerBegin = std::max(r.begin, static_cast<IndexValueType>(std::ceil(iLow)));
    innerEnd = std::min(r.end, static_cast<IndexValueType>(std::floor(iHigh)) + 1);
    while (innerBegin < innerEnd && !interior(innerBegin))
    {
      ++innerBegin;
    }
    while (innerEnd > innerBegin && !interior(innerEnd - 1))
    {
      --innerEnd;
    }
  }
  if (innerBegin < innerEnd)
  {
    r.innerBegin = innerBegin;
    r.innerEnd = innerEnd;
  }
  return true;
}

itkOverlapSamplingTemplate template <typename TRowVisitor>
void
itkOverlapSamplingClass::VisitRows(const SamplingGeometry & g, ThreadIdType workUnit, bool withInterior,
                                   TRowVisitor & visitor, bool movingInteriorOnly) const
{
  const SizeValueType rowBegin = g.numberOfRows * workUnit / g.numberOfWorkUnits;
  const SizeValueType rowEnd = g.numberOfRows * (workUnit + 1) / g.numberOfWorkUnits;
  FastRow             r;
  for (SizeValueType row = rowBegin; row < rowEnd; ++row)
  {
    if (ClipRow(g, row, withInterior, movingInteriorOnly, r))
    {
      visitor(r);
    }
  }
}

itkOverlapSamplingTemplate void
itkOverlapSamplingClass::AssembleDerivative(const SamplingGeometry & g, const std::vector<GradientSums> & sums,
                                            DerivativeType & derivative) const
{
  constexpr unsigned int       D = Dimension;
  const NumberOfParametersType numberOfParameters = this->GetNumberOfParameters();
  derivative.SetSize(numberOfParameters);
  derivative.Fill(NumericTraits<DerivativeValueType>::ZeroValue());
  if (!g.fast)
  {
    for (const auto & s : sums)
    {
      for (NumberOfParametersType p = 0; p < numberOfParameters; ++p)
      {
        derivative[p] += static_cast<DerivativeValueType>(s.derivative[p]);
      }
    }
    return;
  }
  double A[D]{};
  double B[D][D]{};
  for (const auto & s : sums)
  {
    for (unsigned int k = 0; k < D; ++k)
    {
      A[k] += s.A[k];
      for (unsigned int j = 0; j < D; ++j)
      {
        B[k][j] += s.B[k][j];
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
      sum += al * g.jacobianAtIndex[0](l, p);
      for (unsigned int j = 0; j < D; ++j)
      {
        double bl = 0.0;
        for (unsigned int k = 0; k < D; ++k)
        {
          bl += g.movingPhysicalToIndex[k][l] * B[k][j];
        }
        sum += bl * g.jacobianAtIndex[j + 1](l, p);
      }
    }
    derivative[p] = static_cast<DerivativeValueType>(sum);
  }
}

itkOverlapSamplingTemplate void
itkOverlapSamplingClass::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "MaximumNumberOfWorkUnits: " << m_MaximumNumberOfWorkUnits << std::endl;
  os << indent << "NumberOfWorkUnitsUsed: " << m_NumberOfWorkUnitsUsed << std::endl;
  os << indent << "FixedIntensityRange: [" << m_FixedIntensityMinimum << ", " << m_FixedIntensityMaximum << ']'
     << std::endl;
  os << indent << "MovingIntensityRange: [" << m_MovingIntensityMinimum << ", " << m_MovingIntensityMaximum << ']'
     << std::endl;
  os << indent << "UsedFastPath: " << m_UsedFastPath << std::endl;
}

#undef itkOverlapSamplingTemplate
#undef itkOverlapSamplingClass

} // end namespace itk

#endif
