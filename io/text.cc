#include "io/text.h"

#include <cstdio>

namespace sepsim::io {

std::string Trim(const std::string& s, const char* chars) {
  const size_t b = s.find_first_not_of(chars);
  if (b == std::string::npos) return "";
  const size_t e = s.find_last_not_of(chars);
  return s.substr(b, e - b + 1);
}

std::string Num(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string CsvFieldOneLine(const std::string& s) {
  bool quote = false;
  std::string escaped;
  for (char c : s) {
    if (c == '"' || c == ',' || c == '\n' || c == '\r') quote = true;
    if (c == '"') escaped += '"';
    escaped += (c == '\n' || c == '\r') ? ' ' : c;
  }
  return quote ? "\"" + escaped + "\"" : escaped;
}

}  // namespace sepsim::io
