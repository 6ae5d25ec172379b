/*=========================================================================
 *  Code shared by the subcommands of the tsallis command-line tool, one
 *  header per concern (no VTK in any of them):
 *  - tsallisErrors.h     the error policy below, RunCommand()
 *  - tsallisArguments.h  ArgumentParser: options and their values
 *  - tsallisImageIO.h    checked image reading (any ITK format, DICOM), writing
 *  - tsallisFiles.h      atomic output, input protection, text and transforms
 *  - tsallisJson.h       a minimal JSON writer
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

#include "tsallisArguments.h"
#include "tsallisErrors.h"
#include "tsallisFiles.h"
#include "tsallisImageIO.h"
#include "tsallisJson.h"

#endif
