// libFuzzer target: the MCAP reader of ROS 2 recordings on arbitrary bytes. Any cdmp::Error is a
// correct answer to bad input; anything else escaping (another exception, a crash, a sanitizer
// report) is a bug.
#include <cstddef>
#include <cstdint>
#include <string>

#include "cdmp/error.hpp"
#include "cdmp/io/trajectory_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  try {
    cdmp::io::read_mcap(bytes, "fuzz.mcap", cdmp::io::ReadOptions{});
  } catch (const cdmp::Error&) {
  }
  return 0;
}
