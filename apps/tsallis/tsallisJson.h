/*=========================================================================
 *  A minimal JSON writer for the summary files of the tsallis tool.
 *=========================================================================*/
#ifndef tsallisJson_h
#define tsallisJson_h

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace tsallis
{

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
  /** FormatNumber of each value, joined by separator: "6,3,1.5". */
  static std::string
  FormatNumbers(const std::vector<double> & values, const std::string & separator = ",");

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
