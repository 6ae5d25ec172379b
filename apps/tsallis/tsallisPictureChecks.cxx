/*=========================================================================
 *  Checks of the 2D picture formats. See tsallisPictureChecks.h.
 *=========================================================================*/
#include "tsallisPictureChecks.h"
#include "tsallisBytes.h"
#include "tsallisErrors.h"

#include <algorithm>
#include <cctype>
#include <csetjmp>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <vector>

#include "itk_jpeg.h"
#include "itk_png.h"

namespace fs = std::filesystem;

namespace tsallis
{
namespace
{
[[noreturn]] void
Refuse(const std::string & path, const std::string & problem)
{
  throw InputError("cannot read image '" + path + "': " + problem);
}

std::string
Extension(const std::string & path)
{
  std::string extension = fs::path(path).extension().string();
  std::transform(
    extension.begin(), extension.end(), extension.begin(), [](unsigned char c) { return std::tolower(c); });
  return extension;
}

std::uintmax_t
FileSize(const std::string & path)
{
  std::error_code ec;
  const auto      size = fs::file_size(path, ec);
  return ec ? 0 : size;
}

std::string
ReadFileBytes(const std::string & path)
{
  std::ifstream      in(path, std::ios::binary);
  std::ostringstream bytes;
  bytes << in.rdbuf();
  return bytes.str();
}

std::string
FormatMiB(std::uint64_t bytes)
{
  return std::to_string((bytes + (1u << 20) - 1) >> 20) + " MiB";
}

std::string
InParentheses(const std::string & text)
{
  return text.empty() ? std::string() : " (" + text + ")";
}

// ---------------------------------------------------------------------------------------------------------
// PNG: decoded in full with libpng. ITK's PNGImageIO sets no error handler while it reads the header, so libpng's
// default handler aborts the process on a truncated or corrupt one.

struct PngState
{
  std::ifstream  in;
  std::uintmax_t position{ 0 };
  bool           endOfFile{ false };
  std::string    error;
  std::string    warnings;
  enum class Stage
  {
    Header,
    Rows,
    End
  } stage{ Stage::Header };
  png_uint_32 row{ 0 };
  png_uint_32 height{ 0 };
};

void
PngReadData(png_structp png, png_bytep data, png_size_t length)
{
  auto * state = static_cast<PngState *>(png_get_io_ptr(png));
  state->in.read(reinterpret_cast<char *>(data), static_cast<std::streamsize>(length));
  const auto got = static_cast<std::uintmax_t>(state->in.gcount());
  state->position += got;
  if (got != length)
  {
    state->endOfFile = true;
    png_error(png, "unexpected end of file");
  }
}

void
PngError(png_structp png, png_const_charp message)
{
  auto * state = static_cast<PngState *>(png_get_error_ptr(png));
  if (state->error.empty())
  {
    state->error = message;
  }
  png_longjmp(png, 1);
}

void
PngWarning(png_structp png, png_const_charp message)
{
  auto * state = static_cast<PngState *>(png_get_error_ptr(png));
  state->warnings += (state->warnings.empty() ? "" : "; ") + std::string(message);
}

// Decodes every row; false when libpng stopped with an error. libpng leaves this function by longjmp, so it holds
// no object with a destructor; the row buffer belongs to libpng (freed with the read struct's png_free by the caller).
bool
DecodePng(png_structp png, png_infop info, PngState & state, png_bytep & row)
{
  if (setjmp(png_jmpbuf(png)))
  {
    return false;
  }
  png_set_read_fn(png, &state, PngReadData);
  png_read_info(png, info);
  const int passes = png_set_interlace_handling(png);
  png_read_update_info(png, info);
  state.height = png_get_image_height(png, info);
  row = static_cast<png_bytep>(png_malloc(png, png_get_rowbytes(png, info)));
  state.stage = PngState::Stage::Rows;
  for (int pass = 0; pass < passes; ++pass)
  {
    for (state.row = 0; state.row < state.height; ++state.row)
    {
      png_read_row(png, row, nullptr);
    }
  }
  state.stage = PngState::Stage::End;
  png_read_end(png, nullptr);
  return true;
}

/** Every chunk before the end chunk (IEND) must lie inside the file: libpng allocates a chunk's declared length before
 * it reads it, up to 2^31 - 1 bytes (a 76-byte file whose sCAL chunk declared 1.7 GB took 1.8 GB and 5 s, in this
 * check's decoding and again in ITK's reader; found by the image-png fuzz harness). A chunk cut short by the end of the
 * file is left to the decoding, which says where the file ends, when it is image data (IDAT, read in pieces) or
 * declares at most 16 MiB. */
void
CheckPngChunkLengths(const std::string & path, std::istream & in)
{
  constexpr std::uint32_t largestChunkPastTheEnd = 16u << 20; // bytes libpng may allocate for a chunk cut short
  in.seekg(0, std::ios::end);
  const auto    size = static_cast<std::uint64_t>(in.tellg());
  std::uint64_t position = 8;
  while (position + 8 <= size)
  {
    const std::string header = ReadBytesAt(in, position, 8);
    std::uint32_t     length = 0;
    for (int i = 0; i < 4; ++i)
    {
      length = (length << 8) | static_cast<unsigned char>(header[i]);
    }
    const std::string type = header.substr(4, 4);
    const bool printable = std::all_of(type.begin(), type.end(), [](unsigned char c) { return std::isalpha(c); });
    const std::string name = printable ? type : std::string("of a type that is not 4 letters");
    // Image data (IDAT) are read in pieces as they come, and a small chunk costs little: one cut short is a truncated
    // file, which the decoding names.
    if (length > 0x7fffffffu || (type != "IDAT" && length > largestChunkPastTheEnd && position + 12 + length > size))
    {
      Refuse(path,
             "its PNG chunk " + name + " at byte " + std::to_string(position) + " declares " + std::to_string(length) +
               " bytes of data, past the end of the file (" + std::to_string(size) + " bytes)");
    }
    if (type == "IEND")
    {
      return;
    }
    position += 12 + static_cast<std::uint64_t>(length);
  }
}

void
CheckPng(const std::string & path)
{
  PngState state;
  state.in.open(path, std::ios::binary);
  png_byte signature[8] = {};
  state.in.read(reinterpret_cast<char *>(signature), sizeof(signature));
  if (state.in.gcount() != sizeof(signature) || png_sig_cmp(signature, 0, sizeof(signature)) != 0)
  {
    Refuse(path, "it is not a PNG file (it does not start with the PNG signature)");
  }
  CheckPngChunkLengths(path, state.in);
  state.in.clear();
  state.in.seekg(0);
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &state, PngError, PngWarning);
  png_infop   info = png ? png_create_info_struct(png) : nullptr;
  if (info == nullptr)
  {
    png_destroy_read_struct(&png, nullptr, nullptr);
    throw std::runtime_error("cannot read image '" + path + "': libpng cannot allocate its reader");
  }
  png_bytep  row = nullptr;
  const bool decoded = DecodePng(png, info, state, row);
  png_free(png, row);
  png_destroy_read_struct(&png, &info, nullptr);
  if (decoded)
  {
    return;
  }
  if (state.endOfFile)
  {
    std::string where;
    switch (state.stage)
    {
      case PngState::Stage::Header:
        where = "inside its PNG header";
        break;
      case PngState::Stage::Rows:
        where = "at row " + std::to_string(state.row) + " of its " + std::to_string(state.height) + " rows";
        break;
      case PngState::Stage::End:
        where = "after the last row, before the PNG end chunk (IEND)";
        break;
    }
    // A warning while the header is read means a chunk length field past the end: a corrupt header, or a cut one.
    const bool corruptHeader = state.stage == PngState::Stage::Header && !state.warnings.empty();
    Refuse(path,
           std::string(corruptHeader ? "the file is truncated or its PNG header corrupt" : "the file is truncated") +
             ": its data end at byte " + std::to_string(state.position) + ", " + where +
             InParentheses(state.warnings.empty() ? std::string() : "libpng: " + state.warnings));
  }
  Refuse(path,
         "it is not a valid PNG file (libpng: " + state.error + (state.warnings.empty() ? "" : "; " + state.warnings) +
           ")");
}

// ---------------------------------------------------------------------------------------------------------
// JPEG: decoded in full with libjpeg, its messages kept rather than printed. ITK's JPEGImageIO crashes on some corrupt
// headers and reads a truncated file without complaint (libjpeg only warns, and fills the missing rows).

struct JpegErrors
{
  jpeg_error_mgr manager; // first: libjpeg's j_common_ptr->err points here
  std::jmp_buf   jump;
  char           error[JMSG_LENGTH_MAX];
  char           firstWarning[JMSG_LENGTH_MAX];
  unsigned int   warnings;
  bool           endOfFile;
};

void
JpegErrorExit(j_common_ptr info)
{
  auto * errors = reinterpret_cast<JpegErrors *>(info->err);
  (*info->err->format_message)(info, errors->error);
  std::longjmp(errors->jump, 1);
}

void
JpegEmitMessage(j_common_ptr info, int level)
{
  if (level >= 0)
  {
    return; // trace messages
  }
  auto * errors = reinterpret_cast<JpegErrors *>(info->err);
  if (info->err->msg_code == JWRN_JPEG_EOF)
  {
    errors->endOfFile = true;
  }
  if (errors->warnings++ == 0)
  {
    (*info->err->format_message)(info, errors->firstWarning);
  }
}

void
JpegOutputMessage(j_common_ptr)
{}

/** What the frame header (SOF) of a JPEG declares, and the memory libjpeg needs to decode it. */
struct JpegFrame
{
  std::uint64_t width{ 0 };
  std::uint64_t height{ 0 };
  std::uint64_t components{ 0 };
  bool          wholeImageBuffer{ false }; ///< progressive or multi-scan: libjpeg holds every coefficient at once
  std::uint64_t
  Samples() const
  {
    return width * height * components;
  }
  /** The picture ITK's reader holds (a byte per sample), or libjpeg's coefficient buffer (2 bytes per sample, of
   * whole 8 x 8 blocks), whichever is larger. */
  std::uint64_t
  DecodeBytes() const
  {
    const std::uint64_t blocks = ((width + 7) / 8) * ((height + 7) / 8) * components;
    return wholeImageBuffer ? std::max(Samples(), blocks * 64 * 2) : Samples();
  }
};

enum class JpegDecode
{
  Decoded,
  Failed,  ///< libjpeg stopped with an error
  TooLarge ///< the frame declares more than maximumJpegDecodeBytes
};

// Reads the frame header, refuses a declared size beyond maximumJpegDecodeBytes before anything is allocated for the
// image, then decodes scan line by scan line and stops at the first warning. libjpeg leaves this function by
// longjmp, so it holds no object with a destructor.
JpegDecode
DecodeJpeg(jpeg_decompress_struct & info, JpegErrors & errors, const unsigned char * bytes, unsigned long size,
           JpegFrame & frame)
{
  if (setjmp(errors.jump))
  {
    return JpegDecode::Failed;
  }
  jpeg_mem_src(&info, bytes, size);
  jpeg_read_header(&info, TRUE);
  frame.width = info.image_width;
  frame.height = info.image_height;
  frame.components = static_cast<std::uint64_t>(std::max(info.num_components, 0));
  frame.wholeImageBuffer = info.progressive_mode || jpeg_has_multiple_scans(&info);
  if (frame.DecodeBytes() > maximumJpegDecodeBytes)
  {
    return JpegDecode::TooLarge;
  }
  // Also libjpeg's own bound (it has no backing store: a larger request fails).
  info.mem->max_memory_to_use = static_cast<long>(maximumJpegDecodeBytes + (std::uint64_t{ 64 } << 20));
  jpeg_start_decompress(&info);
  if (errors.warnings > 0)
  {
    return JpegDecode::Decoded; // refused for its warning; the rest would be made up by libjpeg
  }
  JSAMPARRAY row = (*info.mem->alloc_sarray)(
    reinterpret_cast<j_common_ptr>(&info), JPOOL_IMAGE, info.output_width * info.output_components, 1);
  while (info.output_scanline < info.output_height && errors.warnings == 0)
  {
    jpeg_read_scanlines(&info, row, 1);
  }
  if (errors.warnings == 0)
  {
    jpeg_finish_decompress(&info);
  }
  return JpegDecode::Decoded;
}

void
CheckJpeg(const std::string & path)
{
  const std::string bytes = ReadFileBytes(path);
  if (bytes.size() < 3 || static_cast<unsigned char>(bytes[0]) != 0xFF ||
      static_cast<unsigned char>(bytes[1]) != 0xD8 || static_cast<unsigned char>(bytes[2]) != 0xFF)
  {
    Refuse(path, "it is not a JPEG file (it does not start with the JPEG start-of-image marker)");
  }
  jpeg_decompress_struct info{};
  JpegErrors             errors{};
  info.err = jpeg_std_error(&errors.manager);
  errors.manager.error_exit = JpegErrorExit;
  errors.manager.emit_message = JpegEmitMessage;
  errors.manager.output_message = JpegOutputMessage;
  jpeg_create_decompress(&info);
  JpegFrame        frame;
  const JpegDecode result = DecodeJpeg(info,
                                       errors,
                                       reinterpret_cast<const unsigned char *>(bytes.data()),
                                       static_cast<unsigned long>(bytes.size()),
                                       frame);
  jpeg_destroy_decompress(&info);
  if (result == JpegDecode::TooLarge)
  {
    // A 231-byte progressive JPEG declaring tens of thousands of pixels a side made libjpeg take more than 2 GB
    // (found by the image-jpg fuzz harness).
    Refuse(path,
           "its JPEG header declares " + std::to_string(frame.width) + " x " + std::to_string(frame.height) +
             " pixels of " + std::to_string(frame.components) + (frame.components == 1 ? " component" : " components") +
             (frame.wholeImageBuffer ? " in progressive or multi-scan coding" : "") + ", which would take " +
             FormatMiB(frame.DecodeBytes()) + " to decode, more than the " + FormatMiB(maximumJpegDecodeBytes) +
             " the tool allows a JPEG");
  }
  const bool        decoded = result == JpegDecode::Decoded;
  const std::string warning = errors.firstWarning;
  const std::string error = decoded ? std::string() : std::string(errors.error);
  if (errors.endOfFile)
  {
    Refuse(path,
           "the file is truncated: its JPEG data end at byte " + std::to_string(bytes.size()) +
             ", before the image is complete (libjpeg: " + warning + (error.empty() ? "" : "; " + error) + ")");
  }
  if (!decoded)
  {
    Refuse(path, "it is not a valid JPEG file (libjpeg: " + error + (warning.empty() ? "" : "; " + warning) + ")");
  }
  if (errors.warnings > 0)
  {
    Refuse(path, "its JPEG data are corrupt (libjpeg: " + warning + ")");
  }
}

// ---------------------------------------------------------------------------------------------------------
// TIFF: every image directory (classic or BigTIFF) and every strip or tile it lists must lie inside the file. ITK's
// TIFF reader prints libtiff's warnings on stderr and then fails with "Problem reading the row", or does not
// recognise the file at all when its directory (written last by ITK) is cut off.

class TiffStructure
{
public:
  explicit TiffStructure(const std::string & path)
    : m_Path(path)
    , m_In(path, std::ios::binary)
    , m_Size(FileSize(path))
  {}

  void
  Check()
  {
    if (m_Size < 8)
    {
      Truncated("it has " + std::to_string(m_Size) + " bytes, fewer than a TIFF header's 8");
    }
    const std::string order = Bytes(0, 2);
    if (order != "II" && order != "MM")
    {
      Refuse(m_Path, "it is not a TIFF file (it does not start with the TIFF byte order mark II or MM)");
    }
    m_LittleEndian = order == "II";
    const auto version = Unsigned(2, 2);
    if (version != 42 && version != 43)
    {
      Refuse(m_Path, "it is not a TIFF file (its version field is " + std::to_string(version) + ", not 42 or 43)");
    }
    m_Big = version == 43;
    if (m_Big && (m_Size < 16 || Unsigned(4, 2) != 8))
    {
      Truncated("it has " + std::to_string(m_Size) + " bytes, fewer than a BigTIFF header's 16");
    }
    std::uint64_t           directory = m_Big ? Unsigned(8, 8) : Unsigned(4, 4);
    std::set<std::uint64_t> seen;
    for (unsigned int page = 0; directory != 0; ++page)
    {
      if (!seen.insert(directory).second || page >= 1u << 16)
      {
        Refuse(m_Path, "it is not a valid TIFF file (its image directories form a loop)");
      }
      directory = CheckDirectory(directory, page);
    }
    // ITK reads the pages of a multi-page TIFF as the slices of one volume with the first page's geometry, each row
    // into a buffer of its own page's row size: a page of another width or sample layout was copied past that
    // buffer's end (AddressSanitizer heap-buffer-overflow in TIFFImageIO::ReadGenericImage, found by the image-tif
    // fuzz harness). It also skips reduced-resolution and mask pages but still takes the first page's geometry, which
    // overflowed the same way: a multi-page TIFF may hold neither.
    for (std::size_t page = 0; m_Pages.size() > 1 && page < m_Pages.size(); ++page)
    {
      const PageLayout & layout = m_Pages[page];
      const PageLayout & first = m_Pages.front();
      if (layout.ignored)
      {
        Refuse(m_Path,
               "its " + DirectoryName(static_cast<unsigned int>(page)) +
                 " is a reduced-resolution or mask page (NewSubfileType " + std::to_string(layout.subfileType) +
                 "), which a multi-page TIFF volume may not hold");
      }
      const char *        what[] = { "width",           "height",
                                     "bits per sample", "samples per pixel",
                                     "sample format",   "planar configuration" };
      const std::uint64_t mine[] = { layout.width,           layout.height,       layout.bitsPerSample,
                                     layout.samplesPerPixel, layout.sampleFormat, layout.planar };
      const std::uint64_t theirs[] = { first.width,           first.height,       first.bitsPerSample,
                                       first.samplesPerPixel, first.sampleFormat, first.planar };
      for (std::size_t k = 0; k < 6; ++k)
      {
        if (mine[k] != theirs[k])
        {
          Refuse(m_Path,
                 "its " + DirectoryName(static_cast<unsigned int>(page)) + " has " + what[k] + " " +
                   std::to_string(mine[k]) + ", the first page " + std::to_string(theirs[k]) +
                   ": the pages of a TIFF volume must share their size and sample layout");
        }
      }
    }
  }

private:
  [[noreturn]] void
  Truncated(const std::string & detail) const
  {
    Refuse(m_Path, "the file is truncated: " + detail);
  }

  static std::string
  DirectoryName(unsigned int page)
  {
    return page == 0 ? "first image directory" : "image directory " + std::to_string(page + 1);
  }

  std::string
  Bytes(std::uint64_t offset, std::size_t count)
  {
    return ReadBytesAt(m_In, offset, count);
  }

  std::uint64_t
  Unsigned(std::uint64_t offset, std::size_t count)
  {
    const std::string bytes = Bytes(offset, count);
    std::uint64_t     value = 0;
    for (std::size_t i = 0; i < bytes.size(); ++i)
    {
      const auto byte =
        static_cast<std::uint64_t>(static_cast<unsigned char>(bytes[m_LittleEndian ? i : bytes.size() - 1 - i]));
      value |= byte << (8 * i);
    }
    return value;
  }

  /** What ITK takes from a page to read it as a slice (TIFF's defaults for the optional tags; 0: no width or height).
   */
  struct PageLayout
  {
    std::uint64_t width{ 0 };
    std::uint64_t height{ 0 };
    std::uint64_t bitsPerSample{ 1 };
    std::uint64_t samplesPerPixel{ 1 };
    std::uint64_t sampleFormat{ 1 };
    std::uint64_t planar{ 1 };
    std::uint64_t subfileType{ 0 };
    bool          ignored{ false }; ///< a reduced-resolution or mask page (NewSubfileType bit 0 or 2), which ITK skips
  };

  /** Where the directory's entry of tag lists its values: the offsets or byte counts of the strips or tiles. */
  struct Entry
  {
    std::uint16_t type{ 0 };
    std::uint64_t count{ 0 };
    std::uint64_t valueOffset{ 0 }; // of the values, inline in the entry or elsewhere
  };

  std::vector<std::uint64_t>
  Values(const Entry & entry, const char * what, unsigned int page)
  {
    if (entry.count == 0)
    {
      return {}; // no such entry
    }
    const std::size_t width = entry.type == 3 ? 2 : entry.type == 4 ? 4 : entry.type == 16 ? 8 : 0;
    if (width == 0)
    {
      Refuse(m_Path,
             "it is not a valid TIFF file (the " + std::string(what) + " of its " + DirectoryName(page) +
               " have type " + std::to_string(entry.type) + ", not an integer type)");
    }
    if (entry.count > m_Size || entry.valueOffset > m_Size || entry.count * width > m_Size - entry.valueOffset)
    {
      Truncated("the " + std::to_string(entry.count) + " " + what + " of its " + DirectoryName(page) + " at byte " +
                std::to_string(entry.valueOffset) + " end after the end of the file (" + std::to_string(m_Size) +
                " bytes)");
    }
    std::vector<std::uint64_t> values(static_cast<std::size_t>(entry.count));
    for (std::size_t i = 0; i < values.size(); ++i)
    {
      values[i] = Unsigned(entry.valueOffset + i * width, width);
    }
    return values;
  }

  // Checks the directory at offset; returns the offset of the next one (0: none).
  std::uint64_t
  CheckDirectory(std::uint64_t offset, unsigned int page)
  {
    const std::size_t countBytes = m_Big ? 8 : 2;
    const std::size_t entryBytes = m_Big ? 20 : 12;
    const std::size_t inlineBytes = m_Big ? 8 : 4;
    const std::string name = DirectoryName(page);
    if (offset > m_Size || m_Size - offset < countBytes)
    {
      // ITK's TIFF writer puts the directory after the pixel data, so a cut file loses it; a garbage header too.
      Refuse(m_Path,
             std::string(page == 0 ? "the file is truncated or its TIFF header corrupt" : "the file is truncated") +
               ": its " + name + " starts at byte " + std::to_string(offset) + ", after the end of the file (" +
               std::to_string(m_Size) + " bytes)");
    }
    const std::uint64_t entries = Unsigned(offset, countBytes);
    const std::uint64_t end = entries > m_Size ? 0 : offset + countBytes + entries * entryBytes + inlineBytes;
    if (entries > m_Size || end > m_Size)
    {
      Truncated("its " + name + " (" + std::to_string(entries) + " entries at byte " + std::to_string(offset) +
                ") ends after the end of the file (" + std::to_string(m_Size) + " bytes)");
    }
    Entry      stripOffsets, stripCounts, tileOffsets, tileCounts;
    PageLayout layout;
    for (std::uint64_t e = 0; e < entries; ++e)
    {
      const std::uint64_t at = offset + countBytes + e * entryBytes;
      const auto          tag = Unsigned(at, 2);
      Entry               entry;
      entry.type = static_cast<std::uint16_t>(Unsigned(at + 2, 2));
      entry.count = Unsigned(at + 4, m_Big ? 8 : 4);
      const std::uint64_t valueField = at + 4 + (m_Big ? 8 : 4);
      const std::size_t   width = TypeWidth(entry.type);
      entry.valueOffset = entry.count * width <= inlineBytes ? valueField : Unsigned(valueField, inlineBytes);
      // ITK copies an ASCII value up to its NUL (strlen), whatever its count: every ASCII value must end with one
      // inside the file (found by the image-tif fuzz harness: a 1-character tag without it was read past its end).
      if (entry.type == 2 && entry.count > 0 &&
          (entry.count > m_Size || entry.valueOffset > m_Size - entry.count ||
           Bytes(entry.valueOffset + entry.count - 1, 1) != std::string(1, '\0')))
      {
        Refuse(m_Path,
               "it is not a valid TIFF file (the text of tag " + std::to_string(tag) + " in its " + name +
                 " does not end with the NUL character TIFF requires, or ends after the end of the file)");
      }
      const auto first = [&]() -> std::uint64_t {
        if ((entry.type != 3 && entry.type != 4) || entry.count == 0 || entry.valueOffset > m_Size ||
            m_Size - entry.valueOffset < width)
        {
          Refuse(m_Path,
                 "it is not a valid TIFF file (tag " + std::to_string(tag) + " of its " + name +
                   " is not a SHORT or LONG value inside the file)");
        }
        return Unsigned(entry.valueOffset, width);
      };
      switch (tag)
      {
        case 254:
          layout.subfileType = first();
          layout.ignored = (layout.subfileType & 5u) != 0;
          break;
        case 256:
          layout.width = first();
          break;
        case 257:
          layout.height = first();
          break;
        case 258:
          layout.bitsPerSample = first();
          break;
        case 277:
          layout.samplesPerPixel = first();
          break;
        case 284:
          layout.planar = first();
          break;
        case 339:
          layout.sampleFormat = first();
          break;
        case 273:
          stripOffsets = entry;
          break;
        case 279:
          stripCounts = entry;
          break;
        case 324:
          tileOffsets = entry;
          break;
        case 325:
          tileCounts = entry;
          break;
        case 306:
          // ITK 5.2's TIFF reader copies the 20 bytes TIFF gives a DateTime ("YYYY:MM:DD HH:MM:SS" and a NUL) from
          // libtiff's copy of the tag, whatever its length: a shorter one was read past its end (AddressSanitizer
          // heap-buffer-overflow in TIFFImageIO::ReadTIFFTags, found by the image-tif fuzz harness).
          // A DateTime of another type (a SHORT, found by the harness) was copied the same way.
          if (entry.type != 2 || entry.count != 20)
          {
            Refuse(m_Path,
                   "it is not a valid TIFF file (the DateTime of its " + name + " has " + std::to_string(entry.count) +
                     (entry.type == 2 ? " characters" : " values of type " + std::to_string(entry.type)) +
                     ", not the 20 characters TIFF requires)");
          }
          break;
        default:
          break;
      }
    }
    const bool   tiled = tileOffsets.count > 0;
    const char * piece = tiled ? "tile" : "strip";
    const auto   starts = Values(tiled ? tileOffsets : stripOffsets, tiled ? "tile offsets" : "strip offsets", page);
    const auto   counts =
      Values(tiled ? tileCounts : stripCounts, tiled ? "tile byte counts" : "strip byte counts", page);
    for (std::size_t i = 0; i < starts.size(); ++i)
    {
      const std::uint64_t bytes = i < counts.size() ? counts[i] : 1;
      if (starts[i] > m_Size || bytes > m_Size - starts[i])
      {
        Truncated(std::string(piece) + " " + std::to_string(i) + " of its " + name + " (" + std::to_string(bytes) +
                  " bytes at byte " + std::to_string(starts[i]) + ") ends after the end of the file (" +
                  std::to_string(m_Size) + " bytes)");
      }
    }
    m_Pages.push_back(layout);
    return Unsigned(end - inlineBytes, inlineBytes);
  }

  /** Bytes per value of a TIFF field type (BYTE, ASCII, SBYTE, UNDEFINED: 1; SHORT, SSHORT: 2; LONG, SLONG, FLOAT,
   * IFD: 4; the others, RATIONAL, DOUBLE and the 64-bit types: 8). */
  static std::size_t
  TypeWidth(std::uint16_t type)
  {
    switch (type)
    {
      case 1:
      case 2:
      case 6:
      case 7:
        return 1;
      case 3:
      case 8:
        return 2;
      case 4:
      case 9:
      case 11:
      case 13:
        return 4;
      default:
        return 8;
    }
  }

  std::string             m_Path;
  std::ifstream           m_In;
  std::uintmax_t          m_Size;
  bool                    m_LittleEndian{ true };
  bool                    m_Big{ false };
  std::vector<PageLayout> m_Pages;
};

// ---------------------------------------------------------------------------------------------------------
// BMP: the header's size, and the pixel data it gives against the file's size. ITK's BMP reader reads past the end
// of a truncated file.

void
CheckBmp(const std::string & path)
{
  const std::uintmax_t size = FileSize(path);
  const std::string    header = [&path] {
    std::string   bytes(14 + 124, '\0');
    std::ifstream in(path, std::ios::binary);
    in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    bytes.resize(static_cast<std::size_t>(in.gcount()));
    return bytes;
  }();
  const auto at = [&header](std::size_t offset, std::size_t count) {
    std::uint64_t value = 0;
    for (std::size_t i = 0; i < count && offset + i < header.size(); ++i)
    {
      value |= static_cast<std::uint64_t>(static_cast<unsigned char>(header[offset + i])) << (8 * i);
    }
    return value;
  };
  if (header.size() < 2 || header.compare(0, 2, "BM") != 0)
  {
    Refuse(path, "it is not a BMP file (it does not start with BM)");
  }
  if (size < 18)
  {
    Refuse(path, "the file is truncated: it has " + std::to_string(size) + " bytes, fewer than a BMP file header's 18");
  }
  const std::uint64_t dataOffset = at(10, 4);
  const std::uint64_t infoSize = at(14, 4);
  if (infoSize != 12 && infoSize != 40 && infoSize != 52 && infoSize != 56 && infoSize != 64 && infoSize != 108 &&
      infoSize != 124)
  {
    Refuse(path,
           "it is not a valid BMP file (its header gives an information header of " + std::to_string(infoSize) +
             " bytes; 12, 40, 108 or 124 expected)");
  }
  if (size < 14 + infoSize)
  {
    Refuse(path,
           "the file is truncated: it has " + std::to_string(size) + " bytes, fewer than its BMP headers' " +
             std::to_string(14 + infoSize));
  }
  const bool          core = infoSize == 12;
  const std::int64_t  width = core ? static_cast<std::int64_t>(at(18, 2)) : static_cast<std::int32_t>(at(18, 4));
  const std::int64_t  height = core ? static_cast<std::int64_t>(at(20, 2)) : static_cast<std::int32_t>(at(22, 4));
  const std::uint64_t bits = core ? at(24, 2) : at(28, 2);
  const std::uint64_t compression = core ? 0 : at(30, 4);
  const std::uint64_t imageBytes = core ? 0 : at(34, 4);
  if (width <= 0 || height == 0)
  {
    Refuse(path,
           "it is not a valid BMP file (its header gives a size of " + std::to_string(width) + " x " +
             std::to_string(height) + " pixels)");
  }
  if (bits != 1 && bits != 4 && bits != 8 && bits != 16 && bits != 24 && bits != 32)
  {
    Refuse(path, "it is not a valid BMP file (its header gives " + std::to_string(bits) + " bits per pixel)");
  }
  if (compression == 1 || compression == 2)
  {
    // ITK 5.2's BMP reader decodes run-length encoded pixels without checking where a run or a line ends: a
    // malformed RLE8 stream wrote outside the image's buffer and corrupted the heap (AddressSanitizer: a free of a
    // pointer not from malloc, found by the image-bmp fuzz harness).
    Refuse(path,
           "it is a run-length encoded BMP (compression " + std::to_string(compression) +
             "), which ITK's BMP reader does not decode safely; save it uncompressed");
  }
  std::uint64_t expected = dataOffset;
  if (compression == 0 || compression == 3) // uncompressed rows (BI_RGB, BI_BITFIELDS), padded to 4 bytes
  {
    const auto rows = static_cast<std::uint64_t>(height < 0 ? -height : height);
    expected += (static_cast<std::uint64_t>(width) * bits + 31) / 32 * 4 * rows;
  }
  else
  {
    expected += imageBytes; // run-length encoded: the header's image size, when it gives one
  }
  if (expected > size)
  {
    Refuse(path,
           "the file is truncated: it has " + std::to_string(size) + " bytes, but its BMP header gives pixel data up " +
             "to byte " + std::to_string(expected) + " (" + std::to_string(width) + " x " +
             std::to_string(height < 0 ? -height : height) + " pixels, " + std::to_string(bits) + " bits)");
  }
}
} // namespace

void
CheckPictureFile(const std::string & path)
{
  const std::string extension = Extension(path);
  if (extension == ".png")
  {
    CheckPictureFile(path, PictureFormat::PNG);
  }
  else if (extension == ".jpg" || extension == ".jpeg")
  {
    CheckPictureFile(path, PictureFormat::JPEG);
  }
  else if (extension == ".tif" || extension == ".tiff")
  {
    CheckPictureFile(path, PictureFormat::TIFF);
  }
  else if (extension == ".bmp")
  {
    CheckPictureFile(path, PictureFormat::BMP);
  }
}

void
CheckPictureFile(const std::string & path, PictureFormat format)
{
  switch (format)
  {
    case PictureFormat::PNG:
      CheckPng(path);
      break;
    case PictureFormat::JPEG:
      CheckJpeg(path);
      break;
    case PictureFormat::TIFF:
      TiffStructure(path).Check();
      break;
    case PictureFormat::BMP:
      CheckBmp(path);
      break;
  }
}

} // namespace tsallis
