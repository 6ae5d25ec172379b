/*=========================================================================
 *  The corpus generator "itk-head" (issue 26): a second held-out generator,
 *  on which no registration setting is chosen. Nothing of it comes from
 *  Colin27 or INIA19, nor from an atlas defined on them.
 *
 *  ANATOMY: the T1-weighted head of another (adult human) subject that ITK's
 *  examples ship (Debian package insighttoolkit5-examples, directory
 *  examples/Data): KmeansTest_T1UCharRaw.nii.gz, 128 x 128 x 62 coronal
 *  slices of 2 x 2 x 3 mm with skull, scalp, face and neck, and its brain
 *  mask KmeansTest_T1RawSkullStrip.nii.gz (labels 5 and 6). Per seed the
 *  head is scaled about the brain's centre of mass by a factor in
 *  [0.95, 1.05] per axis and resampled on a 1 mm model grid (T1 by a cubic
 *  B-spline, the brain mask linearly: a partial-volume brain fraction b).
 *  The source's field of view ends 186 mm along anterior-posterior, through
 *  the forehead: the model's head is cut flat there (air beyond).
 *  TISSUE MODEL: soft posteriors of Gaussian mixtures fitted by EM to the
 *  T1 (512-bin histograms): three classes in the brain (CSF, grey, white;
 *  one variance shared by the classes; fitted on b >= 0.5) and three
 *  outside it in the head (dark: bone and CSF, mid: scalp and muscle,
 *  bright: fat and marrow; a variance each; fitted within 20 mm of the
 *  brain). The head is the complement of the air flood-filled from the
 *  model's faces but its bottom (T1 below a third of the brain's CSF mean,
 *  further than 5 mm from the brain), its border smoothed to a head
 *  fraction h (Gaussian, sigma 0.8 mm). Every voxel is a
 *  mixture: b times the brain posteriors and (h - b) times the outer ones,
 *  these split by the Maurer distance d to the brain: dark is CSF for
 *  d < c (c in [1, 2.5] mm per seed), bone for d up to c + 12 mm, fading
 *  to soft tissue at c + 20 mm; bright is diploe (marrow) for d < c + 7 mm,
 *  subcutaneous fat beyond; mid is soft tissue. The skull's shape and
 *  thickness are the subject's own (its dark band in the T1).
 *  MR: proton-density weighted (CSF 85-95, grey 75-82, white 60-67, fat
 *  85-95, soft tissue 50-58, marrow 55-65, bone 5-10; per seed), a 2D
 *  SAGITTAL acquisition (slices along the head's left-right axis, rows
 *  along anterior-posterior, columns from head to foot): 256 x 256 x 34 at
 *  0.94 x 0.94 mm, slices 3 mm thick every 4 mm (a cos^2 slice profile of
 *  FWHM 3 mm, six sub-slices), covering 136 mm of the head's width, the
 *  slab shifted up to 10 mm left or right on top of its pose; the receive
 *  sensitivity of a posterior loop (surface) coil of radius R in [70, 100]
 *  mm, D in [110, 140] mm behind the slab's centre, on a uniform volume-coil
 *  part: g = a0 + a1 ((R^2 + D^2) / (R^2 + |x - x_coil|^2))^(3/2), a1 in
 *  [0.12, 0.25], a0 = 1 - a1 (g = 1 at the slab's centre); Rician noise
 *  sigma 2.5.
 *  CT: 512 x 512 x 56 at 0.45 x 0.45 x 2 mm (a 230 mm field of view, 112 mm
 *  of the head: partial coverage, shifted up to 25 mm along the head's
 *  axis on top of the pose); HU per seed: bone 1200-1600, diploe 450-750,
 *  grey 36-42, white 26-31, CSF 3-10, soft tissue 40-55, fat -110 to -80,
 *  air -1000; an erf-edged slice profile (a 2 mm box convolved with a
 *  Gaussian of sigma 0.45 mm, five sub-slices); low-dose noise: Gaussian of
 *  sigma 30-40 HU correlated in the slice (white noise filtered by a
 *  Gaussian of sigma 0.7 mm, rescaled to the drawn sigma).
 *  PET: FDG-like: grey matter 3-4 times white matter (2.5 units), with a
 *  smooth physiological variation of the grey uptake (1 + the sum of three
 *  random plane waves of amplitude 0.03-0.06 and wavelength 60-120 mm),
 *  CSF 0.05, bone 0.12, marrow 0.3, soft tissue 0.35 and fat 0.1 of white;
 *  a PSF of a Gaussian core and a tail (0.8 G(core) + 0.2 G(2.5 core)),
 *  the core's in-plane FWHM drawn in [5, 6.5] mm and its axial FWHM in
 *  [6.5, 8] mm; an older whole-body scanner's brain mode: 128 x 128 x 63
 *  voxels of 2.06 x 2.06 x 2.425 mm, each the mean over the voxel (2 x 2 x 2
 *  sub-samples); scatter 0.12 x the activity blurred with 80 mm FWHM in the
 *  plane and 50 mm axially, left in the image; a randoms floor r = 0.08 x
 *  white over the whole field of view; Poisson counts of 8 per unit of
 *  (activity + scatter + r), randoms subtracted: values (counts / 8 - r),
 *  negative in the background as in a randoms-corrected scan.
 *  POSES: W_i(p) = R_i (p - c_i) + m + t_i (tsallisPhantom.h), rotations up
 *  to 12 degrees and translations up to 12 mm per axis for all three images.
 *  FILES: MetaImage with detached, compressed data (mr.mhd + mr.zraw, ...).
 *=========================================================================*/
#ifndef tsallisItkHeadPhantom_h
#define tsallisItkHeadPhantom_h

#include "tsallisCorpusPhantoms.h"

#include <string>
#include <vector>

namespace tsallis
{
/** Where the Debian package insighttoolkit5-examples installs ITK's example data, the generator itk-head's input. */
std::string
ItkHeadPhantomDefaultDataDirectory();

/** The images the generator itk-head reads (in ITK's example data directory). */
std::vector<std::string>
ItkHeadPhantomInputNames();

/** A patient of the generator itk-head from the images in dataDirectory; throws InputError when one is missing. */
CorpusPhantom
SynthesiseItkHeadPhantom(const std::string & dataDirectory, unsigned int seed, bool addNoise);
} // namespace tsallis

#endif
