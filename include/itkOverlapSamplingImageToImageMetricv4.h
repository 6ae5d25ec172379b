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
#ifndef itkOverlapSamplingImageToImageMetricv4_h
#define itkOverlapSamplingImageToImageMetricv4_h

#include "itkImageToImageMetricv4.h"
#include "itkMultiThreaderBase.h"
#include "itkTsallisRegistrationMacro.h"

#include <type_traits>
#include <vector>

namespace itk
{
/** \class OverlapSamplingImageToImageMetricv4
 * \brief Visits the fixed and moving intensities of every sample of the overlap; the sampling layer of this
 * module's metrics, with no measure in it.
 *
 * A sample is a virtual-domain point (every voxel of the virtual domain, or the sampled point set) whose fixed point
 * is valid (inside the fixed image and the fixed mask) and whose mapped moving point lies inside the moving image
 * (continuous index in \f$[-\frac12, N_d - \frac12)\f$ along every axis, as for ITK's interpolators) and inside the
 * moving mask. The moving value \f$m(x)\f$ is the trilinear (bilinear in 2D) interpolant of the moving image, the
 * paper's choice, computed by this class together with its exact gradient \f$\nabla m\f$; the moving interpolator
 * must therefore be a LinearInterpolateImageFunction (the default). Fixed values at virtual points that are not
 * fixed voxels use the fixed interpolator.
 *
 * Affine transforms (MatrixOffsetTransformBase: rigid, similarity, affine; TranslationTransform; IdentityTransform;
 * and CompositeTransforms of these, which is what ImageRegistrationMethodv4 hands to its metric) on a dense virtual
 * domain without masks take a fast path: no virtual call per voxel, the fixed and moving continuous indices are
 * affine in the virtual index and are stepped along rows, each row is clipped once to the range that can map inside
 * both images (VisitRows()), fixed values are read directly when the virtual grid is the fixed grid and
 * interpolated linearly otherwise (shrunk pyramid levels), and the transform Jacobian, affine in the point for these
 * transforms, is applied once per evaluation (AssembleDerivative()). Every other configuration (any other transform,
 * masks, sampled point sets, local-support transforms) takes a general path with the same results up to rounding.
 *
 * Subclasses build a measure on the samples by giving a visitor to VisitSamples() (any path; the visitor returns
 * \f$s = \partial F / \partial m\f$ at the sample when a derivative is wanted) or, on the fast path, to VisitRows().
 * Work is split into work units by rows (or by points of the sampled point set) on this class's own threader;
 * per-work-unit results are meant to be added in work-unit order, so that the value does not depend on timing.
 *
 * Errors: images with NaN or infinite intensities, constant images (no information about alignment), a moving
 * interpolator that is not linear, and evaluations in which no sample lies in the overlap throw an
 * itk::ExceptionObject with a message saying which.
 *
 * \par Reference
 * H. T. Amaral-Silva, L. O. Murta-Jr, P. M. Azevedo-Marques, L. Wichert-Ana, V. B. S. Prasath, C. Studholme,
 * "Validation of Tsallis Entropy In Inter-Modality Neuroimage Registration" (Registration algorithm section).
 *
 * \ingroup TsallisRegistration
 */
template <typename TFixedImage, typename TMovingImage = TFixedImage, typename TVirtualImage = TFixedImage,
          typename TInternalComputationValueType = double,
          typename TMetricTraits =
            DefaultImageToImageMetricTraitsv4<TFixedImage, TMovingImage, TVirtualImage, TInternalComputationValueType>>
class ITK_TEMPLATE_EXPORT OverlapSamplingImageToImageMetricv4
  : public ImageToImageMetricv4<TFixedImage, TMovingImage, TVirtualImage, TInternalComputationValueType, TMetricTraits>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(OverlapSamplingImageToImageMetricv4);

  using Self = OverlapSamplingImageToImageMetricv4;
  using Superclass =
    ImageToImageMetricv4<TFixedImage, TMovingImage, TVirtualImage, TInternalComputationValueType, TMetricTraits>;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkOverrideGetNameOfClassMacro(OverlapSamplingImageToImageMetricv4);

  using MeasureType = typename Superclass::MeasureType;
  using DerivativeType = typename Superclass::DerivativeType;
  using DerivativeValueType = typename DerivativeType::ValueType;
  using FixedImageType = typename Superclass::FixedImageType;
  using FixedImagePointType = typename Superclass::FixedImagePointType;
  using FixedImagePixelType = typename Superclass::FixedImagePixelType;
  using MovingImageType = typename Superclass::MovingImageType;
  using MovingImagePointType = typename Superclass::MovingImagePointType;
  using MovingImagePixelType = typename Superclass::MovingImagePixelType;
  using MovingTransformType = typename Superclass::MovingTransformType;
  using JacobianType = typename Superclass::JacobianType;
  using VirtualImageType = typename Superclass::VirtualImageType;
  using VirtualIndexType = typename Superclass::VirtualIndexType;
  using VirtualPointType = typename Superclass::VirtualPointType;
  using VirtualRegionType = typename Superclass::VirtualRegionType;
  using NumberOfParametersType = typename Superclass::NumberOfParametersType;

  static constexpr unsigned int VirtualImageDimension = TVirtualImage::ImageDimension;
  static constexpr unsigned int FixedImageDimension = TFixedImage::ImageDimension;
  static constexpr unsigned int MovingImageDimension = TMovingImage::ImageDimension;
  static_assert(FixedImageDimension == MovingImageDimension && FixedImageDimension == VirtualImageDimension,
                "The Tsallis metrics need fixed, moving and virtual images of the same dimension.");
  static_assert(std::is_arithmetic<FixedImagePixelType>::value && std::is_arithmetic<MovingImagePixelType>::value,
                "The Tsallis metrics need scalar fixed and moving images.");

  /** Intensity range of each image over its whole buffer, masks ignored (set by Initialize()). */
  itkGetConstMacro(FixedIntensityMinimum, double);
  itkGetConstMacro(FixedIntensityMaximum, double);
  itkGetConstMacro(MovingIntensityMinimum, double);
  itkGetConstMacro(MovingIntensityMaximum, double);

  /** True when the last evaluation used the fast path for affine transforms. */
  itkGetConstMacro(UsedFastPath, bool);

  /** True for metrics whose evaluations build a joint histogram and its entropies (see
   * TsallisJointHistogramImageToImageMetricv4); false here and for measures built on other sums. */
  virtual bool
  ComputesEntropies() const
  {
    return false;
  }

  /** Checks the interpolator, and scans both images for their intensity ranges, NaN and constant images. */
  void
  Initialize() override;

  /** The work-unit count is this class's own (its threads do not go through the base class threaders). */
  void
  SetMaximumNumberOfWorkUnits(const ThreadIdType number) override;
  ThreadIdType
  GetMaximumNumberOfWorkUnits() const override;
  ThreadIdType
  GetNumberOfWorkUnitsUsed() const override;

protected:
  OverlapSamplingImageToImageMetricv4();
  ~OverlapSamplingImageToImageMetricv4() override = default;

  void
  PrintSelf(std::ostream & os, Indent indent) const override;

  static constexpr unsigned int Dimension = VirtualImageDimension;
  static constexpr unsigned int NumberOfCorners = 1u << Dimension;

  /** The sampling of one evaluation: index spaces, buffers, the affine index maps of the fast path, and the work
   * split. Built by PrepareSampling(). */
  struct SamplingGeometry
  {
    static constexpr unsigned int D = Dimension;

    bool          fast{ false };
    ThreadIdType  numberOfWorkUnits{ 1 };
    SizeValueType numberOfSamples{ 0 };

    // Virtual domain (dense sampling): region start and size; rows are all index lines along axis 0.
    IndexValueType regionStart[D]{};
    SizeValueType  regionSize[D]{};
    SizeValueType  numberOfRows{ 0 };

    // Fixed buffer (fast path). When fixedAligned, virtual index == fixed index; otherwise the fixed continuous
    // index (relative to the buffered region) is KF * virtualIndex + kf0 and the fixed value is interpolated.
    const FixedImagePixelType * fixedBuffer{ nullptr };
    IndexValueType              fixedStart[D]{};
    IndexValueType              fixedSize[D]{};
    OffsetValueType             fixedStride[D]{};
    bool                        fixedAligned{ false };
    double                      KF[D][D]{};
    double                      kf0[D]{};

    // Moving buffer, addressed relative to its buffered region.
    const MovingImagePixelType * movingBuffer{ nullptr };
    IndexValueType               movingStart[D]{};
    IndexValueType               movingSize[D]{};
    OffsetValueType              movingStride[D]{};
    double                       movingPhysicalToIndex[D][D]{}; // continuous index = P (x - origin)
    double                       movingOrigin[D]{};

    // Fast path: moving continuous index (relative to the buffered region) = K * virtualIndex + k0.
    double K[D][D]{};
    double k0[D]{};

    // Fast path, edge handling of the moving interpolant: offsets of the 2^D corners (0 along an axis of size 1),
    // the largest index (size - 1), the overlap limit (size - 0.5) and the largest first corner (size - 2).
    OffsetValueType corner[NumberOfCorners]{};
    double          upper[D]{};
    double          limit[D]{};
    IndexValueType  maxBase[D]{};
    bool            movingAtLeastTwo{ false };

    // Fast path with a derivative: the transform Jacobian, affine in the virtual index: J0 + sum_j index_j Jj.
    std::vector<JacobianType> jacobianAtIndex;

    /** First sample of a row: its virtual index, its moving and fixed continuous indices; returns the row's first
     * fixed pixel when the grids are aligned. */
    const FixedImagePixelType *
    StartRow(SizeValueType row, double * index, double * movingRowStart, double * fixedRowStart) const;

    /** Fixed value of sample x of a row: read when the grids are aligned, interpolated otherwise (false outside). */
    bool
    FixedValue(const FixedImagePixelType * fixedRow, const double * fixedRowStart, double x, double & value) const;

    /** The multilinear moving value at a first corner offset and the fractions along each axis. */
    double
    Lerp(const double * frac, OffsetValueType offset) const;
  };

  /** One row of the fast path, clipped: samples outside [begin, end) cannot lie in the overlap; samples in
   * [innerBegin, innerEnd) (when the caller asked for them) lie strictly inside the moving image (0 <= c < size - 1
   * along every axis) and on the fixed grid (or where the caller's own fixed values are, see VisitRows), so they
   * need neither the overlap test nor edge clamping. */
  struct FastRow
  {
    static constexpr unsigned int D = Dimension;

    const SamplingGeometry *    geometry{ nullptr };
    double                      rowStart[D]{};
    double                      fixedRowStart[D]{};
    double                      step[D]{};
    const FixedImagePixelType * fixedRow{ nullptr };
    SizeValueType               row{ 0 }; // the row's number in the virtual region (0 .. numberOfRows - 1)
    IndexValueType              begin{ 0 };
    IndexValueType              end{ 0 };
    IndexValueType              innerBegin{ 0 };
    IndexValueType              innerEnd{ 0 };

    /** Sample x with the overlap test: false when it maps outside the moving image; otherwise the edge-clamped
     * fractions and first corner offset of its moving value. */
    bool
    MovingSample(IndexValueType x, double * frac, OffsetValueType & offset) const;

    /** Sample x of the interior: fractions and first corner offset, no test, no clamping. */
    void
    InteriorSample(IndexValueType x, double * frac, OffsetValueType & offset) const
    {
      const double dx = static_cast<double>(x);
      offset = 0;
      for (unsigned int d = 0; d < D; ++d)
      {
        const double         c = rowStart[d] + step[d] * dx;
        const IndexValueType base = static_cast<IndexValueType>(c);
        frac[d] = c - static_cast<double>(base);
        offset += base * geometry->movingStride[d];
      }
    }

    /** Fixed value of sample x (false outside the fixed image when it is interpolated). */
    bool
    FixedValue(IndexValueType x, double & value) const
    {
      return geometry->FixedValue(fixedRow, fixedRowStart, static_cast<double>(x), value);
    }
  };

  /** Per-work-unit sums for the derivative: valid samples; on the fast path, sum s dm/dc_k and sum s dm/dc_k i_j
   * over the samples (moving continuous index c, virtual index i); on the general path, the derivative itself.
   * Aligned to a cache line, so that work units updating their own sums never share one. */
  struct alignas(64) GradientSums
  {
    SizeValueType       validPoints{ 0 };
    double              A[Dimension]{};
    double              B[Dimension][Dimension]{};
    std::vector<double> derivative;
  };

  /** Throws unless the images, the moving transform and the virtual domain are set. */
  void
  VerifyInputsSet() const;

  /** Throws unless Initialize() has run successfully. */
  void
  VerifyInitialized() const;

  /** Describes this evaluation's sampling (fast or general path, work units, the fast path's index maps and, with
   * needJacobian, the affine Jacobian), and records GetUsedFastPath() and GetNumberOfWorkUnitsUsed(). */
  void
  PrepareSampling(SamplingGeometry & geometry, bool needJacobian) const;

  /** Throws the no-overlap error when no sample was valid. */
  void
  ThrowIfNoOverlap(const SamplingGeometry & geometry, SizeValueType validPoints) const;

  /** Runs function(workUnit) for every work unit of the geometry, on this class's threader; rethrows the first
   * exception of a work unit (in work-unit order). */
  template <typename TFunction>
  void
  ParallelizeWorkUnits(const SamplingGeometry & geometry, TFunction && function) const;

  /** Calls s = visitor(fixedValue, movingValue) for every sample of a work unit, on the fast or general path, counts
   * the samples in sums.validPoints and, with needGradient, adds s times the moving-value gradient to sums. */
  template <typename TVisitor>
  void
  VisitSamples(const SamplingGeometry & geometry, ThreadIdType workUnit, bool needGradient, TVisitor & visitor,
               GradientSums & sums) const;

  /** Fast path only: calls visitor(row) for every row of a work unit that can hold a sample, clipped (FastRow). The
   * interior range is computed when withInterior, the grids are aligned (or movingInteriorOnly: the caller has
   * fixed values of its own for every virtual sample and limits the interior to where they are defined) and the
   * moving image has at least two voxels along every axis; otherwise it is empty (innerBegin = innerEnd = end). */
  template <typename TRowVisitor>
  void
  VisitRows(const SamplingGeometry & geometry, ThreadIdType workUnit, bool withInterior, TRowVisitor & visitor,
            bool movingInteriorOnly = false) const;

  /** The derivative from the work units' GradientSums (added in work-unit order). */
  void
  AssembleDerivative(const SamplingGeometry & geometry, const std::vector<GradientSums> & sums,
                     DerivativeType & derivative) const;

private:
  void
  ComputeIntensityRange(const ImageBase<FixedImageDimension> * image, const void * buffer, bool isFixed,
                        double & minimum, double & maximum) const;

  /** The affine map x -> A x + t of a transform, in physical coordinates. (A struct rather than array references
   * in the signatures below, which SWIG cannot parse.) */
  struct AffineMap
  {
    double A[Dimension][Dimension]{};
    double t[Dimension]{};
  };

  bool
  IsFixedGridAligned(const AffineMap & fixedMap) const;

  void
  PrepareFastPath(SamplingGeometry & geometry, const AffineMap & movingMap, const AffineMap & fixedMap,
                  bool needJacobian) const;

  /** Clips a row; false when no sample of it can lie in the overlap. */
  bool
  ClipRow(const SamplingGeometry & geometry, SizeValueType row, bool withInterior, bool movingInteriorOnly,
          FastRow & fastRow) const;

  template <typename TVisitor>
  void
  VisitSamplesFast(const SamplingGeometry & geometry, ThreadIdType workUnit, bool needGradient, TVisitor & visitor,
                   GradientSums & sums) const;

  template <typename TVisitor>
  void
  VisitSamplesGeneric(const SamplingGeometry & geometry, ThreadIdType workUnit, bool needGradient, TVisitor & visitor,
                      GradientSums & sums) const;

  ThreadIdType               m_MaximumNumberOfWorkUnits;
  mutable ThreadIdType       m_NumberOfWorkUnitsUsed{ 1 };
  MultiThreaderBase::Pointer m_Threader;

  double m_FixedIntensityMinimum{ 0.0 };
  double m_FixedIntensityMaximum{ 0.0 };
  double m_MovingIntensityMinimum{ 0.0 };
  double m_MovingIntensityMaximum{ 0.0 };

  mutable bool m_UsedFastPath{ false };
};
} // end namespace itk

#ifndef ITK_MANUAL_INSTANTIATION
#  include "itkOverlapSamplingImageToImageMetricv4.hxx"
#endif

#endif
