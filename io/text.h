// Text helpers shared by the readers and writers: trimming, number formatting and CSV field
// quoting. One definition each, so that every file formats the same number the same way.
#pragma once

#include <optional>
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

/// Where a text stops being UTF-8: 1-based line and column (in bytes) of the first byte that
/// does not start a well-formed UTF-8 sequence — a byte that is never valid, or the lead byte
/// of a sequence that is cut short, overlong, a surrogate or above U+10FFFF — and that byte.
struct Utf8Fault {
  int line = 0;
  int column = 0;
  unsigned char byte = 0;
  /// "invalid UTF-8 (byte 0xFF): WHAT must be UTF-8 text"
  std::string Message(const std::string& what) const;
};

/// nullopt when text is well-formed UTF-8 (every file sepsim reads is text, and its names
/// reach JSON outputs, which must be UTF-8).
std::optional<Utf8Fault> FindInvalidUtf8(const std::string& text);

}  // namespace sepsim::io
