/*=========================================================================
 *  Images of the tsallis tool: header information, checked reading of any
 *  ITK format or a DICOM series, atomic writing.
 *=========================================================================*/
#ifndef tsallisImageIO_h
#define tsallisImageIO_h

#include "tsallisErrors.h"

#include "itkImage.h"

#include <string>
#include <vector>

namespace tsallis
{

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
  std::vector<std::string>         dicomFiles; ///< a DICOM series' slices, in the order they are stacked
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

} // namespace tsallis

#endif
