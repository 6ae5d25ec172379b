/*=========================================================================
 *  Images of the tsallis tool. See tsallisImageIO.h.
 *=========================================================================*/
#include "tsallisImageIO.h"
#include "tsallisFiles.h"

#include "itkGDCMImageIO.h"
#include "itkGDCMSeriesFileNames.h"
#include "itkImageFileReader.h"
#include "itkImageFileWriter.h"
#include "itkImageIOFactory.h"
#include "itkImageSeriesReader.h"
#include "itkOutputWindow.h"

#include <cmath>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <regex>
#include <sstream>
#include <zlib.h>

namespace fs = std::filesystem;

namespace tsallis
{

namespace
{
std::vector<std::string>
DicomSeriesFiles(const std::string & directory)
{
  auto names = itk::GDCMSeriesFileNames::New();
  names->SetUseSeriesDetails(true);
  names->SetDirectory(directory);
  const auto & uids = names->GetSeriesUIDs();
  if (uids.empty())
  {
    throw InputError("cannot read image '" + directory + "': the directory holds no DICOM series");
  }
  return names->GetFileNames(uids.front());
}

/** ITK's NIfTI reader does not notice a gzip stream that ends early (it fills the rest of the image), so read
 * every .gz input through zlib once and require the end of the stream and a matching CRC. */
void
CheckGzipComplete(const std::string & path)
{
  const std::string extension = ".gz";
  if (path.size() < extension.size() || path.compare(path.size() - extension.size(), extension.size(), extension) != 0)
  {
    return;
  }
  gzFile file = gzopen(path.c_str(), "rb");
  if (file == nullptr)
  {
    throw InputError("cannot read image '" + path + "': cannot open the file");
  }
  std::vector<char> buffer(1 << 20);
  int               read = 0;
  while ((read = gzread(file, buffer.data(), static_cast<unsigned int>(buffer.size()))) > 0)
  {}
  int               code = Z_OK;
  const std::string message = gzerror(file, &code);
  gzclose(file);
  if (read < 0 || (code != Z_OK && code != Z_STREAM_END))
  {
    throw InputError("cannot read image '" + path + "': the compressed file is truncated or corrupt (" + message + ")");
  }
}

/** ITK's NIfTI reader does not notice a short uncompressed .nii either: its pixel data start at byte 352 or later. */
void
CheckUncompressedNiftiSize(const std::string & path, const ImageInformation & info)
{
  const std::string extension = ".nii";
  if (path.size() < extension.size() || path.compare(path.size() - extension.size(), extension.size(), extension) != 0)
  {
    return;
  }
  std::uintmax_t pixels = 1;
  for (const auto n : info.size)
  {
    pixels *= n;
  }
  const std::uintmax_t expected = 352 + pixels * info.numberOfComponents * info.componentBytes;
  std::error_code      ec;
  const auto           actual = fs::file_size(path, ec);
  if (!ec && actual < expected)
  {
    throw InputError("cannot read image '" + path + "': the file is truncated (" + std::to_string(actual) +
                     " bytes, at least " + std::to_string(expected) + " expected)");
  }
}

unsigned int
EffectiveDimension(const std::vector<std::size_t> & size)
{
  auto dimension = static_cast<unsigned int>(size.size());
  while (dimension > 2 && size[dimension - 1] <= 1)
  {
    --dimension;
  }
  return dimension;
}
// Spacing and direction of the axes the image will have: positive finite spacing, an invertible direction.
void
CheckGeometry(const std::string & path, const ImageInformation & info)
{
  const unsigned int n = std::min<unsigned int>(info.dimension, static_cast<unsigned int>(info.spacing.size()));
  for (unsigned int d = 0; d < n; ++d)
  {
    if (!std::isfinite(info.spacing[d]) || !(info.spacing[d] > 0.0))
    {
      std::ostringstream text;
      text << "cannot read image '" << path << "': its spacing along axis " << d << " is " << info.spacing[d]
           << "; spacings must be finite numbers greater than 0";
      throw InputError(text.str());
    }
  }
  if (info.isDicomSeries || n < 2 || info.direction.size() < n)
  {
    return; // a DICOM series' direction comes from its slices' orientation, which ITK checks itself
  }
  const auto & m = info.direction;
  const auto   at = [&m](unsigned int axis, unsigned int component) {
    return component < m[axis].size() ? m[axis][component] : (axis == component ? 1.0 : 0.0);
  };
  double determinant = 0.0;
  if (n == 2)
  {
    determinant = at(0, 0) * at(1, 1) - at(0, 1) * at(1, 0);
  }
  else
  {
    determinant = at(0, 0) * (at(1, 1) * at(2, 2) - at(1, 2) * at(2, 1)) -
                  at(1, 0) * (at(0, 1) * at(2, 2) - at(0, 2) * at(2, 1)) +
                  at(2, 0) * (at(0, 1) * at(1, 2) - at(0, 2) * at(1, 1));
  }
  if (!std::isfinite(determinant) || std::abs(determinant) < 1e-6)
  {
    std::ostringstream text;
    text << "cannot read image '" << path << "': its direction cosines are not invertible (determinant " << determinant
         << ")";
    throw InputError(text.str());
  }
}

// What ITK's readers print while they read one file: ITK's warnings go to its OutputWindow, MetaIO's and GDCM's to
// std::cerr. A ReaderDiagnostics holds both for its lifetime (one at a time: std::cerr is process-wide), so that they
// are not printed above the tool's own one-line message; Text() gives them on one line, to fold into that message.
class CollectingOutputWindow : public itk::OutputWindow
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(CollectingOutputWindow);
  using Self = CollectingOutputWindow;
  using Superclass = itk::OutputWindow;
  using Pointer = itk::SmartPointer<Self>;
  itkNewMacro(Self);
  itkTypeMacro(CollectingOutputWindow, OutputWindow);

  // OutputWindow's error, warning, generic-output and debug texts all come here.
  void
  DisplayText(const char * text) override
  {
    m_Text += text;
    m_Text += ' ';
  }
  std::string m_Text;

protected:
  CollectingOutputWindow() = default;
  ~CollectingOutputWindow() override = default;
};

class ReaderDiagnostics
{
public:
  ReaderDiagnostics()
    : m_Lock(Mutex())
    , m_Previous(itk::OutputWindow::GetInstance())
    , m_Window(CollectingOutputWindow::New())
    , m_SavedCerr(std::cerr.rdbuf(m_Cerr.rdbuf()))
  {
    itk::OutputWindow::SetInstance(m_Window);
  }
  ~ReaderDiagnostics()
  {
    std::cerr.rdbuf(m_SavedCerr);
    itk::OutputWindow::SetInstance(m_Previous);
  }
  ITK_DISALLOW_COPY_AND_MOVE(ReaderDiagnostics);

  /** Everything printed so far, on one line (an ITK warning's "WARNING: In file, line N" framing dropped). */
  std::string
  Text() const
  {
    std::string text = m_Window->m_Text + ' ' + m_Cerr.str();
    text = std::regex_replace(text, std::regex("WARNING: In [^\\n]*, line [0-9]+\\s*"), "");
    text = std::regex_replace(text, std::regex("[A-Za-z0-9]+ \\(0x[0-9a-f]+\\): "), "");
    text = std::regex_replace(text, std::regex("\\s+"), " ");
    const auto first = text.find_first_not_of(' ');
    const auto last = text.find_last_not_of(' ');
    return first == std::string::npos ? std::string() : text.substr(first, last - first + 1);
  }

private:
  static std::mutex &
  Mutex()
  {
    static std::mutex mutex;
    return mutex;
  }
  std::lock_guard<std::mutex>     m_Lock;
  itk::OutputWindow::Pointer      m_Previous;
  CollectingOutputWindow::Pointer m_Window;
  std::ostringstream              m_Cerr;
  std::streambuf *                m_SavedCerr;
};
} // namespace

ImageInformation
ReadImageInformation(const std::string & path)
{
  const ReaderDiagnostics diagnostics; // ITK's messages about the header are folded into the error, if any
  RequireExists(path, "image");
  ImageInformation info;
  info.path = path;
  std::error_code ec;
  try
  {
    itk::ImageIOBase::Pointer io;
    std::size_t               numberOfSlices = 1;
    std::string               file = path;
    if (fs::is_directory(path, ec))
    {
      const auto files = DicomSeriesFiles(path);
      info.isDicomSeries = true;
      numberOfSlices = files.size();
      file = files.front();
      io = itk::GDCMImageIO::New();
    }
    else
    {
      io = itk::ImageIOFactory::CreateImageIO(path.c_str(), itk::ImageIOFactory::ReadMode);
      if (!io)
      {
        throw InputError("cannot read image '" + path + "': no ITK image reader recognises this file");
      }
    }
    io->SetFileName(file);
    io->ReadImageInformation();
    info.fileDimension = io->GetNumberOfDimensions();
    for (unsigned int d = 0; d < info.fileDimension; ++d)
    {
      info.size.push_back(io->GetDimensions(d));
      info.spacing.push_back(io->GetSpacing(d));
      info.direction.push_back(io->GetDirection(d));
    }
    if (info.isDicomSeries && numberOfSlices > 1)
    {
      info.size.resize(2);
      info.spacing.resize(2);
      info.size.push_back(numberOfSlices);
      info.spacing.push_back(info.fileDimension > 2 ? io->GetSpacing(2) : 1.0);
      info.fileDimension = 3;
    }
    info.dimension = EffectiveDimension(info.size);
    info.numberOfComponents = io->GetNumberOfComponents();
    info.componentType = itk::ImageIOBase::GetComponentTypeAsString(io->GetComponentType());
    info.componentBytes = io->GetComponentSize();
  }
  catch (const itk::ExceptionObject & e)
  {
    const std::string printed = diagnostics.Text();
    throw InputError("cannot read image '" + path + "': " + ExceptionText(e) +
                     (printed.empty() ? "" : " (" + printed + ")"));
  }
  return info;
}

unsigned int
GetImageDimension(const std::string & path)
{
  return ReadImageInformation(path).dimension;
}

unsigned int
GetCommonImageDimension(const std::string & fixedPath, const std::string & movingPath)
{
  const unsigned int fixedDimension = GetImageDimension(fixedPath);
  const unsigned int movingDimension = GetImageDimension(movingPath);
  if (fixedDimension != movingDimension)
  {
    throw InputError("the fixed image '" + fixedPath + "' is " + std::to_string(fixedDimension) +
                     "D but the moving image '" + movingPath + "' is " + std::to_string(movingDimension) +
                     "D; both must have the same dimension");
  }
  if (fixedDimension != 2 && fixedDimension != 3)
  {
    throw InputError("the images '" + fixedPath + "' and '" + movingPath + "' are " + std::to_string(fixedDimension) +
                     "D; only 2D and 3D images are supported");
  }
  return fixedDimension;
}

template <unsigned int VDimension>
typename itk::Image<float, VDimension>::Pointer
ReadImage(const std::string & path)
{
  using ImageType = itk::Image<float, VDimension>;
  const ImageInformation info = ReadImageInformation(path);
  if (info.dimension > VDimension)
  {
    throw InputError("cannot read image '" + path + "' as " + std::to_string(VDimension) + "D: it is " +
                     std::to_string(info.dimension) + "D");
  }
  if (info.numberOfComponents > 4)
  {
    // ITK converts grey+alpha, RGB and RGBA pixels to their luminance; other vectors have no scalar meaning.
    throw InputError("cannot read image '" + path + "': it has " + std::to_string(info.numberOfComponents) +
                     " components per pixel; a scalar (or RGB) image is needed");
  }
  CheckGeometry(path, info);
  if (!info.isDicomSeries)
  {
    CheckGzipComplete(path);
    CheckUncompressedNiftiSize(path, info);
  }
  const ReaderDiagnostics diagnostics;
  try
  {
    typename ImageType::Pointer image;
    if (info.isDicomSeries)
    {
      auto reader = itk::ImageSeriesReader<ImageType>::New();
      reader->SetImageIO(itk::GDCMImageIO::New());
      reader->SetFileNames(DicomSeriesFiles(path));
      reader->Update();
      image = reader->GetOutput();
    }
    else
    {
      auto reader = itk::ImageFileReader<ImageType>::New();
      reader->SetFileName(path);
      reader->Update();
      image = reader->GetOutput();
    }
    image->DisconnectPipeline();
    // MetaIO reports data that stop before the end the header gives only by printing, and returns the image.
    const std::string printed = diagnostics.Text();
    if (printed.find("not read completely") != std::string::npos)
    {
      throw InputError("cannot read image '" + path + "': its data stop before the end its header gives (" + printed +
                       ")");
    }
    return image;
  }
  catch (const itk::ExceptionObject & e)
  {
    const std::string printed = diagnostics.Text();
    throw InputError("cannot read image '" + path + "' (truncated or corrupt?): " + ExceptionText(e) +
                     (printed.empty() ? "" : " (" + printed + ")"));
  }
}

template itk::Image<float, 2>::Pointer
ReadImage<2>(const std::string &);
template itk::Image<float, 3>::Pointer
ReadImage<3>(const std::string &);

template <unsigned int VDimension>
void
WriteImage(const itk::Image<float, VDimension> * image, const std::string & path, bool compress)
{
  WriteAtomically(path, [image, compress, &path](const std::string & temporary) {
    try
    {
      auto writer = itk::ImageFileWriter<itk::Image<float, VDimension>>::New();
      writer->SetInput(image);
      writer->SetFileName(temporary);
      writer->SetUseCompression(compress);
      writer->Update();
    }
    catch (const itk::ExceptionObject & e)
    {
      throw std::runtime_error("cannot write image '" + path + "': " + ExceptionText(e));
    }
  });
}

template void
WriteImage<2>(const itk::Image<float, 2> *, const std::string &, bool);
template void
WriteImage<3>(const itk::Image<float, 3> *, const std::string &, bool);

} // namespace tsallis
