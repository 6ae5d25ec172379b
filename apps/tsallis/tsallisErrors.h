/*=========================================================================
 *  The error policy of the tsallis command-line tool, shared by its
 *  subcommands.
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
#ifndef tsallisErrors_h
#define tsallisErrors_h

#include "itkMacro.h"

#include <functional>
#include <stdexcept>
#include <string>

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


} // namespace tsallis

#endif
