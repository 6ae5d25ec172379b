/*=========================================================================
 *  Small text helpers shared by the subcommands of the tsallis tool:
 *  trimming, splitting, CSV fields (RFC 4180 quoting) and string members of the tool's own JSON records. No ITK,
 *  no VTK.
 *=========================================================================*/
#ifndef tsallisText_h
#define tsallisText_h

#include <string>
#include <vector>

namespace tsallis
{

/** The text without leading and trailing spaces, tabs, carriage returns and newlines. */
std::string
Trim(const std::string & text);

/** The parts of text between separators, empty parts kept: Split("a,,b", ',') is {"a", "", "b"} and Split("", ',')
 * is {""}. */
std::vector<std::string>
Split(const std::string & text, char separator);

/** The fields of one CSV line. A field may be quoted with double quotes; inside quotes a comma is text and "" is
 * one quote. A carriage return outside quotes is dropped, so lines written on Windows read the same. */
std::vector<std::string>
SplitCsvLine(const std::string & line);

/** text as one CSV field: unchanged unless it holds a comma, a quote or a newline; then quoted, with quotes doubled
 * and newlines replaced by spaces (a CSV row stays one line). SplitCsvLine(CsvField(t)) gives t back for every t
 * without a newline. */
std::string
CsvField(const std::string & text);

/** The first string member named key anywhere in a JSON text written by the tool (escapes undone, a \n as a space);
 * empty when there is none. Not a JSON parser: for the tool's own records (study options, metadata). */
std::string
JsonStringMember(const std::string & json, const std::string & key);

/** text (surrounding white space aside) as a finite number; false for anything else. */
bool
ParseNumber(const std::string & text, double & value);

/** text as a whole number from 0 to maximum (a count or an index of a record read back); false for anything else,
 * which a cast to an unsigned type would make undefined (a negative start and a NaN count were found by the study
 * fuzz harness). */
bool
ParseWholeNumber(const std::string & text, double maximum, double & value);

} // namespace tsallis

#endif
