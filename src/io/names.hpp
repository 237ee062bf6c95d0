// What a demonstration's (and a DMP's) name may be, the one rule of every reader and of the names
// the tools give (a file's stem, --name): text that every format writes and reads back as itself.
// Private to src/io.
#pragma once

#include <algorithm>
#include <cstddef>
#include <string_view>

#include "cdmp/detail/printable.hpp"

namespace cdmp::io {

/// The longest name, in bytes: the longest file name of Linux's file systems, so that the stem of
/// every recording is a name (a 64-byte limit refused cdmp-run's output for a recording named
/// with its date and task).
inline constexpr std::size_t kMaxDemoName = 255;

/// The rule, for messages.
inline constexpr const char* kDemoNameRule = "at most 255 bytes of text without control characters";

/// Whether `name` is at most kMaxDemoName bytes of UTF-8 text without control characters or
/// invisible code points: detail::printable leaves it as it is, window by window (it cuts its
/// output at kPrintableMax bytes; a window ends before a UTF-8 continuation byte, so that it cuts
/// no character).
inline bool is_demo_name(std::string_view name) {
  if (name.size() > kMaxDemoName) return false;
  constexpr std::size_t kWindow = detail::kPrintableMax - 4;
  while (!name.empty()) {
    std::size_t end = std::min(name.size(), kWindow);
    while (end > 0 && end < name.size() && (static_cast<unsigned char>(name[end]) & 0xc0) == 0x80)
      --end;
    if (end == 0 || detail::printable(name.substr(0, end)) != name.substr(0, end)) return false;
    name.remove_prefix(end);
  }
  return true;
}

}  // namespace cdmp::io
