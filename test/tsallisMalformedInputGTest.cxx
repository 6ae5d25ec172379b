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
// Malformed binary inputs, end to end: each case writes a valid image with ITK (NIfTI, PNG, JPEG, TIFF, BMP, a DICOM
// series), spoils it (truncated, a header that lies about the data or is garbage, a NaN spacing, a second volume, a
// truncated slice), runs the built tsallis binary on it and checks the tool's contract: exit code 2, one line on
// stderr that names the file and the problem (ITK's, NIfTI's, GDCM's, libpng's, libjpeg's and libtiff's own
// warnings folded into it, not printed above it), no output written, every input unchanged. The text formats' cases
// and the empty files of every format are CLI tests (test/CheckToolCommand.cmake). The last cases bound the time and
// the memory of a refusal.
#include "tsallisFiles.h"

#include "itkGDCMImageIO.h"
#include "itkImageFileWriter.h"
#include "itkImageRegionIteratorWithIndex.h"
#include "itkImageSeriesWriter.h"
#include "itkMetaDataObject.h"
#include "itkRGBPixel.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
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

/** Overwrite bytes of a file from offset on. */
void
Overwrite(const fs::path & path, std::size_t offset, const std::string & bytes)
{
  std::string contents = ReadBytes(path);
  contents.replace(offset, bytes.size(), bytes);
  WriteBytes(path, contents);
}

/** Set the value of a one-value LONG entry of the first directory of a little-endian TIFF file (ITK writes those). */
void
SetTiffLong(const fs::path & path, std::uint16_t tag, std::uint32_t value)
{
  std::string   bytes = ReadBytes(path);
  std::uint32_t directory = 0;
  std::uint16_t entries = 0;
  std::memcpy(&directory, &bytes[4], 4);
  std::memcpy(&entries, &bytes[directory], 2);
  for (std::uint16_t e = 0; e < entries; ++e)
  {
    const std::size_t at = directory + 2 + 12 * e;
    std::uint16_t     entryTag = 0;
    std::memcpy(&entryTag, &bytes[at], 2);
    if (entryTag == tag)
    {
      std::memcpy(&bytes[at + 8], &value, 4);
      WriteBytes(path, bytes);
      return;
    }
  }
  FAIL() << "no TIFF tag " << tag << " in " << path;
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

/** A NIfTI-2 volume of 16x16x8 floats (a 540-byte header with 64-bit dimensions, then the pixels at byte 544), as
 * nibabel or the NIfTI-2 C library write it. */
void
WriteNifti2(const fs::path & path, bool compress)
{
  std::string header(540, '\0');
  const auto  put = [&header](std::size_t offset, const auto & value) {
    std::memcpy(&header[offset], &value, sizeof(value));
  };
  put(0, std::int32_t{ 540 });                // sizeof_hdr
  header.replace(4, 8, "n+2\0\r\n\032\n", 8); // magic
  put(12, std::int16_t{ 16 });                // datatype: float32
  put(14, std::int16_t{ 32 });                // bitpix
  const std::int64_t dim[8] = { 3, 16, 16, 8, 1, 1, 1, 1 };
  const double       pixdim[8] = { 1, 1, 1, 2, 1, 1, 1, 1 };
  put(16, dim);
  put(104, pixdim);
  put(168, std::int64_t{ 544 }); // vox_offset
  put(176, 1.0);                 // scl_slope
  put(344, std::int32_t{ 1 });   // qform_code: scanner
  put(500, std::int32_t{ 2 });   // xyzt_units: mm
  std::string pixels(16 * 16 * 8 * sizeof(float), '\0');
  for (std::size_t i = 0; i < 16 * 16 * 8; ++i)
  {
    const float value = static_cast<float>(i % 17);
    std::memcpy(&pixels[i * sizeof(float)], &value, sizeof(float));
  }
  const std::string bytes = header + std::string(4, '\0') + pixels; // no extensions
  WriteBytes(path, compress ? Gzip(bytes) : bytes);
}

/** A DICOM series of 6 slices of 12 x rows, 2.5 mm apart (one file per slice, each with its own position). */
void
WriteDicomSeries(const fs::path & directory, unsigned int rows = 10)
{
  using SliceVolume = itk::Image<short, 3>;
  using Slice = itk::Image<short, 2>;
  const SliceVolume::SizeType size = { { 12, rows, 6 } };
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

/** dir/series: the series of WriteDicomSeries whose slice 3 has 11 rows, the others 10. */
void
WriteDicomSeriesWithATallerSlice(const fs::path & dir)
{
  WriteDicomSeries(dir / "series");
  WriteDicomSeries(dir / "taller", 11);
  fs::copy_file(dir / "taller" / "slice3.dcm", dir / "series" / "slice3.dcm", fs::copy_options::overwrite_existing);
  fs::remove_all(dir / "taller");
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

/** A valid fixed picture and a spoilt moving picture of one format (the extension). */
std::pair<fs::path, fs::path>
Pictures(const fs::path & dir, const std::string & extension, const std::function<void(const fs::path &)> & spoil)
{
  using Picture = itk::Image<unsigned char, 2>;
  const fs::path fixed = dir / ("fixed" + extension);
  const fs::path moving = dir / ("moving" + extension);
  Write(Pattern<Picture>({ { 32, 32 } }).GetPointer(), fixed);
  Write(Pattern<Picture>({ { 32, 32 } }).GetPointer(), moving);
  spoil(moving);
  return { fixed, moving };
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
  { "Nifti2", // ITK's NIfTI library reads NIfTI-1 only: "no ITK image reader recognises this file"
    [](const fs::path & dir) { return Volumes(dir, "moving.nii", [](const fs::path & p) { WriteNifti2(p, false); }); },
    R"(it is a NIfTI-2 file, which ITK's NIfTI reader cannot read \(it reads NIfTI-1 only\); save it as NIfTI-1, )"
    R"(MetaImage or NRRD \(for example with nibabel's Nifti1Image.from_image\))" },
  { "Nifti2Gz",
    [](const fs::path & dir) {
      return Volumes(dir, "moving.nii.gz", [](const fs::path & p) { WriteNifti2(p, true); });
    },
    R"(it is a NIfTI-2 file, which ITK's NIfTI reader cannot read \(it reads NIfTI-1 only\); save it as NIfTI-1, )"
    R"(MetaImage or NRRD \(for example with nibabel's Nifti1Image.from_image\))" },
  { "TruncatedPng", // ITK's reader said only "Error while reading file"
    [](const fs::path & dir) { return Pictures(dir, ".png", [](const fs::path & p) { Cut(p, 0.6); }); },
    R"(the file is truncated: its data end at byte [0-9]+, at row [0-9]+ of its 32 rows)" },
  { "PngCutInsideItsHeader", // libpng aborted the process: ITK sets no error handler while it reads the header
    [](const fs::path & dir) { return Pictures(dir, ".png", [](const fs::path & p) { fs::resize_file(p, 26); }); },
    R"(the file is truncated: its data end at byte 26, inside its PNG header)" },
  { "PngWithAGarbageHeader", // the IHDR chunk after the signature overwritten: libpng aborted the process
    [](const fs::path & dir) {
      return Pictures(dir, ".png", [](const fs::path & p) { Overwrite(p, 8, std::string(32, 'X')); });
    },
    R"(its PNG chunk XXXX at byte 8 declares 1482184792 bytes of data, past the end of the file \([0-9]+ bytes\))" },
  { "PngWithAChunkOfGigabytes", // an sCAL chunk after IHDR declaring 1.7 GB: libpng allocated it (1.8 GB resident)
    [](const fs::path & dir) {
      return Pictures(dir, ".png", [](const fs::path & p) {
        std::string bytes = ReadBytes(p);
        bytes.insert(33, std::string("\x69\x43\x90\x50sCAL", 8)); // length 0x69439050, then the type
        WriteBytes(p, bytes);
      });
    },
    R"(its PNG chunk sCAL at byte 33 declares 1766035536 bytes of data, past the end of the file \([0-9]+ bytes\))" },
  { "PngWithACorruptHeader", // the image size in IHDR overwritten
    [](const fs::path & dir) {
      return Pictures(dir, ".png", [](const fs::path & p) { Overwrite(p, 16, std::string(8, 'X')); });
    },
    R"(it is not a valid PNG file \(libpng: IHDR: CRC error\))" },
  { "TruncatedJpeg", // libjpeg only warned, ITK filled the missing rows and registered them
    [](const fs::path & dir) { return Pictures(dir, ".jpg", [](const fs::path & p) { Cut(p, 0.6); }); },
    R"(the file is truncated: its JPEG data end at byte [0-9]+, before the image is complete )"
    R"(\(libjpeg: Premature end of JPEG file\))" },
  { "JpegWithAGarbageHeader", // the segments after the start-of-image marker overwritten: ITK's reader crashed
    [](const fs::path & dir) {
      return Pictures(dir, ".jpg", [](const fs::path & p) { Overwrite(p, 8, std::string(32, 'X')); });
    },
    R"(it is not a valid JPEG file \(libjpeg: Quantization table 0x00 was not defined; Corrupt JPEG data: [0-9]+ )"
    R"(extraneous bytes before marker 0x[0-9a-f]+\))" },
  { "JpegThatIsNotAJpeg",
    [](const fs::path & dir) {
      return Pictures(dir, ".jpg", [](const fs::path & p) { WriteBytes(p, std::string(1000, 'X')); });
    },
    R"(it is not a JPEG file \(it does not start with the JPEG start-of-image marker\))" },
  { "TruncatedTiff", // ITK writes the directory after the pixels: a cut file was "not recognised"
    [](const fs::path & dir) { return Pictures(dir, ".tif", [](const fs::path & p) { Cut(p, 0.6); }); },
    R"(the file is truncated or its TIFF header corrupt: its first image directory starts at byte [0-9]+, )"
    R"(after the end of the file \([0-9]+ bytes\))" },
  { "TiffWhoseStripEndsAfterTheFile", // libtiff printed warnings above ITK's "Problem reading the row: 0"
    [](const fs::path & dir) {
      return Pictures(dir, ".tif", [](const fs::path & p) { SetTiffLong(p, 273, 3000); }); // StripOffsets
    },
    R"(the file is truncated: strip 0 of its first image directory \(1024 bytes at byte 3000\) ends after the )"
    R"(end of the file \([0-9]+ bytes\))" },
  { "TiffWithAGarbageHeader", // the directory offset overwritten
    [](const fs::path & dir) { return Pictures(dir, ".tif", [](const fs::path & p) { Overwrite(p, 4, "XXXX"); }); },
    R"(the file is truncated or its TIFF header corrupt: its first image directory starts at byte 1482184792, )"
    R"(after the end of the file \([0-9]+ bytes\))" },
  { "TruncatedBmp", // ITK's reader read past the end of the file
    [](const fs::path & dir) { return Pictures(dir, ".bmp", [](const fs::path & p) { Cut(p, 0.6); }); },
    R"(the file is truncated: it has [0-9]+ bytes, but its BMP header gives pixel data up to byte 2102 )"
    R"(\(32 x 32 pixels, 8 bits\))" },
  { "BmpWithAGarbageHeader",
    [](const fs::path & dir) {
      return Pictures(dir, ".bmp", [](const fs::path & p) { Overwrite(p, 2, std::string(32, 'X')); });
    },
    R"(it is not a valid BMP file \(its header gives an information header of 1482184792 bytes; 12, 40, 108 or )"
    R"(124 expected\))" },
  { "DicomSeriesWithATruncatedSlice", // GDCM reads it, fills the rest and only warns
    [](const fs::path & dir) {
      WriteVolume(dir / "fixed.nii");
      WriteDicomSeries(dir / "series");
      Cut(dir / "series" / "slice3.dcm", 0.9);
      return std::make_pair(dir / "fixed.nii", dir / "series");
    },
    R"(its slice '[^']*slice3.dcm' is truncated or corrupt \(its pixel data stop before the end its header gives\))" },
  { "DicomSeriesWithAMissingSlice", // ITK's series reader only warns, and stacks the slices 3.125 mm apart
    [](const fs::path & dir) {
      WriteVolume(dir / "fixed.nii");
      WriteDicomSeries(dir / "series");
      fs::remove(dir / "series" / "slice3.dcm");
      return std::make_pair(dir / "fixed.nii", dir / "series");
    },
    R"(its 5 slices are not evenly spaced: '[^']*slice2.dcm' and '[^']*slice4.dcm' are 5 mm apart, the other )"
    R"(neighbouring slices 2.5 mm \(a slice missing between them\?\))" },
  { "DicomSeriesWithSlicesOfDifferentSizes", // GDCMSeriesFileNames splits the series; the tool read its first part
    [](const fs::path & dir) {
      WriteVolume(dir / "fixed.nii");
      WriteDicomSeriesWithATallerSlice(dir);
      return std::make_pair(dir / "fixed.nii", dir / "series");
    },
    R"(its slices differ in size: '[^']*slice3.dcm' is 12x11 pixels, the other 5 \(like '[^']*slice0.dcm'\) 12x10)" },
  // The same two beside a file that is not DICOM: GDCM scans a temporary directory of links, and the messages still
  // name the slices in the series directory.
  { "DicomSeriesWithAMissingSliceAndAReadme",
    [](const fs::path & dir) {
      WriteVolume(dir / "fixed.nii");
      WriteDicomSeries(dir / "series");
      fs::remove(dir / "series" / "slice3.dcm");
      std::ofstream(dir / "series" / "README.txt") << "exported series\n";
      return std::make_pair(dir / "fixed.nii", dir / "series");
    },
    R"(its 5 slices are not evenly spaced: '[^']*/series/slice2.dcm' and '[^']*/series/slice4.dcm' are 5 mm apart, )"
    R"(the other neighbouring slices 2.5 mm \(a slice missing between them\?\))" },
  { "DicomSeriesWithSlicesOfDifferentSizesAndAReadme",
    [](const fs::path & dir) {
      WriteVolume(dir / "fixed.nii");
      WriteDicomSeriesWithATallerSlice(dir);
      std::ofstream(dir / "series" / "README.txt") << "exported series\n";
      return std::make_pair(dir / "fixed.nii", dir / "series");
    },
    R"(its slices differ in size: '[^']*/series/slice3.dcm' is 12x11 pixels, the other 5 \(like )"
    R"('[^']*/series/slice0.dcm'\) 12x10)" },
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
  EXPECT_FALSE(std::regex_search(line, std::regex("0x[0-9a-fA-F]{8,}"))) << line; // no ITK object address

  EXPECT_FALSE(fs::exists(output));
  EXPECT_EQ(Snapshot(dir), before) << "an input was changed, or a file was written";
  fs::remove_all(dir);
  fs::remove(err);
}

INSTANTIATE_TEST_SUITE_P(Cases, TsallisToolMalformedInput, testing::ValuesIn(cases),
                         [](const testing::TestParamInfo<MalformedCase> & caseInfo) { return caseInfo.param.name; });

// A DICOM series directory that also holds other files is read without them, and register names them on stderr
// as soon as it has read the inputs (these two volumes then do not overlap: the registration fails, not the reading).
TEST(TsallisToolDicomDirectory, FilesThatAreNotDicomAreNamedOnStderr)
{
  const fs::path dir = CaseDirectory("DicomDirectoryWithOtherFiles");
  WriteVolume(dir / "fixed.nii");
  WriteDicomSeries(dir / "series");
  std::ofstream(dir / "series" / "README.txt") << "exported series\n";
  std::ofstream(dir / "series" / "index.html") << "<html></html>\n";
  const fs::path    err = dir / "stderr.txt";
  const std::string command = Quoted(TSALLIS_TOOL) + " register --fixed " + Quoted((dir / "fixed.nii").string()) +
                              " --moving " + Quoted((dir / "series").string()) + " --output-transform " +
                              Quoted((dir / "out.tfm").string()) + " > /dev/null 2> " + Quoted(err.string());
  const int status = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(status)) << command;
  const std::string text = ReadBytes(err);
  const std::string note = "tsallis register: the DICOM series directory '" + (dir / "series").string() +
                           "' also holds 2 files that are not DICOM, left out of the series: '" +
                           (dir / "series" / "README.txt").string() + "', ...\n";
  EXPECT_EQ(text.substr(0, note.size()), note) << text;
  EXPECT_EQ(text.find("cannot read image"), std::string::npos) << text;
  fs::remove_all(dir);
}

// A colour image is registered as the grey values ITK's reader makes of it, with a note on stderr (none with
// --quiet), and the registration of the image with itself still finds the identity.
TEST(TsallisToolColourImage, IsRegisteredAsGreyWithANoteOnStderr)
{
  const fs::path dir = CaseDirectory("ColourImage");
  using RgbImage = itk::Image<itk::RGBPixel<unsigned char>, 2>;
  auto image = RgbImage::New();
  image->SetRegions(RgbImage::SizeType{ { 64, 64 } });
  image->Allocate();
  for (itk::ImageRegionIteratorWithIndex<RgbImage> it(image, image->GetLargestPossibleRegion()); !it.IsAtEnd(); ++it)
  {
    const double                 dx = it.GetIndex()[0] - 30.0;
    const double                 dy = it.GetIndex()[1] - 34.0;
    const double                 blob = 200.0 * std::exp(-(dx * dx / 120.0 + dy * dy / 60.0));
    itk::RGBPixel<unsigned char> pixel;
    pixel[0] = static_cast<unsigned char>(blob);
    pixel[1] = static_cast<unsigned char>(0.5 * blob + 2 * (it.GetIndex()[0] % 8));
    pixel[2] = static_cast<unsigned char>(40 + it.GetIndex()[1]);
    it.Set(pixel);
  }
  const fs::path png = dir / "colour.png";
  itk::WriteImage(image, png.string());
  for (const bool quiet : { false, true })
  {
    const fs::path    err = dir / "stderr.txt";
    const std::string command =
      Quoted(TSALLIS_TOOL) + " register --fixed " + Quoted(png.string()) + " --moving " + Quoted(png.string()) +
      " --preset fast --output-transform " + Quoted((dir / "out.tfm").string()) + " --output-json " +
      Quoted((dir / "out.json").string()) + (quiet ? " --quiet" : "") + " > /dev/null 2> " + Quoted(err.string());
    const int status = std::system(command.c_str());
    ASSERT_TRUE(WIFEXITED(status)) << command;
    EXPECT_EQ(WEXITSTATUS(status), 0) << ReadBytes(err);
    const std::string text = ReadBytes(err);
    const std::string note = "tsallis register: the image '" + png.string() +
                             "' has 3 components per voxel (a colour image?); it is registered as the one grey value "
                             "per voxel that ITK's reader makes of them (for RGB, the luminance)\n";
    if (quiet)
    {
      EXPECT_EQ(text, "");
    }
    else
    {
      // Once for the fixed image and once for the moving one, before anything else.
      EXPECT_EQ(text.substr(0, 2 * note.size()), note + note) << text;
    }
    // The image registered with itself: the identity, to well under a pixel.
    const auto parameters = tsallis::ReadTransform((dir / "out.tfm").string())->GetParameters();
    ASSERT_EQ(parameters.size(), 3u);
    EXPECT_NEAR(parameters[0], 0.0, 0.01); // angle (rad)
    EXPECT_NEAR(parameters[1], 0.0, 0.1);  // translation (mm)
    EXPECT_NEAR(parameters[2], 0.0, 0.1);
    fs::remove(dir / "out.tfm");
  }
  fs::remove_all(dir);
}

// ---------------------------------------------------------------------------------------------------------
// Bounded resources (issue 29): the three inputs that made 'tsallis register' hang, allocate more than 9 GB, or fail
// only after the registration, and a level so coarse that the blur before it overflowed to NaN, are refused with exit
// code 2 and one line, within 5 s and under 200 MB of peak
// resident memory. The tool runs under TsallisPeakResidentMemory, which forks it from a small process and reports its
// wait4 ru_maxrss: forked from this test process, the figure would include this process's own resident set, hundreds
// of MB after the other tests of the binary have run in it.

/** A 40 x 40 x 24 MetaImage of bytes (a smooth pattern) with the given NDims and ElementSpacing fields. */
void
WriteMetaVolume(const fs::path & path, const std::string & dimensions, const std::string & spacing)
{
  std::string data;
  for (int z = 0; z < 24; ++z)
  {
    for (int y = 0; y < 40; ++y)
    {
      for (int x = 0; x < 40; ++x)
      {
        data += static_cast<char>(10 * ((7 * x + 3 * y + 5 * z) % 17));
      }
    }
  }
  WriteBytes(path,
             "ObjectType = Image\nNDims = " + dimensions + "\nDimSize = 40 40 24\nElementType = MET_UCHAR\n" +
               "ElementSpacing = " + spacing + "\nElementDataFile = LOCAL\n" + data);
}

/** The same volume as a NRRD with the given spacings. */
void
WriteNrrdVolume(const fs::path & path, const std::string & spacing)
{
  const std::string meta = ReadBytes(path.parent_path() / "fixed.mha");
  WriteBytes(path,
             "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 40 40 24\nspacings: " + spacing + "\nencoding: raw\n\n" +
               meta.substr(meta.size() - 40 * 40 * 24));
}

struct BoundedCase
{
  const char * name;
  /** Writes the moving image (dir/fixed.mha is there already); returns the arguments after the images. */
  std::function<std::vector<std::string>(const fs::path &)> make;
  /** The whole line on stderr, after "tsallis register: " (a regular expression; @ stands for the directory). */
  const char * message;
};

std::ostream &
operator<<(std::ostream & os, const BoundedCase & c)
{
  return os << c.name;
}

const BoundedCase boundedCases[] = {
  { "MetaImageWithAbsurdNDims", // MetaIO read numbers for ever: no answer after 120 s
    [](const fs::path & dir) {
      WriteMetaVolume(dir / "moving.mha", "1e308", "1 1 1");
      return std::vector<std::string>{ "--output-transform", (dir / "out.tfm").string() };
    },
    "cannot read image '@/moving.mha': its header field NDims = 1e308 is not a whole number of dimensions from 1 to "
    "10" },
  { "MetaImageWithAFarSpacing", // the cubic resampling built a grid 1.5 km long: more than 9 GB within a minute
    [](const fs::path & dir) {
      WriteMetaVolume(dir / "moving.mha", "3", "1 1 65536");
      return std::vector<std::string>{ "--output-transform", (dir / "out.tfm").string() };
    },
    R"(cannot read image '@/moving.mha': its field of view along axis 2 is 1.57286e\+06 mm \(24 voxels of 65536 )"
    R"(mm\), more than the 5000 mm that any image the tool reads may span \(is the spacing in its header wrong\?\))" },
  { "NrrdWithAFarSpacing",
    [](const fs::path & dir) {
      WriteNrrdVolume(dir / "moving.nrrd", "1 1 65536");
      return std::vector<std::string>{ "--output-transform", (dir / "out.tfm").string() };
    },
    R"(cannot read image '@/moving.nrrd': its field of view along axis 2 is 1.57286e\+06 mm \(24 voxels of 65536 )"
    R"(mm\), more than the 5000 mm that any image the tool reads may span \(is the spacing in its header wrong\?\))" },
  { "LevelTooCoarseForTheBlur", // a blur of 425 voxels of sigma: DiscreteGaussianImageFilter gave NaN, blamed on the MR
    [](const fs::path & dir) {
      WriteMetaVolume(dir / "moving.mha", "3", "1 1 1");
      return std::vector<std::string>{ "--levels", "1000", "--output-transform", (dir / "out.tfm").string() };
    },
    R"(registration failed: ResampleToCubicVoxelsImageFilter: resampling to 1000 mm cubic voxels needs a Gaussian )"
    R"(blur of sigma 424\.661 mm along axis 0, 424\.661 voxels of 1 mm: beyond what DiscreteGaussianImageFilter can )"
    R"(compute \(its kernel overflows to NaN beyond a variance of about 709 voxels squared, a sigma of 26\.6 voxels\))" },
  { "OutputTransformIntoAMissingDirectory", // refused only after the registration
    [](const fs::path & dir) {
      WriteMetaVolume(dir / "moving.mha", "3", "1 1 1");
      return std::vector<std::string>{ "--output-transform", (dir / "missing" / "out.tfm").string() };
    },
    R"(cannot write '@/missing/out.tfm' \(--output-transform\): the directory '@/missing' does not exist)" },
};

class TsallisToolBoundedResources : public testing::TestWithParam<BoundedCase>
{};

TEST_P(TsallisToolBoundedResources, RefusedWithinFiveSecondsAndUnder200MB)
{
  const BoundedCase & c = GetParam();
  const fs::path      dir = CaseDirectory(c.name);
  WriteMetaVolume(dir / "fixed.mha", "3", "1 1 1");
  const auto     extra = c.make(dir);
  const fs::path moving = fs::exists(dir / "moving.nrrd") ? dir / "moving.nrrd" : dir / "moving.mha";
  const auto     before = Snapshot(dir);

  const fs::path           err = dir.parent_path() / (std::string(c.name) + ".stderr");
  const fs::path           report = dir.parent_path() / (std::string(c.name) + ".peak");
  std::vector<std::string> arguments{
    TSALLIS_PEAK_RESIDENT_MEMORY, report.string(), TSALLIS_TOOL,    "register", "--fixed",
    (dir / "fixed.mha").string(), "--moving",      moving.string(), "--quiet"
  };
  arguments.insert(arguments.end(), extra.begin(), extra.end());
  const auto  start = std::chrono::steady_clock::now();
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0)
  {
    std::freopen("/dev/null", "w", stdout);
    std::freopen(err.c_str(), "w", stderr);
    std::vector<char *> argv;
    for (auto & a : arguments)
    {
      argv.push_back(a.data());
    }
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    std::_Exit(127);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  const double       seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::istringstream peakText(ReadBytes(report));
  long               peakKiB = -1; // ru_maxrss is in KiB on Linux
  ASSERT_TRUE(peakText >> peakKiB) << "no peak in '" << report.string() << "'";
  ASSERT_GT(peakKiB, 0);
  const double peakMiB = peakKiB / 1024.0;
  std::cout << c.name << ": exit " << (WIFEXITED(status) ? WEXITSTATUS(status) : -1) << ", " << seconds << " s, "
            << peakMiB << " MiB peak resident\n";

  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  EXPECT_LT(seconds, 5.0);
  EXPECT_LT(peakMiB, 200.0);
  const std::string stderrText = ReadBytes(err);
  ASSERT_FALSE(stderrText.empty());
  EXPECT_EQ(std::count(stderrText.begin(), stderrText.end(), '\n'), 1) << stderrText;
  const std::string line = stderrText.substr(0, stderrText.find('\n'));
  std::string       expected = std::string("tsallis register: ") + c.message;
  const std::string directory = std::regex_replace(dir.string(), std::regex(R"([.^$|()\[\]{}*+?\\])"), R"(\$&)");
  for (auto at = expected.find('@'); at != std::string::npos; at = expected.find('@', at + directory.size()))
  {
    expected.replace(at, 1, directory);
  }
  EXPECT_TRUE(std::regex_match(line, std::regex(expected))) << line << "\n  expected: " << expected;
  EXPECT_FALSE(fs::exists(dir / "out.tfm"));
  EXPECT_FALSE(fs::exists(dir / "missing"));
  EXPECT_EQ(Snapshot(dir), before) << "an input was changed, or a file was written";
  fs::remove_all(dir);
  fs::remove(err);
  fs::remove(report);
}

INSTANTIATE_TEST_SUITE_P(Cases, TsallisToolBoundedResources, testing::ValuesIn(boundedCases),
                         [](const testing::TestParamInfo<BoundedCase> & caseInfo) { return caseInfo.param.name; });
} // namespace
