/*=========================================================================
 *  Checks of the 2D picture formats (PNG, JPEG, TIFF, BMP) made before ITK
 *  reads a file, for what ITK's readers do with a malformed one: libpng
 *  aborts the process on a truncated or corrupt header (ITK sets no error
 *  handler for it), ITK's JPEG reader crashes on a corrupt header and reads a
 *  truncated file silently, libtiff prints its warnings to stderr, and ITK's
 *  BMP reader reads past the end of a truncated file.
 *=========================================================================*/
#ifndef tsallisPictureChecks_h
#define tsallisPictureChecks_h

#include <cstdint>
#include <string>

namespace tsallis
{

/** The most memory a JPEG may need to be decoded: its picture as ITK's reader holds it (a byte per sample), or, for a
 * progressive or multi-scan JPEG, libjpeg's buffer of all its coefficients (2 bytes per sample): 1 GiB (a 32768 x
 * 32768 grey picture). A larger declared size is refused from the frame header, before libjpeg allocates anything for
 * the image. */
constexpr std::uint64_t maximumJpegDecodeBytes = std::uint64_t{ 1 } << 30;

/** Checks a file whose extension names a picture format (.png; .jpg, .jpeg; .tif, .tiff; .bmp, any case), and
 * does nothing for other extensions: the file must start with its format's signature, and be complete and
 * decodable. PNG and JPEG files are decoded in full (libpng, libjpeg; nothing is printed; a JPEG only when its declared
 * size is within maximumJpegDecodeBytes, and up to its first warning); TIFF directories and
 * BMP headers are checked against the file's size (every strip or tile inside the file). Throws InputError with
 * one line "cannot read image '<path>': <problem>" (for example "the file is truncated: ..."). */
void
CheckPictureFile(const std::string & path);

/** The same checks for a file of the given format whatever its name: ITK picks an image's reader by its content (a
 * PNG named .nii.gz is read by ITK's PNG reader), so the tool checks a file for the reader ITK picked. */
enum class PictureFormat
{
  PNG,
  JPEG,
  TIFF,
  BMP
};
void
CheckPictureFile(const std::string & path, PictureFormat format);

} // namespace tsallis

#endif
