/*=========================================================================
 *  The phantom generators of the validation corpus (issue 26): independent
 *  ways of making RIRE-like MR / CT / PET patients with an exact ground
 *  truth, so that accuracy is measured on images whose making no registration
 *  setting was chosen on. Every generator draws its poses with the convention
 *  of tsallisPhantom.h, W_i(p) = R_i (p - c_i) + m + t_i, and the truth of a
 *  registration with the MR fixed is W_moving^{-1} o W_mr.
 *
 *  colin-rire  tsallis phantom's own model (tsallisPhantom.h): Colin27 1 mm T1
 *              as the MR, hard k-means labels, 9 mm PET, Gaussian slice profiles,
 *              RIRE grids, NIfTI files.
 *  fuzzy       brain anatomy from the 0.5 mm ch2better.nii.gz: partial-volume
 *              memberships of CSF, grey and white matter (the fractions of its
 *              eight 0.5 mm sub-voxels in each 1 mm model voxel), fuzzy
 *              bone / soft-tissue memberships outside the brain (ITK Maurer
 *              distance, flood-filled air); the MR is synthesised from the
 *              memberships (no Colin27 texture), with a smooth multiplicative
 *              bias field (exp of a random quadratic) and Rician noise; PET
 *              activity ratios drawn per seed (grey 8-12, white 2-4, CSF 0.5-1.5,
 *              soft tissue 1-2.5, bone 0.3-0.8) and an anisotropic Gaussian PSF
 *              (in-plane and axial FWHM each drawn in 6-10 mm); every image
 *              integrates over its slice (box profile, 8 sub-slices); Poisson
 *              PET counts, Gaussian CT noise; RIRE grids; MR slab shifted along
 *              its axis by up to 20 mm (it covers a different part of the head);
 *              MetaImage (.mha) files.
 *  modern      hard labels from the AAL atlas (aal.nii.gz: every AAL region is
 *              grey matter, with its own FDG uptake, 0.75-1.25 of the grey mean
 *              drawn per region and seed), white matter and CSF by 2-means of
 *              the remaining brain; the MR is the Colin27 T1 with a gamma of
 *              0.85 and a linear coil-sensitivity gradient, point-sampled (no
 *              slice profile) on a 256 x 256 x 36 slab of 0.94 x 0.94 x 3 mm
 *              placed 20 mm off the brain's centre at most; a thin-slice CT
 *              (512 x 512 x 100, 0.49 x 0.49 x 1.5 mm) with a 12 degree gantry
 *              tilt in its direction cosines; a modern PET on a 2 mm isotropic
 *              128 x 128 x 80 grid with flipped x and y axes, isotropic PSF of
 *              6-7.5 mm FWHM drawn per seed, Poisson counts; NRRD files.
 *  inia        the held-out generator (tsallisIniaPhantom.h; no setting is
 *              chosen on it): not Colin27 but the INIA19 macaque brain with
 *              its NeuroMaps labels scaled to a human-sized head, skull and
 *              scalp by distance maps; a T2-weighted oblique 2D MR slab (4 mm
 *              slices every 5 mm, coil-bump inhomogeneity); a head CT with
 *              beam hardening, streaks and a headrest; an amyloid-like PET of
 *              4.5-6 mm FWHM on 3.3 mm voxels; NIfTI (.nii.gz) files.
 *  itk-head    a second held-out generator (tsallisItkHeadPhantom.h): the
 *              T1 head of another subject from ITK's example data (not
 *              Colin27, not INIA19), soft Gaussian-mixture posteriors, the
 *              subject's own skull and scalp; a sagittal proton-density MR
 *              with a posterior loop-coil profile; a 0.45 mm, 2 mm-slice CT
 *              of part of the head with correlated low-dose noise; an FDG-like
 *              PET with a tailed PSF on an older scanner's 2.06 x 2.06 x
 *              2.425 mm grid, scatter and a randoms floor; MetaImage files
 *              with detached compressed data (.mhd + .zraw).
 *=========================================================================*/
#ifndef tsallisCorpusPhantoms_h
#define tsallisCorpusPhantoms_h

#include "tsallisJson.h"
#include "tsallisPhantom.h"

#include <string>
#include <vector>

namespace tsallis
{

/** The generators, "colin-rire" (tsallis phantom's own) first. */
std::vector<std::string>
PhantomGeneratorNames();

/** Throws std::invalid_argument naming the generators when name is not one. */
void
VerifyPhantomGeneratorName(const std::string & name);

/** One image of a corpus patient. */
struct CorpusModality
{
  std::string                   name; ///< mr, ct, pet
  PhantomGeometry               geometry;
  PhantomImageType::Pointer     image;
  PhantomTransformType::Pointer imageToModel; ///< W_i
  double                        rotationDegrees[3]{ 0, 0, 0 };
  double                        translationMm[3]{ 0, 0, 0 };
  Json                          acquisition; ///< what the generator did to make it (PSF, slice profile, noise, ...)
};

struct CorpusPhantom
{
  std::string                   generator;
  unsigned int                  seed{ 1 };
  std::string                   extension;         ///< file extension of the images: ".mha", ".nrrd", ".nii.gz", ".mhd"
  std::string                   rireMr{ "MR_T1" }; ///< the MR's modality in the RIRE truth files (MR_T1, MR_T2, MR_PD)
  CorpusModality                mr;
  CorpusModality                ct;
  CorpusModality                pet;
  PhantomTransformType::Pointer ctTruth;  ///< MR physical -> CT physical
  PhantomTransformType::Pointer petTruth; ///< MR physical -> PET physical
  Json                          model;    ///< the tissue model's numbers
};

/** Synthesises a patient with the generator "fuzzy", "modern", "inia" or "itk-head" (colin-rire is
 * SynthesisePhantom()) from the templates of mricron-data in templateDirectory (ch2.nii.gz, ch2bet.nii.gz and
 * ch2better.nii.gz or aal.nii.gz; inia19-t1-brain.nii.gz and inia19-NeuroMaps.nii.gz) or, for itk-head, from ITK's
 * example data in templateDirectory (KmeansTest_T1UCharRaw.nii.gz, KmeansTest_T1RawSkullStrip.nii.gz; see
 * ItkHeadPhantomDefaultDataDirectory()).
 * Throws InputError when a template is missing, std::invalid_argument for another generator. */
CorpusPhantom
SynthesiseCorpusPhantom(const std::string & generator, const std::string & templateDirectory, unsigned int seed,
                        bool addNoise);

/** The header of apps/tsallis/phantom/ that describes a generator's model ("tsallisIniaPhantom.h", ...). */
std::string
CorpusPhantomHeader(const std::string & generator);

/** The templates a generator reads from templateDirectory. */
std::vector<std::string>
CorpusPhantomInputs(const std::string & generator, const std::string & templateDirectory);

/** phantom.json of a corpus patient: generator, seed, model, and per image its file, geometry, pose and
 * acquisition, and both truths. */
Json
DescribeCorpusPhantom(const CorpusPhantom & phantom);

} // namespace tsallis

#endif
