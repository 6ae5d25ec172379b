/*=========================================================================
 *  A bounded walk of a DICOM file's data elements, made before GDCM parses
 *  the file: GDCM 3.0 (Debian) allocates a data element's declared length
 *  before reading it, asserts on items and sequences that do not end where
 *  they should, and recurses once per nested sequence, and ITK's factory
 *  hands it every file that looks like DICOM before a reader is chosen.
 *=========================================================================*/
#ifndef tsallisDicomChecks_h
#define tsallisDicomChecks_h

#include <cstdint>
#include <stdexcept>
#include <string>

namespace tsallis
{

/** What is wrong with a DICOM file, without the file's name (the caller says which file, and how it was reached). */
class DicomStructureError : public std::runtime_error
{
public:
  DicomStructureError(const std::string & problem, bool pixelDataTruncated)
    : std::runtime_error(problem)
    , m_PixelDataTruncated(pixelDataTruncated)
  {}
  /** Only the pixel data (7FE0,0010) end after the end of the file: a cut file, not a corrupt one. */
  bool
  PixelDataTruncated() const
  {
    return m_PixelDataTruncated;
  }

private:
  bool m_PixelDataTruncated;
};

/** The deepest nesting of sequences a checked DICOM file may have, and its most data elements. A data set without a
 * preamble is read by GDCM in a time that grows about 4.4 times per level of nesting from 10 levels on (12 levels: 10
 * s, 14: more than 30 s): it may nest only maximumDicomSequenceDepthWithoutPreamble deep. */
constexpr unsigned int  maximumDicomSequenceDepth = 32;
constexpr unsigned int  maximumDicomSequenceDepthWithoutPreamble = 6;
constexpr std::uint64_t maximumDicomDataElements = std::uint64_t{ 1 } << 20;

/** Whether ITK's GDCMImageIO::CanReadFile (ITK 5.2) would hand the file to GDCM: "DICM" at byte 128 or 0, or a first
 * data element of group 0x0002 or 0x0008 (its heuristic for a DICOM file without a preamble). */
bool
LooksLikeDicom(const std::string & path);

/** Walks every data element of the file as GDCM would read it: a Part 10 file (a 128-byte preamble, "DICM", the file
 * meta information in explicit VR little endian, the data set in the transfer syntax it names: implicit or explicit VR
 * little endian, explicit VR big endian, or an encapsulated (compressed) one), or a data set without a preamble
 * (implicit VR little endian, after an optional file meta information). Each element's length must lie inside the
 * file and inside the item or sequence holding it; an undefined length only on a sequence, an item, a UN element (an
 * implicit VR sequence) or encapsulated pixel data; every item and sequence must end with its delimiter or at its
 * length; sequences may nest at most maximumDicomSequenceDepth deep (maximumDicomSequenceDepthWithoutPreamble without a
 * preamble) and the file hold at most maximumDicomDataElements elements, so the walk's time is bounded by the file's
 * size. Deflated data sets are refused (their size is not
 * known before they are inflated). Reads only the elements' headers and the transfer syntax. Throws
 * DicomStructureError with the problem, for example "its data element (0009,1010) at byte 220 gives a length of
 * 4026531840 bytes, past the end of the file (228 bytes)". */
void
CheckDicomStructure(const std::string & path);

} // namespace tsallis

#endif
