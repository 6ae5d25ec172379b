/*=========================================================================
 *  A minimal JSON writer. See tsallisJson.h.
 *=========================================================================*/
#include "tsallisJson.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace tsallis
{

Json::Json(bool value)
  : m_Type(Type::Bool)
  , m_Bool(value)
{}
Json::Json(double value)
  : m_Type(Type::Number)
  , m_Number(value)
{}
Json::Json(float value)
  : m_Type(Type::Number)
  , m_Number(value)
{}
Json::Json(int value)
  : m_Type(Type::Integer)
  , m_Integer(value)
{}
Json::Json(long value)
  : m_Type(Type::Integer)
  , m_Integer(value)
{}
Json::Json(long long value)
  : m_Type(Type::Integer)
  , m_Integer(value)
{}
Json::Json(unsigned int value)
  : m_Type(Type::Integer)
  , m_Integer(value)
{}
Json::Json(unsigned long value)
  : m_Type(Type::Integer)
  , m_Integer(static_cast<long long>(value))
{}
Json::Json(unsigned long long value)
  : m_Type(Type::Integer)
  , m_Integer(static_cast<long long>(value))
{}
Json::Json(const char * value)
  : m_Type(Type::String)
  , m_String(value ? value : "")
{}
Json::Json(std::string value)
  : m_Type(Type::String)
  , m_String(std::move(value))
{}
Json::Json(const std::vector<double> & values)
  : m_Type(Type::Array)
{
  for (const double v : values)
  {
    m_Elements.emplace_back(v);
  }
}

Json
Json::Array()
{
  Json j;
  j.m_Type = Type::Array;
  return j;
}

Json
Json::Object()
{
  Json j;
  j.m_Type = Type::Object;
  return j;
}

Json &
Json::Set(const std::string & key, Json value)
{
  if (m_Type == Type::Null)
  {
    m_Type = Type::Object;
  }
  if (m_Type != Type::Object)
  {
    throw std::logic_error("Json::Set on a value that is not an object");
  }
  for (auto & member : m_Members)
  {
    if (member.first == key)
    {
      member.second = std::move(value);
      return *this;
    }
  }
  m_Members.emplace_back(key, std::move(value));
  return *this;
}

Json &
Json::Push(Json value)
{
  if (m_Type == Type::Null)
  {
    m_Type = Type::Array;
  }
  if (m_Type != Type::Array)
  {
    throw std::logic_error("Json::Push on a value that is not an array");
  }
  m_Elements.push_back(std::move(value));
  return *this;
}

std::string
Json::Quote(const std::string & text)
{
  std::string out = "\"";
  for (const char c : text)
  {
    switch (c)
    {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\b':
        out += "\\b";
        break;
      case '\f':
        out += "\\f";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20)
        {
          char buffer[8];
          std::snprintf(buffer, sizeof(buffer), "\\u%04x", static_cast<unsigned int>(static_cast<unsigned char>(c)));
          out += buffer;
        }
        else
        {
          out += c; // UTF-8 bytes pass through unchanged
        }
    }
  }
  out += '"';
  return out;
}

std::string
Json::FormatNumber(double value)
{
  if (!std::isfinite(value))
  {
    return "null";
  }
  char       buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value); // shortest round-trip text
  return std::string(buffer, result.ptr);
}

std::string
Json::FormatNumbers(const std::vector<double> & values, const std::string & separator)
{
  std::string text;
  for (std::size_t i = 0; i < values.size(); ++i)
  {
    text += (i ? separator : "") + FormatNumber(values[i]);
  }
  return text;
}

void
Json::DumpTo(std::string & out, int indent, int level) const
{
  const auto newline = [&out, indent](int l) {
    if (indent > 0)
    {
      out += '\n';
      out += std::string(static_cast<std::size_t>(indent * l), ' ');
    }
  };
  switch (m_Type)
  {
    case Type::Null:
      out += "null";
      break;
    case Type::Bool:
      out += m_Bool ? "true" : "false";
      break;
    case Type::Number:
      out += FormatNumber(m_Number);
      break;
    case Type::Integer:
      out += std::to_string(m_Integer);
      break;
    case Type::String:
      out += Quote(m_String);
      break;
    case Type::Array:
      if (m_Elements.empty())
      {
        out += "[]";
        break;
      }
      out += '[';
      for (std::size_t i = 0; i < m_Elements.size(); ++i)
      {
        out += i ? "," : "";
        newline(level + 1);
        m_Elements[i].DumpTo(out, indent, level + 1);
      }
      newline(level);
      out += ']';
      break;
    case Type::Object:
      if (m_Members.empty())
      {
        out += "{}";
        break;
      }
      out += '{';
      for (std::size_t i = 0; i < m_Members.size(); ++i)
      {
        out += i ? "," : "";
        newline(level + 1);
        out += Quote(m_Members[i].first);
        out += indent > 0 ? ": " : ":";
        m_Members[i].second.DumpTo(out, indent, level + 1);
      }
      newline(level);
      out += '}';
      break;
  }
}

std::string
Json::Dump(int indent) const
{
  std::string out;
  DumpTo(out, indent, 0);
  if (indent > 0)
  {
    out += '\n';
  }
  return out;
}

} // namespace tsallis
