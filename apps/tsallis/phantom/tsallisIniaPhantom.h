/*=========================================================================
 *  The corpus generator "inia" (issue 26): the held-out generator, on which
 *  no registration setting is chosen. Nothing of it comes from Colin27.
 *
 *  ANATOMY: the INIA19 rhesus macaque template (Rohlfing et al. 2012;
 *  Debian package mricron-data: inia19-t1-brain.nii.gz, 0.5 mm T1 of the
 *  brain only, and its NeuroMaps labels inia19-NeuroMaps.nii.gz), scaled per
 *  seed to a human-sized brain about its centre of mass (isotropic scale
 *  drawn in [1.9, 2.15], times a factor in [0.96, 1.04] per axis) and
 *  resampled on a 1 mm model grid (T1 linear, labels nearest neighbour).
 *  TISSUE MODEL: brain = scaled T1 above 40 % of its 5th percentile; CSF,
 *  grey and white matter by 3-means of its T1 (hard classes for the PET,
 *  piecewise-linear maps of the T1 through the three means for the MR and
 *  CT, so their brains keep the template's partial volumes). Outside the
 *  brain, by d the Euclidean (ITK Maurer) distance to it: a CSF rim of
 *  thickness c in [1.5, 3] mm; a skull of thickness k(u) = k0 (1 + 0.25 v1.u
 *  + 0.2 ((v2.u)^2 - 1/3)) varying with the direction u from the brain's
 *  centre (k0 in [5.5, 7.5] mm, v1, v2 random unit vectors, k in [3.5, 11]),
 *  with outer and inner tables (the outer and inner 30 %) and a diploe
 *  between them where k >= 4 mm; a scalp of thickness s(u) = s0 (1 + 0.2
 *  v3.u), s0 in [4.5, 7] mm, whose middle third is subcutaneous fat; air
 *  beyond.
 *  MR: T2-weighted (CSF bright): CSF 95-105, grey 58-66, white 38-46, the
 *  iron-rich pallidum and substantia nigra 0.8 x, bone 4, diploe (marrow)
 *  35-50, scalp 35, fat 60-75; a clinical 2D slab of 256 x 256 x 24 slices of
 *  0.9 x 0.9 mm, 4 mm thick every 5 mm (a trapezoidal slice profile of FWHM
 *  4 mm, 10 sub-slices: a 1 mm gap), oblique (direction cosines tilted 5-20
 *  degrees about x per seed), shifted up to 15 mm along the model's z on top
 *  of its pose (it covers 120 mm of the head); a multiplicative inhomogeneity
 *  of 2-4 Gaussian bumps (coil elements: 1 + sum a_k exp(-|x - mu_k|^2 /
 *  (2 sigma_k^2)), a_k in [0.15, 0.4], sigma_k in [40, 70] mm, mu_k on a
 *  ring of 70-100 mm about the slab's axis); Rician noise sigma 2.5.
 *  CT: 512 x 512 x 52 at 0.5 x 0.5 x 3 mm, triangular slice profile of FWHM
 *  3 mm (4 sub-slices), origin at a couch position 350-500 mm below the
 *  scanner's isocentre; HU: air -1000, fat -90, scalp 40, CSF 8, grey 38,
 *  white 28 (piecewise linear in the T1), tables 1500-1900, diploe 500-800;
 *  beam-hardening-like darkening of the brain under the skull, b (k / k0)
 *  exp(-depth / 5 mm) HU with b in [8, 18]; 3-6 streaks through the lowest
 *  20-40 % of the slices (Gaussian line profiles of +-15-40 HU); a carbon
 *  headrest (300 HU, 3 mm, U-shaped, at least 5 mm below the head) and the
 *  table (100 HU, 8 mm) in the CT's frame, outside the head; Gaussian noise
 *  sigma 12 HU; values rounded to whole HU.
 *  PET: amyloid-like tracer: high non-specific white-matter uptake a_w in
 *  [5, 7], grey matter 0.5-0.6 a_w, cerebellar cortex (the reference region,
 *  from the NeuroMaps labels) 0.45-0.55 a_w; per seed amyloid-negative
 *  (probability 1/2) or positive with a load P in [0.5, 1]: the precuneus,
 *  cingulate, frontal, orbital, parietal, temporal and insular cortex and the
 *  striatum get (1 + P f_r) of the grey value, f_r in [0.6, 1.1] drawn per
 *  NeuroMaps region; thalamus 0.75 a_w, CSF 0.12 a_w, bone 0.15 a_w, diploe
 *  0.25 a_w, scalp 0.2 a_w, fat 0.08 a_w; a scatter background of 0.1 x the
 *  activity blurred with 60 mm FWHM; a sharp PSF (in-plane and axial FWHM
 *  each drawn in [4.5, 6] mm); 80 x 80 x 48 voxels of 3.3 mm, point-sampled,
 *  centred 80-140 mm off the scanner's origin along z; Poisson counts of 5
 *  per unit of activity.
 *  POSES: W_i(p) = R_i (p - c_i) + m + t_i (tsallisPhantom.h), rotations up
 *  to 10 degrees and translations up to 15 mm per axis for all three images.
 *  FILES: NIfTI (.nii.gz).
 *=========================================================================*/
#ifndef tsallisIniaPhantom_h
#define tsallisIniaPhantom_h

#include "tsallisCorpusPhantoms.h"

#include <string>
#include <vector>

namespace tsallis
{
/** The templates of the generator inia (in the directory of mricron-data's templates). */
std::vector<std::string>
IniaPhantomTemplateNames();

/** A patient of the generator inia from the templates in templateDirectory; throws InputError when one is missing. */
CorpusPhantom
SynthesiseIniaPhantom(const std::string & templateDirectory, unsigned int seed, bool addNoise);
} // namespace tsallis

#endif
