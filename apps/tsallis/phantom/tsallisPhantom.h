/*=========================================================================
 *  A RIRE-like synthetic patient (MR T1, CT, PET with known rigid poses)
 *  built from the Colin27 T1 template (Holmes et al. 1998; Debian package
 *  mricron-data: ch2.nii.gz, the BET brain ch2bet.nii.gz).
 *
 *  TISSUE MODEL (1 mm, on the grid of ch2.nii.gz), BuildTissueModel():
 *  1. brain = ch2bet > 0. Its T1 values are split into CSF / grey / white
 *     matter by 1D k-means with 3 classes (initial means at the 5th, 50th and
 *     95th percentiles; thresholds at the midpoints of the final means).
 *  2. air = the voxels darker than airThreshold = 0.25 * (grey-matter mean)
 *     connected (6-neighbourhood) to the four lateral faces or the top face of
 *     the volume (flood fill), and never closer than 8 mm to the brain.
 *  3. Every other non-brain voxel, with d its (chamfer) distance to the brain:
 *     - T1 < darkThreshold = (CSF mean + grey mean) / 2 ("dark" in T1):
 *       d <= 2 mm: CSF (subarachnoid CSF outside the BET mask);
 *       d <= 14 mm: bone (the skull is the dark band between brain and scalp);
 *       further: air (internal cavities: airway, sinuses far from the brain);
 *     - otherwise: soft tissue (scalp, fat, muscle).
 *     Eyes and other dark structures within 14 mm of the brain become bone:
 *     a known simplification.
 *  MODALITIES, from the model, each with the RIRE geometry (RireGeometry()):
 *  - MR T1: the Colin27 T1 itself, slice profile blurred along z
 *    (FWHM = slice thickness), Rician noise sigma = 2% of the white-matter mean.
 *  - CT (Hounsfield units): air -1000, soft tissue 40, CSF 15, grey 40, white 25,
 *    bone 700 + 1200 * (darkThreshold - T1) / darkThreshold clamped to [700, 1900]
 *    (darker in T1 = denser bone); z slice profile; Gaussian noise 8 HU.
 *  - PET (FDG-like): grey 10, white 3, CSF 1, soft tissue 2, bone 0.5, air 0;
 *    blurred with a 9 mm FWHM Gaussian (plus the 8 mm slice profile along z);
 *    noise sigma = 0.05 * sqrt(value * 10), clamped at 0.
 *  POSES: image i's physical point p shows the model point
 *    W_i(p) = R_i (p - c_i) + m + t_i
 *  (c_i the centre of image i's field of view, m the centre of mass of the
 *  brain in the model, R_i a rotation by Euler angles drawn uniformly in
 *  [-maxRotation, maxRotation] degrees about each axis, t_i drawn uniformly in
 *  [-maxTranslation, maxTranslation] mm per axis, all from the seed; ITK's
 *  Euler3DTransform angle convention). The ground truth of a registration with
 *  MR fixed and CT moving is T_ct = W_ct^{-1} o W_mr : MR physical -> CT
 *  physical, exactly what ImageRegistrationMethodv4 should return.
 *  ORIGIN / DIRECTION CONVENTIONS: MR and PET have RIRE's origin 0 (first voxel
 *  centre at (0,0,0)) and identity direction; the CT has a scanner-like origin
 *  that puts the centre of its field of view at (0,0,0), so that tools must use
 *  the image geometry, not the voxel indices.
 *=========================================================================*/
#ifndef tsallisPhantom_h
#define tsallisPhantom_h

#include "tsallisCommon.h"

#include "itkEuler3DTransform.h"
#include "itkImage.h"

#include <string>

namespace tsallis
{

using PhantomImageType = itk::Image<float, 3>;
using PhantomLabelImageType = itk::Image<unsigned char, 3>;
using PhantomTransformType = itk::Euler3DTransform<double>;

/** Tissue classes of the model (values of PhantomLabelImageType). */
enum class Tissue : unsigned char
{
  Air = 0,
  SoftTissue = 1,
  Bone = 2,
  CSF = 3,
  GreyMatter = 4,
  WhiteMatter = 5
};

/** The 1 mm tissue model. */
struct TissueModel
{
  PhantomImageType::Pointer      t1;     ///< the Colin27 T1
  PhantomLabelImageType::Pointer labels; ///< Tissue classes
  PhantomImageType::Pointer      ct;     ///< CT values (HU) at 1 mm, before blur and noise
  PhantomImageType::Pointer      pet;    ///< PET uptake at 1 mm, before blur and noise
  double                         csfMean{ 0 };
  double                         greyMean{ 0 };
  double                         whiteMean{ 0 };
  double                         airThreshold{ 0 };
  double                         darkThreshold{ 0 };
  itk::Point<double, 3>          brainCentre; ///< centre of mass of the brain mask (model physical, mm)
};

/** Build the model from a T1 and a brain-extracted T1 (or mask: brain = value > 0) on the same grid. Throws
 * std::runtime_error when the grids differ or the brain is empty. */
TissueModel
BuildTissueModel(const PhantomImageType * t1, const PhantomImageType * brain);

/** The brain mask next to a T1: ".../ch2.nii.gz" -> ".../ch2bet.nii.gz" (the name with "bet" before the extension). */
std::string
BrainMaskPathFor(const std::string & colinT1Path);

/** Read ch2.nii.gz and the ch2bet.nii.gz next to it (throws InputError when missing) and build the model. */
TissueModel
BuildTissueModel(const std::string & colinT1Path);

/** The geometry of an image. */
struct PhantomGeometry
{
  itk::Size<3>              size;
  itk::Vector<double, 3>    spacing;
  itk::Point<double, 3>     origin;
  itk::Matrix<double, 3, 3> direction;
  itk::Point<double, 3>
  Centre() const; ///< physical centre of the field of view (centre of the voxel-centre box)
};

/** The pose W(p) = R (p - c) + m + t of an image of geometry g (c its Centre()): R the Euler3DTransform rotation by
 * the given angles (degrees, about x, y, z), t the translation (mm), m the model point shown at the centre. */
PhantomTransformType::Pointer
MakeImageToModel(const PhantomGeometry & g, const itk::Point<double, 3> & m, const double rotationDegrees[3],
                 const double translationMm[3]);

/** A point as a JSON array of its three coordinates. */
Json
PhantomPointJson(const itk::Point<double, 3> & p);

/** An Euler3DTransform as JSON: class, parameters (angles in radians, then translation in mm), centre, matrix and
 * offset. */
Json
PhantomTransformJson(const PhantomTransformType * t);

/** RIRE geometry of "mr" (256x256x26, 1.25x1.25x4 mm), "ct" (512x512x29, 0.65x0.65x4 mm) or "pet"
 * (128x128x15, 2.59x2.59x8 mm), with the origin conventions above. */
PhantomGeometry
RireGeometry(const std::string & modality);

struct PhantomOptions
{
  unsigned int seed{ 1 };
  double       maxRotationDegrees{ 4.0 };
  double       maxTranslationMm{ 5.0 };
  bool         addNoise{ true };
  bool         makeLabels{ true }; ///< also resample the labels (nearest neighbour) on each grid
};

struct PhantomModality
{
  std::string                    name; ///< "mr", "ct", "pet"
  PhantomImageType::Pointer      image;
  PhantomLabelImageType::Pointer labels;       ///< nearest-neighbour tissue labels (if makeLabels)
  PhantomTransformType::Pointer  imageToModel; ///< W_i: image physical -> model physical
  double                         rotationDegrees[3]{ 0, 0, 0 };
  double                         translationMm[3]{ 0, 0, 0 };
};

struct Phantom
{
  PhantomModality               mr;
  PhantomModality               ct;
  PhantomModality               pet;
  PhantomTransformType::Pointer ctTruth;  ///< MR physical -> CT physical (fixed MR, moving CT)
  PhantomTransformType::Pointer petTruth; ///< MR physical -> PET physical
  PhantomOptions                options;
};

/** Draw the poses from options.seed and synthesise the three images in memory. */
Phantom
SynthesisePhantom(const TissueModel & model, const PhantomOptions & options);

/** The truth W_moving^{-1} o W_fixed (fixed physical -> moving physical), centred on the fixed image's centre. */
PhantomTransformType::Pointer
ComposeTruth(const PhantomTransformType * fixedToModel, const PhantomTransformType * movingToModel,
             const itk::Point<double, 3> & centre);

/** A JSON description of the model, the poses and the truth transforms. */
Json
DescribePhantom(const TissueModel & model, const Phantom & phantom);

} // namespace tsallis

#endif
