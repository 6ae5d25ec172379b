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
// Malformed binary inputs, end to end: each case writes a valid image with ITK (NIfTI, PNG, a DICOM series), spoils
// it (truncated, a header that lies about the data, a NaN spacing, a second volume, a truncated slice), runs the
// built tsallis binary on it and checks the tool's contract: exit code 2, one line on stderr that names the file
// and the problem (ITK's, NIfTI's and GDCM's own warnings folded into it, not printed above it), no output
// written, every input unchanged. The text formats' cases are CLI tests (test/CheckToolCommand.cmake).
#include "itkGDCMImageIO.h"
#include "itkImageFileWriter.h"
#include "itkImageRegionIteratorWithIndex.h"
#include "itkImageSeriesWriter.h"
#include "itkMetaDataObject.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <regex>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>
#include <zlib.h>

namespace fs = std::filesystem;

namespace
{
fs::path
CaseDirectory(const std::string & name)
{
  const fs::path dir = fs::temp_directory_path() / ("tsallisMalformedGTest-" + std::to_string(::getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

template <typename TImage>
typename TImage::Pointer
Pattern(const typename TImage::SizeType & size)
{
  auto image = TImage::New();
  image->SetRegions(size);
  image->Allocate();
  itk::ImageRegionIteratorWithIndex<TImage> it(image, image->GetLargestPossibleRegion());
  for (; !it.IsAtEnd(); ++it)
  {
    long v = 0;
    for (unsigned int d = 0; d < TImage::ImageDimension; ++d)
    {
      v += static_cast<long>(3 * d + 7) * it.GetIndex()[d];
    }
    it.Set(static_cast<typename TImage::PixelType>(10 * (v % 17)));
  }
  return image;
}

template <typename TImage>
void
Write(const TImage * image, const fs::path & path, bool compress = false)
{
  auto writer = itk::ImageFileWriter<TImage>::New();
  writer->SetInput(image);
  writer->SetFileName(path.string());
  writer->SetUseCompression(compress);
  writer->Update();
}

std::string
ReadBytes(const fs::path & path)
{
  std::ifstream      in(path, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

void
WriteBytes(const fs::path & path, const std::string & bytes)
{
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
}

/** Keep the first fraction of a file. */
void
Cut(const fs::path & path, double fraction)
{
  fs::resize_file(path, static_cast<std::uintmax_t>(fraction * static_cast<double>(fs::file_size(path))));
}

std::string
Gzip(const std::string & bytes)
{
  uLongf      size = compressBound(static_cast<uLong>(bytes.size())) + 32;
  std::string out(size, '\0');
  z_stream    stream{};
  deflateInit2(&stream, Z_DEFAULT_COMPRESSION, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY); // 16: gzip framing
  stream.next_in = reinterpret_cast<Bytef *>(const_cast<char *>(bytes.data()));
  stream.avail_in = static_cast<uInt>(bytes.size());
  stream.next_out = reinterpret_cast<Bytef *>(out.data());
  stream.avail_out = static_cast<uInt>(size);
  deflate(&stream, Z_FINISH);
  out.resize(stream.total_out);
  deflateEnd(&stream);
  return out;
}

using Volume = itk::Image<float, 3>;

/** A valid 16x16x8 float NIfTI volume (the fixed image of the 3D cases, and the start of the spoilt ones). */
void
WriteVolume(const fs::path & path, bool compress = false)
{
  Write(Pattern<Volume>({ { 16, 16, 8 } }).GetPointer(), path, compress);
}

/** A DICOM series of 6 slices of 12x10 (one file per slice, each with its own position). */
void
WriteDicomSeries(const fs::path & directory)
{
  using SliceVolume = itk::Image<short, 3>;
  using Slice = itk::Image<short, 2>;
  const SliceVolume::SizeType size = { { 12, 10, 6 } };
  auto                        volume = Pattern<SliceVolume>(size);
  const double                spacing[3] = { 0.75, 0.75, 2.5 };
  volume->SetSpacing(spacing);
  fs::create_directories(directory);
  auto                                                            io = itk::GDCMImageIO::New();
  std::vector<itk::MetaDataDictionary>                            dictionaries(size[2]);
  itk::ImageSeriesWriter<SliceVolume, Slice>::DictionaryArrayType pointers;
  std::vector<std::string>                                        files;
  for (unsigned int k = 0; k < size[2]; ++k)
  {
    auto & d = dictionaries[k];
    itk::EncapsulateMetaData<std::string>(d, "0008|0060", "CT");
    itk::EncapsulateMetaData<std::string>(d, "0028|0004", "MONOCHROME2");
    itk::EncapsulateMetaData<std::string>(d, "0020|000d", "1.2.826.0.1.3680043.2.1125.2");
    itk::EncapsulateMetaData<std::string>(d, "0020|000e", "1.2.826.0.1.3680043.2.1125.2.1");
    itk::EncapsulateMetaData<std::string>(d, "0020|0037", "1\\0\\0\\0\\1\\0");
    itk::EncapsulateMetaData<std::string>(d, "0020|0032", "0\\0\\" + std::to_string(k * 2.5));
    itk::EncapsulateMetaData<std::string>(d, "0020|0013", std::to_string(k + 1));
    itk::EncapsulateMetaData<std::string>(d, "0028|0030", "0.75\\0.75");
    itk::EncapsulateMetaData<std::string>(d, "0018|0050", "2.5");
    pointers.push_back(&d);
    files.push_back((directory / ("slice" + std::to_string(k) + ".dcm")).string());
  }
  auto writer = itk::ImageSeriesWriter<SliceVolume, Slice>::New();
  writer->SetInput(volume);
  writer->SetImageIO(io);
  writer->SetFileNames(files);
  writer->SetMetaDataDictionaryArray(&pointers);
  io->KeepOriginalUIDOn();
  writer->Update();
}

/** Every regular file under a directory with its contents. */
std::map<std::string, std::string>
Snapshot(const fs::path & directory)
{
  std::map<std::string, std::string> files;
  for (const auto & entry : fs::recursive_directory_iterator(directory))
  {
    if (entry.is_regular_file())
    {
      files[entry.path().string()] = ReadBytes(entry.path());
    }
  }
  return files;
}

std::string
Quoted(const std::string & text)
{
  return "'" + text + "'"; // the temporary paths hold no quote
}

struct MalformedCase
{
  const char * name;
  /** Writes the fixed and the malformed moving image into the directory; returns {fixed, moving}. */
  std::function<std::pair<fs::path, fs::path>(const fs::path &)> make;
  /** The problem the message must give after "cannot read image '<moving>': " (a regular expression). */
  const char * problem;
};

std::ostream &
operator<<(std::ostream & os, const MalformedCase & c)
{
  return os << c.name;
}

std::pair<fs::path, fs::path>
Volumes(const fs::path & dir, const std::string & movingName, const std::function<void(const fs::path &)> & spoil)
{
  WriteVolume(dir / "fixed.nii");
  const fs::path moving = dir / movingName;
  spoil(moving);
  return { dir / "fixed.nii", moving };
}

const MalformedCase cases[] = {
  { "TruncatedNifti",
    [](const fs::path & dir) {
      return Volumes(dir, "moving.nii", [](const fs::path & p) {
        WriteVolume(p);
        Cut(p, 0.6);
      });
    },
    R"(the file is truncated \([0-9]+ bytes, at least 8544 expected\))" },
  { "TruncatedNiftiGz",
    [](const fs::path & dir) {
      return Volumes(dir, "moving.nii.gz", [](const fs::path & p) {
        WriteVolume(p, true);
        Cut(p, 0.6);
      });
    },
    R"(the compressed file is truncated or corrupt \(.*\))" },
  { "NiftiGzWhoseHeaderLiesAboutItsSize", // a complete gzip stream, but 8 slices where the header says 80
    [](const fs::path & dir) {
      return Volumes(dir, "moving.nii.gz", [&dir](const fs::path & p) {
        WriteVolume(dir / "plain.nii");
        std::string        bytes = ReadBytes(dir / "plain.nii");
        const std::int16_t dim[4] = { 3, 16, 16, 80 };
        std::memcpy(&bytes[40], dim, sizeof(dim));
        WriteBytes(p, Gzip(bytes));
        fs::remove(dir / "plain.nii");
      });
    },
    R"(the file is truncated \(8544 bytes once uncompressed, at least 82272 expected\))" },
  { "NiftiWithNaNSpacing", // the NIfTI library would read pixdim NaN as 1 mm
    [](const fs::path & dir) {
      return Volumes(dir, "moving.nii", [](const fs::path & p) {
        WriteVolume(p);
        std::string bytes = ReadBytes(p);
        const float nan = std::numeric_limits<float>::quiet_NaN();
        std::memcpy(&bytes[76 + 2 * 4], &nan, 4); // pixdim[2]: axis 1
        WriteBytes(p, bytes);
      });
    },
    R"(its spacing along axis 1 is nan; spacings must be finite numbers greater than 0)" },
  { "NiftiWithInfiniteSpacing",
    [](const fs::path & dir) {
      return Volumes(dir, "moving.nii.gz", [&dir](const fs::path & p) {
        WriteVolume(dir / "plain.nii");
        std::string bytes = ReadBytes(dir / "plain.nii");
        const float inf = std::numeric_limits<float>::infinity();
        std::memcpy(&bytes[76 + 3 * 4], &inf, 4); // pixdim[3]: axis 2
        WriteBytes(p, Gzip(bytes));
        fs::remove(dir / "plain.nii");
      });
    },
    R"(its spacing along axis 2 is inf; spacings must be finite numbers greater than 0)" },
  { "NiftiWithTwoVolumes", // 4D where a 3D image is expected
    [](const fs::path & dir) {
      return Volumes(dir, "moving.nii.gz", [](const fs::path & p) {
        Write(Pattern<itk::Image<float, 4>>({ { 16, 16, 8, 2 } }).GetPointer(), p, true);
      });
    },
    R"(it is 4D \(16x16x8x2, 2 volumes\); only a single 2D or 3D image is supported)" },
  { "TruncatedPng",
    [](const fs::path & dir) {
      using Picture = itk::Image<unsigned char, 2>;
      Write(Pattern<Picture>({ { 32, 32 } }).GetPointer(), dir / "fixed.png");
      Write(Pattern<Picture>({ { 32, 32 } }).GetPointer(), dir / "moving.png");
      Cut(dir / "moving.png", 0.6);
      return std::make_pair(dir / "fixed.png", dir / "moving.png");
    },
    R"(it is truncated or corrupt \(.+\))" },
  { "DicomSeriesWithATruncatedSlice", // GDCM reads it, fills the rest and only warns
    [](const fs::path & dir) {
      WriteVolume(dir / "fixed.nii");
      WriteDicomSeries(dir / "series");
      Cut(dir / "series" / "slice3.dcm", 0.9);
      return std::make_pair(dir / "fixed.nii", dir / "series");
    },
    R"(its slice '[^']*slice3.dcm' is truncated or corrupt \(its pixel data stop before the end its header gives\))" },
};

class TsallisToolMalformedInput : public testing::TestWithParam<MalformedCase>
{};

TEST_P(TsallisToolMalformedInput, RefusedWithOneLineAndNothingWritten)
{
  const MalformedCase & c = GetParam();
  const fs::path        dir = CaseDirectory(c.name);
  const auto [fixed, moving] = c.make(dir);
  const fs::path output = dir / "out.tfm";
  const auto     before = Snapshot(dir);
  ASSERT_FALSE(before.empty());

  const fs::path    err = dir.parent_path() / (std::string(c.name) + ".stderr");
  const std::string command = Quoted(TSALLIS_TOOL) + " register --fixed " + Quoted(fixed.string()) + " --moving " +
                              Quoted(moving.string()) + " --output-transform " + Quoted(output.string()) +
                              " --quiet > /dev/null 2> " + Quoted(err.string());
  const int status = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(status)) << command;
  EXPECT_EQ(WEXITSTATUS(status), 2) << command;

  const std::string stderrText = ReadBytes(err);
  ASSERT_FALSE(stderrText.empty());
  EXPECT_EQ(std::count(stderrText.begin(), stderrText.end(), '\n'), 1) << stderrText;
  EXPECT_EQ(stderrText.back(), '\n') << stderrText;
  const std::string line = stderrText.substr(0, stderrText.find('\n'));
  const std::string expected = "tsallis register: cannot read image '" + moving.string() + "': " + c.problem;
  EXPECT_TRUE(std::regex_match(line, std::regex(expected))) << line << "\n  expected: " << expected;
  EXPECT_EQ(line.find("0x"), std::string::npos) << line; // no ITK object address

  EXPECT_FALSE(fs::exists(output));
  EXPECT_EQ(Snapshot(dir), before) << "an input was changed, or a file was written";
  fs::remove_all(dir);
  fs::remove(err);
}

INSTANTIATE_TEST_SUITE_P(Cases, TsallisToolMalformedInput, testing::ValuesIn(cases),
                         [](const testing::TestParamInfo<MalformedCase> & info) { return info.param.name; });
} // namespace
