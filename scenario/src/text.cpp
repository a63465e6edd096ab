// SPDX-License-Identifier: Apache-2.0
#include "text.h"

#include <cstdint>
#include <cstdio>

namespace corral::scenario::text {
namespace {

/// Length of the valid UTF-8 sequence at s[i] (1 to 4) and its code point, or 0 when the
/// bytes there are not valid UTF-8 (RFC 3629: no overlong forms, no surrogates, at most
/// U+10FFFF).
std::size_t utf8_at(const std::string& s, std::size_t i, std::uint32_t& cp) {
  const auto b = [&](std::size_t k) { return static_cast<unsigned char>(s[i + k]); };
  const unsigned char c = b(0);
  std::size_t n = 0;
  std::uint32_t min = 0;
  if (c < 0x80) {
    cp = c;
    return 1;
  } else if ((c & 0xE0) == 0xC0) {
    n = 2, cp = c & 0x1F, min = 0x80;
  } else if ((c & 0xF0) == 0xE0) {
    n = 3, cp = c & 0x0F, min = 0x800;
  } else if ((c & 0xF8) == 0xF0) {
    n = 4, cp = c & 0x07, min = 0x10000;
  } else {
    return 0;
  }
  if (i + n > s.size()) return 0;
  for (std::size_t k = 1; k < n; ++k) {
    if ((b(k) & 0xC0) != 0x80) return 0;
    cp = (cp << 6) | (b(k) & 0x3F);
  }
  if (cp < min || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return 0;
  return n;
}

bool control(std::uint32_t cp) {
  return cp < 0x20 || cp == 0x7F || (cp >= 0x80 && cp <= 0x9F);
}

std::string hex(unsigned char c) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "\\x%02x", c);
  return buf;
}

}  // namespace

std::string printable_problem(const std::string& s) {
  for (std::size_t i = 0; i < s.size();) {
    std::uint32_t cp = 0;
    const std::size_t n = utf8_at(s, i, cp);
    if (n == 0) {
      return "is not valid UTF-8 (byte " + hex(static_cast<unsigned char>(s[i])) + " at offset " +
             std::to_string(i) + ")";
    }
    if (control(cp)) {
      char buf[16];
      std::snprintf(buf, sizeof buf, "U+%04X", static_cast<unsigned>(cp));
      return std::string("holds a control character (") + buf + " at offset " + std::to_string(i) +
             ")";
    }
    i += n;
  }
  return {};
}

std::string one_line(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size();) {
    std::uint32_t cp = 0;
    const std::size_t n = utf8_at(s, i, cp);
    if (n == 0 || control(cp)) {
      const auto c = static_cast<unsigned char>(s[i]);
      out += c == '\n' ? "\\n" : c == '\r' ? "\\r" : c == '\t' ? "\\t" : hex(c);
      // An invalid byte is shown alone; a C1 control (two bytes) byte by byte.
      ++i;
      continue;
    }
    out.append(s, i, n);
    i += n;
  }
  return out;
}

std::string quote(const std::string& s) {
  constexpr std::size_t kMaxShown = 40;
  if (s.size() <= kMaxShown) return "'" + s + "'";
  std::size_t cut = kMaxShown;
  // Back to the start of a character: never half of a UTF-8 sequence.
  while (cut > 0 && (static_cast<unsigned char>(s[cut]) & 0xC0) == 0x80) --cut;
  return "'" + s.substr(0, cut) + "...'";
}

}  // namespace corral::scenario::text
