// NumPy .npy arrays of poses (man/cdmp-formats.5, "NUMPY ARRAYS"): shape (T x W) for one demo or
// (M x T x W) for M demos, float32 or float64 of either byte order, C or Fortran order. W = 7: each
// row a position x, y, z then a quaternion in the order ReadOptions::quat_order states, no time
// stamps (ReadOptions::rate); any W: columns 0 .. W - 1 named by ReadOptions::columns, read as a
// CSV with that header is (read_numeric_table). The header is parsed here (the .npy format,
// version 1.0 to 3.0, as numpy's documentation of numpy.lib.format defines it), strictly: anything
// else is a DataError naming the file.
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>
#include <string_view>
#include <utility>
#include <vector>

#include "cdmp/detail/printable.hpp"
#include "cdmp/detail/trajectory_validation.hpp"
#include "cdmp/error.hpp"
#include "cdmp/io/trajectory_io.hpp"
#include "layouts.hpp"

namespace cdmp::io {

namespace {

constexpr std::string_view kMagic("\x93NUMPY", 6);
constexpr std::size_t kPoseWidth = 7;  // x, y, z, then the quaternion's four components
// A header is a short dict; numpy itself refuses headers over 10000 bytes by default.
constexpr std::size_t kMaxHeader = 65536;

bool host_is_big_endian() {
  const std::uint16_t one = 1;
  unsigned char first = 0;
  std::memcpy(&first, &one, 1);
  return first == 0;
}

// A number's type: float ('f', 4 or 8 bytes), signed or unsigned integer ('i', 'u', 1 to 8
// bytes), or a datetime64 / timedelta64 count of nanoseconds ('M', 'm', 8 bytes: an integer).
struct NpyScalar {
  char kind = 'f';
  std::size_t size = 8;
  bool big_endian = false;
};

// A named field of a structured array's records (numpy's dtype of tuples), at `offset` bytes.
struct NpyField {
  std::string name;
  NpyScalar type;
  std::size_t offset = 0;
};

struct NpyHeader {
  std::size_t item = 0;          // bytes of one number, or of one record of a structured array
  NpyScalar type;                // of every number of a plain array
  std::vector<NpyField> fields;  // of a structured array's records; empty for a plain array
  bool fortran = false;
  std::vector<std::size_t> shape;
  std::size_t data_offset = 0;
};

// A tiny reader of the header's Python literal: {'descr': '<f8', 'fortran_order': False,
// 'shape': (3, 7), } with blanks anywhere between tokens.
class Literal {
 public:
  Literal(std::string_view text, const std::string& name) : text_(text), name_(name) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw DataError(name_, fmt::format("not a readable .npy header: {} (at byte {} of the "
                                       "header)",
                                       what, pos_));
  }
  void skip_blanks() {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t' ||
                                   text_[pos_] == '\n' || text_[pos_] == '\r')) {
      ++pos_;
    }
  }
  bool accept(char c) {
    skip_blanks();
    if (pos_ < text_.size() && text_[pos_] == c) {
      ++pos_;
      return true;
    }
    return false;
  }
  void expect(char c) {
    if (!accept(c)) fail(fmt::format("expected '{}'", c));
  }
  std::string_view string() {
    skip_blanks();
    if (pos_ >= text_.size() || (text_[pos_] != '\'' && text_[pos_] != '"'))
      fail("expected a string");
    const char quote = text_[pos_++];
    const std::size_t end = text_.find(quote, pos_);
    if (end == std::string_view::npos) fail("a string has no closing quote");
    const std::string_view out = text_.substr(pos_, end - pos_);
    pos_ = end + 1;
    return out;
  }
  std::string_view word() {
    skip_blanks();
    const std::size_t begin = pos_;
    while (pos_ < text_.size() && std::isalnum(static_cast<unsigned char>(text_[pos_]))) ++pos_;
    return text_.substr(begin, pos_ - begin);
  }
  std::size_t integer() {
    skip_blanks();
    std::size_t value = 0;
    const auto [stop, ec] =
        std::from_chars(text_.data() + pos_, text_.data() + text_.size(), value);
    if (ec != std::errc()) fail("expected a dimension (a non-negative integer that fits)");
    pos_ = static_cast<std::size_t>(stop - text_.data());
    if (pos_ < text_.size() && (text_[pos_] == 'L' || text_[pos_] == 'l')) ++pos_;  // Python 2
    return value;
  }
  bool at_end() {
    skip_blanks();
    return pos_ == text_.size();
  }

 private:
  std::string_view text_;
  const std::string& name_;
  std::size_t pos_ = 0;
};

// The scalar type of the dtype string `descr`: '<f8', '>f4', '<i8', '|u1', '<M8[ns]', ... (the
// byte order '|' only for single bytes, '=' the host's).
NpyScalar read_scalar(std::string_view descr, const Literal& literal) {
  const auto refuse = [&] {
    literal.fail(
        fmt::format("dtype '{}' is not a number this reader takes (float32 or float64, "
                    "an integer, or datetime64 / timedelta64 in ns: '<f8', '<f4', "
                    "'<i8', '<M8[ns]', ...)",
                    detail::printable(descr)));
  };
  if (descr.size() < 3) refuse();
  const char order = descr[0];
  NpyScalar out;
  out.kind = descr[1];
  std::string_view size = descr.substr(2);
  if (out.kind == 'M' || out.kind == 'm') {
    if (size != "8[ns]") {
      literal.fail(
          fmt::format("dtype '{}': a datetime64 or timedelta64 is read in nanoseconds "
                      "only (save it as .astype('datetime64[ns]'))",
                      detail::printable(descr)));
    }
    size = "8";
  }
  if (size.size() != 1 || size[0] < '1' || size[0] > '8') refuse();
  out.size = static_cast<std::size_t>(size[0] - '0');
  const bool sized = out.kind == 'f' ? out.size == 4 || out.size == 8
                     : out.kind == 'i' || out.kind == 'u'
                         ? out.size == 1 || out.size == 2 || out.size == 4 || out.size == 8
                         : (out.kind == 'M' || out.kind == 'm') && out.size == 8;
  const bool ordered =
      order == '<' || order == '>' || order == '=' || (order == '|' && out.size == 1);
  if (!sized || !ordered) refuse();
  out.big_endian = order == '>' || (order == '=' && host_is_big_endian());
  return out;
}

void read_descr(std::string_view descr, NpyHeader& header, const Literal& literal) {
  header.type = read_scalar(descr, literal);
  if (header.type.kind != 'f') {
    literal.fail(
        fmt::format("dtype '{}' is not float32 or float64 ('<f4', '>f4', '<f8', '>f8'): "
                    "a plain array holds poses",
                    detail::printable(descr)));
  }
  header.item = header.type.size;
}

// The descr of a structured array: [('name', 'dtype'), ...], each field a number; a field of
// padding ('', '|V4') is skipped; a field that is itself an array is refused.
void read_fields(Literal& literal, NpyHeader& header) {
  std::size_t offset = 0;
  while (!literal.accept(']')) {
    literal.expect('(');
    const std::string_view name = literal.string();
    literal.expect(',');
    const std::string_view descr = literal.string();
    if (literal.accept(',')) {
      literal.fail(
          fmt::format("field '{}' holds an array of numbers in each record: save one "
                      "field per number",
                      detail::printable(name)));
    }
    literal.expect(')');
    if (name.empty() && descr.size() >= 3 && descr[0] == '|' && descr[1] == 'V') {
      std::size_t pad = 0;
      const auto [stop, ec] = std::from_chars(descr.data() + 2, descr.data() + descr.size(), pad);
      if (ec != std::errc() || stop != descr.data() + descr.size() || pad > kMaxHeader) {
        literal.fail(fmt::format("padding '{}' is not |V<bytes>", detail::printable(descr)));
      }
      offset += pad;
    } else {
      if (name.empty()) literal.fail("a field without a name");
      for (const NpyField& field : header.fields) {
        if (field.name == name)
          literal.fail(fmt::format("field '{}' twice", detail::printable(name)));
      }
      NpyField field{std::string(name), read_scalar(descr, literal), offset};
      offset += field.type.size;
      header.fields.push_back(std::move(field));
    }
    if (!literal.accept(',')) {
      literal.expect(']');
      break;
    }
  }
  if (header.fields.empty()) literal.fail("a structured dtype without fields");
  header.item = offset;
}

void read_shape(Literal& literal, NpyHeader& header) {
  literal.expect('(');
  while (!literal.accept(')')) {
    if (header.shape.size() == 8) literal.fail("more than 8 dimensions");
    header.shape.push_back(literal.integer());
    if (!literal.accept(',')) {
      literal.expect(')');
      break;
    }
  }
}

// The dict of the header: its three keys, each once, in any order.
void read_dict(Literal& literal, NpyHeader& header) {
  literal.expect('{');
  bool seen[3] = {};
  while (!literal.accept('}')) {
    const std::string_view key = literal.string();
    literal.expect(':');
    int k = key == "descr" ? 0 : key == "fortran_order" ? 1 : key == "shape" ? 2 : -1;
    if (k < 0) literal.fail(fmt::format("unknown key '{}'", detail::printable(key)));
    if (seen[k]) literal.fail(fmt::format("key '{}' twice", key));
    seen[k] = true;
    if (k == 0) {
      if (literal.accept('[')) {
        read_fields(literal, header);
      } else {
        read_descr(literal.string(), header, literal);
      }
    } else if (k == 1) {
      const std::string_view value = literal.word();
      if (value != "True" && value != "False") literal.fail("fortran_order is not True or False");
      header.fortran = value == "True";
    } else {
      read_shape(literal, header);
    }
    if (!literal.accept(',')) {
      literal.expect('}');
      break;
    }
  }
  if (!literal.at_end()) literal.fail("text after the dict");
  if (!seen[0] || !seen[1] || !seen[2])
    literal.fail("it needs the keys descr, fortran_order, shape");
}

NpyHeader read_header(std::string_view bytes, const std::string& name) {
  if (bytes.size() < kMagic.size() + 4 || bytes.substr(0, kMagic.size()) != kMagic) {
    throw DataError(name, "not a .npy file (no \\x93NUMPY signature, or truncated)");
  }
  const auto byte = [&](std::size_t k) {
    return static_cast<std::size_t>(static_cast<unsigned char>(bytes[k]));
  };
  const std::size_t major = byte(6);
  if (major < 1 || major > 3) {
    throw DataError(
        name, fmt::format(".npy format version {}.{} is not 1.0, 2.0 or 3.0", major, byte(7)));
  }
  std::size_t length = byte(8) | byte(9) << 8;  // little-endian
  std::size_t start = 10;
  if (major >= 2) {
    if (bytes.size() < 12) throw DataError(name, "truncated .npy header");
    length |= byte(10) << 16 | byte(11) << 24;
    start = 12;
  }
  if (length > kMaxHeader || start + length > bytes.size()) {
    throw DataError(name, fmt::format("truncated or oversized .npy header ({} bytes in a file of "
                                      "{})",
                                      length, bytes.size()));
  }
  std::string_view text = bytes.substr(start, length);
  Literal literal(text, name);
  NpyHeader header;
  read_dict(literal, header);
  header.data_offset = start + length;
  return header;
}

// The demos of the array: (T x W) or (M x T x W) numbers, or (T) or (M x T) records of a
// structured array, every dimension checked against the bytes the file has before anything is
// allocated.
void check_shape(const NpyHeader& header, std::size_t data_bytes, const std::string& name) {
  const auto& shape = header.shape;
  const std::string text = fmt::format("({})", fmt::join(shape, " x "));
  const bool structured = !header.fields.empty();
  if (structured && shape.size() != 1 && shape.size() != 2) {
    throw DataError(name, fmt::format("structured array of shape {}; expected (T) or (M x T) "
                                      "records",
                                      text));
  }
  if (!structured && shape.size() != 2 && shape.size() != 3) {
    throw DataError(name, fmt::format("array of shape {}; expected (T x 7) or (M x T x 7): "
                                      "position x, y, z, then the quaternion (or other columns "
                                      "named by --columns)",
                                      text));
  }
  std::size_t count = 1;
  for (std::size_t dim : shape) {
    if (dim == 0) throw DataError(name, fmt::format("array of shape {} holds no samples", text));
    if (count > std::numeric_limits<std::size_t>::max() / header.item / dim) {
      throw DataError(name, fmt::format("array of shape {} is larger than memory", text));
    }
    count *= dim;
  }
  if (count * header.item != data_bytes) {
    throw DataError(name, fmt::format("array of shape {} of {}-byte {} needs {} bytes of "
                                      "data; the file has {} (truncated?)",
                                      text, header.item, structured ? "records" : "numbers",
                                      count * header.item, data_bytes));
  }
}

// Whether `text` names a column of an array of `width` by its number (0 .. width - 1).
bool column_number(std::string_view text, std::size_t width) {
  std::size_t value = 0;
  const auto [stop, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  return !text.empty() && ec == std::errc() && stop == text.data() + text.size() && value < width &&
         (text.size() == 1 || text[0] != '0');
}

// The names of an array's columns (man/cdmp-formats.5, NUMPY ARRAYS): a (.. x 7) array without
// --columns naming its columns by number is px, py, pz, q0 .. q3; any other is 0, 1, ..., W - 1,
// which --columns must map (and --ignore-columns may skip).
std::vector<std::string> column_names(const NpyHeader& header, const std::string& name,
                                      const ReadOptions& options) {
  const ColumnMap& map = options.columns;
  if (!header.fields.empty()) {  // a structured array: its fields' names
    std::vector<std::string> names;
    bool timed = false;
    for (const NpyField& field : header.fields) {
      const auto mapped = std::find_if(map.names.begin(), map.names.end(),
                                       [&](const auto& pair) { return pair.first == field.name; });
      const std::string& target = mapped == map.names.end() ? field.name : mapped->second;
      timed = timed || target == "t" || target == "t.ns" || target == "t.sec";
      names.push_back(field.name);
    }
    if (!timed && options.rate <= 0.0) {
      throw UsageError(
          fmt::format("{}: no field of the .npy array is the time (t, or one "
                      "mapped by --columns to t, t.ns, or t.sec with t.nanosec): "
                      "map one, or pass --rate HZ",
                      name));
    }
    return names;
  }
  const std::size_t width = header.shape.back();
  bool by_number = false;
  bool timed = false;
  for (const auto& [column, target] : map.names) {
    if (!column_number(column, width)) continue;
    by_number = true;
    timed = timed || target == "t" || target == "t.ns" || target == "t.sec";
  }
  if (width == kPoseWidth && !by_number) {
    if (options.quat_order == QuatOrder::unstated) {
      throw UsageError(
          fmt::format("{}: the quaternion order of a .npy array is not in the file: "
                      "pass --quat-order wxyz or --quat-order xyzw",
                      name));
    }
    if (options.rate <= 0.0) {
      throw UsageError(fmt::format("{}: a .npy array has no time stamps: pass --rate HZ", name));
    }
    return {"px", "py", "pz", "q0", "q1", "q2", "q3"};
  }
  if (!by_number) {
    throw DataError(name, fmt::format("array of shape ({}); one of 7 columns is x, y, z and the "
                                      "quaternion, any other is read by column number: name its "
                                      "columns with --columns (e.g. --columns "
                                      "0=t,1=px,2=py,3=pz,4=qx,5=qy,6=qz,7=qw) and skip the rest "
                                      "with --ignore-columns (numbers, or all)",
                                      fmt::join(header.shape, " x ")));
  }
  if (!timed && options.rate <= 0.0) {
    throw UsageError(
        fmt::format("{}: no column of the .npy array is mapped to the time (t, "
                    "t.ns, or t.sec with t.nanosec): map one with --columns, or "
                    "pass --rate HZ",
                    name));
  }
  std::vector<std::string> names(width);
  for (std::size_t k = 0; k < width; ++k) names[k] = std::to_string(k);
  return names;
}

// The number of type `type` at `at`, in the host's byte order, as its bits: an unsigned integer of
// type.size bytes.
std::uint64_t bits_at(const char* at, const NpyScalar& type) {
  unsigned char raw[8];
  std::memcpy(raw, at, type.size);
  if (type.big_endian != host_is_big_endian()) std::reverse(raw, raw + type.size);
  std::uint64_t out = 0;
  switch (type.size) {
    case 1:
      out = raw[0];
      break;
    case 2: {
      std::uint16_t v;
      std::memcpy(&v, raw, 2);
      out = v;
      break;
    }
    case 4: {
      std::uint32_t v;
      std::memcpy(&v, raw, 4);
      out = v;
      break;
    }
    default:
      std::memcpy(&out, raw, 8);
      break;
  }
  return out;
}

// The integer of type `type` at `at` (nothing for a float, or an unsigned one beyond int64).
std::optional<std::int64_t> integer_at(const char* at, const NpyScalar& type) {
  if (type.kind == 'f') return std::nullopt;
  const std::uint64_t bits = bits_at(at, type);
  if (type.kind == 'u') {
    if (bits > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
      return std::nullopt;
    return static_cast<std::int64_t>(bits);
  }
  const unsigned shift = 64 - 8 * static_cast<unsigned>(type.size);  // sign extension
  return static_cast<std::int64_t>(bits << shift) >> shift;
}

double value_at(const char* at, const NpyScalar& type) {
  if (type.kind != 'f') {
    if (type.kind == 'u') return static_cast<double>(bits_at(at, type));
    return static_cast<double>(*integer_at(at, type));
  }
  const std::uint64_t bits = bits_at(at, type);
  if (type.size == 4) {
    const auto narrow = static_cast<std::uint32_t>(bits);
    float value = 0.0F;
    std::memcpy(&value, &narrow, 4);
    return static_cast<double>(value);
  }
  double value = 0.0;
  std::memcpy(&value, &bits, 8);
  return value;
}

}  // namespace

std::size_t npy_header_bytes(std::string_view head) {
  if (head.size() < 10 || !has_npy_signature(head)) return 10;
  const auto byte = [&](std::size_t k) {
    return static_cast<std::size_t>(static_cast<unsigned char>(head[k]));
  };
  if (byte(6) < 2) return 10 + (byte(8) | byte(9) << 8);
  if (head.size() < 12) return 12;
  // A longer header is refused by read_header, from its first kMaxHeader + 1 bytes.
  return 12 + std::min(kMaxHeader + 1, byte(8) | byte(9) << 8 | byte(10) << 16 | byte(11) << 24);
}

std::uint64_t npy_file_bytes(std::string_view head, const std::string& name) {
  const NpyHeader header = read_header(head, name);
  std::uint64_t count = header.item;
  for (std::size_t dim : header.shape) {
    if (dim != 0 && count > std::numeric_limits<std::uint64_t>::max() / dim) {
      throw DataError(name, fmt::format("array of shape ({}) is larger than memory",
                                        fmt::join(header.shape, " x ")));
    }
    count *= dim;
  }
  if (count > std::numeric_limits<std::uint64_t>::max() - header.data_offset) {
    throw DataError(name, fmt::format("array of shape ({}) is larger than memory",
                                      fmt::join(header.shape, " x ")));
  }
  return header.data_offset + count;
}

bool has_npy_signature(std::string_view bytes) { return bytes.substr(0, kMagic.size()) == kMagic; }

namespace {
// Whether field `f` of a structured array of one demo is pandas' index, as DataFrame.to_records
// writes it: an integer field named "index" holding 0, 1, 2, ..., that --columns and
// --ignore-columns do not name.
bool pandas_index(const NpyHeader& header, std::size_t f, const char* data,
                  const ReadOptions& options) {
  const NpyField& field = header.fields[f];
  const ColumnMap& map = options.columns;
  if (field.name != "index" || field.type.kind == 'f' || header.shape.size() != 1) return false;
  const auto named = [&](const auto& pair) { return pair.first == field.name; };
  if (std::any_of(map.names.begin(), map.names.end(), named) ||
      std::find(map.ignored.begin(), map.ignored.end(), field.name) != map.ignored.end()) {
    return false;
  }
  for (std::size_t j = 0; j < header.shape[0]; ++j) {
    const std::optional<std::int64_t> value =
        integer_at(data + j * header.item + field.offset, field.type);
    if (!value || *value != static_cast<std::int64_t>(j)) return false;
  }
  return true;
}
}  // namespace

Database read_npy(const std::string& bytes, const std::string& name, const ReadOptions& options) {
  const NpyHeader header = read_header(bytes, name);
  check_shape(header, bytes.size() - header.data_offset, name);
  const bool structured = !header.fields.empty();
  const bool one = header.shape.size() == (structured ? 1 : 2);
  const char* data = bytes.data() + header.data_offset;
  ReadOptions read = options;
  for (std::size_t f = 0; f < header.fields.size(); ++f) {
    if (!pandas_index(header, f, data, options)) continue;
    read.columns.ignored.push_back(header.fields[f].name);
    if (options.notes != nullptr) {
      options.notes->pandas_index_rows = header.shape[0];
      options.notes->pandas_index_column = header.fields[f].name;
    }
  }
  NumericTable table;
  table.names = column_names(header, name, read);
  table.demos = one ? 1 : header.shape[0];
  table.samples = header.shape[one ? 0 : 1];
  const std::size_t width = structured ? 1 : header.shape.back();
  const std::size_t demos = table.demos;
  const std::size_t samples = table.samples;
  // The bytes of element (demo m, sample j, column k) in C or Fortran order: a number of a plain
  // array, or field k of a record.
  const auto at = [&](std::size_t m, std::size_t j, std::size_t k) -> const char* {
    const std::size_t column = structured ? 0 : k;
    const std::size_t index =
        header.fortran ? m + demos * (j + samples * column) : (m * samples + j) * width + column;
    return data + index * header.item + (structured ? header.fields[k].offset : 0);
  };
  const auto type = [&](std::size_t k) -> const NpyScalar& {
    return structured ? header.fields[k].type : header.type;
  };
  table.value = [&](std::size_t m, std::size_t j, std::size_t k) {
    return value_at(at(m, j, k), type(k));
  };
  table.integer = [&](std::size_t m, std::size_t j, std::size_t k) {
    return integer_at(at(m, j, k), type(k));
  };
  table.demo_name = [one](std::size_t m) {
    return one ? std::string() : fmt::format("demo_{}", m);
  };
  table.place = [&](std::size_t m, std::ptrdiff_t j) {
    const std::string part = one ? "" : fmt::format(", demo {}", m);
    if (j < 0) return name + part;
    return fmt::format("{}{}, sample {}", name, part, j);
  };
  Database db = read_numeric_table(table, name, read);
  detail::validate(db, options.validation,
                   [&](std::size_t demo, detail::Member, Eigen::Index row) -> std::string {
                     return table.place(demo, static_cast<std::ptrdiff_t>(row));
                   });
  return db;
}

}  // namespace cdmp::io
