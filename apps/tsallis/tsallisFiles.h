/*=========================================================================
 *  Files of the tsallis tool: output written completely or not at all,
 *  never over an input; text files; ITK transform files.
 *=========================================================================*/
#ifndef tsallisFiles_h
#define tsallisFiles_h

#include "tsallisErrors.h"

#include "itkTransformBase.h"

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace tsallis
{

// ---------------------------------------------------------------------------------------------------------
// Safe output

/** Throws UsageError("<commandName>: refusing to write '<output>' over the input '<input>'") when output and one
 * of the inputs name the same file (compared as canonical paths; inputs that do not exist are ignored). */
void
CheckNotAnInput(const std::string & commandName, const std::string & outputPath,
                const std::vector<std::string> & inputPaths);

/** Checks, before any work starts, that a command can write the file outputPath (given to optionName, for the
 * message): its directory exists and is a directory the process may write into, the path is not a directory, and it
 * is not one of the inputs (CheckNotAnInput). Throws UsageError("<commandName>: cannot write '<output>'
 * (--<option>): the directory '<directory>' does not exist"), and likewise for the other cases. */
void
CheckOutputFile(const std::string & commandName, const std::string & optionName, const std::string & outputPath,
                const std::vector<std::string> & inputPaths);

/** Checks, before any work starts, that a command can write into the directory given to optionName: it is a
 * directory the process may write into, or it does not exist yet and can be created (its nearest existing ancestor
 * is such a directory). Creates nothing. Throws UsageError for a path that exists and is not a directory (an input
 * file, for example), that lies under a file, or whose directory may not be written into. */
void
CheckOutputDirectory(const std::string & commandName, const std::string & optionName, const std::string & directory);

/** Write a file completely or not at all: writeTo(temporaryPath) writes a temporary file in the SAME directory
 * whose name ends like outputPath (so ITK picks the same format from the extension), which is then renamed over
 * outputPath. On any exception the temporary file is removed and the exception rethrown. */
void
WriteAtomically(const std::string & outputPath, const std::function<void(const std::string &)> & writeTo);

/** WriteAtomically for a header whose data go to files of their own that the header names without a directory
 * (MetaImage .mhd, NRRD .nhdr, Analyze / NIfTI .hdr): writeTo(temporaryPath) writes outputPath's file name into a
 * hidden temporary directory in outputPath's directory, from where every file written there is renamed into that
 * directory, the header last. Each file is replaced whole; on any exception the temporary directory is removed and
 * the exception rethrown. */
void
WriteAtomicallyWithDataFiles(const std::string & outputPath, const std::function<void(const std::string &)> & writeTo);

/** Calls visit for every entry under root, recursively, leaving out hidden ones (a name starting with '.') and what
 * hidden directories hold; symbolic links to directories are not followed. */
void
ForEachVisibleEntry(const std::filesystem::path &                                         root,
                    const std::function<void(const std::filesystem::directory_entry &)> & visit);

/** Create the directory (and its parents) when needed. Throws UsageError when it cannot be created (a file in the
 * way) or may not be written into: a wrong output directory on the command line. */
void
CreateDirectories(const std::string & directory);

/** Throws InputError("cannot read <what> '<path>': no such file or directory") when path does not exist, and
 * InputError("no <what> path given") when it is empty. */
void
RequireExists(const std::string & path, const char * what);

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

} // namespace tsallis

#endif
