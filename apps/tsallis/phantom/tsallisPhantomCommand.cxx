/*=========================================================================
 *  tsallis phantom: synthesise a RIRE-like MR/CT/PET patient from Colin27
 *  with known poses (see tsallisPhantom.h for the model).
 *=========================================================================*/
#include "tsallisCommands.h"
#include "tsallisCommon.h"
#include "tsallisCorpusPhantoms.h"
#include "tsallisItkHeadPhantom.h"
#include "tsallisPhantom.h"
#include "tsallisRire.h"

#include "itkImageFileWriter.h"

#include <chrono>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>

#include <unistd.h>

namespace
{
std::string
Triple(const double v[3])
{
  std::ostringstream os;
  os.precision(4);
  os << std::fixed << v[0] << ", " << v[1] << ", " << v[2];
  return os.str();
}

std::string
Markdown(const tsallis::Phantom & phantom)
{
  std::ostringstream os;
  os << "# RIRE-like phantom (seed " << phantom.options.seed << ")\n\n"
     << "Synthesised by `tsallis phantom` from the Colin27 T1 (ch2.nii.gz) and its brain mask (ch2bet.nii.gz).\n"
     << "Tissue model and conventions: apps/tsallis/phantom/tsallisPhantom.h; all numbers: phantom.json.\n\n"
     << "| image | size | spacing (mm) | rotation (deg, x y z) | translation (mm) |\n|---|---|---|---|---|\n";
  for (const auto * m : { &phantom.mr, &phantom.ct, &phantom.pet })
  {
    const auto g = tsallis::RireGeometry(m->name);
    os << "| " << m->name << ".nii.gz | " << g.size[0] << "x" << g.size[1] << "x" << g.size[2] << " | " << g.spacing[0]
       << "x" << g.spacing[1] << "x" << g.spacing[2] << " | " << Triple(m->rotationDegrees) << " | "
       << Triple(m->translationMm) << " |\n";
  }
  os << "\nGround truth for a registration with the MR fixed:\n\n"
     << "- `ct_truth.tfm`, `pet_truth.tfm`: ITK transforms mapping MR physical points to CT / PET physical points\n"
     << "  (what `ImageRegistrationMethodv4` returns for a perfect registration).\n"
     << "- `ct_truth_rire.txt`, `pet_truth_rire.txt`: RIRE transformation files: the 8 corner voxel centres of\n"
     << "  the CT / PET volume and their positions in MR space (the inverse mapping, as RIRE defines it).\n";
  return os.str();
}

/** Writes a patient of the corpus generators (fuzzy, modern, inia, itk-head) into dir; returns the names written. */
std::vector<std::string>
WriteCorpusPhantom(const tsallis::CorpusPhantom & phantom, const std::filesystem::path & dir)
{
  using namespace tsallis;
  const auto               path = [&dir](const std::string & name) { return (dir / name).string(); };
  std::vector<std::string> written;
  for (const auto * m : { &phantom.mr, &phantom.ct, &phantom.pet })
  {
    if (phantom.extension == ".mhd")
    {
      tsallis::WriteImage<3>(m->image, (dir / (m->name + ".mhd")).string(), true);
      written.push_back(m->name + ".mhd");
      written.push_back(m->name + ".zraw");
      continue;
    }
    WriteImage<3>(m->image, path(m->name + phantom.extension));
    written.push_back(m->name + phantom.extension);
  }
  WriteTransform(phantom.ctTruth, path("ct_truth.tfm"));
  WriteTransform(phantom.petTruth, path("pet_truth.tfm"));
  const std::string patient = phantom.generator + "-seed-" + std::to_string(phantom.seed);
  auto              ctRire =
    MakeRireTransformation(phantom.ctTruth, phantom.ct.image, "CT", phantom.rireMr, patient, "ground truth");
  auto petRire =
    MakeRireTransformation(phantom.petTruth, phantom.pet.image, "PET", phantom.rireMr, patient, "ground truth");
  ctRire.investigators = petRire.investigators = "tsallis phantom --generator " + phantom.generator;
  WriteRireTransformation(ctRire, path("ct_truth_rire.txt"));
  WriteRireTransformation(petRire, path("pet_truth_rire.txt"));
  WriteTextFile(path("phantom.json"), DescribeCorpusPhantom(phantom).Dump());
  std::ostringstream os;
  os << "# Corpus phantom: generator " << phantom.generator << ", seed " << phantom.seed << "\n\n"
     << "Synthesised by `tsallis phantom --generator " << phantom.generator << "` (apps/tsallis/phantom/"
     << CorpusPhantomHeader(phantom.generator)
     << "). Every number of the model, the poses and the acquisitions: phantom.json.\n\n"
     << "- `mr" << phantom.extension << "`, `ct" << phantom.extension << "`, `pet" << phantom.extension
     << "`: the images"
     << (phantom.extension == ".mhd" ? " (MetaImage headers; their compressed data in `mr.zraw`, `ct.zraw`, `pet.zraw`)"
                                     : "")
     << ";\n"
     << "- `ct_truth.tfm`, `pet_truth.tfm`: ITK transforms mapping MR physical points to CT / PET physical points;\n"
     << "- `ct_truth_rire.txt`, `pet_truth_rire.txt`: the same truths as RIRE transformation files.\n";
  WriteTextFile(path("README.md"), os.str());
  written.insert(
    written.end(),
    { "ct_truth.tfm", "pet_truth.tfm", "ct_truth_rire.txt", "pet_truth_rire.txt", "phantom.json", "README.md" });
  return written;
}
} // namespace

int
tsallis::RunPhantomCommand(int argc, char * argv[])
{
  const std::string command = "tsallis phantom";
  return RunCommand(command, [&]() {
    ArgumentParser parser(command,
                          "Synthesise a RIRE-like patient (MR T1 256x256x26 at 1.25x1.25x4 mm, CT 512x512x29 at "
                          "0.65x0.65x4 mm, PET 128x128x15 at 2.59x2.59x8 mm) from the Colin27 T1, each image with "
                          "its own random rigid pose, and write the images with the ground-truth transforms.");
    parser.AddOption("out", "DIR", "output directory (created if needed)", "", true);
    parser.AddOption(
      "generator",
      "NAME",
      "colin-rire (this tool's RIRE-like model, NIfTI files; the options below apply to it), fuzzy "
      "(ch2better partial-volume memberships, synthetic MR with a bias field, anisotropic 6-10 mm PET, "
      "box slice profiles, Poisson PET, RIRE grids, MetaImage files), modern (AAL grey matter with an "
      "uptake per region, point sampling, thin-slice tilted CT, 2 mm isotropic PET of 6-7.5 mm, NRRD "
      "files), inia (a held-out generator: INIA19 macaque brain scaled to a human head, T2-weighted "
      "oblique 2D MR of 4 mm slices every 5 mm with coil-bump inhomogeneity, head CT with headrest, "
      "beam hardening and streaks, amyloid-like PET of 4.5-6 mm FWHM on 3.3 mm voxels, NIfTI .nii.gz "
      "files) or itk-head (a second held-out generator: the T1 head of another subject from ITK's example "
      "data, Gaussian-mixture posteriors with the subject's own skull and scalp, sagittal proton-density "
      "MR with a posterior loop-coil profile, 0.45 mm CT of 2 mm slices covering part of the head with "
      "correlated low-dose noise, FDG-like PET with a tailed PSF on a 2.06 x 2.06 x 2.425 mm grid, "
      "scatter and randoms, MetaImage .mhd + .zraw files): independent generators of the validation "
      "corpus (apps/tsallis/phantom/tsallisCorpusPhantoms.h, tsallisIniaPhantom.h, "
      "tsallisItkHeadPhantom.h)",
      "colin-rire");
    parser.AddOption("seed", "N", "random seed of the poses and the noise", "1");
    parser.AddOption("colin",
                     "PATH",
                     "Colin27 T1; the brain mask is read from the 'bet' file next to it, the other generators' "
                     "templates (fuzzy, modern: ch2*.nii.gz, aal.nii.gz; inia: inia19-t1-brain.nii.gz, "
                     "inia19-NeuroMaps.nii.gz) from its directory (itk-head reads --itk-data instead)",
                     "/usr/share/mricron/templates/ch2.nii.gz");
    parser.AddOption("itk-data",
                     "DIR",
                     "ITK's example data (Debian package insighttoolkit5-examples), where the generator itk-head reads "
                     "KmeansTest_T1UCharRaw.nii.gz and KmeansTest_T1RawSkullStrip.nii.gz",
                     tsallis::ItkHeadPhantomDefaultDataDirectory());
    parser.AddOption("max-rotation", "DEG", "largest rotation about each axis, degrees", "4");
    parser.AddOption("max-translation", "MM", "largest translation along each axis, mm", "5");
    parser.AddFlag("no-noise", "synthesise noise-free images");
    parser.AddFlag("labels", "also write the tissue labels on each grid (mr_labels.nii.gz, ...)");
    if (!parser.Parse(argc, argv))
    {
      return 0;
    }
    const std::string out = parser.GetString("out");
    PhantomOptions    options;
    options.seed = static_cast<unsigned int>(parser.GetInt("seed", 0));
    options.maxRotationDegrees = parser.GetDouble("max-rotation", 0.0, 90.0);
    options.maxTranslationMm = parser.GetDouble("max-translation", 0.0, 100.0);
    options.addNoise = !parser.GetFlag("no-noise");
    options.makeLabels = parser.GetFlag("labels");
    const std::string colin = parser.GetString("colin");
    const std::string generator = parser.GetString("generator");
    try
    {
      VerifyPhantomGeneratorName(generator);
    }
    catch (const std::invalid_argument & e)
    {
      throw UsageError(std::string("--generator: ") + e.what()); // a wrong command line: exit code 2
    }
    if (generator != "colin-rire")
    {
      for (const char * option : { "max-rotation", "max-translation", "labels" })
      {
        if (parser.IsSet(option))
        {
          throw UsageError(std::string("--") + option + " applies to the generator colin-rire only");
        }
      }
      if (parser.IsSet("itk-data") && generator != "itk-head")
      {
        throw UsageError("--itk-data applies to the generator itk-head only");
      }
      if (parser.IsSet("colin") && generator == "itk-head")
      {
        throw UsageError("--colin does not apply to the generator itk-head (its data: --itk-data)");
      }
      const std::string templates =
        generator == "itk-head" ? parser.GetString("itk-data") : std::filesystem::path(colin).parent_path().string();
      const auto inputs = CorpusPhantomInputs(generator, templates);
      CreateDirectories(out);
      const std::filesystem::path dir(out);
      for (const std::string name : { "mr", "ct", "pet" })
      {
        for (const std::string extension : { ".mha", ".nrrd", ".nii.gz", ".mhd", ".zraw" })
        {
          CheckNotAnInput(command, (dir / (name + extension)).string(), inputs);
        }
      }
      const auto   start = std::chrono::steady_clock::now();
      const auto   phantom = SynthesiseCorpusPhantom(generator, templates, options.seed, options.addNoise);
      const auto   written = WriteCorpusPhantom(phantom, dir);
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      std::cout << "tsallis phantom: generator " << generator << ", seed " << options.seed << ": wrote";
      for (std::size_t i = 0; i < written.size(); ++i)
      {
        std::cout << (i == 0 ? " " : ", ") << written[i];
      }
      std::cout << " to " << out << " in " << seconds << " s\n";
      return 0;
    }

    CreateDirectories(out);
    const std::filesystem::path    dir(out);
    const auto                     path = [&dir](const std::string & name) { return (dir / name).string(); };
    const std::vector<std::string> inputs = { colin, BrainMaskPathFor(colin) };
    std::vector<std::string>       outputs = { "mr.nii.gz",          "ct.nii.gz",     "pet.nii.gz",
                                               "ct_truth.tfm",       "pet_truth.tfm", "ct_truth_rire.txt",
                                               "pet_truth_rire.txt", "phantom.json",  "README.md" };
    if (options.makeLabels)
    {
      outputs.insert(outputs.end(), { "mr_labels.nii.gz", "ct_labels.nii.gz", "pet_labels.nii.gz" });
    }
    for (const auto & name : outputs)
    {
      CheckNotAnInput(command, path(name), inputs);
    }
    const auto        start = std::chrono::steady_clock::now();
    const TissueModel model = BuildTissueModel(colin);
    const Phantom     phantom = SynthesisePhantom(model, options);
    WriteImage<3>(phantom.mr.image, path("mr.nii.gz"));
    WriteImage<3>(phantom.ct.image, path("ct.nii.gz"));
    WriteImage<3>(phantom.pet.image, path("pet.nii.gz"));
    WriteTransform(phantom.ctTruth, path("ct_truth.tfm"));
    WriteTransform(phantom.petTruth, path("pet_truth.tfm"));
    const std::string patient = "phantom-seed-" + std::to_string(options.seed);
    auto ctRire = MakeRireTransformation(phantom.ctTruth, phantom.ct.image, "CT", "MR_T1", patient, "ground truth");
    auto petRire = MakeRireTransformation(phantom.petTruth, phantom.pet.image, "PET", "MR_T1", patient, "ground truth");
    ctRire.investigators = petRire.investigators = "tsallis phantom (synthetic ground truth)";
    WriteRireTransformation(ctRire, path("ct_truth_rire.txt"));
    WriteRireTransformation(petRire, path("pet_truth_rire.txt"));
    WriteTextFile(path("phantom.json"), DescribePhantom(model, phantom).Dump());
    WriteTextFile(path("README.md"), Markdown(phantom));
    if (options.makeLabels)
    {
      for (const auto * m : { &phantom.mr, &phantom.ct, &phantom.pet })
      {
        // Labels are written as float images like everything else the tool writes (values 0..5).
        auto labels = PhantomImageType::New();
        labels->CopyInformation(m->labels);
        labels->SetRegions(m->labels->GetLargestPossibleRegion());
        labels->Allocate();
        const auto   n = m->labels->GetPixelContainer()->Size();
        const auto * in = m->labels->GetBufferPointer();
        float *      o = labels->GetBufferPointer();
        for (std::size_t i = 0; i < n; ++i)
        {
          o[i] = in[i];
        }
        WriteImage<3>(labels, path(m->name + "_labels.nii.gz"));
      }
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::cout << "tsallis phantom: wrote mr.nii.gz, ct.nii.gz, pet.nii.gz, ct_truth.tfm, pet_truth.tfm, "
                 "ct_truth_rire.txt, pet_truth_rire.txt, phantom.json, README.md"
              << (options.makeLabels ? " and the label images" : "") << " to " << out << " in " << seconds << " s\n";
    return 0;
  });
}
