/*=========================================================================
 *  The building blocks the corpus generators share (defined in
 *  tsallisCorpusPhantoms.cxx): reading a template, distance maps, the
 *  centred grids, drawing a pose with the convention of tsallisPhantom.h,
 *  acquiring a model through a pose, blur and noise. Internal to the
 *  phantom generators (namespace tsallis::corpus); the generators' public
 *  interface is tsallisCorpusPhantoms.h.
 *=========================================================================*/
#ifndef tsallisCorpusPhantomTools_h
#define tsallisCorpusPhantomTools_h

#include "tsallisCorpusPhantoms.h"
#include "tsallisPhantomRandom.h"

#include "itkAffineTransform.h"

#include <array>
#include <string>
#include <vector>

namespace tsallis
{
namespace corpus
{
using LabelImageType = itk::Image<unsigned char, 3>;
constexpr double pi = 3.14159265358979323846;
constexpr double fwhmToSigma = 1.0 / 2.354820045030949;

/** directory/name. */
std::string
TemplatePath(const std::string & directory, const std::string & name);

/** Reads directory/name as float pixels; throws InputError naming the Debian package mricron-data when it is missing.
 */
PhantomImageType::Pointer
ReadTemplate(const std::string & directory, const std::string & name);

/** An image on the grid of reference, filled with value. */
PhantomImageType::Pointer
NewImageLike(const PhantomImageType * reference, float value);

std::size_t
VoxelCount(const itk::ImageBase<3> * image);

/** Signed Euclidean distance (mm) to the border of mask > 0: positive outside, negative inside (ITK's Maurer). */
PhantomImageType::Pointer
SignedDistance(const PhantomImageType * mask);

/** Euclidean distance (mm) of every voxel to the voxels where mask > 0 (0 inside), ITK's Maurer transform. */
std::vector<float>
DistanceToMask(const PhantomImageType * mask);

/** The air around the head: voxels below threshold and further than minimumDistance mm from the brain, connected
 * (ITK's flood fill, face neighbours) to such voxels on the volume's faces other than its bottom one. */
std::vector<unsigned char>
AirAroundHead(const PhantomImageType * t1, double threshold, const std::vector<float> & distance,
              float minimumDistance);

/** Two-means of the given values (started at their 25th and 75th percentiles); returns the midpoint of the means. */
double
TwoMeansThreshold(std::vector<float> values);

double
Median(std::vector<float> values);

/** The centre of mass of the voxels where mask > 0 (physical, mm) and, when low and high are given, their bounding
 * box. Throws std::runtime_error "<what> is (nearly) empty" when fewer than 1000 voxels are > 0. */
itk::Point<double, 3>
MaskCentre(const PhantomImageType * mask, const std::string & what = "the corpus phantom's brain mask",
           std::array<double, 3> * low = nullptr, std::array<double, 3> * high = nullptr);

/** A grid whose field of view is centred on the physical origin. */
PhantomGeometry
CentredGeometry(const itk::Size<3> & size, const std::array<double, 3> & spacing,
                const itk::Matrix<double, 3, 3> & direction);

/** Draws a pose (angles in [-maxRotation, maxRotation] degrees, translations in [-maxTranslation, maxTranslation]
 * mm) and an extra shift along the model's z axis in [-maxSlabShift, maxSlabShift] mm; sets modality.imageToModel
 * from modality.geometry. */
void
DrawCorpusPose(PhantomRandom & random, double maxRotation, double maxTranslation, double maxSlabShift,
               const itk::Point<double, 3> & brainCentre, CorpusModality & modality);

/** Samples the model through W on the geometry with linear interpolation; with subSlices > 1 every voxel is the mean
 * of subSlices points spread evenly over its slice (a box slice profile of the slice thickness). */
PhantomImageType::Pointer
Acquire(const PhantomImageType * model, const PhantomTransformType * imageToModel, const PhantomGeometry & g,
        unsigned int subSlices, float background);

/** Samples the model through W on the geometry with a slice profile: every voxel is the weighted mean of the
 * (linearly interpolated) points at the given offsets from its centre, in mm along the image's three axes. */
PhantomImageType::Pointer
AcquireAveraged(const PhantomImageType * model, const PhantomTransformType * imageToModel, const PhantomGeometry & g,
                const std::vector<std::array<double, 3>> & offsets, const std::vector<double> & weights,
                float background);

/** The record of a slice profile: its kind, the offsets along the slice normal (mm) and the weights. */
Json
ProfileJson(const std::string & kind, const std::vector<double> & offsets, const std::vector<double> & weights);

/** Anisotropic Gaussian blur of the model: FWHM in mm along its x, y and z axes. */
PhantomImageType::Pointer
BlurModel(const PhantomImageType * model, double fwhmX, double fwhmY, double fwhmZ);

/** Multiplies the image by exp(sum c_ijk P_i(u) P_j(v) P_k(w)) over Legendre polynomials of degree i + j + k in
 * 1..2 of the index coordinates scaled to [-1, 1]; the nine coefficients are drawn from N(0, sigma^2). */
Json
ApplyQuadraticBias(PhantomImageType * image, PhantomRandom & random, double sigma);

void
AddRicianNoise(PhantomImageType * image, PhantomRandom & random, double sigma);

void
AddGaussianNoise(PhantomImageType * image, PhantomRandom & random, double sigma);

/** Poisson counts of mean countsPerUnit * (value + floor), divided back by countsPerUnit, less the floor (a randoms
 * floor that a scanner subtracts; 0: plain counts of the value). */
void
AddPoissonNoise(PhantomImageType * image, PhantomRandom & random, double countsPerUnit, double floor = 0.0);

/** [a, b, c] as JSON. */
Json
Triple(double a, double b, double c);

itk::Matrix<double, 3, 3>
Identity();

/** The map from a model scaled by scale about the source point q0 back to the source: q = S^-1 p + q0. */
itk::AffineTransform<double, 3>::Pointer
ScalingToSource(const std::array<double, 3> & scale, const itk::Point<double, 3> & q0);

/** A patient of the generator with its model's description and the three images' names (mr, ct, pet), before any
 * pose or image. */
CorpusPhantom
StartCorpusPhantom(const std::string & generator, unsigned int seed, const std::string & extension, const Json & model);
} // namespace corpus
} // namespace tsallis

#endif
