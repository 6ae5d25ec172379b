/*=========================================================================
 *  Command-line options of the tsallis subcommands: declaration, parsing
 *  and range-checked conversion of their values.
 *=========================================================================*/
#ifndef tsallisArguments_h
#define tsallisArguments_h

#include "tsallisErrors.h"

#include <map>
#include <ostream>
#include <string>
#include <vector>

namespace tsallis
{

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

} // namespace tsallis

#endif
