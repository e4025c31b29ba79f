// Text helpers shared by the readers and writers: trimming, number formatting and CSV field
// quoting. One definition each, so that every file formats the same number the same way.
#pragma once

#include <string>

namespace sepsim::io {

/// Blanks: spaces and tabs. Whitespace: blanks and line ends.
inline constexpr char kBlanks[] = " \t";
inline constexpr char kWhitespace[] = " \t\r\n";

/// `s` without the leading and trailing characters found in `chars` ("" when all are).
std::string Trim(const std::string& s, const char* chars = kWhitespace);

/// `s` without leading and trailing blanks (line ends kept).
inline std::string TrimBlanks(const std::string& s) { return Trim(s, kBlanks); }

/// printf "%.<digits>g" of `v` (the stream default of 6 significant digits unless told).
std::string Num(double v, int digits = 6);

/// A CSV field: as is, or in double quotes (inner quotes doubled) when it holds a comma, a
/// quote or a line end.
std::string CsvField(const std::string& s);

/// A CSV field on one line: like CsvField, with line ends turned into spaces (files whose
/// records must stay one per line).
std::string CsvFieldOneLine(const std::string& s);

}  // namespace sepsim::io
