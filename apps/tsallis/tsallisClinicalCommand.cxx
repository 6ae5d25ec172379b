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
// tsallis clinical: experiment 3 of the paper (RIRE protocol) on a manifest, a RIRE-style directory or phantoms.
#include "tsallisClinical.h"
#include "tsallisCommands.h"
#include "tsallisCommon.h"
#include "tsallisFigures.h"
#include "tsallisPhantom.h"
#include "tsallisRire.h"
#include "tsallisStudyRunner.h"

#include <filesystem>
#include <iostream>
#include <sstream>

namespace
{
const char * const commandName = "tsallis clinical";

std::vector<std::string>
SplitNames(const std::string & text)
{
  std::vector<std::string> names;
  std::istringstream       in(text);
  std::string              item;
  while (std::getline(in, item, ','))
  {
    if (!item.empty())
    {
      names.push_back(item);
    }
  }
  return names;
}

// Write 'tsallis phantom' outputs for one seed into dir unless they are all there already.
void
MakePhantom(const std::string & colin, unsigned int seed, const std::string & dir, tsallis::TissueModel * model,
            bool & modelBuilt)
{
  using namespace tsallis;
  namespace fs = std::filesystem;
  bool complete = true;
  for (const char * name : { "mr.nii.gz", "ct.nii.gz", "pet.nii.gz", "ct_truth.tfm", "pet_truth.tfm" })
  {
    complete = complete && fs::is_regular_file(fs::path(dir) / name);
  }
  if (complete)
  {
    return;
  }
  if (!modelBuilt)
  {
    *model = BuildTissueModel(colin);
    modelBuilt = true;
  }
  PhantomOptions options;
  options.seed = seed;
  options.makeLabels = false;
  const Phantom phantom = SynthesisePhantom(*model, options);
  CreateDirectories(dir);
  const auto path = [&dir](const std::string & name) { return (fs::path(dir) / name).string(); };
  WriteImage<3>(phantom.mr.image, path("mr.nii.gz"));
  WriteImage<3>(phantom.ct.image, path("ct.nii.gz"));
  WriteImage<3>(phantom.pet.image, path("pet.nii.gz"));
  WriteTransform(phantom.ctTruth, path("ct_truth.tfm"));
  WriteTransform(phantom.petTruth, path("pet_truth.tfm"));
  const std::string patient = "phantom-seed-" + std::to_string(seed);
  WriteRireTransformation(MakeRireTransformation(phantom.ctTruth, phantom.ct.image, "CT", "MR_T1", patient, "truth"),
                          path("ct_truth_rire.txt"));
  WriteRireTransformation(MakeRireTransformation(phantom.petTruth, phantom.pet.image, "PET", "MR_T1", patient, "truth"),
                          path("pet_truth_rire.txt"));
  WriteTextFile(path("phantom.json"), DescribePhantom(*model, phantom).Dump());
}

/** What was run, for clinical.md and clinical.json. */
std::string
StudyDescription(const tsallis::ClinicalSettings & settings, std::size_t pairs, const std::string & source)
{
  using tsallis::Json;
  std::string measures;
  for (const auto & m : settings.measures)
  {
    measures += (measures.empty() ? "" : ", ") + m;
  }
  std::string levels;
  for (double l : settings.registration.levels)
  {
    levels += (levels.empty() ? "" : ", ") + Json::FormatNumber(l);
  }
  return std::to_string(pairs) + " pairs from " + source + "; measures " + measures + "; " +
         settings.registration.transform + " transform, " + std::to_string(settings.registration.bins) +
         " bins, schedule " + tsallis::ScheduleName(settings.registration) + ": sampling levels " + levels +
         " mm, final step finest/" + Json::FormatNumber(settings.registration.finalStepDivisor) +
         " mm; starting estimate: image centres aligned, no rotation.";
}
void
AddClinicalOptions(tsallis::ArgumentParser & parser)
{
  parser.AddOption("out", "DIR", "output directory (created if needed)", "", true);
  parser.AddOption("manifest", "FILE", "CSV list of pairs (see above)");
  parser.AddOption("rire-dir", "DIR", "RIRE-style directory of patients (see above)");
  parser.AddOption("rire-fixed", "LIST", "fixed modality directories of --rire-dir", "mr_T1");
  parser.AddOption("rire-moving", "LIST", "moving modality directories of --rire-dir", "ct,pet");
  parser.AddOption("phantoms", "N", "synthesise N phantom patients (seeds --seed, --seed+1, ...) into DIR/phantoms");
  parser.AddOption("seed", "N", "first phantom seed", "1");
  parser.AddOption("colin", "PATH", "Colin27 T1 for --phantoms", "/usr/share/mricron/templates/ch2.nii.gz");
  parser.AddOption(
    "measures", "LIST", "measures (ncc, ecc, mi, nmi, mit:Q, nmit:Q, mattes)", "ecc,mi,nmi,mit:0.9,nmit:1.1");
  parser.AddOption("jobs", "N", "pairs registered in parallel (ITK threads are shared out)", "1");
  parser.AddOption("threads", "N", "ITK threads in all (default: all cores)");
  tsallis::AddScheduleOptions(parser, "levels");
  tsallis::AddQualityCheckOptions(parser, false);
  parser.AddOption("bins", "N", "histogram bins per image", "64");
  parser.AddOption("transform", "NAME", "euler | versor | similarity | affine", "euler");
  parser.AddOption("pet-fwhm", "MM", "resolution matching for pet* pairs: MR 1 mm, PET this FWHM (0: off)", "0");
  parser.AddOption("max-memory",
                   "SIZE",
                   "most memory the images of the --jobs registrations at once may take (MiB, or with a unit: 512M, "
                   "2G); a pair that would need more is refused before any registration (default: half of the "
                   "physical memory)");
  parser.AddFlag("no-figures", "no tracking charts");
  parser.AddFlag("no-overlays", "no overlay figures (one per pair: MR in grey, the moving image's edges on top)");
  parser.AddFlag("quiet", "no progress output");
}

/** The settings of the command line but the description, the metadata and the figures. */
tsallis::ClinicalSettings
ReadClinicalSettings(const tsallis::ArgumentParser & parser)
{
  using namespace tsallis;
  const int sources =
    (parser.IsSet("manifest") ? 1 : 0) + (parser.IsSet("rire-dir") ? 1 : 0) + (parser.IsSet("phantoms") ? 1 : 0);
  if (sources != 1)
  {
    parser.Fail("give exactly one of --manifest, --rire-dir, --phantoms");
  }
  ClinicalSettings settings;
  settings.outputDirectory = parser.GetString("out");
  try
  {
    settings.measures = ParseMeasureList(parser.GetString("measures"));
  }
  catch (const std::invalid_argument & e)
  {
    parser.Fail(e.what());
  }
  settings.jobs = static_cast<unsigned int>(parser.GetInt("jobs", 1, 64));
  ReadScheduleOptions(parser, "levels", settings.registration);
  settings.quality = tsallis::ReadQualityCheckOptions(parser, false);
  settings.registration.bins = static_cast<unsigned int>(parser.GetInt("bins", 2, 4096));
  settings.registration.transform = parser.GetString("transform");
  settings.petFWHM = parser.GetDouble("pet-fwhm", 0.0, 100.0);
  try
  {
    VerifyRegistrationOptions(settings.registration);
  }
  catch (const std::invalid_argument & e)
  {
    parser.Fail(e.what());
  }
  settings.threads = parser.IsSet("threads") ? static_cast<unsigned int>(parser.GetInt("threads", 1, 1024)) : 0u;
  return settings;
}

/** --phantoms N: synthesise the phantoms that are not there yet into DIR/phantoms, list their pairs in
 * DIR/phantoms/manifest.csv. */
std::vector<tsallis::ClinicalPair>
PhantomPairs(const tsallis::ArgumentParser & parser, const std::string & outputDirectory, bool quiet,
             std::string & source)
{
  using namespace tsallis;
  namespace fs = std::filesystem;
  const int          n = parser.GetInt("phantoms", 1, 100);
  const unsigned int first = static_cast<unsigned int>(parser.GetInt("seed", 0));
  const std::string  colin = parser.GetString("colin");
  if (!fs::is_regular_file(colin))
  {
    throw InputError("cannot read the Colin27 T1 '" + colin + "': no such file");
  }
  TissueModel               model;
  bool                      built = false;
  std::vector<ClinicalPair> pairs;
  for (int i = 0; i < n; ++i)
  {
    const unsigned int seed = first + static_cast<unsigned int>(i);
    const std::string  dir = (fs::path(outputDirectory) / "phantoms" / ("seed_" + std::to_string(seed))).string();
    if (!quiet)
    {
      std::cout << "clinical: phantom seed " << seed << " in " << dir << std::endl;
    }
    MakePhantom(colin, seed, dir, &model, built);
    const auto p = PairsForPhantomDirectory(dir, "phantom-seed-" + std::to_string(seed));
    pairs.insert(pairs.end(), p.begin(), p.end());
  }
  CreateDirectories(outputDirectory);
  WriteTextFile((fs::path(outputDirectory) / "phantoms" / "manifest.csv").string(), FormatClinicalManifest(pairs));
  source = std::to_string(n) + " phantom patients (tsallis phantom, seeds from " + std::to_string(first) +
           "; manifest in phantoms/manifest.csv)";
  return pairs;
}

/** The pairs of --manifest, --rire-dir or --phantoms, and what they are (for the description). */
std::vector<tsallis::ClinicalPair>
ReadPairs(const tsallis::ArgumentParser & parser, const std::string & outputDirectory, bool quiet, std::string & source)
{
  using namespace tsallis;
  if (parser.IsSet("manifest"))
  {
    source = "the manifest " + parser.GetString("manifest");
    return ReadClinicalManifest(parser.GetString("manifest"));
  }
  if (parser.IsSet("rire-dir"))
  {
    source = "the RIRE directory " + parser.GetString("rire-dir");
    return ScanRireDirectory(parser.GetString("rire-dir"),
                             SplitNames(parser.GetString("rire-fixed")),
                             SplitNames(parser.GetString("rire-moving")));
  }
  return PhantomPairs(parser, outputDirectory, quiet, source);
}
} // namespace

int
tsallis::RunClinicalCommand(int argc, char * argv[])
{
  return tsallis::RunCommand(commandName, [&]() -> int {
    ArgumentParser parser(
      commandName,
      "Experiment 3 of Amaral-Silva et al. (RIRE protocol): register every pair from the image centres aligned with "
      "no rotation, with every measure, and report the corner errors (mean, median, max) per pair and per measure "
      "(DIR/clinical.csv, clinical.md, clinical_summary.csv, clinical.json), RIRE transformation files to submit "
      "(DIR/transforms/*_rire.txt), information-measure tracking charts and fused overlays (DIR/figures/*.png; "
      "charts need an X display: run under xvfb-run -a). Resumable: rows already in DIR/clinical.csv are skipped. "
      "Pairs come from exactly one of --manifest, --rire-dir, --phantoms. Manifest: CSV with the header "
      "'patient,fixed,moving,gold[,modality]' (gold: empty, an ITK transform fixed->moving, or a RIRE corner file). "
      "RIRE directory: DIR/patient_XXX/ (or training_XXX/) with one sub-directory per modality (ct, pet, mr_T1, "
      "mr_T1_rectified, ...) holding a .mhd image or a DICOM series; gold standards, when present, in "
      "patient_XXX/<moving>_<fixed>.standard|.txt|_rire.txt (or patient_XXX/gold/).");
    AddClinicalOptions(parser);
    if (!parser.Parse(argc, argv))
    {
      return 0;
    }
    ClinicalSettings settings = ReadClinicalSettings(parser);
    // The output directory is checked before anything is read or synthesised, the memory before any registration.
    CheckOutputDirectory(commandName, "out", settings.outputDirectory);
    const MemoryLimit limit = parser.IsSet("max-memory")
                                ? ParseMemoryLimit("max-memory", parser.GetString("max-memory"))
                                : DefaultMemoryLimit();
    // --threads for all the command does (the phantoms too); the study shares them out among its jobs.
    const StudyThreads commandThreads(1, settings.threads, false);
    const bool         quiet = parser.GetFlag("quiet");
    std::string        source;
    const auto         pairs = ReadPairs(parser, settings.outputDirectory, quiet, source);
    settings.description = StudyDescription(settings, pairs.size(), source);
    std::string command = "tsallis clinical";
    for (int i = 0; i < argc; ++i)
    {
      command += std::string(" ") + argv[i];
    }
    settings.metadata = Json::Object().Set("command", command).Set("source", source);
    if (!quiet)
    {
      settings.log = [](const std::string & line) { std::cout << line << std::endl; };
    }
    for (const auto & p : pairs) // unreadable images: one line before anything else is printed
    {
      const ImageInformation fixed = ReadImageInformation(p.fixed);
      const ImageInformation moving = ReadImageInformation(p.moving);
      RegistrationOptions    options = settings.registration;
      if (settings.petFWHM > 0.0 && p.modality.rfind("pet", 0) == 0) // as RunClinicalStudy does
      {
        options.fixedFWHM = 1.0;
        options.movingFWHM = settings.petFWHM;
      }
      const auto parallel = static_cast<unsigned int>(std::min<std::size_t>(settings.jobs, pairs.size()));
      CheckRegistrationMemory<3>(fixed, moving, options, !parser.GetFlag("no-overlays"), parallel, limit);
    }
    std::string reason;
    settings.figures = !parser.GetFlag("no-figures") && CanRenderCharts(&reason);
    if (!parser.GetFlag("no-figures") && !settings.figures)
    {
      std::cerr << "tsallis clinical: no tracking charts (" << reason << "); run under xvfb-run -a" << std::endl;
    }
    settings.overlays = !parser.GetFlag("no-overlays");
    settings.drawChart = [](const LineChart & c, const std::string & path) { WriteLineChartPng(c, path); };
    settings.drawOverlay = [](const PanelFigure & f, const std::string & path) { WritePanelFigurePng(f, path); };
    const auto rows = RunClinicalStudy(pairs, settings);
    if (!quiet)
    {
      std::cout << "clinical: " << rows.size() << " rows in " << settings.outputDirectory << "/clinical.csv; tables "
                << "clinical.md, clinical_summary.csv" << std::endl;
    }
    return 0;
  });
}
