// Trajectory CSV (man/cdmp-formats.5): reader, writer and the query table. The reader takes the
// whole text at once and parses it in place: fields are views into the text, numbers go through
// std::from_chars, and each sample keeps its line number so that validation errors name it.
#include <fmt/compile.h>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <iterator>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_set>
#include <utility>

#include "cdmp/detail/printable.hpp"
#include "cdmp/detail/trajectory_validation.hpp"
#include "cdmp/error.hpp"
#include "cdmp/io/file.hpp"
#include "cdmp/io/trajectory_io.hpp"
#include "columns.hpp"
#include "input_stream.hpp"
#include "layouts.hpp"
#include "names.hpp"

namespace cdmp::io {

namespace {

using detail::Member;

// ---------------------------------------------------------------------------------------------
// Lines and fields.

/// The data lines of a text, or of an input read as they are needed: a line ends at '\n' (a '\r'
/// before it is dropped); blank lines and lines whose first non-blank character is '#' are
/// skipped, and so is a UTF-8 byte-order mark before the first line (spreadsheets write one;
/// man/cdmp-formats.5).
class CsvLines {
 public:
  static constexpr std::size_t kMaxLineBytes = kMaxCsvLineBytes;

  explicit CsvLines(std::string_view text) : text_(without_utf8_bom(text)) {}
  /// The lines of `in`, read chunk by chunk: only the line being read is held, at most
  /// kMaxLineBytes of it (an input without line ends, such as /dev/zero, never ends a line).
  CsvLines(InputStream& in, const std::string& name)
      : in_(&in), name_(&name), bom_checked_(false) {}

  /// The next data line, without its end; false at the end of the text. The line is valid
  /// until the next call.
  bool next(std::string_view& out) {
    std::string_view line;
    while (raw_line(line)) {
      ++line_;
      if (!bom_checked_) {
        line = without_utf8_bom(line);
        bom_checked_ = true;
      }
      if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
      const std::size_t first = line.find_first_not_of(" \t");
      if (line_ == 1 && first != std::string_view::npos && line[first] == '#') {
        first_comment_ = std::string(line);
      }
      if (first == std::string_view::npos || line[first] == '#') continue;
      out = line;
      return true;
    }
    return false;
  }

  /// The 1-based number of the line next() returned last.
  std::size_t line() const { return line_; }
  /// The file's first line when it is a comment, else empty.
  const std::string& first_comment() const { return first_comment_; }

 private:
  /// The next line without its '\n', false at the end: a view into the chunk being read, or into
  /// carry_ for a line that runs on into the next chunk (only such a line is copied: a chunk's
  /// bytes are not copied again, each page of a copy being a first touch).
  bool raw_line(std::string_view& line) {
    if (carried_) carry_.clear();  // the line handed out last lived there
    carried_ = false;
    while (true) {
      const char* begin = text_.data() + pos_;
      const std::size_t rest = text_.size() - pos_;
      const void* newline = rest > 0 ? std::memchr(begin, '\n', rest) : nullptr;
      const std::size_t length =
          newline ? static_cast<std::size_t>(static_cast<const char*>(newline) - begin) : rest;
      pos_ += newline ? length + 1 : length;
      if (newline != nullptr && carry_.empty()) {
        line = std::string_view(begin, length);
        return true;
      }
      carry_.append(begin, length);
      if (carry_.size() > kMaxLineBytes) throw line_too_long(*name_, line_ + 1);
      if (newline != nullptr || !refill()) {
        line = carry_;
        carried_ = true;
        return newline != nullptr || !carry_.empty();
      }
    }
  }

  /// The input's next chunk in place of the read one; false at the input's end (and for a text
  /// given whole).
  bool refill() {
    if (in_ == nullptr) return false;
    text_ = in_->read();
    pos_ = 0;
    if (text_.empty()) in_ = nullptr;
    return in_ != nullptr;
  }

  std::string_view text_;
  InputStream* in_ = nullptr;
  const std::string* name_ = nullptr;  // the input's name in messages, with in_
  std::string carry_;                  // the start of a line that runs on into the next chunk
  bool carried_ = false;               // the last line handed out is carry_
  bool bom_checked_ = true;
  std::size_t pos_ = 0;
  std::size_t line_ = 0;
  std::string first_comment_;
};

// Whether a file's first line is the provenance line a cdmp tool writes ("# cdmp-run 0.1.0",
// WriteOptions::provenance): the file's time stamps are then seconds, whatever --time-unit says
// of the other inputs (quat-diff of a cdmp-run output against a recording in ns).
bool written_by_cdmp(std::string_view first) {
  static constexpr std::string_view kTools[] = {"cdmp-fit",       "cdmp-run",  "lwr-generalize",
                                                "make-synthetic", "quat-diff", "cdmp-plot"};
  if (first.substr(0, 2) != "# ") return false;
  first.remove_prefix(2);
  for (const std::string_view tool : kTools) {
    if (first.size() > tool.size() + 1 && first.substr(0, tool.size()) == tool &&
        first[tool.size()] == ' ' &&
        std::isdigit(static_cast<unsigned char>(first[tool.size() + 1]))) {
      return true;
    }
  }
  return false;
}

bool blank(char c) { return c == ' ' || c == '\t'; }

// The field without surrounding blanks: a character test, not find_first_not_of, which looks
// every character up in its set (a tenth of reading a CSV of numbers).
std::string_view trim(std::string_view s) {
  while (!s.empty() && blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && blank(s.back())) s.remove_suffix(1);
  return s;
}

/// One field of a line: its text without surrounding blanks and quotes. A field in double quotes
/// may hold commas; `""` inside it stands for one quote (`escaped` says whether it has any).
struct Field {
  std::string_view text;
  bool escaped = false;
};

std::string field_string(const Field& field) {
  if (!field.escaped) return std::string(field.text);
  std::string out;
  out.reserve(field.text.size());
  for (std::size_t k = 0; k < field.text.size(); ++k) {
    out += field.text[k];
    if (field.text[k] == '"') ++k;  // the second quote of a pair
  }
  return out;
}

/// A line of a file, for messages; formatted only when an error is thrown.
struct LinePlace {
  const std::string& file;
  std::size_t line;
  operator std::string() const { return fmt::format("{}:{}", file, line); }
};

/// How a CSV file separates its fields. A header without a comma but with semicolons or tabs
/// is a spreadsheet's export in a locale whose decimal mark is a comma: fields separated by them,
/// numbers with a decimal comma (or point). Any other file: commas, decimal points.
struct Dialect {
  char separator = ',';
  bool decimal_comma = false;
};

Dialect dialect_of(std::string_view header) {
  if (header.find(',') != std::string_view::npos) return {};
  if (header.find(';') != std::string_view::npos) return {';', true};
  if (header.find('\t') != std::string_view::npos) return {'\t', true};
  return {};
}

/// Split `line` at `separator` into `fields` (cleared first; its capacity is reused).
void split_fields(std::string_view line, std::vector<Field>& fields, const LinePlace& where,
                  char separator) {
  fields.clear();
  std::size_t pos = 0;
  while (true) {
    std::size_t end = line.find(separator, pos);
    std::string_view raw = line.substr(pos, end == std::string_view::npos ? end : end - pos);
    Field field{trim(raw)};
    if (!field.text.empty() && field.text.front() == '"') {
      // A quoted field runs to its closing quote, separators included.
      const std::size_t open = pos + static_cast<std::size_t>(field.text.data() - raw.data());
      std::size_t k = open + 1;
      while (true) {
        k = line.find('"', k);
        if (k == std::string_view::npos)
          throw DataError(where, "a quoted field has no closing quote");
        if (k + 1 < line.size() && line[k + 1] == '"') {
          field.escaped = true;
          k += 2;
          continue;
        }
        break;
      }
      field.text = line.substr(open + 1, k - open - 1);
      const std::string_view after = trim(line.substr(k + 1, line.find(separator, k + 1) - k - 1));
      if (!after.empty()) throw DataError(where, "text after the closing quote of a field");
      end = line.find(separator, k + 1);
    }
    fields.push_back(field);
    if (end == std::string_view::npos) return;
    pos = end + 1;
  }
}

enum class NumberStatus { ok, empty, not_number, out_of_range, not_finite };

NumberStatus parse_number(std::string_view text, double& value) {
  if (text.empty()) return NumberStatus::empty;
  const char* begin = text.data();
  const char* const end = begin + text.size();
  if (*begin == '+') {  // from_chars takes no '+'; a written-out sign is still a number
    ++begin;
    if (begin == end || *begin == '-' || *begin == '+') return NumberStatus::not_number;
  }
  const auto [stop, ec] = std::from_chars(begin, end, value);
  if (ec == std::errc::result_out_of_range) return NumberStatus::out_of_range;
  if (ec != std::errc() || stop != end) return NumberStatus::not_number;
  if (!std::isfinite(value)) return NumberStatus::not_finite;
  return NumberStatus::ok;
}

/// The number in `field` of column `column`, or a DataError at `where`.
double number_or_throw(std::string_view text, std::string_view column, const LinePlace& where) {
  double value = 0.0;
  // The column's name may come from the file (a query table's header): shown escaped.
  const auto name = [column] { return detail::printable(column); };
  switch (parse_number(text, value)) {
    case NumberStatus::ok:
      return value;
    case NumberStatus::empty:
      throw DataError(where, fmt::format("column {}: empty field", name()));
    case NumberStatus::not_number:
      throw DataError(
          where, fmt::format("column {}: '{}' is not a number", name(), detail::printable(text)));
    case NumberStatus::out_of_range:
      throw DataError(where, fmt::format("column {}: {} is out of the range of a double", name(),
                                         detail::printable(text)));
    case NumberStatus::not_finite:
      throw DataError(where,
                      fmt::format("column {}: {} is not finite", name(), detail::printable(text)));
  }
  return value;
}

/// number_or_throw for a field of a file in `dialect`: with a decimal comma, the one comma of a
/// number is its decimal point (an error names the field as written).
double number_in(std::string_view text, const Dialect& dialect, std::string_view column,
                 const LinePlace& where) {
  const std::size_t comma = dialect.decimal_comma ? text.find(',') : std::string_view::npos;
  if (comma == std::string_view::npos) return number_or_throw(text, column, where);
  char buffer[64];  // longer than any number's digits that a double tells apart
  double value = 0.0;
  if (text.size() <= sizeof buffer) {
    std::copy(text.begin(), text.end(), buffer);
    buffer[comma] = '.';
    if (parse_number(std::string_view(buffer, text.size()), value) == NumberStatus::ok) {
      return value;
    }
  }
  return number_or_throw(text, column, where);  // throws: the text with its comma is no number
}

// ---------------------------------------------------------------------------------------------
// The columns of a trajectory CSV.

// Each row is parsed into a row of `Layout::width` doubles: time, position, orientation (w x y z),
// the derivative groups present, then the query.
constexpr int kSlotTime = 0;
constexpr int kSlotPosition = 1;
constexpr int kSlotOrientation = 4;  // w, x, y, z
constexpr int kSlotsFixed = 8;

struct DerivativeGroup {
  const char* prefix;  // column names are prefix + x/y/z
  Member member;
  std::optional<MatrixX3> Trajectory::*values;
};
constexpr std::array<DerivativeGroup, 4> kDerivatives = {{
    {"v", Member::vs, &Trajectory::vs},
    {"a", Member::as, &Trajectory::as},
    {"w", Member::omegas_world, &Trajectory::omegas_world},
    {"dw", Member::domegas_world, &Trajectory::domegas_world},
}};
constexpr const char* kAxes = "xyz";
constexpr const char* kQuatNamed[4] = {"qw", "qx", "qy", "qz"};

constexpr const char* kValidColumns =
    "demo, i, t, px, py, pz, qw, qx, qy, qz (or q0, q1, q2, q3 with a stated quaternion order), "
    "vx, vy, vz, ax, ay, az, wx, wy, wz, dwx, dwy, dwz, s0, s1, ...";

enum class Role {
  demo,
  ignored,
  unnamed,  // an empty header field (a spreadsheet's trailing separator): its fields must be too
  time,
  stamp,  // a part of the time in integers (index: kStampNs, kStampSec, kStampNanosec)
  position,
  quat_named,
  quat_generic,
  derivative,
  query
};

// The integer time columns a mapping may name: nanoseconds, or seconds and nanoseconds.
constexpr int kStampNs = 0;
constexpr int kStampSec = 1;
constexpr int kStampNanosec = 2;
constexpr const char* kStampNames[3] = {"t.ns", "t.sec", "t.nanosec"};

struct ColumnName {
  Role role;
  int index = 0;  // axis, quaternion component, derivative group or query dimension
};

/// The meaning of a header name, or nothing for an unknown name.
std::optional<ColumnName> classify(std::string_view name) {
  if (name == "demo") return ColumnName{Role::demo};
  if (name == "i") return ColumnName{Role::ignored};
  if (name == "t") return ColumnName{Role::time};
  for (int k = 0; k < 4; ++k) {
    if (name == kQuatNamed[k]) return ColumnName{Role::quat_named, k};
  }
  if (name.size() == 2 && name[0] == 'q' && name[1] >= '0' && name[1] <= '3') {
    return ColumnName{Role::quat_generic, name[1] - '0'};
  }
  for (int k = 0; k < 3; ++k) {
    if (name.size() == 2 && name[0] == 'p' && name[1] == kAxes[k]) {
      return ColumnName{Role::position, k};
    }
  }
  for (std::size_t g = 0; g < kDerivatives.size(); ++g) {
    const std::string_view prefix = kDerivatives[g].prefix;
    if (name.size() != prefix.size() + 1 || name.substr(0, prefix.size()) != prefix) continue;
    const char* axis = std::strchr(kAxes, name.back());
    if (axis && *axis) {
      return ColumnName{Role::derivative, static_cast<int>(g) * 3 + static_cast<int>(axis - kAxes)};
    }
  }
  // s<digits>, no sign ("s-3" from fuzzing indexed the query table at -3), no leading zero.
  if (name.size() >= 2 && name[0] == 's' && name[1] >= '0' && name[1] <= '9' &&
      (name[1] != '0' || name.size() == 2)) {
    int dim = 0;
    const auto [stop, ec] = std::from_chars(name.data() + 1, name.data() + name.size(), dim);
    if (ec == std::errc() && stop == name.data() + name.size()) return ColumnName{Role::query, dim};
  }
  return std::nullopt;
}

/// The cdmp column a mapping names (its integer time parts included), or nothing.
std::optional<ColumnName> classify_target(std::string_view name) {
  for (int k = 0; k < 3; ++k) {
    if (name == kStampNames[k]) return ColumnName{Role::stamp, k};
  }
  return classify(name);
}

/// Where each field of a row goes, from the header.
struct Layout {
  std::vector<std::string> names;   // header names, for messages
  std::vector<int> slot;            // per field: its slot in the row, or -1 (demo, ignored)
  std::vector<int> unnamed_fields;  // fields without a name in the header: empty in every row
  int demo_field = -1;
  /// The fields of the integer time parts (kStampNs, ...), or -1; any present: the time is
  /// theirs, in seconds, and not divided by ReadOptions::time_units_per_second.
  std::array<int, 3> stamp_field{-1, -1, -1};
  bool stamped() const { return stamp_field[kStampNs] >= 0 || stamp_field[kStampSec] >= 0; }
  /// The file was written by a cdmp tool (written_by_cdmp): its column t is seconds.
  bool cdmp_written = false;
  Dialect dialect;  // of the header, for every row
  std::array<bool, kDerivatives.size()> has_derivative{};
  std::array<int, kDerivatives.size()> derivative_slot{};
  int query_slot = 0;
  int query_dims = 0;
  int width = kSlotsFixed;
};

// Where each column of a header is: the first field of each fixed and derivative column, of the
// generic quaternion columns q0..q3 and of the query columns s0, s1, ...
struct HeaderFields {
  std::vector<int> named_at = std::vector<int>(kSlotsFixed + 12, -1);
  std::array<int, 4> generic_at{-1, -1, -1, -1};
  std::vector<int> query_at;
  bool any_named_quat = false;
  bool any_generic_quat = false;
};

// Records column `column` of field `field` of a header of `count` fields.
void record_column(const ColumnName& column, int field, std::size_t count, const std::string& where,
                   Layout& layout, HeaderFields& at) {
  switch (column.role) {
    case Role::demo:
      layout.demo_field = field;
      break;
    case Role::ignored:
      break;
    case Role::unnamed:
      layout.unnamed_fields.push_back(field);
      break;
    case Role::stamp:
      layout.stamp_field[static_cast<std::size_t>(column.index)] = field;
      break;
    case Role::time:
      at.named_at[kSlotTime] = field;
      break;
    case Role::position:
      at.named_at[kSlotPosition + column.index] = field;
      break;
    case Role::quat_named:
      at.named_at[kSlotOrientation + column.index] = field;
      at.any_named_quat = true;
      break;
    case Role::quat_generic:
      at.generic_at[column.index] = field;
      at.any_generic_quat = true;
      break;
    case Role::derivative:
      at.named_at[kSlotsFixed + column.index] = field;
      break;
    case Role::query:
      // A header of n fields has at most n query columns: a larger index means a gap, found
      // here before a column such as s924988498 sizes a table of a billion entries (fuzzing).
      if (column.index >= static_cast<int>(count)) {
        throw DataError(where, fmt::format("query columns must be s0, s1, ... without gaps; "
                                           "column s{} is beyond the {} columns of the header",
                                           column.index, count));
      }
      if (column.index >= static_cast<int>(at.query_at.size()))
        at.query_at.resize(column.index + 1, -1);
      at.query_at[column.index] = field;
      break;
  }
}

// The integer time parts: t.ns alone, or t.sec with t.nanosec, and not beside a column t.
void check_stamp_columns(const HeaderFields& at, const Layout& layout, const ReadOptions& options,
                         const std::string& where) {
  const auto& stamp = layout.stamp_field;
  if (!layout.stamped() && stamp[kStampNanosec] < 0) return;
  if (at.named_at[kSlotTime] >= 0 || (stamp[kStampNs] >= 0 && stamp[kStampSec] >= 0)) {
    throw DataError(where, "two time columns (t, t.ns, t.sec with t.nanosec); map one");
  }
  if (stamp[kStampNs] < 0 && (stamp[kStampSec] < 0) != (stamp[kStampNanosec] < 0)) {
    throw DataError(where, "the time columns t.sec and t.nanosec go together; found only one");
  }
  if (options.time_units_per_second != 1.0) {
    throw UsageError(
        fmt::format("--time-unit does not apply to {}: its time columns (t.ns, "
                    "t.sec, t.nanosec) state their unit",
                    where));
  }
}

// The generic columns q0..q3 in the orientation slots (w, x, y, z) by the stated order, and every
// fixed column present.
void resolve_fixed_columns(HeaderFields& at, const Layout& layout, const ReadOptions& options,
                           const std::string& where) {
  const QuatOrder quat_order = options.quat_order;
  const bool rate = options.rate > 0.0;
  check_stamp_columns(at, layout, options, where);
  const bool has_time = at.named_at[kSlotTime] >= 0 || layout.stamped();
  if (at.any_named_quat && at.any_generic_quat) {
    throw DataError(where, "both qw, qx, qy, qz and q0, q1, q2, q3 columns; give one quaternion");
  }
  if (at.any_generic_quat) {
    if (quat_order == QuatOrder::unstated) {
      throw DataError(where,
                      "columns q0, q1, q2, q3 need the quaternion order: pass --quat-order "
                      "wxyz or --quat-order xyzw (it is never guessed)");
    }
    // Orientation slots are w, x, y, z; xyzw files hold w in q3.
    static constexpr int kFromXyzw[4] = {1, 2, 3, 0};
    for (int k = 0; k < 4; ++k) {
      if (at.generic_at[k] < 0) throw DataError(where, fmt::format("missing column 'q{}'", k));
      const int component = quat_order == QuatOrder::wxyz ? k : kFromXyzw[k];
      at.named_at[kSlotOrientation + component] = at.generic_at[k];
    }
  }
  if (rate && has_time) {
    throw UsageError(
        fmt::format("--rate is for files without time stamps; {} has a time column "
                    "'t' (leave --rate out, or give --time-unit)",
                    where));
  }
  std::vector<std::string> missing;
  const char* fixed_names[kSlotsFixed] = {"t", "px", "py", "pz", "qw", "qx", "qy", "qz"};
  for (int s = rate || has_time ? kSlotPosition : 0; s < kSlotsFixed; ++s) {
    if (at.named_at[s] < 0) missing.emplace_back(fixed_names[s]);
  }
  if (!missing.empty()) {
    throw DataError(where, fmt::format("missing column{} {}", missing.size() > 1 ? "s" : "",
                                       fmt::join(missing, ", ")));
  }
}

// The slots of the layout's rows: the fixed columns, then each derivative group present, then
// the query.
void assign_slots(const HeaderFields& at, std::size_t count, const std::string& where,
                  Layout& layout) {
  layout.slot.assign(count, -1);
  for (int s = 0; s < kSlotsFixed; ++s) {
    if (at.named_at[s] >= 0) layout.slot[at.named_at[s]] = s;  // t is absent under --rate
  }
  for (std::size_t g = 0; g < kDerivatives.size(); ++g) {
    const int* group = &at.named_at[kSlotsFixed + 3 * g];
    const int present = (group[0] >= 0) + (group[1] >= 0) + (group[2] >= 0);
    if (present == 0) continue;
    if (present < 3) {
      const std::string prefix = kDerivatives[g].prefix;
      std::vector<std::string> found;
      for (int k = 0; k < 3; ++k) {
        if (group[k] >= 0) found.push_back(prefix + kAxes[k]);
      }
      throw DataError(where, fmt::format("columns {0}x, {0}y, {0}z go together; found only {1}",
                                         prefix, fmt::join(found, ", ")));
    }
    layout.has_derivative[g] = true;
    layout.derivative_slot[g] = layout.width;
    for (int k = 0; k < 3; ++k) layout.slot[group[k]] = layout.width + k;
    layout.width += 3;
  }
  for (std::size_t d = 0; d < at.query_at.size(); ++d) {
    if (at.query_at[d] < 0) {
      throw DataError(where, fmt::format("query columns must be s0, s1, ... without gaps; s{} is "
                                         "missing",
                                         d));
    }
  }
  layout.query_slot = layout.width;
  layout.query_dims = static_cast<int>(at.query_at.size());
  for (std::size_t d = 0; d < at.query_at.size(); ++d) {
    layout.slot[at.query_at[d]] = layout.width + static_cast<int>(d);
  }
  layout.width += layout.query_dims;
}

// What the header name `name` is read as (--columns, --ignore-columns; cdmp-formats(5)), and the
// cdmp column that is in `target` ("" for an ignored one).
ColumnName column_of(const std::string& name, const ColumnMap& map, const std::string& where,
                     std::string& target) {
  const std::optional<std::string> mapped = mapping::mapped_column(map, name);
  target = mapped.value_or(name);
  if (mapped && target.empty()) return ColumnName{Role::ignored};  // a preset's skipped column
  if (target.empty()) {
    return mapping::ignored_column(map, name) ? ColumnName{Role::ignored}
                                              : ColumnName{Role::unnamed};
  }
  const auto column = mapped ? classify_target(target) : classify(target);
  if (column) return *column;
  if (mapping::ignored_column(map, name)) {
    target.clear();
    return ColumnName{Role::ignored};
  }
  if (const std::size_t at = name.find_first_of(";\t"); at != std::string::npos) {
    // A spreadsheet's export in a locale with decimal commas: "t;px;py;...", then "0,5;...".
    throw DataError(where, fmt::format("unknown column '{}': its names are separated by '{}', "
                                       "but the file is read as comma-separated text (export it "
                                       "with ',' between fields and '.' in numbers)",
                                       detail::printable(name), name[at] == ';' ? ";" : "\\t"));
  }
  throw DataError(where,
                  fmt::format("unknown column '{}'; valid columns: {}; map it with "
                              "--columns '{}=COLUMN' or skip it with --ignore-columns "
                              "(NAME,... or all)",
                              detail::printable(name), kValidColumns, detail::printable(name)));
}

Layout parse_header(const std::vector<Field>& fields, const std::string& where,
                    const ReadOptions& options) {
  Layout layout;
  HeaderFields at;
  std::vector<std::string> targets;  // the cdmp column of each field ("" ignored)
  for (std::size_t f = 0; f < fields.size(); ++f) {
    const std::string name = field_string(fields[f]);
    std::string target;
    const ColumnName column = column_of(name, options.columns, where, target);
    for (std::size_t g = 0; g < f; ++g) {
      if ((!name.empty() && layout.names[g] == name) || (!target.empty() && targets[g] == target)) {
        throw DataError(
            where, fmt::format("column '{}' appears twice (fields {} and {})",
                               detail::printable(target.empty() ? name : target), g + 1, f + 1));
      }
    }
    layout.names.push_back(name);
    targets.push_back(target);
    record_column(column, static_cast<int>(f), fields.size(), where, layout, at);
  }
  resolve_fixed_columns(at, layout, options, where);
  assign_slots(at, fields.size(), where, layout);
  return layout;
}

/// The rows of one demo as parsed: `values` holds (T x width) row-major, `lines` (T).
struct DemoRows {
  std::string name;
  std::vector<double> values;
  std::vector<std::size_t> lines;
  /// The file's rows so far, all demos (the next value of a pandas index), and whether its
  /// unnamed first field is that index: unknown before the first row.
  std::size_t file_rows = 0;
  std::optional<bool> pandas_index;
};

// pandas' to_csv writes its default index as an unnamed first column holding 0, 1, 2, ... in
// order: that column, and only that (man/cdmp-formats.5), is skipped. Whether field `f` is it
// (an unnamed first field whose first row holds "0"); an index that breaks its count is an error.
bool skipped_index(std::size_t f, std::string_view text, const LinePlace& where, DemoRows& rows) {
  if (f != 0) return false;
  if (!rows.pandas_index) rows.pandas_index = rows.file_rows == 0 && text == "0";
  if (!*rows.pandas_index) return false;
  if (text == std::to_string(rows.file_rows)) return true;
  throw DataError(where, fmt::format("field 1 holds '{}' but its column has no name in the header, "
                                     "and it is not a pandas index (0, 1, 2, ...: {} here); name "
                                     "it, or skip it with --ignore-columns all",
                                     detail::printable(text), rows.file_rows));
}

Trajectory make_trajectory(const DemoRows& rows, const Layout& layout, const ReadOptions& options) {
  const auto t = static_cast<Eigen::Index>(rows.lines.size());
  const std::size_t w = static_cast<std::size_t>(layout.width);
  auto at = [&](Eigen::Index j, int slot) {
    return rows.values[static_cast<std::size_t>(j) * w + static_cast<std::size_t>(slot)];
  };
  auto block3 = [&](int slot) {
    MatrixX3 out(t, 3);
    for (Eigen::Index j = 0; j < t; ++j) {
      for (int k = 0; k < 3; ++k) out(j, k) = at(j, slot + k);
    }
    return out;
  };
  Trajectory traj;
  traj.name = rows.name;
  traj.ts.resize(t);
  // Division, not a product with 1 / units: exact for seconds, and correctly rounded else.
  for (Eigen::Index j = 0; j < t; ++j) {
    traj.ts(j) = options.rate > 0.0 ? static_cast<double>(j) / options.rate
                 : layout.stamped() || layout.cdmp_written
                     ? at(j, kSlotTime)  // seconds
                     : at(j, kSlotTime) / options.time_units_per_second;
  }
  traj.ps = block3(kSlotPosition);
  traj.qs.reserve(static_cast<std::size_t>(t));
  for (Eigen::Index j = 0; j < t; ++j) {
    traj.qs.push_back(quat_wxyz(at(j, kSlotOrientation), at(j, kSlotOrientation + 1),
                                at(j, kSlotOrientation + 2), at(j, kSlotOrientation + 3)));
  }
  for (std::size_t g = 0; g < kDerivatives.size(); ++g) {
    if (layout.has_derivative[g]) traj.*kDerivatives[g].values = block3(layout.derivative_slot[g]);
  }
  traj.query.resize(layout.query_dims);
  for (int d = 0; d < layout.query_dims; ++d) traj.query(d) = at(0, layout.query_slot + d);
  return traj;
}

// ---------------------------------------------------------------------------------------------
// Writing.

/// Whether a field must be quoted to read back as itself (a line break in it is quoted too, as
/// RFC 4180 writes it, though this reader reads line by line).
bool needs_quotes(const std::string& name) {
  return name.find_first_of(",\"\r\n") != std::string::npos ||
         (!name.empty() && name.front() == '#') || trim(name).size() != name.size();
}

/// The shortest text that reads back as the same double (fmt's "{}"): bit-exact round trips.
void append_number(std::string& out, double value) {
  char buffer[32];  // the longest such text, "-2.2250738585072014e-308", has 24 characters
  char* const end = fmt::format_to(buffer, FMT_COMPILE("{}"), value);
  out.append(buffer, static_cast<std::size_t>(end - buffer));
}

void append_name(std::string& out, const std::string& name) {
  if (!needs_quotes(name)) {
    out.append(name);
    return;
  }
  out.push_back('"');
  for (char c : name) {
    if (c == '"') out.push_back('"');
    out.push_back(c);
  }
  out.push_back('"');
}

void check_shapes(const Trajectory& traj, std::size_t demo) {
  const Eigen::Index t = traj.size();
  bool ok = traj.ps.rows() == t && static_cast<Eigen::Index>(traj.qs.size()) == t;
  for (const auto& group : kDerivatives) {
    const auto& values = traj.*group.values;
    ok = ok && (!values || values->rows() == t);
  }
  if (!ok) {
    throw DataError("",
                    fmt::format("demo {} ('{}'): members of different lengths", demo, traj.name));
  }
}

// The name in a demo column's field, checked: not empty, short, printable.
std::string checked_demo_name(const Field& demo, const LinePlace& where) {
  std::string demo_name = field_string(demo);
  if (demo_name.empty()) throw DataError(where, "column demo: empty demo name");
  if (!is_demo_name(demo_name)) {
    throw DataError(where, fmt::format("column demo: '{}' is not a demo name ({})",
                                       detail::printable(demo_name), kDemoNameRule));
  }
  return demo_name;
}

// The integer in field `f` of a time column, in [low, high].
std::int64_t stamp_integer(const std::vector<Field>& fields, const Layout& layout, int f,
                           std::int64_t low, std::int64_t high, const LinePlace& where) {
  const std::string_view text = fields[static_cast<std::size_t>(f)].text;
  std::int64_t value = 0;
  const auto [stop, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || stop != text.data() + text.size() || value < low || value > high) {
    throw DataError(where, fmt::format("column {}: '{}' is not an integer in [{}, {}]",
                                       detail::printable(layout.names[static_cast<std::size_t>(f)]),
                                       detail::printable(text), low, high));
  }
  return value;
}

constexpr std::int64_t kNanoPerSecond = 1000000000;
constexpr std::int64_t kMaxStamp = std::numeric_limits<std::int64_t>::max();

// The time of a row from its integer time columns, in seconds: the nanoseconds are summed as
// integers (exact; a stamp of 2^63 ns is the year 2262) and divided by 1e9 once in long double,
// whose 64-bit significand holds every such integer, then rounded to a double. `part(field, low,
// high)` is the integer of a field, checked to lie in [low, high].
template <class Part>
double seconds_of_stamp(const Layout& layout, Part&& part) {
  std::int64_t ns = 0;
  if (layout.stamp_field[kStampNs] >= 0) {
    ns = part(layout.stamp_field[kStampNs], -kMaxStamp, kMaxStamp);
  } else {
    const std::int64_t sec = part(layout.stamp_field[kStampSec], -kMaxStamp / kNanoPerSecond + 1,
                                  kMaxStamp / kNanoPerSecond - 1);
    ns = sec * kNanoPerSecond + part(layout.stamp_field[kStampNanosec], 0, kNanoPerSecond - 1);
  }
  return static_cast<double>(static_cast<long double>(ns) / 1e9L);
}

double stamp_seconds(const std::vector<Field>& fields, const Layout& layout,
                     const LinePlace& where) {
  return seconds_of_stamp(layout, [&](int f, std::int64_t low, std::int64_t high) {
    return stamp_integer(fields, layout, f, low, high, where);
  });
}

// Appends the numbers of one line's fields to the demo's rows (before its line is recorded),
// checking that its query is the demo's.
void append_row(const std::vector<Field>& fields, const Layout& layout, const LinePlace& where,
                DemoRows& rows) {
  const std::size_t base = rows.values.size();
  rows.values.resize(base + static_cast<std::size_t>(layout.width));
  double* row = rows.values.data() + base;
  for (std::size_t f = 0; f < fields.size(); ++f) {
    const int slot = layout.slot[f];
    if (slot >= 0) row[slot] = number_in(fields[f].text, layout.dialect, layout.names[f], where);
  }
  for (const int f : layout.unnamed_fields) {
    const std::string_view text = fields[static_cast<std::size_t>(f)].text;
    if (skipped_index(static_cast<std::size_t>(f), text, where, rows) || text.empty()) continue;
    throw DataError(where, fmt::format("field {} holds '{}' but its column has no name in the "
                                       "header; name it, or skip it with --ignore-columns all",
                                       f + 1, detail::printable(text)));
  }
  if (layout.stamped()) row[kSlotTime] = stamp_seconds(fields, layout, where);
  if (!rows.lines.empty()) {
    const double* first = rows.values.data();
    for (int d = layout.query_slot; d < layout.width; ++d) {
      if (row[d] != first[d]) {
        throw DataError(where,
                        fmt::format("column s{}: query {} differs from {} on line {} of "
                                    "the same demo; a query is constant within a demo",
                                    d - layout.query_slot, row[d], first[d], rows.lines.front()));
      }
    }
  }
}

/// The layout of a file from its first line, and whether that line is a sample: a file a preset
/// knows without a header (`ros2 topic echo --csv` writes none) starts with a number.
struct Header {
  Layout layout;
  std::size_t line = 0;
  bool is_sample = false;
};

Header read_header(CsvLines& lines, std::string_view& line, std::vector<Field>& fields,
                   const std::string& name, const ReadOptions& options) {
  if (!lines.next(line)) {
    throw DataError(name, fmt::format("no header row; a trajectory CSV starts with a header "
                                      "naming its columns: {}",
                                      kValidColumns));
  }
  const LinePlace where{name, lines.line()};
  const Dialect dialect = dialect_of(line);
  split_fields(line, fields, where, dialect.separator);
  std::vector<std::string> implied;
  double first = 0.0;
  if (!options.columns.presets.empty() &&
      parse_number(fields.front().text, first) == NumberStatus::ok) {
    implied = mapping::implied_header(options.columns, fields.size());
  }
  Header out;
  if (implied.empty()) {
    out = {parse_header(fields, where, options), where.line, false};
  } else {
    std::vector<Field> named;
    for (const std::string& column : implied) named.push_back(Field{column});
    out = {parse_header(named, where, options), where.line, true};
  }
  out.layout.dialect = dialect;
  return out;
}

// The demos of `lines`, each handed to `sink` as soon as its last row is read and it is checked
// (count 0: the number of demos is known only at the end).
void read_csv_lines(CsvLines& lines, const std::string& name, const ReadOptions& options,
                    const DemoSink& sink) {
  std::string_view line;
  std::vector<Field> fields;
  Header header = read_header(lines, line, fields, name, options);
  header.layout.cdmp_written = written_by_cdmp(lines.first_comment());
  const Layout& layout = header.layout;
  const std::size_t header_line = header.line;
  const std::size_t field_count = layout.names.size();
  const bool named = layout.demo_field >= 0;

  std::unordered_set<std::string> finished;  // names of demos already complete
  DemoRows rows;
  std::size_t demos = 0;
  bool started = false;
  detail::DatabaseCheck check(
      options.validation, [&](std::size_t, Member, Eigen::Index row) -> std::string {
        if (row >= 0) return LinePlace{name, rows.lines[static_cast<std::size_t>(row)]};
        if (!named) return name;
        return fmt::format("{}:{}: demo '{}'", name, rows.lines.front(), rows.name);
      });
  auto finish_demo = [&] {
    finished.insert(rows.name);
    Trajectory traj = make_trajectory(rows, layout, options);
    check.add(traj, demos);
    rows.values.clear();
    rows.lines.clear();
    sink(demos++, 0, std::move(traj));
  };

  bool pending = header.is_sample;  // the first line, already in `line`
  while (std::exchange(pending, false) || lines.next(line)) {
    const std::size_t number = lines.line();
    const LinePlace where{name, number};
    split_fields(line, fields, where, layout.dialect.separator);
    if (fields.size() != field_count) {
      throw DataError(where, fmt::format("{} fields, the header (line {}) has {}", fields.size(),
                                         header_line, field_count));
    }
    if (named) {
      const Field& demo = fields[static_cast<std::size_t>(layout.demo_field)];
      const bool same = started && !demo.escaped && demo.text == rows.name;
      if (!same) {
        std::string demo_name = checked_demo_name(demo, where);
        if (!started || demo_name != rows.name) {
          if (started) finish_demo();
          if (finished.count(demo_name)) {
            throw DataError(where, fmt::format("demo '{}' appears again after other demos; the "
                                               "rows of a demo must be contiguous",
                                               demo_name));
          }
          rows.name = std::move(demo_name);
          started = true;
        }
      }
    }
    started = true;
    append_row(fields, layout, where, rows);
    rows.lines.push_back(number);
    ++rows.file_rows;
  }
  if (rows.pandas_index.value_or(false) && options.notes != nullptr) {
    options.notes->pandas_index_rows = rows.file_rows;
  }
  if (!started) {
    throw DataError(LinePlace{name, header_line}, "no samples after the header");
  }
  finish_demo();
}

}  // namespace

Database read_csv(const std::string& text, const std::string& name, const ReadOptions& options) {
  CsvLines lines(text);
  Database db;
  read_csv_lines(lines, name, options, [&db](std::size_t, std::size_t, Trajectory&& demo) {
    db.push_back(std::move(demo));
  });
  return db;
}

DataError line_too_long(const std::string& name, std::size_t line) {
  return DataError(fmt::format("{}:{}", name, line),
                   fmt::format("a line longer than {} MiB: not a CSV text (a file without line "
                               "ends, a device?)",
                               kMaxCsvLineBytes >> 20));
}

void refuse_csv_without_line_end(InputStream& in, const std::string& name) {
  // A line end in the first bytes settles it: a CSV file is not held 16 MiB at a time here.
  constexpr std::size_t kFirstLook = 4096;
  if (in.peek(kFirstLook).find('\n') != std::string_view::npos) return;
  const std::string_view head = in.peek(kMaxCsvLineBytes + 1);
  if (head.size() > kMaxCsvLineBytes && head.find('\n') == std::string_view::npos) {
    throw line_too_long(name, 1);
  }
}

void read_csv_each(InputStream& in, const std::string& name, const ReadOptions& options,
                   const DemoSink& sink) {
  CsvLines lines(in, name);
  read_csv_lines(lines, name, options, sink);
}

namespace {
// The integer of a table's number (a time part): finite, whole and within [low, high].
std::int64_t table_integer(double value, std::int64_t low, std::int64_t high,
                           const std::string& column, const std::string& where) {
  // 2^63 as a double: every double below it converts to an int64 exactly.
  constexpr double kLimit = 9223372036854775808.0;
  if (!(std::abs(value) < kLimit) || value != std::trunc(value) ||
      static_cast<std::int64_t>(value) < low || static_cast<std::int64_t>(value) > high) {
    throw DataError(where, fmt::format("column {}: {} is not an integer in [{}, {}]", column, value,
                                       low, high));
  }
  return static_cast<std::int64_t>(value);
}
}  // namespace

Database read_numeric_table(const NumericTable& table, const std::string& name,
                            const ReadOptions& options) {
  std::vector<Field> header;
  header.reserve(table.names.size());
  for (const std::string& column : table.names) header.push_back(Field{column});
  const Layout layout = parse_header(header, name, options);
  if (layout.demo_field >= 0) {
    throw DataError(name,
                    "a column read as 'demo': the demos of an array are its first "
                    "dimension, not a column");
  }
  const std::size_t width = static_cast<std::size_t>(layout.width);
  Database db;
  db.reserve(table.demos);
  for (std::size_t m = 0; m < table.demos; ++m) {
    DemoRows rows;
    rows.name = table.demo_name(m);
    rows.values.resize(table.samples * width);
    for (std::size_t j = 0; j < table.samples; ++j) {
      double* row = rows.values.data() + j * width;
      for (std::size_t f = 0; f < table.names.size(); ++f) {
        const int slot = layout.slot[f];
        if (slot >= 0) row[slot] = table.value(m, j, f);
      }
      if (layout.stamped()) {
        row[kSlotTime] = seconds_of_stamp(layout, [&](int f, std::int64_t low, std::int64_t high) {
          const auto field = static_cast<std::size_t>(f);
          const std::optional<std::int64_t> exact =
              table.integer ? table.integer(m, j, field) : std::nullopt;
          if (exact && *exact >= low && *exact <= high) return *exact;
          return table_integer(table.value(m, j, field), low, high, table.names[field],
                               table.place(m, static_cast<std::ptrdiff_t>(j)));
        });
      }
      for (int d = layout.query_slot; d < layout.width && j > 0; ++d) {
        if (row[d] != rows.values[static_cast<std::size_t>(d)]) {
          throw DataError(
              table.place(m, static_cast<std::ptrdiff_t>(j)),
              fmt::format("query s{} is {}, {} at sample 0 of the same demo; a query "
                          "is constant within a demo",
                          d - layout.query_slot, row[d], rows.values[static_cast<std::size_t>(d)]));
        }
      }
      rows.lines.push_back(j);
    }
    db.push_back(make_trajectory(rows, layout, options));
  }
  return db;
}

std::string csv_field(const std::string& text) {
  std::string out;
  append_name(out, text);
  return out;
}

namespace {

// What a CSV of `db` holds: checked before any byte is written.
struct CsvPlan {
  bool demo_column = false;
  std::array<bool, kDerivatives.size()> write_group{};  // written when every demo has it
  Eigen::Index query_dims = 0;
  std::size_t columns = 0;
};

void check_demo_names(const Database& db) {
  for (std::size_t i = 0; i < db.size(); ++i) {
    if (db[i].name.empty()) throw DataError("", fmt::format("demo {} has no name", i));
    if (db[i].name.find_first_of("\r\n") != std::string::npos) {
      throw DataError("", fmt::format("demo {}: a name with a line break cannot be written to "
                                      "CSV",
                                      i));
    }
  }
}

CsvPlan plan_csv(const Database& db, const WriteOptions& options) {
  if (db.empty()) throw DataError("", "no demonstrations to write");
  for (std::size_t i = 0; i < db.size(); ++i) check_shapes(db[i], i);
  CsvPlan plan;
  plan.demo_column = db.size() > 1 || !db.front().name.empty();
  if (plan.demo_column) check_demo_names(db);
  // A derivative group is written when every demo has it (a CSV has one set of columns).
  for (std::size_t g = 0; g < kDerivatives.size(); ++g) {
    plan.write_group[g] =
        options.derivatives && std::all_of(db.begin(), db.end(), [&](const Trajectory& traj) {
          return (traj.*kDerivatives[g].values).has_value();
        });
  }
  plan.query_dims = db.front().query.size();
  for (const Trajectory& traj : db) {
    if (traj.query.size() != plan.query_dims) {
      throw DataError("",
                      fmt::format("demo '{}' has a query of dimension {}, demo '{}' of {}; a "
                                  "CSV holds one query dimension for all demos",
                                  traj.name, traj.query.size(), db.front().name, plan.query_dims));
    }
  }
  plan.columns =
      kSlotsFixed + static_cast<std::size_t>(plan.query_dims) + (plan.demo_column ? 1 : 0);
  for (std::size_t g = 0; g < kDerivatives.size(); ++g) plan.columns += plan.write_group[g] ? 3 : 0;
  return plan;
}

// The provenance comment lines and the header line.
void append_csv_head(std::string& out, const CsvPlan& plan, const WriteOptions& options) {
  auto it = std::back_inserter(out);
  for (const std::string& text : options.provenance) {
    std::size_t pos = 0;
    do {
      const std::size_t end = text.find('\n', pos);
      fmt::format_to(it, "# {}\n", text.substr(pos, end == std::string::npos ? end : end - pos));
      pos = end == std::string::npos ? end : end + 1;
    } while (pos != std::string::npos);
  }
  if (plan.demo_column) out += "demo,";
  out +=
      options.quat_order == QuatOrder::xyzw ? "t,px,py,pz,qx,qy,qz,qw" : "t,px,py,pz,qw,qx,qy,qz";
  for (std::size_t g = 0; g < kDerivatives.size(); ++g) {
    if (plan.write_group[g]) fmt::format_to(it, ",{0}x,{0}y,{0}z", kDerivatives[g].prefix);
  }
  for (Eigen::Index d = 0; d < plan.query_dims; ++d) fmt::format_to(it, ",s{}", d);
  out += '\n';
}

// The line of sample j of `traj`.
void append_csv_row(std::string& out, const Trajectory& traj, Eigen::Index j, const CsvPlan& plan,
                    const WriteOptions& options) {
  if (plan.demo_column) {
    append_name(out, traj.name);
    out += ',';
  }
  const std::array<double, 4> q =
      quat_components(traj.qs[static_cast<std::size_t>(j)], options.quat_order);
  const double fixed[kSlotsFixed] = {traj.ts(j), traj.ps(j, 0), traj.ps(j, 1), traj.ps(j, 2),
                                     q[0],       q[1],          q[2],          q[3]};
  for (int k = 0; k < kSlotsFixed; ++k) {
    if (k > 0) out += ',';
    append_number(out, fixed[k]);
  }
  for (std::size_t g = 0; g < kDerivatives.size(); ++g) {
    if (!plan.write_group[g]) continue;
    const MatrixX3& values = *(traj.*kDerivatives[g].values);
    for (int k = 0; k < 3; ++k) {
      out += ',';
      append_number(out, values(j, k));
    }
  }
  for (Eigen::Index d = 0; d < plan.query_dims; ++d) {
    out += ',';
    append_number(out, traj.query(d));
  }
  out += '\n';
}

}  // namespace

std::string format_csv(const Database& db, const WriteOptions& options) {
  const CsvPlan plan = plan_csv(db, options);
  std::size_t rows = 0;
  std::size_t names = 0;  // a quoted name doubles its quotes at most
  for (const Trajectory& traj : db) {
    rows += static_cast<std::size_t>(traj.size());
    if (plan.demo_column)
      names += static_cast<std::size_t>(traj.size()) * (2 * traj.name.size() + 3);
  }
  std::string out;
  // At most 24 characters and a separator a number: the text never grows by copying. Pages that
  // stay unused are never touched.
  out.reserve(rows * plan.columns * 25 + names + 4096);
  append_csv_head(out, plan, options);
  for (const Trajectory& traj : db) {
    for (Eigen::Index j = 0; j < traj.size(); ++j) append_csv_row(out, traj, j, plan, options);
  }
  return out;
}

void write_csv(std::ostream& stream, const Database& db, const WriteOptions& options) {
  // In pieces of about 64 KiB through one buffer: the memory is a piece's, not the file's, and
  // its pages are touched once however long the output.
  constexpr std::size_t kPiece = std::size_t{1} << 16;
  const CsvPlan plan = plan_csv(db, options);
  std::string out;
  out.reserve(2 * kPiece);
  append_csv_head(out, plan, options);
  const auto flush = [&] {
    stream.write(out.data(), static_cast<std::streamsize>(out.size()));
    out.clear();
  };
  for (const Trajectory& traj : db) {
    for (Eigen::Index j = 0; j < traj.size(); ++j) {
      append_csv_row(out, traj, j, plan, options);
      if (out.size() >= kPiece) flush();
    }
  }
  flush();
}

namespace {

// The key columns a query table may have (man/cdmp-formats.5): `demo` names the demonstration a
// row gives the query of, `name` the query a row asks for; either is accepted for both uses.
bool is_key_column(const std::string& column) { return column == "demo" || column == "name"; }

// The header of a query table: its key column (-1 for none) and the query columns.
int read_query_header(const std::vector<Field>& fields, const std::string& place,
                      QueryTable& table) {
  int key_field = -1;
  for (std::size_t f = 0; f < fields.size(); ++f) {
    std::string column = field_string(fields[f]);
    if (column.empty())
      throw DataError(place, fmt::format("field {} of the header is empty", f + 1));
    if (is_key_column(column)) {
      if (key_field >= 0) {
        throw DataError(place,
                        fmt::format("columns '{}' and '{}': a query table has one key "
                                    "column, 'demo' or 'name'",
                                    detail::printable(table.key), detail::printable(column)));
      }
      key_field = static_cast<int>(f);
      table.key = std::move(column);
      continue;
    }
    if (std::find(table.columns.begin(), table.columns.end(), column) != table.columns.end()) {
      throw DataError(place, fmt::format("column '{}' appears twice", detail::printable(column)));
    }
    table.columns.push_back(std::move(column));
  }
  return key_field;
}

}  // namespace

const QueryRow* QueryTable::find(const std::string& name) const {
  const auto it = by_name.find(name);
  return it == by_name.end() ? nullptr : &rows[it->second];
}

namespace {
// The header of a small CSV file (a query table, a manifest) into `fields`, and the file's
// dialect; returns its place. `missing` says what the file starts with, for a file without a
// header.
std::string read_small_header(CsvLines& lines, std::vector<Field>& fields, const std::string& name,
                              const char* missing, Dialect& dialect) {
  std::string_view line;
  if (!lines.next(line)) throw DataError(name, fmt::format("no header row; {}", missing));
  const LinePlace where{name, lines.line()};
  dialect = dialect_of(line);
  split_fields(line, fields, where, dialect.separator);
  return where;
}
}  // namespace

QueryTable read_query_table(const std::string& path, QueryKey key) {
  const std::string name = display_name(path);
  InputStream in(path);  // read as it streams: a device without line ends is refused
  CsvLines lines(in, name);
  std::string_view line;
  std::vector<Field> fields;
  Dialect dialect;
  const std::string header_place = read_small_header(
      lines, fields, name,
      "a query table starts with a header 'demo,<query dimension names...>' (or 'name,...')",
      dialect);
  QueryTable table;
  const int key_field = read_query_header(fields, header_place, table);
  if (key_field < 0 && key == QueryKey::required) {
    throw DataError(header_place, "missing column 'demo' (or 'name')");
  }
  if (table.columns.empty()) {
    throw DataError(header_place, "no query columns; expected 'demo,<query dimension names...>'");
  }
  const std::size_t width = table.columns.size() + (key_field >= 0 ? 1 : 0);
  while (lines.next(line)) {
    const LinePlace where{name, lines.line()};
    split_fields(line, fields, where, dialect.separator);
    if (fields.size() != width) {
      throw DataError(where, fmt::format("{} fields, the header has {}", fields.size(), width));
    }
    QueryRow row;
    row.line = lines.line();
    row.query.resize(static_cast<Eigen::Index>(table.columns.size()));
    Eigen::Index d = 0;
    for (std::size_t f = 0; f < fields.size(); ++f) {
      if (static_cast<int>(f) == key_field) {
        row.name = field_string(fields[f]);
        continue;
      }
      row.query(d) =
          number_in(fields[f].text, dialect, table.columns[static_cast<std::size_t>(d)], where);
      ++d;
    }
    if (key_field >= 0) {
      if (row.name.empty()) {
        throw DataError(where, fmt::format("column {}: empty {}", table.key,
                                           table.key == "demo" ? "demo name" : "name"));
      }
      const auto [it, inserted] = table.by_name.emplace(row.name, table.rows.size());
      if (!inserted) {
        throw DataError(where,
                        fmt::format("{} '{}' already has a query on line {}", table.key,
                                    detail::printable(row.name), table.rows[it->second].line));
      }
    }
    table.rows.push_back(std::move(row));
  }
  if (table.rows.empty()) throw DataError(header_place, "no rows after the header");
  return table;
}

namespace {

// The columns of a manifest's header: file, name (or -1) and the query columns s0, s1, ...
struct ManifestHeader {
  int file = -1;
  int name = -1;
  std::vector<int> query;  // field of s0, s1, ...
};

ManifestHeader read_manifest_header(const std::vector<Field>& fields, const std::string& place) {
  ManifestHeader header;
  std::vector<int> query(fields.size(), -1);
  std::size_t dims = 0;
  for (std::size_t f = 0; f < fields.size(); ++f) {
    const std::string column = field_string(fields[f]);
    const auto kind = classify(column);
    // s<k> with k beyond the header's fields leaves a gap: refused before it indexes anything.
    const bool is_query =
        kind && kind->role == Role::query && static_cast<std::size_t>(kind->index) < fields.size();
    int* slot = column == "file"   ? &header.file
                : column == "name" ? &header.name
                : is_query         ? &query[static_cast<std::size_t>(kind->index)]
                                   : nullptr;
    if (slot == nullptr) {
      throw DataError(place, fmt::format("unknown column '{}'; a manifest has the columns file, "
                                         "name (optional) and s0, s1, ... (optional)",
                                         detail::printable(column)));
    }
    if (*slot >= 0) {
      throw DataError(place, fmt::format("column '{}' appears twice", detail::printable(column)));
    }
    *slot = static_cast<int>(f);
    if (is_query) dims = std::max(dims, static_cast<std::size_t>(kind->index) + 1);
  }
  if (header.file < 0) throw DataError(place, "missing column 'file'");
  for (std::size_t d = 0; d < dims; ++d) {
    if (query[d] < 0)
      throw DataError(
          place, fmt::format("query columns must be s0, s1, ... without gaps; s{} is missing", d));
    header.query.push_back(query[d]);
  }
  return header;
}

// A manifest's path `file`, relative to the manifest's folder unless absolute.
std::string manifest_path(const std::string& manifest, const std::string& file) {
  const std::filesystem::path path(file);
  if (path.is_absolute() || manifest == "-") return file;
  return (std::filesystem::path(manifest).parent_path() / path).string();
}

}  // namespace

std::vector<InputFile> read_manifest(const std::string& path) {
  const std::string name = display_name(path);
  InputStream in(path);  // read as it streams: a device without line ends is refused
  CsvLines lines(in, name);
  std::string_view line;
  std::vector<Field> fields;
  Dialect dialect;
  const std::string header_place = read_small_header(
      lines, fields, name, "a manifest starts with a header 'file,name,s0,...'", dialect);
  const ManifestHeader header = read_manifest_header(fields, header_place);
  std::vector<InputFile> inputs;
  while (lines.next(line)) {
    const LinePlace where{name, lines.line()};
    split_fields(line, fields, where, dialect.separator);
    if (fields.size() != header.query.size() + 1 + (header.name >= 0 ? 1 : 0)) {
      throw DataError(where, "another number of fields than the header");
    }
    InputFile input;
    input.place = where;
    const std::string file = field_string(fields[static_cast<std::size_t>(header.file)]);
    if (file.empty()) throw DataError(where, "column file: empty file name");
    input.path = manifest_path(path, file);
    if (header.name >= 0) {
      input.name = checked_demo_name(fields[static_cast<std::size_t>(header.name)], where);
    }
    input.query.resize(static_cast<Eigen::Index>(header.query.size()));
    for (std::size_t d = 0; d < header.query.size(); ++d) {
      input.query(static_cast<Eigen::Index>(d)) =
          number_in(fields[static_cast<std::size_t>(header.query[d])].text, dialect,
                    fmt::format("s{}", d), where);
    }
    inputs.push_back(std::move(input));
  }
  if (inputs.empty()) throw DataError(header_place, "no files after the header");
  return inputs;
}

std::string format_query_table(const Database& db, const std::vector<std::string>& columns,
                               const std::vector<std::string>& provenance) {
  std::string text;
  for (const std::string& line : provenance) text += "# " + line + "\n";
  text += "demo";
  for (const std::string& c : columns) text += "," + csv_field(c);
  text += "\n";
  for (const Trajectory& demo : db) {
    append_name(text, demo.name);
    for (Eigen::Index d = 0; d < demo.query.size(); ++d) {
      text += ',';
      append_number(text, demo.query(d));
    }
    text += "\n";
  }
  return text;
}

}  // namespace cdmp::io
