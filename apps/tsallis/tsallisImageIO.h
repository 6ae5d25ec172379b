/*=========================================================================
 *  Images of the tsallis tool: header information, checked reading of any
 *  ITK format or a DICOM series, atomic writing.
 *=========================================================================*/
#ifndef tsallisImageIO_h
#define tsallisImageIO_h

#include "tsallisErrors.h"

#include "itkImage.h"

#include <cstdint>
#include <string>
#include <vector>

namespace tsallis
{
struct RegistrationOptions; // tsallisRegistration.h

// ---------------------------------------------------------------------------------------------------------
// Images

/** What ReadImageInformation() learns without reading the pixels. */
struct ImageInformation
{
  std::string                      path;
  bool                             isDicomSeries{ false };
  unsigned int                     fileDimension{ 0 }; ///< the number of axes stored in the file
  unsigned int                     dimension{ 0 };     ///< effective: trailing axes of size 1 removed, at least 2
  std::vector<std::size_t>         size;
  std::vector<double>              spacing;
  std::vector<std::vector<double>> direction; ///< direction[axis][component], as the file gives it
  unsigned int                     numberOfComponents{ 1 };
  std::string                      componentType;
  std::size_t                      componentBytes{ 0 };
  std::vector<std::string>         dicomFiles;    ///< a DICOM series' slices, in the order they are stacked
  std::vector<std::string>         notDicomFiles; ///< files of a DICOM series directory left out: not DICOM files
};

/** The largest field of view (number of voxels times spacing) along any axis of an image the tool reads: 5 m. A
 * whole-body CT is under 2 m long; an extent of metres to kilometres comes from a wrong or corrupt spacing (a
 * 65536 mm spacing in a header), which would make the cubic resampling build a grid kilometres long. */
constexpr double maximumImageExtentMm = 5000.0;

/** Read the header of an image file, or of the first file of the DICOM series in a directory (whose slices' headers
 * are checked: one size, even spacing). Throws InputError when the path does not exist, no ITK ImageIO can read it,
 * a series' slices differ in size or are not evenly spaced (a slice missing), or the geometry is implausible: a
 * MetaImage header with an NDims that is not a whole number from 1 to 10 or a DimSize that is not a whole number of
 * voxels, or a field of view longer than maximumImageExtentMm along one of the image's axes. */
ImageInformation
ReadImageInformation(const std::string & path);

/** The effective dimension (2 or 3, see ImageInformation::dimension) of the image at path. */
unsigned int
GetImageDimension(const std::string & path);

/** The common dimension of a fixed and a moving image; throws InputError with a message naming both files
 * when they differ, or when it is neither 2 nor 3. */
unsigned int
GetCommonImageDimension(const std::string & fixedPath, const std::string & movingPath);
unsigned int
GetCommonImageDimension(const ImageInformation & fixedInformation, const ImageInformation & movingInformation);

/** Read an image file of any format ITK reads (NIfTI, MetaImage, NRRD, PNG, ...), or a DICOM series directory
 * (the first series that itk::GDCMSeriesFileNames finds), as float pixels. RGB / RGBA pixels become their
 * luminance (ITK's conversion); more than 4 components are refused. A file of lower dimension is read with the
 * missing axes of size 1. Throws InputError on a missing, unreadable or truncated input (a .gz input is checked
 * to be a complete gzip stream: ITK's NIfTI reader does not notice a truncated one). Instantiated for D = 2, 3. */
template <unsigned int VDimension>
typename itk::Image<float, VDimension>::Pointer
ReadImage(const std::string & path);


/** Write an image atomically (see WriteAtomically) in the format its extension names; compress when the format can. */
template <unsigned int VDimension>
void
WriteImage(const itk::Image<float, VDimension> * image, const std::string & path, bool compress = true);

// ---------------------------------------------------------------------------------------------------------
// Memory of the images a command makes, checked before any is read

/** A limit on the memory that the images a command holds at once may take. The process needs more: about 62 MiB of
 * its own (libraries, histograms, transforms), and the memory of freed images that the allocator keeps. In the
 * registrations of utilities/record-registration-outputs.sh the peak resident memory was 62 MiB plus 1.4 to 1.5
 * times the images' estimate (phantom CT to MR: 103 MiB estimated, 206 MiB peak; PET to MR with resolution
 * matching: 77 and 179 MiB). */
struct MemoryLimit
{
  std::uintmax_t bytes{ 0 };
  std::string    source; ///< where the limit comes from, for the message: "--max-memory 512M" or the default's origin
};

/** The default of --max-memory: half of the machine's physical memory (sysconf), or of the memory limit of the
 * process's control group (cgroup v2 memory.max, v1 memory.limit_in_bytes) when that is lower. */
MemoryLimit
DefaultMemoryLimit();

/** A memory size given to optionName: a number of MiB ("512"), or a number with a binary unit, case-insensitive, an
 * optional "i" and "B": K, M, G, T ("512M", "1.5GiB", "800kb"). Throws UsageError for anything else, zero or less
 * than 1 MiB. */
MemoryLimit
ParseMemoryLimit(const std::string & optionName, const std::string & text);

/** A number of bytes as "123 B", "1.5 KiB", "64 MiB", "2.81 GiB" (3 significant digits). */
std::string
FormatBytes(double bytes);

/** Checks, from the headers alone and before any pixel is read, the images a registration of moving to fixed with
 * these options (the levels and voxel size of RegisterImages(), resolution matching when both FWHMs are given) makes
 * against limit; outputImage: the moving image is then resampled onto the fixed grid; parallel: registrations at
 * once, each with its own images. They are added up in the order the registration holds them
 * (itk::MultiResolutionHillClimbingRegistration on ITK 5.2): the two images as read (float; the file's pixels too while
 * they are converted); per image, the blurred copy of resolution matching and the cubic-voxel copy
 * (itk::ResampleToCubicVoxelsImageFilter's size, and its two blur slabs of up to 16 MiB); per pyramid level, the
 * smoothed copies of both pre-processed images, one more while they are smoothed, and the level's sampling grid; then
 * the output image. With parallel > 1 each registration's images count that many times. Throws InputError with one line
 * naming the first image that takes the total above the limit, its size in voxels and bytes, the total and the limit.
 */
template <unsigned int VDimension>
void
CheckRegistrationMemory(const ImageInformation & fixed, const ImageInformation & moving,
                        const RegistrationOptions & options, bool outputImage, unsigned int parallel,
                        const MemoryLimit & limit);

} // namespace tsallis

#endif
