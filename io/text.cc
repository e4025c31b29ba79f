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

std::string Utf8Fault::Message(const std::string& what) const {
  char hex[8];
  std::snprintf(hex, sizeof hex, "0x%02X", static_cast<unsigned>(byte));
  return std::string("invalid UTF-8 (byte ") + hex + "): " + what + " must be UTF-8 text";
}

std::optional<Utf8Fault> FindInvalidUtf8(const std::string& text) {
  const auto* s = reinterpret_cast<const unsigned char*>(text.data());
  const size_t n = text.size();
  int line = 1;
  size_t line_start = 0;
  size_t i = 0;
  auto fault = [&](size_t at) {
    return Utf8Fault{line, static_cast<int>(at - line_start) + 1, s[at]};
  };
  while (i < n) {
    const unsigned char c = s[i];
    if (c < 0x80) {
      if (c == '\n') {
        ++line;
        line_start = i + 1;
      }
      ++i;
      continue;
    }
    // Lead byte: the sequence length and the allowed range of the second byte (RFC 3629).
    int length = 0;
    unsigned char lo = 0x80, hi = 0xBF;
    if (c >= 0xC2 && c <= 0xDF) {
      length = 2;
    } else if (c >= 0xE0 && c <= 0xEF) {
      length = 3;
      if (c == 0xE0) lo = 0xA0;  // no overlong forms
      if (c == 0xED) hi = 0x9F;  // no surrogates
    } else if (c >= 0xF0 && c <= 0xF4) {
      length = 4;
      if (c == 0xF0) lo = 0x90;  // no overlong forms
      if (c == 0xF4) hi = 0x8F;  // nothing above U+10FFFF
    } else {
      return fault(i);
    }
    for (int k = 1; k < length; ++k) {
      if (i + k >= n) return fault(i);  // cut short by the end of the text
      const unsigned char b = s[i + k];
      if (b < (k == 1 ? lo : 0x80) || b > (k == 1 ? hi : 0xBF)) return fault(i);
    }
    i += length;
  }
  return std::nullopt;
}

}  // namespace sepsim::io
