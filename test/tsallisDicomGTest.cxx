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
// The tool reads a DICOM series directory: a series written here with ITK's GDCM writer (one file per slice, each
// with its own image position) is read back with its size, spacing, origin and values.
#include "tsallisCommon.h"

#include "itkGDCMImageIO.h"
#include "itkImageFileWriter.h"
#include "itkImageRegionIteratorWithIndex.h"
#include "itkImageSeriesWriter.h"
#include "itkMetaDataObject.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <sstream>

TEST(TsallisToolDicom, ReadsASeriesDirectoryWithItsGeometry)
{
  using VolumeType = itk::Image<short, 3>;
  using SliceType = itk::Image<short, 2>;
  VolumeType::SizeType size = { { 12, 10, 6 } };
  auto                 volume = VolumeType::New();
  volume->SetRegions(size);
  const double spacing[3] = { 0.75, 0.75, 2.5 };
  const double origin[3] = { -4.5, 3.0, 10.0 };
  volume->SetSpacing(spacing);
  volume->SetOrigin(origin);
  volume->Allocate();
  itk::ImageRegionIteratorWithIndex<VolumeType> it(volume, volume->GetLargestPossibleRegion());
  for (; !it.IsAtEnd(); ++it)
  {
    const auto i = it.GetIndex();
    it.Set(static_cast<short>(i[0] + 20 * i[1] + 300 * i[2]));
  }

  const auto directory = std::filesystem::temp_directory_path() / ("tsallis_dicom_" + std::to_string(::getpid()));
  std::filesystem::remove_all(directory);
  std::filesystem::create_directories(directory);

  // One dictionary per slice, with its image position, so that readers can order the slices.
  auto                                                               io = itk::GDCMImageIO::New();
  std::vector<itk::MetaDataDictionary>                               dictionaries(size[2]);
  itk::ImageSeriesWriter<VolumeType, SliceType>::DictionaryArrayType dictionaryPointers;
  std::vector<std::string>                                           files;
  for (unsigned int k = 0; k < size[2]; ++k)
  {
    auto & d = dictionaries[k];
    itk::EncapsulateMetaData<std::string>(d, "0008|0060", "CT");
    itk::EncapsulateMetaData<std::string>(d, "0020|000d", "1.2.826.0.1.3680043.2.1125.1");
    itk::EncapsulateMetaData<std::string>(d, "0020|000e", "1.2.826.0.1.3680043.2.1125.1.1");
    itk::EncapsulateMetaData<std::string>(d, "0020|0037", "1\\0\\0\\0\\1\\0");
    std::ostringstream position;
    position << origin[0] << '\\' << origin[1] << '\\' << origin[2] + k * spacing[2];
    itk::EncapsulateMetaData<std::string>(d, "0020|0032", position.str());
    itk::EncapsulateMetaData<std::string>(d, "0020|0013", std::to_string(k + 1));
    itk::EncapsulateMetaData<std::string>(d, "0028|0030", "0.75\\0.75");
    itk::EncapsulateMetaData<std::string>(d, "0018|0050", "2.5");
    dictionaryPointers.push_back(&d);
    files.push_back((directory / ("slice" + std::to_string(k) + ".dcm")).string());
  }
  auto writer = itk::ImageSeriesWriter<VolumeType, SliceType>::New();
  writer->SetInput(volume);
  writer->SetImageIO(io);
  writer->SetFileNames(files);
  writer->SetMetaDataDictionaryArray(&dictionaryPointers);
  io->KeepOriginalUIDOn();
  ASSERT_NO_THROW(writer->Update());

  const auto info = tsallis::ReadImageInformation(directory.string());
  EXPECT_TRUE(info.isDicomSeries);
  EXPECT_EQ(info.dimension, 3u);
  const auto image = tsallis::ReadImage<3>(directory.string());
  ASSERT_EQ(image->GetLargestPossibleRegion().GetSize(), size);
  for (unsigned int d = 0; d < 3; ++d)
  {
    EXPECT_NEAR(image->GetSpacing()[d], spacing[d], 1e-4) << d;
    EXPECT_NEAR(image->GetOrigin()[d], origin[d], 1e-4) << d;
  }
  for (it.GoToBegin(); !it.IsAtEnd(); ++it)
  {
    ASSERT_EQ(image->GetPixel(it.GetIndex()), static_cast<float>(it.Get())) << it.GetIndex();
  }
  EXPECT_TRUE(info.notDicomFiles.empty());

  // Files that are not DICOM (a README, an index page, a macOS ._ file named like a slice) are left out of the
  // series and named; the series reads as without them, and the temporary directory GDCM scanned is removed.
  const auto temporaries = [] {
    std::size_t count = 0;
    for (const auto & entry : std::filesystem::directory_iterator(std::filesystem::temp_directory_path()))
    {
      count += entry.path().filename().string().rfind("tsallis-dicom-", 0) == 0 ? 1 : 0;
    }
    return count;
  };
  const std::size_t temporariesBefore = temporaries();
  const auto        write = [](const std::filesystem::path & path, const std::string & bytes) {
    std::ofstream(path, std::ios::binary) << bytes;
  };
  write(directory / "README.txt", "exported series\n");
  write(directory / "index.html", "<html><body>6 slices</body></html>\n");
  write(directory / "._slice0.dcm", std::string("\0\5\x16\7\0\2\0\0", 8) + "Mac OS X        ");
  const auto mixed = tsallis::ReadImageInformation(directory.string());
  EXPECT_TRUE(mixed.isDicomSeries);
  EXPECT_EQ(mixed.dicomFiles, info.dicomFiles); // the same slices, in the same order, by their own names
  EXPECT_EQ(mixed.notDicomFiles,
            (std::vector<std::string>{ (directory / "._slice0.dcm").string(),
                                       (directory / "README.txt").string(),
                                       (directory / "index.html").string() }));
  const auto mixedImage = tsallis::ReadImage<3>(directory.string());
  ASSERT_EQ(mixedImage->GetLargestPossibleRegion().GetSize(), size);
  EXPECT_EQ(mixedImage->GetSpacing(), image->GetSpacing());
  EXPECT_EQ(mixedImage->GetOrigin(), image->GetOrigin());
  EXPECT_EQ(mixedImage->GetDirection(), image->GetDirection());
  for (it.GoToBegin(); !it.IsAtEnd(); ++it)
  {
    ASSERT_EQ(mixedImage->GetPixel(it.GetIndex()), image->GetPixel(it.GetIndex())) << it.GetIndex();
  }
  EXPECT_EQ(temporaries(), temporariesBefore);
  std::filesystem::remove_all(directory);

  // A directory without DICOM files is a clear input error, also when it holds other files.
  const auto empty = std::filesystem::temp_directory_path() / ("tsallis_nodicom_" + std::to_string(::getpid()));
  std::filesystem::create_directories(empty);
  EXPECT_THROW(tsallis::ReadImage<3>(empty.string()), tsallis::InputError);
  write(empty / "README.txt", "no images here\n");
  try
  {
    tsallis::ReadImageInformation(empty.string());
    ADD_FAILURE() << "a directory with a README only was read";
  }
  catch (const tsallis::InputError & e)
  {
    EXPECT_NE(std::string(e.what()).find("the directory holds no DICOM series"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(empty);
}

namespace
{
/** The bytes of a file. */
std::string
FileBytes(const std::filesystem::path & path)
{
  std::ifstream      in(path, std::ios::binary);
  std::ostringstream bytes;
  bytes << in.rdbuf();
  return bytes.str();
}

/** The message of the InputError reading path gives, or "" when it reads. */
std::string
ReadError(const std::filesystem::path & path)
{
  try
  {
    tsallis::ReadImageInformation(path.string());
    tsallis::ReadImage<2>(path.string());
  }
  catch (const tsallis::InputError & e)
  {
    return e.what();
  }
  return "";
}
} // namespace

// The pixel description GDCM trusts: a photometric interpretation that is a defined term (GDCM takes any prefix of
// one, and "YBR_PARTIAL_" for one 16-bit sample aborted the process in its raw decoder), agrees with the samples per
// pixel and is one of native pixel data; bits allocated GDCM has a pixel format for. A slice ITK writes is read; the
// same slice with one value changed in place is refused with a message naming the element.
TEST(TsallisToolDicom, PixelDescriptionGdcmTrustsIsChecked)
{
  using SliceType = itk::Image<short, 2>;
  auto slice = SliceType::New();
  slice->SetRegions(SliceType::SizeType{ { 12, 10 } });
  slice->Allocate();
  itk::ImageRegionIteratorWithIndex<SliceType> it(slice, slice->GetLargestPossibleRegion());
  for (; !it.IsAtEnd(); ++it)
  {
    it.Set(static_cast<short>(it.GetIndex()[0] + 20 * it.GetIndex()[1]));
  }
  const auto directory =
    std::filesystem::temp_directory_path() / ("tsallis_dicom_pixels_" + std::to_string(::getpid()));
  std::filesystem::remove_all(directory);
  std::filesystem::create_directories(directory);
  const auto written = directory / "slice.dcm";
  auto       writer = itk::ImageFileWriter<SliceType>::New();
  writer->SetInput(slice);
  writer->SetImageIO(itk::GDCMImageIO::New());
  writer->SetFileName(written.string());
  ASSERT_NO_THROW(writer->Update());
  ASSERT_EQ(ReadError(written), "");

  // ITK writes implicit VR little endian: tag, 32-bit length, value.
  const std::string original = FileBytes(written);
  auto              variant = [&](const std::string & element, const std::string & value, const std::string & by) {
    const std::size_t at = original.find(element + value);
    EXPECT_NE(at, std::string::npos) << "element not found";
    std::string bytes = original;
    bytes.replace(at + element.size(), by.size(), by);
    const auto path = directory / "variant.dcm";
    std::ofstream(path, std::ios::binary) << bytes;
    return ReadError(path);
  };
  const std::string photometric("\x28\x00\x04\x00\x0c\x00\x00\x00", 8);
  const std::string bitsAllocated("\x28\x00\x00\x01\x02\x00\x00\x00", 8);
  EXPECT_EQ(variant(photometric, "MONOCHROME2 ", "MONOCHROME1 "), "");
  for (const char * bad : { "YBR_PARTIAL_", "MONOCHROME  ", "PALETTE COLO", "            " })
  {
    const std::string message = variant(photometric, "MONOCHROME2 ", bad);
    EXPECT_NE(message.find("(0028,0004)"), std::string::npos) << bad << ": " << message;
    EXPECT_NE(message.find("not one of DICOM's defined terms"), std::string::npos) << bad << ": " << message;
  }
  for (const char * other : { "RGB         ", "YBR_FULL    " })
  {
    const std::string message = variant(photometric, "MONOCHROME2 ", other);
    EXPECT_NE(message.find("has 3 samples per pixel, its samples per pixel (0028,0002) say 1"), std::string::npos)
      << other << ": " << message;
  }
  const std::string compressedOnly = variant(photometric, "MONOCHROME2 ", "YBR_ICT     ");
  EXPECT_NE(compressedOnly.find("(0028,0004)"), std::string::npos) << compressedOnly;
  const std::string twelve = variant(bitsAllocated, std::string("\x10\x00", 2), std::string("\x0c\x00", 2));
  EXPECT_NE(twelve.find("(bits allocated) is 12, not 1, 8, 16, 32 or 64"), std::string::npos) << twelve;
  std::filesystem::remove_all(directory);
}
