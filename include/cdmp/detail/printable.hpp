// Text from a file, made safe for a one-line message: a hostile file can put control characters,
// invalid UTF-8 or megabytes into a field or an object name, and the error that names it must
// stay one short line.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace cdmp::detail {

/// Longest quoted text, in bytes; longer text is cut and says how long it was.
inline constexpr std::size_t kPrintableMax = 64;

/// Whether the code point `c` prints as nothing or moves text around: the C1 controls, the
/// zero-width and direction marks (U+200B-U+200F, U+202A-U+202E, U+2060-U+2069), the line and
/// paragraph separators and the byte-order mark U+FEFF, which a spreadsheet puts before a CSV's
/// header (issue 13: a message quoting it looked like it quoted the right name).
inline bool invisible(char32_t c) {
  return (c >= 0x80 && c < 0xa0) || (c >= 0x200b && c <= 0x200f) || (c >= 0x2028 && c <= 0x202e) ||
         (c >= 0x2060 && c <= 0x2069) || c == 0xfeff;
}

/// `text` with control characters, invisible code points (`invisible`) and bytes that are not
/// valid UTF-8 written as \xNN (each byte), cut to about `max` bytes ("...(N bytes)").
inline std::string escaped(std::string_view text, std::size_t max) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  std::size_t k = 0;
  auto escape = [&out](unsigned char c) {
    out += "\\x";
    out += kHex[c >> 4];
    out += kHex[c & 15];
  };
  while (k < text.size() && out.size() < max) {
    const auto c = static_cast<unsigned char>(text[k]);
    if (c < 0x20 || c == 0x7f) {
      escape(c);
      ++k;
      continue;
    }
    if (c < 0x80) {
      out += static_cast<char>(c);
      ++k;
      continue;
    }
    // A UTF-8 sequence: a lead byte and 1 to 3 continuation bytes (no overlong 2-byte forms).
    const std::size_t length = c >= 0xc2 && c < 0xe0   ? 2
                               : c >= 0xe0 && c < 0xf0 ? 3
                               : c >= 0xf0 && c < 0xf5 ? 4
                                                       : 0;
    bool valid = length > 0 && k + length <= text.size();
    char32_t code = length == 2 ? c & 0x1fu : length == 3 ? c & 0x0fu : c & 0x07u;
    for (std::size_t j = 1; valid && j < length; ++j) {
      const auto next = static_cast<unsigned char>(text[k + j]);
      valid = (next & 0xc0) == 0x80;
      code = (code << 6) | (next & 0x3fu);
    }
    if (!valid) {
      escape(c);
      ++k;
      continue;
    }
    if (invisible(code)) {
      for (std::size_t j = 0; j < length; ++j) escape(static_cast<unsigned char>(text[k + j]));
    } else {
      out.append(text.substr(k, length));
    }
    k += length;
  }
  if (k < text.size()) out += "...(" + std::to_string(text.size()) + " bytes)";
  return out;
}

/// escaped(text) cut to kPrintableMax bytes: text from a file (a field, an object name).
inline std::string printable(std::string_view text) { return escaped(text, kPrintableMax); }

/// escaped(text) whole: a file name given by the user, which a message names in full, on one
/// line and without control characters for the terminal (a newline is "\x0a", ESC "\x1b").
inline std::string escaped(std::string_view text) { return escaped(text, std::string_view::npos); }

}  // namespace cdmp::detail
