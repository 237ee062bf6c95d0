// ROS 2 recordings in MCAP files (man/cdmp-formats.5, "ROS 2 RECORDINGS"): the poses of one topic
// of a file that `ros2 bag record` wrote with its MCAP storage (the default since ROS 2 Iron).
//
// The container is read as the MCAP format specification (mcap.dev/spec, major version 0)
// defines it: the magic, then records <opcode u8><length u64><content>, little-endian; Schema
// (0x03), Channel (0x04) and Message (0x05) records, at the top level or inside Chunk records
// (0x06) whose records are stored, zstd- or lz4-compressed (LZ4 frames), with a CRC-32 of the
// uncompressed bytes; every other record is skipped by its length. One pass from the start: the
// index at the end is not needed, and a file whose recording was cut short (no footer) is read
// as far as its last whole record.
//
// The messages' poses, the choice of a topic and the demo: src/io/ros_poses.hpp.
#include <fmt/format.h>
#include <lz4frame.h>
#include <zlib.h>
#include <zstd.h>

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "cdmp/detail/printable.hpp"
#include "cdmp/error.hpp"
#include "cdmp/io/trajectory_io.hpp"
#include "layouts.hpp"
#include "ros_poses.hpp"

namespace cdmp::io {

namespace {

constexpr std::string_view kMagic("\x89MCAP0\r\n", 8);
constexpr std::uint8_t kFooter = 0x02;
constexpr std::uint8_t kSchema = 0x03;
constexpr std::uint8_t kChannel = 0x04;
constexpr std::uint8_t kMessage = 0x05;
constexpr std::uint8_t kChunk = 0x06;
constexpr std::uint8_t kDataEnd = 0x0f;
// The largest record or uncompressed chunk read into memory: far beyond the chunks ros2 bag writes
// (about 1 MiB), and a bound on what a hostile length can make the reader allocate.
constexpr std::uint64_t kMaxRecord = std::uint64_t{256} << 20;

// Little-endian fields of a record's content, each read checked against its end.
class Fields {
 public:
  Fields(std::string_view bytes, const std::string& where) : bytes_(bytes), where_(where) {}
  std::uint64_t number(std::size_t size) {
    need(size);
    std::uint64_t out = 0;
    for (std::size_t k = 0; k < size; ++k) {
      out |= static_cast<std::uint64_t>(static_cast<unsigned char>(bytes_[pos_ + k])) << (8 * k);
    }
    pos_ += size;
    return out;
  }
  std::string_view bytes(std::uint64_t size) {
    need(size);
    const std::string_view out = bytes_.substr(pos_, static_cast<std::size_t>(size));
    pos_ += static_cast<std::size_t>(size);
    return out;
  }
  std::string_view string() { return bytes(number(4)); }
  std::string_view rest() { return bytes(bytes_.size() - pos_); }

 private:
  void need(std::uint64_t size) const {
    if (size > bytes_.size() - pos_) {
      throw DataError(where_,
                      fmt::format("a record ends {} bytes early", size - (bytes_.size() - pos_)));
    }
  }
  std::string_view bytes_;
  const std::string& where_;
  std::size_t pos_ = 0;
};

// What one pass over an MCAP file collects: every channel, and the poses of the channels of a
// pose type (all of them, or only those of options.topic).
class Collector {
 public:
  Collector(const std::string& name, const ReadOptions& options) : name_(name), options_(options) {}

  // The records of `bytes`, a chunk's, up to a footer or the end of a data section (neither
  // belongs in a chunk: what follows one is skipped).
  void records(std::string_view bytes, const std::string& where) {
    Fields in(bytes, where);
    std::size_t left = bytes.size();
    while (left > 0) {
      const auto opcode = static_cast<std::uint8_t>(in.number(1));
      const std::uint64_t length = in.number(8);
      left -= 9;
      if (length > left)
        throw DataError(where, fmt::format("record 0x{:02x} runs past the end", opcode));
      record(opcode, in.bytes(length), where, false);
      left -= static_cast<std::size_t>(length);
      if (opcode == kFooter || opcode == kDataEnd) return;
    }
  }

  // One record; `top`: in the data section, not in a chunk, whose records hold no chunk (the
  // specification's rule, which bounds the recursion a hostile file could ask for).
  void record(std::uint8_t opcode, std::string_view content, const std::string& where, bool top) {
    Fields in(content, where);
    if (opcode == kSchema) {
      const auto id = static_cast<std::uint16_t>(in.number(2));
      schemas_[id] = std::string(in.string());
    } else if (opcode == kChannel) {
      const auto id = static_cast<std::uint16_t>(in.number(2));
      const auto schema = static_cast<std::uint16_t>(in.number(2));
      ros::Topic channel;
      channel.name = std::string(in.string());
      channel.encoding = std::string(in.string());
      const auto found = schemas_.find(schema);
      channel.type = found == schemas_.end() ? std::string() : found->second;
      channels_[id] = std::move(channel);
    } else if (opcode == kMessage) {
      const auto id = static_cast<std::uint16_t>(in.number(2));
      in.number(4);  // sequence
      const std::uint64_t log_time = in.number(8);
      in.number(8);  // publish_time
      message(id, log_time, in.rest());
    } else if (opcode == kChunk && top) {
      chunk(in, where);
    }
  }

  // What the records read so far hold, added to `out`.
  void into(ros::Recording& out) {
    for (auto& [id, channel] : channels_) {
      out.topics.push_back(channel);
      std::vector<ros::PoseSample>& poses = poses_[id];
      std::vector<ros::PoseSample>& all = out.samples[channel.name];
      all.insert(all.end(), poses.begin(), poses.end());
    }
  }

 private:
  void message(std::uint16_t id, std::uint64_t log_time, std::string_view data) {
    const auto channel = channels_.find(id);
    if (channel == channels_.end()) return;  // a malformed file; its topic is unknown
    const ros::Topic& c = channel->second;
    if (!options_.topic.empty() && c.name != options_.topic) return;
    const ros::PoseType* type = ros::pose_type(c.type);
    if (type == nullptr || c.encoding != "cdr") return;
    std::vector<ros::PoseSample>& poses = poses_[id];
    const std::string where =
        fmt::format("{}: topic {}, message {}", name_, detail::printable(c.name), poses.size());
    const auto log_ns = static_cast<std::int64_t>(std::min<std::uint64_t>(
        log_time, static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())));
    poses.push_back(ros::decode(*type, data, log_ns, where));
  }

  void chunk(Fields& in, const std::string& where) {
    ++chunks_;
    in.number(8);  // message_start_time
    in.number(8);  // message_end_time
    const std::uint64_t size = in.number(8);
    const auto crc = static_cast<std::uint32_t>(in.number(4));
    const std::string compression(in.string());
    const std::string_view stored = in.bytes(in.number(8));
    const std::string place = fmt::format("{}, chunk {}", where, chunks_);
    if (size > kMaxRecord) {
      throw DataError(place, fmt::format("a chunk of {} bytes, beyond the {} MiB this reader takes",
                                         size, kMaxRecord >> 20));
    }
    std::string plain;
    if (compression.empty()) {
      plain.assign(stored);
    } else if (compression == "zstd") {
      plain.resize(static_cast<std::size_t>(size));
      const std::size_t got =
          ZSTD_decompress(plain.data(), plain.size(), stored.data(), stored.size());
      if (ZSTD_isError(got) || got != size) {
        throw DataError(
            place,
            fmt::format("its zstd data do not give its {} bytes{}", size,
                        ZSTD_isError(got) ? fmt::format(" ({})", ZSTD_getErrorName(got)) : ""));
      }
    } else if (compression == "lz4") {
      plain = lz4_frame(stored, size, place);
    } else {
      throw DataError(place, fmt::format("compression '{}' is not read (zstd, lz4 or none)",
                                         detail::printable(compression)));
    }
    if (plain.size() != size) {
      throw DataError(place, fmt::format("{} bytes where its header says {}", plain.size(), size));
    }
    if (crc != 0) {
      const uLong sum = crc32(crc32(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(plain.data()),
                              static_cast<uInt>(plain.size()));
      if (static_cast<std::uint32_t>(sum) != crc)
        throw DataError(place, "its CRC-32 does not match its data (a damaged file)");
    }
    records(plain, place);
  }

  static std::string lz4_frame(std::string_view stored, std::uint64_t size,
                               const std::string& place) {
    LZ4F_dctx* context = nullptr;
    if (LZ4F_isError(LZ4F_createDecompressionContext(&context, LZ4F_VERSION))) {
      throw DataError(place, "cannot set up an lz4 decompression");
    }
    std::string out(static_cast<std::size_t>(size), '\0');
    std::size_t done = 0;
    std::size_t used = 0;
    std::size_t status = 1;
    while (status != 0 && used < stored.size()) {
      std::size_t space = out.size() - done;
      std::size_t input = stored.size() - used;
      status = LZ4F_decompress(context, out.data() + done, &space, stored.data() + used, &input,
                               nullptr);
      if (LZ4F_isError(status)) {
        LZ4F_freeDecompressionContext(context);
        throw DataError(place,
                        fmt::format("its lz4 data are damaged ({})", LZ4F_getErrorName(status)));
      }
      done += space;
      used += input;
      if (space == 0 && input == 0) break;
    }
    LZ4F_freeDecompressionContext(context);
    if (status != 0 || done != size) {
      throw DataError(place, fmt::format("its lz4 data do not give its {} bytes", size));
    }
    return out;
  }

  const std::string& name_;
  const ReadOptions& options_;
  std::map<std::uint16_t, std::string> schemas_;
  std::map<std::uint16_t, ros::Topic> channels_;
  std::map<std::uint16_t, std::vector<ros::PoseSample>> poses_;
  std::size_t chunks_ = 0;
};

// The records of an MCAP file read from `in`, one at a time (a chunk whole), into `collector`.
void read_stream_records(std::istream& in, std::uint64_t size, const std::string& name,
                         Collector& collector) {
  char magic[8];
  if (!in.read(magic, 8) || std::string_view(magic, 8) != kMagic) {
    throw DataError(name, "not an MCAP file (no \\x89MCAP0 signature)");
  }
  std::uint64_t offset = 8;
  std::string content;
  while (true) {
    char head[9];
    in.read(head, 9);
    if (in.gcount() == 0) return;  // a recording cut short after a whole record
    if (in.gcount() < 9)
      throw DataError(name, fmt::format("a record cut short at byte {}", offset));
    const std::string where = fmt::format("{}, byte {}", name, offset);
    Fields fields(std::string_view(head, 9), where);
    const auto opcode = static_cast<std::uint8_t>(fields.number(1));
    const std::uint64_t length = fields.number(8);
    offset += 9;
    if (length > size - std::min(size, offset)) {
      throw DataError(where, fmt::format("record 0x{:02x} of {} bytes runs past the end of the "
                                         "file",
                                         opcode, length));
    }
    const bool wanted =
        opcode == kSchema || opcode == kChannel || opcode == kMessage || opcode == kChunk;
    if (!wanted) {
      in.seekg(static_cast<std::streamoff>(length), std::ios::cur);
    } else {
      if (length > kMaxRecord) {
        throw DataError(where, fmt::format("a record of {} bytes, beyond the {} MiB this reader "
                                           "takes",
                                           length, kMaxRecord >> 20));
      }
      content.resize(static_cast<std::size_t>(length));
      if (!in.read(content.data(), static_cast<std::streamsize>(length))) {
        throw DataError(where, "a record cut short");
      }
      collector.record(opcode, content, where, true);
    }
    offset += length;
    if (opcode == kFooter || opcode == kDataEnd) return;
  }
}

Database read_from(std::istream& in, std::uint64_t size, const std::string& name,
                   const ReadOptions& options) {
  ros::check_options(name, options);
  Collector collector(name, options);
  read_stream_records(in, size, name, collector);
  ros::Recording recording;
  collector.into(recording);
  return ros::demo_of(recording, name, options);
}

// A file opened for reading records, and its size.
std::uint64_t open_file(std::ifstream& in, const std::string& path, const std::string& name) {
  in.open(path, std::ios::binary);
  if (!in) throw IoError(fmt::format("cannot open {}", name));
  in.seekg(0, std::ios::end);
  const auto size = static_cast<std::uint64_t>(in.tellg());
  in.seekg(0);
  return size;
}

}  // namespace

bool has_mcap_signature(std::string_view bytes) { return bytes.substr(0, kMagic.size()) == kMagic; }

Database read_mcap(const std::string& bytes, const std::string& name, const ReadOptions& options) {
  std::istringstream in(bytes);
  return read_from(in, bytes.size(), name, options);
}

void read_mcap_file_each(const std::string& path, const std::string& name,
                         const ReadOptions& options, const DemoSink& sink) {
  std::ifstream in;
  const std::uint64_t size = open_file(in, path, name);
  Database db = read_from(in, size, name, options);
  sink(0, 1, std::move(db.front()));
}

void ros::collect_mcap(const std::string& path, const std::string& name, const ReadOptions& options,
                       Recording& out) {
  std::ifstream in;
  const std::uint64_t size = open_file(in, path, name);
  Collector collector(name, options);
  read_stream_records(in, size, name, collector);
  collector.into(out);
}

}  // namespace cdmp::io
