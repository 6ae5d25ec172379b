/*=========================================================================
 *  Code shared by the subcommands of the tsallis command-line tool:
 *  argument parsing, image and transform I/O, safe (atomic) output and a
 *  minimal JSON writer. No VTK here.
 *
 *  Error policy of the tool (see tsallisCommands.h for the exit codes):
 *  - tsallis::UsageError: the command line is wrong (unknown option, bad
 *    value, missing required option, output onto an input). Exit code 2.
 *  - tsallis::InputError: an input file is missing, unreadable, truncated or
 *    of the wrong kind (for example a 2D fixed image with a 3D moving image).
 *    Exit code 2.
 *  - Any other std::exception or itk::ExceptionObject: a runtime failure.
 *    Exit code 1.
 *  Every message is ONE line: "tsallis <command>: <what went wrong>".
 *  RunCommand() below implements this policy for a command body.
 *=========================================================================*/
#ifndef tsallisCommon_h
#define tsallisCommon_h

#include "itkImage.h"
#include "itkTransformBase.h"

#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace tsallis
{

/** The command line is wrong. what() is the complete one-line message. */
class UsageError : public std::runtime_error
{
public:
  explicit UsageError(const std::string & message)
    : std::runtime_error(message)
  {}
};

/** An input file is missing, unreadable, truncated or not what the command needs. */
class InputError : public std::runtime_error
{
public:
  explicit InputError(const std::string & message)
    : std::runtime_error(message)
  {}
};

/** Run the body of a subcommand with the tool's error policy: returns the body's exit code, or prints one line
 * "<commandName>: <message>" to std::cerr and returns 2 for UsageError / InputError, 1 for any other
 * std::exception or itk::ExceptionObject. commandName is for example "tsallis register". */
int
RunCommand(const std::string & commandName, const std::function<int()> & body);

/** Replace every run of newlines / tabs / repeated spaces by one space and trim: ITK's multi-line exception
 * texts become one line. */
std::string
OneLine(const std::string & text);

/** The description of an ITK exception as one line for a user: without the "ITK ERROR: ClassName(0x55...): "
 * prefix that itkExceptionMacro adds (a pointer tells a user nothing). */
std::string
ExceptionText(const itk::ExceptionObject & e);

/** \class ArgumentParser
 * \brief Declares the options of a subcommand, parses them and converts their values with range checks.
 *
 * Syntax: "--name value" (or "--name=value") for options, "--name" for flags, "--help" (or "-h") for help.
 * Every option is declared first; unknown options, missing values, repeated options and positional
 * arguments are errors. Getters convert the text and check its range; every failure throws UsageError with a
 * message such as
 *   "tsallis register: --q must be a number greater than 0, got 'abc'".
 *
 * \code
 *   tsallis::ArgumentParser parser("tsallis phantom", "Synthesise a RIRE-like patient.");
 *   parser.AddOption("out", "DIR", "output directory", "", true);   // required
 *   parser.AddOption("seed", "N", "random seed", "1");
 *   if (!parser.Parse(argc, argv)) { return 0; }                     // --help was printed
 *   const int seed = parser.GetInt("seed", 0);
 * \endcode
 */
class ArgumentParser
{
public:
  ArgumentParser(std::string commandName, std::string description);

  /** Declare an option taking a value. An empty defaultValue with required == false means "no default"
   * (IsSet() tells whether the user gave it). */
  void
  AddOption(const std::string & name, const std::string & valueName, const std::string & help,
            const std::string & defaultValue = "", bool required = false);
  /** Declare a flag (no value). */
  void
  AddFlag(const std::string & name, const std::string & help);

  /** Parse argc/argv (the arguments AFTER the subcommand name). Returns false when --help was requested (the
   * help text has then been printed to helpStream); throws UsageError on any error. */
  bool
  Parse(int argc, char * argv[], std::ostream * helpStream = nullptr);
  bool
  Parse(const std::vector<std::string> & arguments, std::ostream * helpStream = nullptr);

  /** The help text generated from the declared options and their defaults. */
  std::string
  HelpText() const;

  /** True when the user gave the option (or flag) on the command line. */
  bool
  IsSet(const std::string & name) const;
  /** True when the option has a value (given or default). */
  bool
  HasValue(const std::string & name) const;

  bool
  GetFlag(const std::string & name) const;
  /** The raw text (given or default). Throws UsageError when it has none. */
  std::string
  GetString(const std::string & name) const;
  /** A finite number in [minimum, maximum] (or in (minimum, maximum] when exclusiveMinimum). */
  double
  GetDouble(const std::string & name, double minimum = -1e308, double maximum = 1e308,
            bool exclusiveMinimum = false) const;
  /** A number > 0. */
  double
  GetPositiveDouble(const std::string & name) const;
  /** An integer in [minimum, maximum]. */
  int
  GetInt(const std::string & name, int minimum = -2147483647, int maximum = 2147483647) const;
  /** A comma-separated list of finite numbers ("1,2.5,3"); each in (minimum, ...) when exclusiveMinimum, else
   * [minimum, ...). expectedCount > 0 requires exactly that many. */
  std::vector<double>
  GetDoubleList(const std::string & name, std::size_t expectedCount = 0, double minimum = -1e308,
                bool exclusiveMinimum = false) const;
  /** One of the given choices (exact match). */
  std::string
  GetChoice(const std::string & name, const std::vector<std::string> & choices) const;

  const std::string &
  GetCommandName() const
  {
    return m_CommandName;
  }

  /** Throw UsageError("<command>: <message>"). */
  [[noreturn]] void
  Fail(const std::string & message) const;

private:
  struct Option
  {
    std::string name;
    std::string valueName;
    std::string help;
    std::string defaultValue;
    bool        required{ false };
    bool        isFlag{ false };
    bool        given{ false };
    std::string value;
  };
  const Option &
  Find(const std::string & name) const;

  std::string                   m_CommandName;
  std::string                   m_Description;
  std::vector<std::string>      m_Order;
  std::map<std::string, Option> m_Options;
};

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
};

/** Read the header of an image file, or of the first file of the DICOM series in a directory. Throws
 * InputError when the path does not exist or no ITK ImageIO can read it. */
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

// ---------------------------------------------------------------------------------------------------------
// Safe output

/** Throws UsageError("<commandName>: refusing to write '<output>' over the input '<input>'") when output and one
 * of the inputs name the same file (compared as canonical paths; inputs that do not exist are ignored). */
void
CheckNotAnInput(const std::string & commandName, const std::string & outputPath,
                const std::vector<std::string> & inputPaths);

/** Write a file completely or not at all: writeTo(temporaryPath) writes a temporary file in the SAME directory
 * whose name ends like outputPath (so ITK picks the same format from the extension), which is then renamed over
 * outputPath. On any exception the temporary file is removed and the exception rethrown. */
void
WriteAtomically(const std::string & outputPath, const std::function<void(const std::string &)> & writeTo);

/** Create the directory (and its parents) when needed; throws std::runtime_error on failure. */
void
CreateDirectories(const std::string & directory);

template <unsigned int VDimension>
void
WriteImage(const itk::Image<float, VDimension> * image, const std::string & path, bool compress = true);

void
WriteTextFile(const std::string & path, const std::string & text);

/** Read a whole text file; throws InputError when it cannot be read. */
std::string
ReadTextFile(const std::string & path);

// ---------------------------------------------------------------------------------------------------------
// Transforms (ITK transform files: .tfm/.txt (legacy text), .h5/.hdf5 (HDF5), .mat (Matlab))

using TransformBaseType = itk::TransformBaseTemplate<double>;

/** Write one transform (a CompositeTransform is written with its components). Atomic, see WriteAtomically. */
void
WriteTransform(const TransformBaseType * transform, const std::string & path);

/** Read the first transform of a transform file (a CompositeTransform when the file holds one). Registers
 * ITK's default transforms first. Throws InputError on a missing or unreadable file. */
TransformBaseType::Pointer
ReadTransform(const std::string & path);

// ---------------------------------------------------------------------------------------------------------
// JSON

/** \class Json
 * \brief A minimal JSON value for summary files: null, bool, number, string, array or object (keys keep their
 * insertion order). Numbers are printed with the shortest text that reads back to the same double (17
 * significant digits at most); NaN and infinities, which JSON cannot represent, are printed as null.
 *
 * \code
 *   tsallis::Json summary = tsallis::Json::Object();
 *   summary.Set("q", 1.5).Set("errors", tsallis::Json::Array().Push(0.5).Push(1.25));
 *   std::string text = summary.Dump();
 * \endcode
 */
class Json
{
public:
  enum class Type
  {
    Null,
    Bool,
    Number,
    Integer,
    String,
    Array,
    Object
  };

  Json() = default;
  Json(std::nullptr_t) {}
  Json(bool value);
  Json(double value);
  Json(float value);
  Json(int value);
  Json(long value);
  Json(long long value);
  Json(unsigned int value);
  Json(unsigned long value);
  Json(unsigned long long value);
  Json(const char * value);
  Json(std::string value);
  Json(const std::vector<double> & values);

  static Json
  Array();
  static Json
  Object();

  /** Set (or replace) a member of an object. */
  Json &
  Set(const std::string & key, Json value);
  /** Append an element to an array. */
  Json &
  Push(Json value);

  Type
  GetType() const
  {
    return m_Type;
  }

  /** The JSON text; indent > 0 pretty-prints with that many spaces per level, 0 prints on one line. */
  std::string
  Dump(int indent = 2) const;

  /** The JSON text of a string: quotes, and escapes for ", \, control characters. */
  static std::string
  Quote(const std::string & text);
  /** The JSON text of a number (null for NaN/inf). */
  static std::string
  FormatNumber(double value);

private:
  void
  DumpTo(std::string & out, int indent, int level) const;

  Type                                      m_Type{ Type::Null };
  bool                                      m_Bool{ false };
  double                                    m_Number{ 0.0 };
  long long                                 m_Integer{ 0 };
  std::string                               m_String;
  std::vector<Json>                         m_Elements;
  std::vector<std::pair<std::string, Json>> m_Members;
};

} // namespace tsallis

#endif
