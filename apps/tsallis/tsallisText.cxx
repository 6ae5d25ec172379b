/*=========================================================================
 *  Text helpers of the tsallis tool: see tsallisText.h.
 *=========================================================================*/
#include "tsallisText.h"

#include <cmath>
#include <cstdlib>

#include <regex>

namespace tsallis
{

std::string
Trim(const std::string & text)
{
  const auto begin = text.find_first_not_of(" \t\r\n");
  if (begin == std::string::npos)
  {
    return std::string();
  }
  const auto end = text.find_last_not_of(" \t\r\n");
  return text.substr(begin, end - begin + 1);
}

std::vector<std::string>
Split(const std::string & text, char separator)
{
  std::vector<std::string> parts(1);
  for (char c : text)
  {
    if (c == separator)
    {
      parts.emplace_back();
    }
    else
    {
      parts.back() += c;
    }
  }
  return parts;
}

std::vector<std::string>
SplitCsvLine(const std::string & line)
{
  std::vector<std::string> fields(1);
  bool                     quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i)
  {
    const char c = line[i];
    if (quoted && c == '"' && i + 1 < line.size() && line[i + 1] == '"')
    {
      fields.back() += '"';
      ++i;
    }
    else if (c == '"')
    {
      quoted = !quoted;
    }
    else if (c == ',' && !quoted)
    {
      fields.emplace_back();
    }
    else if (c != '\r' || quoted)
    {
      fields.back() += c;
    }
  }
  return fields;
}

std::string
CsvField(const std::string & text)
{
  if (text.find_first_of(",\"\n\r") == std::string::npos)
  {
    return text;
  }
  std::string out = "\"";
  for (char c : text)
  {
    out += (c == '\n') ? ' ' : c;
    if (c == '"')
    {
      out += '"';
    }
  }
  return out + "\"";
}

std::string
JsonStringMember(const std::string & json, const std::string & key)
{
  const std::regex re("\"" + key + "\"\\s*:\\s*\"((?:[^\"\\\\]|\\\\.)*)\"");
  std::smatch      m;
  if (!std::regex_search(json, m, re))
  {
    return std::string();
  }
  std::string       out;
  const std::string raw = m[1].str();
  for (std::size_t i = 0; i < raw.size(); ++i)
  {
    if (raw[i] == '\\' && i + 1 < raw.size())
    {
      ++i;
      out += raw[i] == 'n' ? ' ' : raw[i];
    }
    else
    {
      out += raw[i];
    }
  }
  return out;
}

bool
ParseNumber(const std::string & text, double & value)
{
  const std::string t = Trim(text);
  if (t.empty())
  {
    return false;
  }
  char * end = nullptr;
  value = std::strtod(t.c_str(), &end);
  return end != nullptr && *end == '\0' && std::isfinite(value);
}

bool
ParseWholeNumber(const std::string & text, double maximum, double & value)
{
  return ParseNumber(text, value) && value >= 0.0 && value <= maximum && value == std::floor(value);
}

} // namespace tsallis
