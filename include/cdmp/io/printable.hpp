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

/// `text` with control characters and bytes that are not valid UTF-8 written as \xNN, and cut
/// to kPrintableMax bytes ("...(N bytes)").
inline std::string printable(std::string_view text) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  std::size_t k = 0;
  auto escape = [&out](unsigned char c) {
    out += "\\x";
    out += kHex[c >> 4];
    out += kHex[c & 15];
  };
  while (k < text.size() && out.size() < kPrintableMax) {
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
    for (std::size_t j = 1; valid && j < length; ++j) {
      valid = (static_cast<unsigned char>(text[k + j]) & 0xc0) == 0x80;
    }
    if (!valid) {
      escape(c);
      ++k;
      continue;
    }
    out.append(text.substr(k, length));
    k += length;
  }
  if (k < text.size()) out += "...(" + std::to_string(text.size()) + " bytes)";
  return out;
}

}  // namespace cdmp::detail
