/*=========================================================================
 *  The error policy of the tsallis command-line tool. See tsallisErrors.h.
 *=========================================================================*/
#include "tsallisErrors.h"

#include <iostream>
#include <regex>

namespace tsallis
{

std::string
OneLine(const std::string & text)
{
  std::string out;
  bool        space = false;
  for (const char c : text)
  {
    if (c == '\n' || c == '\r' || c == '\t' || c == ' ')
    {
      space = !out.empty();
      continue;
    }
    if (space)
    {
      out += ' ';
      space = false;
    }
    out += c;
  }
  return out;
}

std::string
ExceptionText(const itk::ExceptionObject & e)
{
  const std::string text = OneLine(e.GetDescription());
  // itkExceptionMacro: "ITK ERROR: " + GetNameOfClass() + "(" + this + "): " + message; itkGenericExceptionMacro:
  // "ITK ERROR: " + message.
  static const std::regex prefix(R"(^ITK ERROR: ([A-Za-z0-9_:]*\((0x)?[0-9A-Fa-f]+\): )?)");
  return std::regex_replace(text, prefix, "", std::regex_constants::format_first_only);
}

int
RunCommand(const std::string & commandName, const std::function<int()> & body)
{
  const auto prefixed = [&commandName](const std::string & message) {
    // UsageError messages from ArgumentParser already carry the command name.
    if (message.compare(0, commandName.size() + 1, commandName + ":") == 0)
    {
      return OneLine(message);
    }
    return commandName + ": " + OneLine(message);
  };
  try
  {
    return body();
  }
  catch (const UsageError & e)
  {
    std::cerr << prefixed(e.what()) << '\n';
    return 2;
  }
  catch (const InputError & e)
  {
    std::cerr << prefixed(e.what()) << '\n';
    return 2;
  }
  catch (const itk::ExceptionObject & e)
  {
    std::cerr << prefixed(ExceptionText(e)) << '\n';
    return 1;
  }
  catch (const std::exception & e)
  {
    std::cerr << prefixed(e.what()) << '\n';
    return 1;
  }
}

} // namespace tsallis
