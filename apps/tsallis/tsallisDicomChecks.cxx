/*=========================================================================
 *  A bounded walk of a DICOM file's data elements. See tsallisDicomChecks.h.
 *=========================================================================*/
#include "tsallisDicomChecks.h"
#include "tsallisBytes.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>

namespace tsallis
{
namespace
{
constexpr std::uint32_t undefinedLength = 0xFFFFFFFFu;

struct Syntax
{
  bool explicitVR{ true };
  bool bigEndian{ false };
};

constexpr Syntax explicitLittle{ true, false };
constexpr Syntax implicitLittle{ false, false };

std::string
TagText(std::uint16_t group, std::uint16_t element)
{
  char text[16];
  std::snprintf(text, sizeof(text), "(%04X,%04X)", group, element);
  return text;
}

bool
IsVR(const std::string & vr)
{
  static const std::set<std::string> vrs = { "AE", "AS", "AT", "CS", "DA", "DS", "DT", "FL", "FD", "IS", "LO", "LT",
                                             "OB", "OD", "OF", "OL", "OV", "OW", "PN", "SH", "SL", "SQ", "SS", "ST",
                                             "SV", "TM", "UC", "UI", "UL", "UN", "UR", "US", "UT", "UV" };
  return vrs.count(vr) > 0;
}

/** The VRs whose explicit length field has 4 bytes (after 2 reserved ones). */
bool
HasLongLength(const std::string & vr)
{
  static const std::set<std::string> vrs = { "OB", "OD", "OF", "OL", "OV", "OW", "SQ",
                                             "SV", "UC", "UN", "UR", "UT", "UV" };
  return vrs.count(vr) > 0;
}

class DicomWalk
{
public:
  explicit DicomWalk(const std::string & path)
    : m_In(path, std::ios::binary)
  {
    std::error_code ec;
    m_Size = std::filesystem::file_size(path, ec);
    if (ec || !m_In)
    {
      throw DicomStructureError("the file cannot be opened", false);
    }
  }

  void
  Run()
  {
    std::uint64_t position = 0;
    bool          meta = false;
    if (m_Size >= 132 && Bytes(128, 4) == "DICM")
    {
      position = 132;
      meta = true;
      m_MaximumDepth = maximumDicomSequenceDepth;
    }
    else if (m_Size >= 4 && Bytes(0, 4) == "DICM")
    {
      throw DicomStructureError("it starts with 'DICM' but has no 128-byte preamble before it", false);
    }
    else if (m_Size >= 2 && U16(0, explicitLittle) == 0x0002)
    {
      meta = true; // file meta information without a preamble
    }
    Syntax syntax = implicitLittle;
    if (meta)
    {
      position = Walk(position, m_Size, explicitLittle, 0, Mode::MetaGroup);
      if (m_MetaGroupEnd > m_Size)
      {
        // GDCM read on by the group length past the end and asserted ("Should not happen" in
        // gdcm::ReadExplicitDataElement, found by the image-dcm fuzz harness).
        throw DicomStructureError("its file meta information group length (0002,0000) reaches byte " +
                                    std::to_string(m_MetaGroupEnd) + ", after the end of the file",
                                  false);
      }
      if (m_TransferSyntax.empty())
      {
        throw DicomStructureError("its file meta information (group 0002) gives no transfer syntax UID (0002,0010)",
                                  false);
      }
      syntax = SyntaxOf(m_TransferSyntax);
    }
    else
    {
      // GDCM guesses the encoding of a data set without file meta information from its first element (and asserts on
      // most other first groups): group 0008, explicit VR when a VR follows the tag.
      if (m_Size < 8 || U16(0, explicitLittle) != 0x0008)
      {
        throw DicomStructureError("it has no DICOM preamble and file meta information, and its first data element is "
                                  "not of group 0008",
                                  false);
      }
      syntax.explicitVR = IsVR(Bytes(4, 2));
    }
    Walk(position, m_Size, syntax, 0, Mode::ToEnd);
    // GDCM clears the bits above BitsStored of 16-bit pixels only and asserts for any other allocation
    // (gdcm::ImageCodec::DoOverlayCleanup, found by the image-dcm fuzz harness).
    if (m_BitsAllocated > 0 && m_BitsStored > 0 &&
        (m_BitsStored > m_BitsAllocated ||
         (m_BitsStored < m_BitsAllocated && m_BitsAllocated != 8 && m_BitsAllocated != 16)))
    {
      throw DicomStructureError("its pixels have " + std::to_string(m_BitsStored) + " bits stored of " +
                                  std::to_string(m_BitsAllocated) +
                                  " allocated (0028,0101 and 0028,0100): fewer are readable only in 8 or 16 bits",
                                false);
    }
    CheckRescale();
    CheckNativePixelDataLength();
  }

private:
  enum class Mode
  {
    MetaGroup,       ///< the elements of group 0002 from position on
    ToEnd,           ///< up to the end (of the file, an item of defined length)
    ToItemDelimiter, ///< an item of undefined length
  };

  std::string
  Bytes(std::uint64_t offset, std::size_t count)
  {
    return ReadBytesAt(m_In, offset, count);
  }

  std::uint32_t
  Unsigned(std::uint64_t offset, std::size_t count, const Syntax & syntax)
  {
    const std::string bytes = Bytes(offset, count);
    if (bytes.size() != count)
    {
      throw DicomStructureError("the file cannot be read at byte " + std::to_string(offset), false);
    }
    std::uint32_t value = 0;
    for (std::size_t i = 0; i < count; ++i)
    {
      const auto byte =
        static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[syntax.bigEndian ? i : count - 1 - i]));
      value = (value << 8) | byte;
    }
    return value;
  }
  std::uint16_t
  U16(std::uint64_t offset, const Syntax & syntax)
  {
    return static_cast<std::uint16_t>(Unsigned(offset, 2, syntax));
  }
  std::uint32_t
  U32(std::uint64_t offset, const Syntax & syntax)
  {
    return Unsigned(offset, 4, syntax);
  }

  static Syntax
  SyntaxOf(const std::string & uid)
  {
    if (uid == "1.2.840.10008.1.2")
    {
      return implicitLittle;
    }
    if (uid == "1.2.840.10008.1.2.2")
    {
      return { true, true };
    }
    if (uid == "1.2.840.10008.1.2.1.99")
    {
      throw DicomStructureError("its data set is deflated (transfer syntax 1.2.840.10008.1.2.1.99), which the tool "
                                "does not read",
                                false);
    }
    // Explicit VR little endian, and the encapsulated (compressed) syntaxes: JPEG, JPEG-LS, JPEG 2000, RLE, MPEG.
    if (uid == "1.2.840.10008.1.2.1" || uid.rfind("1.2.840.10008.1.2.4.", 0) == 0 || uid == "1.2.840.10008.1.2.5")
    {
      return explicitLittle;
    }
    throw DicomStructureError("its transfer syntax UID '" + uid + "' (0002,0010) is not a standard one", false);
  }

  [[noreturn]] void
  PastTheEnd(const std::string & what, std::uint64_t length, std::uint64_t limit, bool pixelData)
  {
    const bool inFile = limit == m_Size;
    throw DicomStructureError(what + " gives a length of " + std::to_string(length) + " bytes, past the end of " +
                                (inFile ? "the file (" + std::to_string(m_Size) + " bytes)"
                                        : "the item or sequence holding it (byte " + std::to_string(limit) + ")"),
                              pixelData && inFile);
  }

  void
  Count(std::uint64_t position)
  {
    if (++m_Elements > maximumDicomDataElements)
    {
      throw DicomStructureError("it holds more than " + std::to_string(maximumDicomDataElements) +
                                  " data elements (at byte " + std::to_string(position) + ")",
                                false);
    }
  }

  /** The data elements from position up to limit (see Mode); returns the position after the last one read. */
  std::uint64_t
  Walk(std::uint64_t position, std::uint64_t limit, const Syntax & syntax, unsigned int depth, Mode mode)
  {
    const std::uint64_t start = position;
    while (position < limit || mode == Mode::ToItemDelimiter)
    {
      if (limit - position < 8)
      {
        if (mode == Mode::ToItemDelimiter)
        {
          throw DicomStructureError("its item at byte " + std::to_string(start - 8) +
                                      " has no item delimiter (FFFE,E00D) before the end of " +
                                      (limit == m_Size ? "the file" : "the sequence holding it"),
                                    false);
        }
        throw DicomStructureError("it ends inside the header of a data element at byte " + std::to_string(position),
                                  false);
      }
      const Syntax  elementSyntax = mode == Mode::MetaGroup ? explicitLittle : syntax;
      std::uint16_t group = U16(position, elementSyntax);
      if (mode == Mode::MetaGroup && group != 0x0002)
      {
        return position;
      }
      const std::uint16_t element = U16(position + 2, elementSyntax);
      const std::string   tag = TagText(group, element);
      if (group == 0xFFFE)
      {
        if (element == 0xE00D && mode == Mode::ToItemDelimiter)
        {
          Count(position);
          return position + 8;
        }
        throw DicomStructureError("it has an item or delimiter tag " + tag + " at byte " + std::to_string(position) +
                                    " where a data element is expected",
                                  false);
      }
      std::string   vr;
      std::uint64_t header = 8;
      std::uint32_t length = 0;
      if (elementSyntax.explicitVR)
      {
        vr = Bytes(position + 4, 2);
        if (!IsVR(vr))
        {
          throw DicomStructureError("its data element " + tag + " at byte " + std::to_string(position) +
                                      " has no valid value representation (explicit VR expected)",
                                    false);
        }
        if (HasLongLength(vr))
        {
          if (limit - position < 12)
          {
            throw DicomStructureError("it ends inside the header of a data element at byte " + std::to_string(position),
                                      false);
          }
          header = 12;
          length = U32(position + 8, elementSyntax);
        }
        else
        {
          length = U16(position + 6, elementSyntax);
        }
      }
      else
      {
        length = U32(position + 4, elementSyntax);
      }
      Count(position);
      const std::string what =
        "its data element " + tag + (vr.empty() ? "" : " (" + vr + ")") + " at byte " + std::to_string(position);
      const std::uint64_t value = position + header;
      const bool          pixelData = group == 0x7FE0 && element == 0x0010;
      if (group == 0x0002 && vr == "SQ")
      {
        // GDCM asserts ("Should not happen", gdcm::ReadExplicitDataElement) on a sequence in the file meta
        // information (found by the image-dcm fuzz harness).
        throw DicomStructureError(what + " is a sequence in the file meta information, which holds none", false);
      }
      if (length == undefinedLength)
      {
        if (pixelData && (vr.empty() || vr == "OB" || vr == "OW"))
        {
          position = Fragments(value, limit, what);
        }
        else if (vr.empty() || vr == "SQ" || vr == "UN")
        {
          // A UN element of undefined length holds an implicit VR little endian sequence (DICOM CP 246).
          position = Sequence(value, limit, false, vr == "UN" ? implicitLittle : syntax, depth + 1, what);
        }
        else
        {
          throw DicomStructureError(what + " has an undefined length, which only a sequence, a UN element or "
                                           "encapsulated pixel data may have",
                                    false);
        }
        continue;
      }
      if (length > limit - value)
      {
        PastTheEnd(what, length, limit, pixelData);
      }
      if (depth == 0 && pixelData)
      {
        m_PixelDataLength = length; // a defined length: native (uncompressed) pixels
      }
      if (depth == 0 && group == 0x0028 && length >= 2 && (element == 0x0010 || element == 0x0011))
      {
        (element == 0x0010 ? m_Rows : m_Columns) = U16(value, syntax);
      }
      if (depth == 0 && group == 0x0028 && element == 0x0002 && length >= 2)
      {
        m_SamplesPerPixel = U16(value, syntax);
      }
      if (depth == 0 && group == 0x0028 && element == 0x0008 && length <= 16)
      {
        m_Frames = Bytes(value, length); // number of frames (IS)
      }
      if (vr == "SQ")
      {
        Sequence(value, value + length, true, syntax, depth + 1, what);
      }
      else if ((vr.empty() || vr == "UN") && !pixelData && length >= 8 && U16(value, syntax) == 0xFFFE &&
               U16(value + 2, syntax) == 0xE000)
      {
        // GDCM reads an implicit VR (or UN) value that starts with an item as a sequence.
        Sequence(value, value + length, true, vr == "UN" ? implicitLittle : syntax, depth + 1, what);
      }
      if (group == 0x0028 && length >= 2 && (element == 0x0002 || (element >= 0x0100 && element <= 0x0103)))
      {
        // The pixel description, checked against GDCM's assertions below (of every data set, items included).
        const std::uint16_t number = U16(value, syntax);
        if (element == 0x0002 && number != 1 && number != 3 && number != 4)
        {
          // gdcm::PixelFormat::SetSamplesPerPixel asserts (found by the image-dcm fuzz harness).
          throw DicomStructureError(what + " (samples per pixel) is " + std::to_string(number) + ", not 1, 3 or 4",
                                    false);
        }
        if (element == 0x0103 && number > 1)
        {
          throw DicomStructureError(what + " (pixel representation) is " + std::to_string(number) + ", not 0 or 1",
                                    false);
        }
        if (depth == 0 && element == 0x0103)
        {
          m_Signed = number == 1;
        }
        if (element == 0x0100 && number != 1 && number != 8 && number != 16 && number != 32 && number != 64)
        {
          // DICOM allows 1 or a multiple of 8; GDCM's pixel formats have 1, 8, 16, 32 and 64 bits (and ACR-NEMA's
          // packed 12, whose unpacking asserts unless the pixel data have exactly the packed length).
          throw DicomStructureError(
            what + " (bits allocated) is " + std::to_string(number) + ", not 1, 8, 16, 32 or 64", false);
        }
        if (depth == 0 && element == 0x0100)
        {
          m_BitsAllocated = number;
        }
        if (depth == 0 && element == 0x0101)
        {
          m_BitsStored = number;
        }
      }
      if (group == 0x0028 && element == 0x0006 && length >= 2 && U16(value, syntax) > 1)
      {
        // gdcm::ImageCodec::DecodeByStreams asserts a planar configuration of 0 or 1.
        throw DicomStructureError(
          what + " (planar configuration) is " + std::to_string(U16(value, syntax)) + ", not 0 or 1", false);
      }
      if (group == 0x0028 && element == 0x0004)
      {
        const std::string photometric = PhotometricInterpretation(value, length, what);
        if (depth == 0)
        {
          m_Photometric = photometric;
        }
      }
      if (depth == 0 && group == 0x0008 && element == 0x0010 && length > 0)
      {
        // GDCM takes a non-empty recognition code (an ACR-NEMA element) as ACR-NEMA and asserts that it says so
        // (gdcm::PixmapReader::ReadImageInternal, found by the image-dcm fuzz harness).
        const std::string code = Bytes(value, std::min<std::uint32_t>(length, 8));
        if (code.rfind("ACR-NEMA", 0) != 0 && code.rfind("ACRNEMA", 0) != 0 && code.rfind("MIPS 2.0", 0) != 0)
        {
          throw DicomStructureError(what + " (recognition code) is neither 'ACR-NEMA', 'ACRNEMA' nor 'MIPS 2.0'",
                                    false);
        }
      }
      if (depth == 0 && group == 0x0028 && (element == 0x1052 || element == 0x1053) && length <= 64)
      {
        // Rescale intercept and slope (DS): the decimal text, parsed after the walk.
        (element == 0x1052 ? m_Intercept : m_Slope) = Bytes(value, length);
      }
      if (group == 0x0002 && element == 0x0000 && length == 4)
      {
        m_MetaGroupEnd = value + 4 + U32(value, elementSyntax); // GDCM reads the meta group by this length
      }
      if (group == 0x0002 && element == 0x0010)
      {
        m_TransferSyntax = Bytes(value, std::min<std::uint32_t>(length, 64));
        while (!m_TransferSyntax.empty() && (m_TransferSyntax.back() == '\0' || m_TransferSyntax.back() == ' '))
        {
          m_TransferSyntax.pop_back();
        }
      }
      position = value + length;
    }
    return position;
  }

  /** The photometric interpretation (0028,0004) of a data set, without its padding: one of DICOM's defined terms
   * for grey and colour images. GDCM takes any prefix of a defined term as that term (so "M" is MONOCHROME1 and
   * "YBR_PARTIAL_" is YBR_PARTIAL_422), dereferences the empty value of an icon image's, asserts on the lookup tables
   * of PALETTE COLOR images whose sizes disagree, and cannot decode the retired HSV and CMYK. */
  std::string
  PhotometricInterpretation(std::uint64_t value, std::uint32_t length, const std::string & what)
  {
    std::string term = length <= 64 ? Bytes(value, length) : std::string(65, ' ');
    while (!term.empty() && (term.back() == ' ' || term.back() == '\0'))
    {
      term.pop_back();
    }
    term.erase(0, std::min(term.find_first_not_of(' '), term.size()));
    if (term == "PALETTE COLOR" || term == "HSV" || term == "ARGB" || term == "CMYK")
    {
      throw DicomStructureError(what + " (photometric interpretation) is " + term +
                                  ", which the tool does not read: grey images (MONOCHROME1, MONOCHROME2) and RGB "
                                  "or YBR colour images only",
                                false);
    }
    for (const char * defined : { "MONOCHROME1",
                                  "MONOCHROME2",
                                  "RGB",
                                  "YBR_FULL",
                                  "YBR_FULL_422",
                                  "YBR_PARTIAL_422",
                                  "YBR_PARTIAL_420",
                                  "YBR_ICT",
                                  "YBR_RCT" })
    {
      if (term == defined)
      {
        return term;
      }
    }
    throw DicomStructureError(what + " (photometric interpretation) is not one of DICOM's defined terms for grey "
                                     "and colour images (MONOCHROME1, MONOCHROME2, RGB, YBR_FULL, ...)",
                              false);
  }

  /** The photometric interpretation of the image against its samples per pixel and its encoding: GDCM makes the
   * number of samples that of the photometric interpretation, and so reads three times the pixels of a one-sample
   * header, and its raw decoder asserts on the YBR interpretations that only compressed pixel data may have
   * (gdcm::RAWCodec::DecodeBytes, found by the image-dcm fuzz harness: YBR_PARTIAL_ for one 16-bit sample). A
   * big-endian data set's native pixel data must have an even length, as DICOM asks: GDCM swaps their bytes in
   * pairs and asserts otherwise. */
  void
  CheckPixelEncoding(bool native) const
  {
    if (!m_Photometric.empty())
    {
      const bool          grey = m_Photometric.rfind("MONOCHROME", 0) == 0;
      const std::uint16_t samples = grey ? 1 : 3;
      if (m_SamplesPerPixel != 0 && m_SamplesPerPixel != samples)
      {
        throw DicomStructureError("its photometric interpretation (0028,0004) " + m_Photometric + " has " +
                                    std::to_string(samples) + (grey ? " sample" : " samples") +
                                    " per pixel, its samples per pixel (0028,0002) say " +
                                    std::to_string(m_SamplesPerPixel),
                                  false);
      }
      if (native && m_Photometric != "MONOCHROME1" && m_Photometric != "MONOCHROME2" && m_Photometric != "RGB" &&
          m_Photometric != "YBR_FULL" && m_PixelDataLength >= 0)
      {
        throw DicomStructureError("its photometric interpretation (0028,0004) " + m_Photometric +
                                    " is one of compressed pixel data, and its pixel data are not compressed",
                                  false);
      }
    }
    if (native && m_TransferSyntax == "1.2.840.10008.1.2.2" && m_PixelDataLength > 0 && m_PixelDataLength % 2 != 0)
    {
      throw DicomStructureError("its big-endian pixel data (7FE0,0010) have an odd length, " +
                                  std::to_string(m_PixelDataLength) + " bytes",
                                false);
    }
  }

  /** The items of a sequence starting at position: up to limit when defined, else up to its delimiter. */
  std::uint64_t
  Sequence(std::uint64_t position, std::uint64_t limit, bool defined, const Syntax & syntax, unsigned int depth,
           const std::string & owner)
  {
    if (depth > m_MaximumDepth)
    {
      throw DicomStructureError("its sequences are nested more than " + std::to_string(m_MaximumDepth) + " deep" +
                                  (m_MaximumDepth < maximumDicomSequenceDepth ? " in a file without a preamble" : "") +
                                  " (" + owner.substr(4) + ")",
                                false);
    }
    while (!defined || position < limit)
    {
      if (limit - position < 8)
      {
        throw DicomStructureError(owner + " (a sequence) " +
                                    (defined ? "ends inside the header of an item"
                                             : "has no sequence delimiter (FFFE,E0DD) before the end of " +
                                                 std::string(limit == m_Size ? "the file" : "the item holding it")),
                                  false);
      }
      const std::uint16_t group = U16(position, syntax);
      const std::uint16_t element = U16(position + 2, syntax);
      const std::uint32_t length = U32(position + 4, syntax);
      Count(position);
      if (group == 0xFFFE && element == 0xE0DD && !defined)
      {
        return position + 8;
      }
      if (group != 0xFFFE || element != 0xE000)
      {
        throw DicomStructureError(owner + " (a sequence) holds " + TagText(group, element) + " at byte " +
                                    std::to_string(position) + " where an item (FFFE,E000) is expected",
                                  false);
      }
      const std::uint64_t value = position + 8;
      if (length == undefinedLength)
      {
        position = Walk(value, limit, syntax, depth, Mode::ToItemDelimiter);
        continue;
      }
      if (length > limit - value)
      {
        PastTheEnd("its item at byte " + std::to_string(position), length, limit, false);
      }
      Walk(value, value + length, syntax, depth, Mode::ToEnd);
      position = value + length;
    }
    return position;
  }

  /** The fragments of encapsulated pixel data (items of defined length) up to the sequence delimiter. */
  std::uint64_t
  Fragments(std::uint64_t position, std::uint64_t limit, const std::string & owner)
  {
    const Syntax syntax = explicitLittle;
    while (true)
    {
      if (limit - position < 8)
      {
        throw DicomStructureError(owner + " (encapsulated pixel data) has no sequence delimiter (FFFE,E0DD) before "
                                          "the end of the file",
                                  limit == m_Size);
      }
      const std::uint16_t group = U16(position, syntax);
      const std::uint16_t element = U16(position + 2, syntax);
      const std::uint32_t length = U32(position + 4, syntax);
      Count(position);
      if (group == 0xFFFE && element == 0xE0DD)
      {
        return position + 8;
      }
      if (group != 0xFFFE || element != 0xE000 || length == undefinedLength)
      {
        throw DicomStructureError(owner + " (encapsulated pixel data) holds " + TagText(group, element) + " at byte " +
                                    std::to_string(position) +
                                    " where a fragment (FFFE,E000) of defined length is expected",
                                  false);
      }
      if (length > limit - (position + 8))
      {
        PastTheEnd("its pixel data fragment at byte " + std::to_string(position), length, limit, true);
      }
      position += 8 + std::uint64_t{ length };
    }
  }

  std::ifstream  m_In;
  std::uintmax_t m_Size{ 0 };
  std::uint64_t  m_Elements{ 0 };
  unsigned int   m_MaximumDepth{ maximumDicomSequenceDepthWithoutPreamble };
  std::string    m_TransferSyntax;
  /** ITK's GDCMImageIO asserts ("Pixel type larger than output type") when the integer type GDCM chooses for the
   * rescaled values (gdcm::Rescaler::ComputeInterceptSlopePixelType: the smallest integer type holding the stored
   * range times the slope plus the intercept, when both are whole numbers) is smaller than the stored pixel type
   * (found by the image-dcm fuzz harness: 2 bits stored of 16, slope 0). A slope of 0 is refused, and so is a
   * rescale whose values would fit a smaller integer type than the pixels'. */
  void
  CheckRescale() const
  {
    const auto number = [](const std::string & text, double & out) {
      std::string trimmed = text;
      while (!trimmed.empty() && (trimmed.back() == ' ' || trimmed.back() == '\0'))
      {
        trimmed.pop_back();
      }
      const auto first = trimmed.find_first_not_of(' ');
      if (first == std::string::npos)
      {
        return false;
      }
      char * end = nullptr;
      out = std::strtod(trimmed.c_str() + first, &end);
      return end != nullptr && *end == '\0' && std::isfinite(out);
    };
    double     slope = 1.0;
    double     intercept = 0.0;
    const bool hasSlope = number(m_Slope, slope);
    const bool hasIntercept = number(m_Intercept, intercept);
    if (!hasSlope && !hasIntercept)
    {
      return;
    }
    if (slope == 0.0)
    {
      throw DicomStructureError("its rescale slope (0028,1053) is 0", false);
    }
    if ((slope == 1.0 && intercept == 0.0) || slope != std::floor(slope) || intercept != std::floor(intercept) ||
        (m_BitsAllocated != 8 && m_BitsAllocated != 16 && m_BitsAllocated != 32))
    {
      return; // no rescale, or a floating-point one (a wider type than any stored integer)
    }
    const unsigned int stored =
      m_BitsStored > 0 ? std::min<unsigned int>(m_BitsStored, m_BitsAllocated) : m_BitsAllocated;
    const double low = m_Signed ? -std::ldexp(1.0, static_cast<int>(stored) - 1) : 0.0;
    const double high =
      m_Signed ? std::ldexp(1.0, static_cast<int>(stored) - 1) - 1.0 : std::ldexp(1.0, static_cast<int>(stored)) - 1.0;
    const double a = slope * low + intercept;
    const double b = slope * high + intercept;
    const double lo = std::min(a, b);
    const double hi = std::max(a, b);
    // GDCM's order of scalar types: UINT8 < INT8 < UINT12 < INT12 < UINT16 < INT16 < UINT32 < INT32.
    const auto rank = [](unsigned int bits, bool isSigned) {
      return (bits == 8 ? 0 : bits == 16 ? 4 : 6) + (isSigned ? 1 : 0);
    };
    int fit = 8; // beyond INT32
    if (lo >= 0.0)
    {
      fit = hi <= 255.0 ? rank(8, false) : hi <= 65535.0 ? rank(16, false) : hi <= 4294967295.0 ? rank(32, false) : 8;
    }
    else
    {
      fit = (lo >= -128.0 && hi <= 127.0)                 ? rank(8, true)
            : (lo >= -32768.0 && hi <= 32767.0)           ? rank(16, true)
            : (lo >= -2147483648.0 && hi <= 2147483647.0) ? rank(32, true)
                                                          : 8;
    }
    if (fit < rank(m_BitsAllocated, m_Signed))
    {
      throw DicomStructureError("its rescale (slope " + m_Slope + ", intercept " + m_Intercept + ") maps its " +
                                  std::to_string(stored) + "-bit pixels to a smaller integer type than they are " +
                                  "stored in, which ITK's DICOM reader cannot read",
                                false);
    }
  }

  /** GDCM's raw decoder reads the rows x columns x samples x frames pixels the header gives from native pixel data
   * without checking the element's length (AddressSanitizer heap-buffer-overflow in gdcm::RAWCodec::DecodeBytes,
   * found by the image-dcm fuzz harness: 11 x 11 pixels for a 12 x 11 image): native pixel data must hold them. */
  void
  CheckNativePixelDataLength() const
  {
    const bool native = m_TransferSyntax.empty() || m_TransferSyntax == "1.2.840.10008.1.2" ||
                        m_TransferSyntax == "1.2.840.10008.1.2.1" || m_TransferSyntax == "1.2.840.10008.1.2.2";
    CheckPixelEncoding(native);
    if (!native || m_PixelDataLength < 0 || m_Rows == 0 || m_Columns == 0 || m_BitsAllocated == 0)
    {
      return;
    }
    double      frames = 1.0;
    std::string text = m_Frames;
    text.erase(std::remove(text.begin(), text.end(), ' '), text.end());
    text.erase(std::remove(text.begin(), text.end(), '\0'), text.end());
    if (!text.empty())
    {
      char * end = nullptr;
      frames = std::strtod(text.c_str(), &end);
      if (end == nullptr || *end != '\0' || !(frames >= 1.0) || frames != std::floor(frames) || frames > 1e6)
      {
        throw DicomStructureError("its number of frames (0028,0008) is '" + m_Frames + "'", false);
      }
    }
    const double samples = m_SamplesPerPixel > 0 ? m_SamplesPerPixel : 1.0;
    const double needed = std::ceil(static_cast<double>(m_Rows) * m_Columns * samples * frames * m_BitsAllocated / 8.0);
    if (static_cast<double>(m_PixelDataLength) < needed)
    {
      throw DicomStructureError(
        "its pixel data (7FE0,0010) hold " + std::to_string(m_PixelDataLength) + " bytes, fewer than the " +
          std::to_string(static_cast<long long>(needed)) + " its header gives (" + std::to_string(m_Rows) + " rows, " +
          std::to_string(m_Columns) + " columns, " + std::to_string(m_BitsAllocated) + " bits allocated)",
        false);
    }
  }

  long long     m_PixelDataLength{ -1 }; ///< of native pixel data in the top-level data set; -1 when none
  std::uint16_t m_Rows{ 0 };
  std::uint16_t m_Columns{ 0 };
  std::uint16_t m_SamplesPerPixel{ 0 };
  std::string   m_Frames;
  std::string   m_Photometric;       ///< of the top-level data set, without padding; empty when not given
  std::uint64_t m_MetaGroupEnd{ 0 }; ///< where (0002,0000) says the file meta information ends
  bool          m_Signed{ false };
  std::string   m_Slope;
  std::string   m_Intercept;
  std::uint16_t m_BitsAllocated{ 0 }; ///< of the top-level data set, 0 when not given
  std::uint16_t m_BitsStored{ 0 };
};
} // namespace

bool
LooksLikeDicom(const std::string & path)
{
  std::ifstream in(path, std::ios::binary);
  char          bytes[132] = {};
  in.read(bytes, sizeof(bytes));
  const auto read = static_cast<std::size_t>(in.gcount());
  if ((read >= 4 && std::string(bytes, 4) == "DICM") || (read >= 132 && std::string(bytes + 128, 4) == "DICM"))
  {
    return true;
  }
  // ITK's heuristic for a file without a preamble reads on only while the first group is 0002 or 0008: a superset.
  const unsigned int group =
    read >= 2 ? static_cast<unsigned char>(bytes[0]) | (static_cast<unsigned char>(bytes[1]) << 8) : 0;
  return group == 0x0002 || group == 0x0008;
}

void
CheckDicomStructure(const std::string & path)
{
  DicomWalk(path).Run();
}

} // namespace tsallis
