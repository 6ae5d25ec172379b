/*=========================================================================
 *  Command-line options of the tsallis subcommands. See tsallisArguments.h.
 *=========================================================================*/
#include "tsallisArguments.h"

#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <sstream>

namespace tsallis
{

namespace
{
std::string
ShortNumber(double value)
{
  std::ostringstream os;
  os << value;
  return os.str();
}

bool
ParseDouble(const std::string & text, double & value)
{
  if (text.empty() || std::isspace(static_cast<unsigned char>(text.front())))
  {
    return false;
  }
  const char * begin = text.c_str();
  char *       end = nullptr;
  errno = 0;
  value = std::strtod(begin, &end);
  return end == begin + text.size() && errno == 0 && std::isfinite(value);
}
} // namespace

ArgumentParser::ArgumentParser(std::string commandName, std::string description)
  : m_CommandName(std::move(commandName))
  , m_Description(std::move(description))
{}

void
ArgumentParser::AddOption(const std::string & name, const std::string & valueName, const std::string & help,
                          const std::string & defaultValue, bool required)
{
  Option option;
  option.name = name;
  option.valueName = valueName;
  option.help = help;
  option.defaultValue = defaultValue;
  option.required = required;
  if (m_Options.count(name) == 0)
  {
    m_Order.push_back(name);
  }
  m_Options[name] = option;
}

void
ArgumentParser::AddFlag(const std::string & name, const std::string & help)
{
  Option option;
  option.name = name;
  option.help = help;
  option.isFlag = true;
  if (m_Options.count(name) == 0)
  {
    m_Order.push_back(name);
  }
  m_Options[name] = option;
}

void
ArgumentParser::Fail(const std::string & message) const
{
  throw UsageError(m_CommandName + ": " + message);
}

bool
ArgumentParser::Parse(int argc, char * argv[], std::ostream * helpStream)
{
  std::vector<std::string> arguments;
  for (int i = 0; i < argc; ++i)
  {
    arguments.emplace_back(argv[i]);
  }
  return Parse(arguments, helpStream);
}

bool
ArgumentParser::Parse(const std::vector<std::string> & arguments, std::ostream * helpStream)
{
  for (std::size_t i = 0; i < arguments.size(); ++i)
  {
    const std::string & argument = arguments[i];
    if (argument == "--help" || argument == "-h")
    {
      (helpStream ? *helpStream : std::cout) << HelpText();
      return false;
    }
    if (argument.size() < 3 || argument.compare(0, 2, "--") != 0)
    {
      Fail("unexpected argument '" + argument + "' (options are written --name value; see --help)");
    }
    std::string       name = argument.substr(2);
    std::string       inlineValue;
    bool              hasInlineValue = false;
    const std::size_t equals = name.find('=');
    if (equals != std::string::npos)
    {
      inlineValue = name.substr(equals + 1);
      name = name.substr(0, equals);
      hasInlineValue = true;
    }
    const auto it = m_Options.find(name);
    if (it == m_Options.end())
    {
      Fail("unknown option '--" + name + "' (run '" + m_CommandName + " --help' for the options)");
    }
    Option & option = it->second;
    if (option.given)
    {
      Fail("--" + name + " is given more than once");
    }
    option.given = true;
    if (option.isFlag)
    {
      if (hasInlineValue)
      {
        Fail("--" + name + " is a flag and takes no value, got '" + inlineValue + "'");
      }
      continue;
    }
    if (hasInlineValue)
    {
      option.value = inlineValue;
    }
    else
    {
      if (i + 1 >= arguments.size() || arguments[i + 1].compare(0, 2, "--") == 0)
      {
        Fail("--" + name + " needs a value (" + option.valueName + ")");
      }
      option.value = arguments[++i];
    }
  }
  for (const auto & name : m_Order)
  {
    const Option & option = m_Options.at(name);
    if (option.required && !option.given)
    {
      Fail("--" + name + " is required (run '" + m_CommandName + " --help' for the options)");
    }
  }
  return true;
}

std::string
ArgumentParser::HelpText() const
{
  std::ostringstream os;
  os << "Usage: " << m_CommandName;
  for (const auto & name : m_Order)
  {
    const Option &    o = m_Options.at(name);
    const std::string text = "--" + name + (o.isFlag ? "" : " " + o.valueName);
    os << ' ' << (o.required ? text : "[" + text + "]");
  }
  os << " [--help]\n\n" << m_Description << "\n\nOptions:\n";
  for (const auto & name : m_Order)
  {
    const Option & o = m_Options.at(name);
    std::string    left = "  --" + name + (o.isFlag ? "" : " " + o.valueName);
    if (left.size() < 28)
    {
      left += std::string(28 - left.size(), ' ');
    }
    else
    {
      left += "\n" + std::string(28, ' ');
    }
    os << left << o.help;
    if (o.required)
    {
      os << " (required)";
    }
    else if (!o.isFlag && !o.defaultValue.empty())
    {
      os << " (default: " << o.defaultValue << ")";
    }
    os << '\n';
  }
  os << "  --help                    print this help and exit\n";
  return os.str();
}

const ArgumentParser::Option &
ArgumentParser::Find(const std::string & name) const
{
  const auto it = m_Options.find(name);
  if (it == m_Options.end())
  {
    // A programming error in a command, not a user error; still one clear line.
    throw std::logic_error(m_CommandName + ": internal error: option --" + name + " was never declared");
  }
  return it->second;
}

bool
ArgumentParser::IsSet(const std::string & name) const
{
  return Find(name).given;
}

bool
ArgumentParser::HasValue(const std::string & name) const
{
  const Option & o = Find(name);
  return !o.isFlag && (o.given || !o.defaultValue.empty());
}

bool
ArgumentParser::GetFlag(const std::string & name) const
{
  return Find(name).given;
}

std::string
ArgumentParser::GetString(const std::string & name) const
{
  const Option & o = Find(name);
  if (o.given)
  {
    return o.value;
  }
  if (o.defaultValue.empty())
  {
    Fail("--" + name + " is required here");
  }
  return o.defaultValue;
}

double
ArgumentParser::GetDouble(const std::string & name, double minimum, double maximum, bool exclusiveMinimum) const
{
  const std::string text = GetString(name);
  double            value = 0.0;
  const bool        hasMin = minimum > -1e307;
  const bool        hasMax = maximum < 1e307;
  std::string       range;
  if (hasMin && hasMax)
  {
    range = std::string(" ") +
            (exclusiveMinimum ? "greater than " + ShortNumber(minimum) + " and at most "
                              : "between " + ShortNumber(minimum) + " and ") +
            ShortNumber(maximum);
  }
  else if (hasMin)
  {
    range = exclusiveMinimum ? " greater than " + ShortNumber(minimum) : " of at least " + ShortNumber(minimum);
  }
  else if (hasMax)
  {
    range = " of at most " + ShortNumber(maximum);
  }
  const bool ok =
    ParseDouble(text, value) && (exclusiveMinimum ? value > minimum : value >= minimum) && value <= maximum;
  if (!ok)
  {
    Fail("--" + name + " must be a number" + range + ", got '" + text + "'");
  }
  return value;
}

double
ArgumentParser::GetPositiveDouble(const std::string & name) const
{
  return GetDouble(name, 0.0, 1e308, true);
}

int
ArgumentParser::GetInt(const std::string & name, int minimum, int maximum) const
{
  const std::string text = GetString(name);
  long long         value = 0;
  const char *      begin = text.c_str();
  const char *      end = begin + text.size();
  if (!text.empty() && text.front() == '+')
  {
    ++begin;
  }
  const auto result = std::from_chars(begin, end, value);
  const bool ok =
    !text.empty() && result.ec == std::errc() && result.ptr == end && value >= minimum && value <= maximum;
  if (!ok)
  {
    std::string range;
    if (minimum > -2147483647 && maximum < 2147483647)
    {
      range = " between " + std::to_string(minimum) + " and " + std::to_string(maximum);
    }
    else if (minimum > -2147483647)
    {
      range = " of at least " + std::to_string(minimum);
    }
    else if (maximum < 2147483647)
    {
      range = " of at most " + std::to_string(maximum);
    }
    Fail("--" + name + " must be an integer" + range + ", got '" + text + "'");
  }
  return static_cast<int>(value);
}

std::vector<double>
ArgumentParser::GetDoubleList(const std::string & name, std::size_t expectedCount, double minimum,
                              bool exclusiveMinimum) const
{
  const std::string   text = GetString(name);
  std::vector<double> values;
  std::size_t         start = 0;
  bool                ok = !text.empty();
  while (ok)
  {
    const std::size_t comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    double            value = 0.0;
    ok = ParseDouble(item, value) && (exclusiveMinimum ? value > minimum : value >= minimum);
    values.push_back(value);
    if (comma == std::string::npos)
    {
      break;
    }
    start = comma + 1;
  }
  if (ok && expectedCount > 0 && values.size() != expectedCount)
  {
    ok = false;
  }
  if (!ok)
  {
    std::string what = "a comma-separated list of ";
    what += expectedCount > 0 ? std::to_string(expectedCount) + " numbers" : "numbers";
    if (minimum > -1e307)
    {
      what += exclusiveMinimum ? " greater than " + ShortNumber(minimum) : " of at least " + ShortNumber(minimum);
    }
    Fail("--" + name + " must be " + what + ", got '" + text + "'");
  }
  return values;
}

std::string
ArgumentParser::GetChoice(const std::string & name, const std::vector<std::string> & choices) const
{
  const std::string text = GetString(name);
  std::string       list;
  for (const auto & c : choices)
  {
    if (c == text)
    {
      return text;
    }
    list += (list.empty() ? "" : ", ") + c;
  }
  Fail("--" + name + " must be one of " + list + ", got '" + text + "'");
}

} // namespace tsallis
