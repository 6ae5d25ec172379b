/*=========================================================================
 *  Seed corpora of the fuzz harnesses, made at run time from valid files:
 *
 *    tsallis-fuzz-seeds OUT_DIR IMAGE... [--text FILE...]
 *
 *  Each IMAGE (any format the tool reads) is shrunk to at most 12 voxels per
 *  axis and written in every image family the harnesses read, as 2D and 3D
 *  where the format stores both, into OUT_DIR/image-<ext>/. Each FILE after
 *  --text (.tfm transforms, RIRE corner files) goes to OUT_DIR/transform/.
 *  OUT_DIR/study/ and OUT_DIR/arguments/ get records and command lines made
 *  with the tool's own writers (FormatClinicalCsvRow, FormatCaptureRangeRow).
 *=========================================================================*/
#include "tsallisCaptureRange.h"
#include "tsallisClinical.h"
#include "tsallisImageIO.h"

#include "itkCastImageFilter.h"
#include "itkExtractImageFilter.h"
#include "itkGDCMImageIO.h"
#include "itkImageFileWriter.h"
#include "itkRescaleIntensityImageFilter.h"
#include "itkShrinkImageFilter.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace
{
unsigned int seedNumber = 0;

template <typename TImage>
void
Write(const TImage * image, const fs::path & directory, const std::string & extension, bool compress, bool gdcm = false)
{
  fs::create_directories(directory);
  const fs::path path = directory / ("seed" + std::to_string(seedNumber++) + "." + extension);
  auto           writer = itk::ImageFileWriter<TImage>::New();
  writer->SetInput(image);
  writer->SetFileName(path.string());
  writer->SetUseCompression(compress);
  if (gdcm)
  {
    writer->SetImageIO(itk::GDCMImageIO::New());
  }
  try
  {
    writer->Update();
  }
  catch (const itk::ExceptionObject & e)
  {
    // Not every format stores every image (GDCM writes no 3D single file of some kinds): a seed fewer.
    std::cerr << "tsallis-fuzz-seeds: no seed " << path.string() << ": " << e.GetDescription() << "\n";
    std::error_code ec;
    fs::remove(path, ec);
  }
}

template <typename TPixel, unsigned int VDimension>
typename itk::Image<TPixel, VDimension>::Pointer
Rescaled(const itk::Image<float, VDimension> * image, double minimum, double maximum)
{
  using OutputType = itk::Image<TPixel, VDimension>;
  auto rescale = itk::RescaleIntensityImageFilter<itk::Image<float, VDimension>, itk::Image<float, VDimension>>::New();
  rescale->SetInput(image);
  rescale->SetOutputMinimum(minimum);
  rescale->SetOutputMaximum(maximum);
  auto cast = itk::CastImageFilter<itk::Image<float, VDimension>, OutputType>::New();
  cast->SetInput(rescale->GetOutput());
  cast->Update();
  typename OutputType::Pointer output = cast->GetOutput();
  output->DisconnectPipeline();
  return output;
}

template <unsigned int VDimension>
void
WriteFamilies(const itk::Image<float, VDimension> * image, const fs::path & out)
{
  for (const char * extension : { "mha", "nii", "nii.gz", "nrrd" })
  {
    Write(image, out / ("image-" + std::string(extension)), extension, false);
  }
  Write(image, out / "image-mha", "mha", true);
  Write(image, out / "image-nrrd", "nrrd", true);
  const auto shorts = Rescaled<short, VDimension>(image, -1000, 2000);
  Write(shorts.GetPointer(), out / "image-tif", "tif", false);
  Write(shorts.GetPointer(), out / "image-dcm", "dcm", false, true);
  Write(shorts.GetPointer(), out / "image-nii", "nii", false);
  if constexpr (VDimension == 2)
  {
    const auto bytes = Rescaled<unsigned char, 2>(image, 0, 255);
    Write(bytes.GetPointer(), out / "image-png", "png", true);
    Write(bytes.GetPointer(), out / "image-jpg", "jpg", false);
    Write(bytes.GetPointer(), out / "image-bmp", "bmp", false);
    Write(bytes.GetPointer(), out / "image-tif", "tif", false);
    const auto words = Rescaled<unsigned short, 2>(image, 0, 65535);
    Write(words.GetPointer(), out / "image-png", "png", true);
  }
}

void
WriteSeed(const fs::path & directory, const std::string & bytes)
{
  fs::create_directories(directory);
  std::ofstream(directory / ("seed" + std::to_string(seedNumber++)), std::ios::binary) << bytes;
}

std::string
Arguments(const std::vector<std::string> & arguments)
{
  std::string bytes;
  for (const auto & a : arguments)
  {
    bytes += a + std::string(1, '\0');
  }
  return bytes;
}
} // namespace

int
main(int argc, char * argv[])
{
  if (argc < 2)
  {
    std::cerr << "usage: tsallis-fuzz-seeds OUT_DIR IMAGE... [--text FILE...]\n";
    return 2;
  }
  const fs::path out(argv[1]);
  bool           text = false;
  try
  {
    for (int i = 2; i < argc; ++i)
    {
      const std::string argument = argv[i];
      if (argument == "--text")
      {
        text = true;
        continue;
      }
      if (text)
      {
        fs::create_directories(out / "transform");
        fs::copy_file(
          argument, out / "transform" / ("seed" + std::to_string(seedNumber++)), fs::copy_options::overwrite_existing);
        continue;
      }
      const auto image = tsallis::ReadImage<3>(argument);
      auto       shrink = itk::ShrinkImageFilter<itk::Image<float, 3>, itk::Image<float, 3>>::New();
      shrink->SetInput(image);
      const auto size = image->GetLargestPossibleRegion().GetSize();
      for (unsigned int d = 0; d < 3; ++d)
      {
        shrink->SetShrinkFactor(d, std::max<unsigned int>(1, static_cast<unsigned int>((size[d] + 11) / 12)));
      }
      shrink->Update();
      const auto small = shrink->GetOutput();
      if (small->GetLargestPossibleRegion().GetSize()[2] == 1)
      {
        auto extract = itk::ExtractImageFilter<itk::Image<float, 3>, itk::Image<float, 2>>::New();
        extract->SetInput(small);
        auto region = small->GetLargestPossibleRegion();
        region.SetSize(2, 0);
        extract->SetExtractionRegion(region);
        extract->SetDirectionCollapseToSubmatrix();
        extract->Update();
        WriteFamilies<2>(extract->GetOutput(), out);
      }
      else
      {
        WriteFamilies<3>(small, out);
      }
    }

    // Study records, by the tool's writers; the first byte picks the reader (tsallisFuzzEntries.h).
    tsallis::ClinicalRow clinical;
    clinical.patient = "patient_001";
    clinical.pair = "ct";
    clinical.measure = "nmi";
    clinical.hasGold = true;
    clinical.errors = tsallis::SummariseCornerErrors({ 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2 });
    clinical.startErrors = clinical.errors;
    clinical.rireFile = "rire/patient_001_ct_nmi.txt";
    clinical.transform = "transforms/patient_001_ct_nmi.tfm";
    tsallis::ClinicalRow failed = clinical;
    failed.status = "failed";
    failed.hasGold = false;
    failed.message = "registration failed: too few samples";
    const std::string clinicalCsv = tsallis::ClinicalCsvHeader() + "\n" + tsallis::FormatClinicalCsvRow(clinical) +
                                    "\n" + tsallis::FormatClinicalCsvRow(failed) + "\n";
    tsallis::CaptureRangeRow capture;
    capture.index = 3;
    capture.measure = "mit";
    capture.q = "0.9";
    capture.fov = "TF1";
    capture.fovSpec = "0.5";
    capture.level = 10;
    capture.start = 2;
    capture.startParameters = { 0.1, -0.1, 0.05, 3, -4, 5 };
    capture.finalParameters = { 0, 0, 0, 0.1, 0.1, 0 };
    capture.errorMean = 0.4;
    capture.errorMax = 0.9;
    capture.success = true;
    const std::string captureCsv =
      tsallis::CaptureRangeCsvHeader() + "\n" + tsallis::FormatCaptureRangeRow(capture) + "\n";
    const std::string manifest = "# pairs\npatient,fixed,moving,gold,modality\np1,mr.nii.gz,ct.nii.gz,gold.tfm,ct\n"
                                 "p1,mr.nii.gz,pet.nii.gz,,pet\n";
    const std::string record = "{\n  \"experiment\": \"capture-range\",\n  \"starts\": 50\n}\n";
    WriteSeed(out / "study", std::string(1, '\0') + manifest);
    WriteSeed(out / "study", std::string(1, '\1') + clinicalCsv);
    WriteSeed(out / "study", std::string(1, '\2') + captureCsv);
    WriteSeed(out / "study", std::string(1, '\3') + clinicalCsv);
    WriteSeed(out / "study", std::string(1, '\4') + record);
    WriteSeed(out / "study", std::string(1, '\5') + captureCsv + std::string(1, '\0') + record);
    WriteSeed(out / "study",
              std::string(1, '\6') + "level,iteration,value,similarity\n0,1,-1.2,1.2\n0,2,-1.25,1.25\n"
                                     "1,1,-1.3,1.3\n2,1,null,null\n");

    WriteSeed(out / "arguments",
              Arguments({ "--fixed",
                          "mr.nii.gz",
                          "--moving",
                          "ct.nii.gz",
                          "--metric",
                          "mit:0.9",
                          "--levels",
                          "6,3,1.5",
                          "--max-memory",
                          "512M",
                          "--quiet" }));
    WriteSeed(out / "arguments",
              Arguments({ "--fixed",
                          "a",
                          "--preset",
                          "fast",
                          "--q",
                          "1.5",
                          "--bins",
                          "32",
                          "--transform",
                          "affine",
                          "--offset",
                          "1,2,3",
                          "--fov",
                          "0.5,20mm" }));
    WriteSeed(out / "arguments", Arguments({ "--fixed=a", "--final-step-divisor", "256", "--max-memory", "1.5GiB" }));
    WriteSeed(out / "arguments", Arguments({ "--help" }));
    WriteSeed(out / "arguments",
              Arguments({ "--fixed",
                          "mr.nii.gz",
                          "--moving",
                          "ct.nii.gz",
                          "--truth",
                          "t.tfm",
                          "--out",
                          "study",
                          "--measures",
                          "nmi,mi,ecc,mit:0.9",
                          "--levels",
                          "10,20,30",
                          "--starts",
                          "5",
                          "--jobs",
                          "2",
                          "--fov",
                          "auto" }));
  }
  catch (const itk::ExceptionObject & e) // before std::exception, its base
  {
    std::cerr << "tsallis-fuzz-seeds: " << e.GetDescription() << "\n";
    return 1;
  }
  catch (const std::exception & e)
  {
    std::cerr << "tsallis-fuzz-seeds: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
