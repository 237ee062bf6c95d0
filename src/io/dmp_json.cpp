#include "cdmp/io/dmp_json.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "cdmp/detail/printable.hpp"
#include "cdmp/error.hpp"
#include "cdmp/io/file.hpp"
#include "cdmp/io/trajectory_io.hpp"
#include "input_stream.hpp"
#include "names.hpp"

namespace cdmp::io {

namespace {

using Json = nlohmann::ordered_json;

// A quaternion read from a file may be off unit norm by this much (hand-edited, printed with
// few digits); beyond it the file is wrong. The trajectory readers use the same tolerance.
constexpr double kUnitNormTolerance = 1e-6;
// Quaternions within this of unit norm are kept as written, so that a file written by
// format_dmp_json (norm error ~1e-16) reads back bit for bit; others are renormalized.
constexpr double kKeepAsWrittenBelow = 1e-14;

// ---------------------------------------------------------------------------------------------
// Writing

void require_finite(double value, const std::string& what) {
  if (!std::isfinite(value)) {
    throw NumericalError(fmt::format("cannot write DMP file: {} is {}", what, value));
  }
}

Json number_array(const Eigen::Ref<const Eigen::VectorXd>& values, const std::string& what) {
  Json out = Json::array();
  for (Eigen::Index i = 0; i < values.size(); ++i) {
    require_finite(values(i), fmt::format("{}[{}]", what, i));
    out.push_back(values(i));
  }
  return out;
}

Json matrix_rows(const MatrixX3& m, const std::string& what) {
  Json out = Json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    out.push_back(number_array(m.row(i).transpose(), fmt::format("{}[{}]", what, i)));
  }
  return out;
}

Json dmp_to_json(const CartesianDmp& dmp) {
  const std::string who = fmt::format("DMP \"{}\"", detail::printable(dmp.name));
  const int n = dmp.basis.size();
  if (dmp.basis.widths().size() != n || dmp.weights_p.rows() != n || dmp.weights_o.rows() != n) {
    throw DataError("", fmt::format("{}: {} centers, {} widths, {} x 3 position weights and {} x "
                                    "3 orientation weights do not agree",
                                    who, n, dmp.basis.widths().size(), dmp.weights_p.rows(),
                                    dmp.weights_o.rows()));
  }
  const auto scalar = [&](double value, const char* key) {
    require_finite(value, fmt::format("{} {}", who, key));
    return value;
  };
  Json j;
  j["name"] = dmp.name;
  j["query"] = number_array(dmp.query, who + " query");
  j["formulation"] = std::string(formulation_name(dmp.formulation));
  j["alpha_z"] = scalar(dmp.constants.alpha_z, "alpha_z");
  j["beta_z"] = scalar(dmp.constants.beta_z, "beta_z");
  j["alpha_x"] = scalar(dmp.constants.alpha_x, "alpha_x");
  j["N"] = n;
  j["centers"] = number_array(dmp.basis.centers(), who + " centers");
  j["widths"] = number_array(dmp.basis.widths(), who + " widths");
  j["tau"] = scalar(dmp.tau, "tau");
  j["p0"] = number_array(dmp.p0, who + " p0");
  j["v0"] = number_array(dmp.v0, who + " v0");
  j["goal_p"] = number_array(dmp.goal_p, who + " goal_p");
  j["q0_wxyz"] = number_array(to_wxyz(dmp.q0), who + " q0");
  j["omega0_world"] = number_array(dmp.omega0_world, who + " omega0_world");
  j["goal_o_wxyz"] = number_array(to_wxyz(dmp.goal_o), who + " goal_o");
  j["weights_p"] = matrix_rows(dmp.weights_p, who + " weights_p");
  j["weights_o"] = matrix_rows(dmp.weights_o, who + " weights_o");
  return j;
}

bool is_scalar_array(const Json& j) {
  return j.is_array() &&
         std::all_of(j.begin(), j.end(), [](const Json& e) { return e.is_primitive(); });
}

// A compact layout: arrays of numbers on one line (a weight row, a start position), everything
// else one member per line. Scalars use the library's dump, whose doubles round-trip exactly.
void emit(const Json& j, int indent, std::string& out) {
  const std::string pad(static_cast<std::size_t>(indent + 2), ' ');
  if (j.is_object() && !j.empty()) {
    out += "{\n";
    bool first = true;
    for (const auto& [key, value] : j.items()) {
      if (!first) out += ",\n";
      first = false;
      out += pad + Json(key).dump() + ": ";
      emit(value, indent + 2, out);
    }
    out += "\n" + std::string(static_cast<std::size_t>(indent), ' ') + "}";
  } else if (j.is_array() && !j.empty() && !is_scalar_array(j)) {
    out += "[\n";
    for (std::size_t i = 0; i < j.size(); ++i) {
      if (i) out += ",\n";
      out += pad;
      emit(j[i], indent + 2, out);
    }
    out += "\n" + std::string(static_cast<std::size_t>(indent), ' ') + "]";
  } else if (j.is_array()) {
    out += "[";
    for (std::size_t i = 0; i < j.size(); ++i) {
      if (i) out += ", ";
      out += j[i].dump();
    }
    out += "]";
  } else {
    out += j.dump();
  }
}

// ---------------------------------------------------------------------------------------------
// Reading

// RFC 6901: "~" and "/" in a key are escaped as "~0" and "~1".
std::string pointer_token(const std::string& key) {
  std::string out;
  for (char c : key) {
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out += c;
    }
  }
  return out;
}

std::string describe(const Json& j) {
  switch (j.type()) {
    case Json::value_t::null:
      return "null";
    case Json::value_t::boolean:
      return j.get<bool>() ? "true" : "false";
    case Json::value_t::string:
      return "a string";
    case Json::value_t::array:
      return fmt::format("an array of {} element{}", j.size(), j.size() == 1 ? "" : "s");
    case Json::value_t::object:
      return "an object";
    case Json::value_t::number_integer:
    case Json::value_t::number_unsigned:
    case Json::value_t::number_float:
      return fmt::format("the number {}", j.dump());
    default:
      return "a binary value";
  }
}

// Finds a key that appears twice in one object, which nlohmann's parser would silently resolve
// to the last value. Tracks the path through parse events to name the key by its JSON pointer.
class DuplicateKeyFinder {
 public:
  bool operator()(int /*depth*/, nlohmann::json::parse_event_t event, Json& parsed) {
    using Event = nlohmann::json::parse_event_t;
    switch (event) {
      case Event::object_start:
        frames_.push_back(Frame{false, {}, {}, 0});
        break;
      case Event::array_start:
        frames_.push_back(Frame{true, {}, {}, 0});
        break;
      case Event::key: {
        Frame& top = frames_.back();
        top.key = parsed.get<std::string>();
        if (!top.keys.insert(top.key).second && !duplicate_) duplicate_ = pointer();
        break;
      }
      case Event::value:
        element_done();
        break;
      case Event::object_end:
      case Event::array_end:
        frames_.pop_back();
        element_done();
        break;
    }
    return true;
  }
  const std::optional<std::string>& duplicate() const { return duplicate_; }

 private:
  struct Frame {
    bool is_array;
    std::set<std::string> keys;
    std::string key;
    std::size_t index;
  };
  void element_done() {
    if (!frames_.empty() && frames_.back().is_array) ++frames_.back().index;
  }
  std::string pointer() const {
    std::string out;
    for (const Frame& f : frames_) {
      out += "/" + (f.is_array ? std::to_string(f.index) : pointer_token(f.key));
    }
    return out;
  }
  std::vector<Frame> frames_;
  std::optional<std::string> duplicate_;
};

// Reads values out of a parsed document, naming the place of every error as file:/pointer.
class Reader {
 public:
  explicit Reader(std::string name) : name_(std::move(name)) {}

  [[noreturn]] void fail(const std::string& pointer, const std::string& what) const {
    throw DataError(name_ + ":" + (pointer.empty() ? "/" : pointer), what);
  }

  // Every key of `obj` must be in `required` or `optional`, and every required key present.
  void check_keys(const Json& obj, const std::string& pointer,
                  const std::vector<std::string>& required,
                  const std::vector<std::string>& optional = {}) const {
    if (!obj.is_object()) fail(pointer, "expected an object, found " + describe(obj));
    for (const auto& [key, value] : obj.items()) {
      const bool known = std::find(required.begin(), required.end(), key) != required.end() ||
                         std::find(optional.begin(), optional.end(), key) != optional.end();
      if (!known) {
        std::vector<std::string> all = required;
        all.insert(all.end(), optional.begin(), optional.end());
        fail(pointer + "/" + pointer_token(key),
             fmt::format("unknown key \"{}\" (expected {})", detail::printable(key),
                         fmt::join(all, ", ")));
      }
    }
    for (const std::string& key : required) {
      if (!obj.contains(key)) fail(pointer, fmt::format("missing key \"{}\"", key));
    }
  }

  double number(const Json& j, const std::string& pointer) const {
    if (!j.is_number()) fail(pointer, "expected a number, found " + describe(j));
    const double value = j.get<double>();
    if (!std::isfinite(value)) fail(pointer, "expected a finite number, found " + j.dump());
    return value;
  }

  double positive(const Json& j, const std::string& pointer) const {
    const double value = number(j, pointer);
    if (!(value > 0.0)) fail(pointer, fmt::format("expected a positive number, found {}", value));
    return value;
  }

  std::string string(const Json& j, const std::string& pointer) const {
    if (!j.is_string()) fail(pointer, "expected a string, found " + describe(j));
    return j.get<std::string>();
  }

  void expect_string(const Json& j, const std::string& pointer, const std::string& want) const {
    const std::string got = string(j, pointer);
    if (got != want) {
      fail(pointer, fmt::format("expected \"{}\", found \"{}\"", want, detail::printable(got)));
    }
  }

  // One of the names of kFormulations.
  Formulation formulation(const Json& j, const std::string& pointer) const {
    const std::string got = string(j, pointer);
    if (const std::optional<Formulation> known = formulation_from_name(got)) return *known;
    std::string names;
    for (const FormulationName& entry : kFormulations) {
      names += fmt::format("{}\"{}\"", names.empty() ? "" : ", ", entry.name);
    }
    fail(pointer, fmt::format("expected one of {}, found \"{}\"", names, detail::printable(got)));
  }

  // An array of numbers; `size` < 0 accepts any length.
  Eigen::VectorXd numbers(const Json& j, const std::string& pointer, int size) const {
    const bool shape_ok = j.is_array() && (size < 0 || j.size() == static_cast<std::size_t>(size));
    const std::string expected =
        size < 0 ? std::string("an array of numbers") : fmt::format("an array of {} numbers", size);
    if (!shape_ok) fail(pointer, fmt::format("expected {}, found {}", expected, describe(j)));
    Eigen::VectorXd out(static_cast<Eigen::Index>(j.size()));
    for (std::size_t i = 0; i < j.size(); ++i) {
      if (!j[i].is_number())
        fail(pointer,
             fmt::format("expected {}, found {} at index {}", expected, describe(j[i]), i));
      out(static_cast<Eigen::Index>(i)) = number(j[i], pointer + "/" + std::to_string(i));
    }
    return out;
  }

  Eigen::Vector3d vec3(const Json& j, const std::string& pointer) const {
    return numbers(j, pointer, 3);
  }

  Quat unit_quaternion(const Json& j, const std::string& pointer) const {
    const Eigen::Vector4d wxyz = numbers(j, pointer, 4);
    const double norm = wxyz.norm();
    if (!(std::abs(norm - 1.0) <= kUnitNormTolerance)) {
      fail(pointer,
           fmt::format("quaternion norm {} is not 1 (tolerance {})", norm, kUnitNormTolerance));
    }
    const Quat q = quat_from_wxyz(wxyz);
    return std::abs(norm - 1.0) <= kKeepAsWrittenBelow ? q : q.normalized();
  }

  MatrixX3 rows3(const Json& j, const std::string& pointer, int rows) const {
    if (!j.is_array() || j.size() != static_cast<std::size_t>(rows)) {
      fail(pointer, fmt::format("expected an array of N = {} rows of 3 numbers, found {}", rows,
                                describe(j)));
    }
    MatrixX3 out(rows, 3);
    for (int i = 0; i < rows; ++i) {
      out.row(i) = vec3(j[static_cast<std::size_t>(i)], pointer + "/" + std::to_string(i));
    }
    return out;
  }

 private:
  std::string name_;
};

CartesianDmp dmp_from_json(const Reader& r, const Json& j, const std::string& ptr) {
  r.check_keys(
      j, ptr,
      {"name", "query", "alpha_z", "beta_z", "alpha_x", "N", "centers", "widths", "tau", "p0", "v0",
       "goal_p", "q0_wxyz", "omega0_world", "goal_o_wxyz", "weights_p", "weights_o"},
      {"formulation", "fit"});
  CartesianDmp dmp;
  dmp.name = r.string(j["name"], ptr + "/name");
  if (!dmp.name.empty() && !is_demo_name(dmp.name)) {  // a DMP is named by its demo or query
    r.fail(ptr + "/name", fmt::format("expected a name ({}), found \"{}\"", kDemoNameRule,
                                      detail::printable(dmp.name)));
  }
  dmp.query = r.numbers(j["query"], ptr + "/query", -1);
  if (j.contains("formulation"))
    dmp.formulation = r.formulation(j["formulation"], ptr + "/formulation");
  dmp.constants.alpha_z = r.positive(j["alpha_z"], ptr + "/alpha_z");
  dmp.constants.beta_z = r.positive(j["beta_z"], ptr + "/beta_z");
  dmp.constants.alpha_x = r.positive(j["alpha_x"], ptr + "/alpha_x");
  const Json& jn = j["N"];
  if (!jn.is_number_integer() || jn.get<long long>() < 2 || jn.get<long long>() > 1000000) {
    r.fail(ptr + "/N", "expected an integer number of basis functions >= 2, found " + describe(jn));
  }
  const int n = jn.get<int>();
  Eigen::VectorXd centers = r.numbers(j["centers"], ptr + "/centers", n);
  Eigen::VectorXd widths = r.numbers(j["widths"], ptr + "/widths", n);
  for (int i = 0; i < n; ++i)
    r.positive(j["widths"][static_cast<std::size_t>(i)], ptr + "/widths/" + std::to_string(i));
  try {
    dmp.basis = Basis(std::move(centers), std::move(widths));
  } catch (const DataError& e) {
    r.fail(ptr + "/centers", e.what());
  }
  dmp.tau = r.positive(j["tau"], ptr + "/tau");
  dmp.p0 = r.vec3(j["p0"], ptr + "/p0");
  dmp.v0 = r.vec3(j["v0"], ptr + "/v0");
  dmp.goal_p = r.vec3(j["goal_p"], ptr + "/goal_p");
  dmp.q0 = r.unit_quaternion(j["q0_wxyz"], ptr + "/q0_wxyz");
  dmp.omega0_world = r.vec3(j["omega0_world"], ptr + "/omega0_world");
  dmp.goal_o = r.unit_quaternion(j["goal_o_wxyz"], ptr + "/goal_o_wxyz");
  dmp.weights_p = r.rows3(j["weights_p"], ptr + "/weights_p", n);
  dmp.weights_o = r.rows3(j["weights_o"], ptr + "/weights_o", n);
  return dmp;
}

DmpSettings settings_from_json(const Reader& r, const Json& s, const std::string& sptr) {
  DmpSettings settings;
  if (!s.is_object()) r.fail(sptr, "expected an object, found " + describe(s));
  for (const auto& [key, value] : s.items()) {
    const std::string vptr = sptr + "/" + pointer_token(key);
    if (value.is_boolean()) {
      settings[key] = value.get<bool>();
    } else if (value.is_string()) {
      settings[key] = value.get<std::string>();
    } else if (value.is_number_integer() &&
               !(value.is_number_unsigned() &&
                 value.get<std::uint64_t>() >
                     static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))) {
      settings[key] = value.get<std::int64_t>();
    } else if (value.is_number()) {
      settings[key] = r.number(value, vptr);
    } else {
      r.fail(vptr, "expected a number, string or boolean, found " + describe(value));
    }
  }
  return settings;
}

DmpProvenance provenance_from_json(const Reader& r, const Json& j, const std::string& ptr) {
  r.check_keys(j, ptr, {"tool", "version", "command_line"}, {"settings"});
  DmpProvenance p;
  p.tool = r.string(j["tool"], ptr + "/tool");
  p.version = r.string(j["version"], ptr + "/version");
  p.command_line = r.string(j["command_line"], ptr + "/command_line");
  if (j.contains("settings")) p.settings = settings_from_json(r, j["settings"], ptr + "/settings");
  return p;
}

Json settings_to_json(const DmpSettings& settings) {
  Json out = Json::object();
  for (const auto& [key, value] : settings) {
    std::visit([&, k = key](const auto& v) { out[k] = v; }, value);
    if (const double* d = std::get_if<double>(&value)) {
      require_finite(*d, "provenance setting " + key);
    }
  }
  return out;
}

// "new.json:3" from a parse error at byte `byte` (1-based, as nlohmann counts).
std::string line_of(const std::string& text, std::size_t byte) {
  const std::size_t end = std::min(text.size(), byte > 0 ? byte - 1 : 0);
  return std::to_string(1 + std::count(text.begin(), text.begin() + static_cast<long>(end), '\n'));
}

}  // namespace

// Indentation of a DMP object inside "dmps" (emit's layout: members of the top object at 2,
// elements of its arrays at 4).
constexpr int kEntryIndent = 4;

std::string format_dmp_entry(const CartesianDmp& dmp, const DmpSettings* fit) {
  std::string out;
  Json j = dmp_to_json(dmp);
  if (fit != nullptr && !fit->empty()) j["fit"] = settings_to_json(*fit);
  emit(j, kEntryIndent, out);
  return out;
}

DmpJsonWriter::DmpJsonWriter(const std::optional<DmpProvenance>& provenance) {
  Json j;
  j["format"] = kDmpFormatName;
  j["version"] = kDmpFormatVersion;
  j["quaternion_order"] = "wxyz";
  j["omega_frame"] = "world";
  if (provenance) {
    const DmpProvenance& p = *provenance;
    Json jp;
    jp["tool"] = p.tool;
    jp["version"] = p.version;
    jp["command_line"] = p.command_line;
    if (!p.settings.empty()) jp["settings"] = settings_to_json(p.settings);
    j["provenance"] = jp;
  }
  // emit()'s layout of the whole object, with "dmps" (the last member) made of the entries: "[]"
  // when there are none, else one element per line at kEntryIndent.
  head_ = "{\n";
  for (const auto& [key, value] : j.items()) {
    head_ += "  " + Json(key).dump() + ": ";
    emit(value, 2, head_);
    head_ += ",\n";
  }
  head_ += "  \"dmps\": ";
}

void DmpJsonWriter::begin(std::ostream& out) const { out << head_; }

void DmpJsonWriter::add(std::ostream& out, const std::string& name, const std::string& entry) {
  if (!names_.insert(name).second && !duplicate_) duplicate_ = name;
  out << (count_ == 0 ? "[\n" : ",\n") << std::string(kEntryIndent, ' ') << entry;
  ++count_;
}

void DmpJsonWriter::finish(std::ostream& out) const {
  if (duplicate_) {
    throw DataError("",
                    fmt::format("two DMPs are named \"{}\"; names must be unique", *duplicate_));
  }
  out << (count_ == 0 ? "[]" : "\n  ]") << "\n}\n";
}

std::string format_dmp_json(const DmpFile& file) {
  DmpJsonWriter writer(file.provenance);
  std::ostringstream out;
  writer.begin(out);
  for (std::size_t i = 0; i < file.dmps.size(); ++i) {
    const DmpSettings* fit = i < file.fits.size() ? &file.fits[i] : nullptr;
    writer.add(out, file.dmps[i].name, format_dmp_entry(file.dmps[i], fit));
  }
  writer.finish(out);
  return out.str();
}

void write_dmp_json(const std::string& path, const DmpFile& file) {
  write_file_atomically(path, format_dmp_json(file));
}

DmpFile parse_dmp_json(const std::string& text, const std::string& name) {
  if (text.find_first_not_of(" \t\r\n") == std::string::npos) {
    throw DataError(name, "empty input; expected a DMP parameter file (JSON)");
  }
  if (detect_format(text) == TrajectoryFormat::hdf5) {
    throw DataError(name, "an HDF5 file, not a DMP parameter file (JSON)");
  }
  // nlohmann-json skips a UTF-8 byte-order mark itself; this first look must too.
  const std::string_view body = without_utf8_bom(text);
  const std::size_t start = body.find_first_not_of(" \t\r\n");
  const char first = start == std::string_view::npos ? '\0' : body[start];
  if (first != '{' && first != '[') {
    throw DataError(name + ":1",
                    "not JSON; a DMP parameter file is a JSON object (a trajectory "
                    "file given in its place?)");
  }
  DuplicateKeyFinder duplicates;
  Json j;
  try {
    j = Json::parse(text, std::ref(duplicates));
  } catch (const nlohmann::json::parse_error& e) {
    // e.what() is "[json.exception.parse_error.101] parse error at line L, column C: why".
    std::string why = e.what();
    const auto colon = why.find(": ", why.find("column"));
    if (colon != std::string::npos) why = why.substr(colon + 2);
    throw DataError(name + ":" + line_of(text, e.byte), "invalid JSON: " + why);
  } catch (const nlohmann::json::out_of_range& e) {
    // A number too large for a double ("1e999"); the message quotes it, which finds its line.
    std::string why = e.what();
    why = why.substr(why.find(' ') + 1);
    const auto open = why.find('\'');
    const auto close = why.rfind('\'');
    const std::size_t at = open < close ? text.find(why.substr(open + 1, close - open - 1)) : 0;
    throw DataError(name + ":" + line_of(text, at == std::string::npos ? 0 : at + 1),
                    "invalid JSON: " + why);
  }
  if (duplicates.duplicate()) {
    throw DataError(name + ":" + *duplicates.duplicate(), "key appears twice in one object");
  }
  const Reader r(name);
  if (!j.is_object()) r.fail("", "expected a JSON object, found " + describe(j));
  // The format and version first: a newer file may legitimately have keys this one lacks.
  if (!j.contains("format")) r.fail("", "missing key \"format\" (not a cdmp DMP file?)");
  r.expect_string(j["format"], "/format", kDmpFormatName);
  if (!j.contains("version")) r.fail("", "missing key \"version\"");
  const Json& jv = j["version"];
  if (!jv.is_number_integer() || jv.get<long long>() < 1) {
    r.fail("/version", "expected a positive integer, found " + describe(jv));
  }
  if (jv.get<long long>() > kDmpFormatVersion) {
    r.fail("/version", fmt::format("version {} is newer than the newest this program reads ({})",
                                   jv.dump(), kDmpFormatVersion));
  }
  r.check_keys(j, "", {"format", "version", "quaternion_order", "omega_frame", "dmps"},
               {"provenance"});
  r.expect_string(j["quaternion_order"], "/quaternion_order", "wxyz");
  r.expect_string(j["omega_frame"], "/omega_frame", "world");
  DmpFile file;
  if (j.contains("provenance"))
    file.provenance = provenance_from_json(r, j["provenance"], "/provenance");
  const Json& jd = j["dmps"];
  if (!jd.is_array() || jd.empty()) {
    r.fail("/dmps", "expected a non-empty array of DMPs, found " + describe(jd));
  }
  std::set<std::string> names;
  for (std::size_t i = 0; i < jd.size(); ++i) {
    const std::string ptr = "/dmps/" + std::to_string(i);
    file.dmps.push_back(dmp_from_json(r, jd[i], ptr));
    file.fits.push_back(jd[i].contains("fit") ? settings_from_json(r, jd[i]["fit"], ptr + "/fit")
                                              : DmpSettings{});
    if (!names.insert(file.dmps.back().name).second) {
      r.fail(ptr + "/name", fmt::format("a second DMP named \"{}\"; names must be unique",
                                        detail::printable(file.dmps.back().name)));
    }
  }
  return file;
}

DmpFile read_dmp_json(const std::string& path) {
  InputStream in(path);
  // A DMP file is a JSON object: an input whose first bytes are not one (binary junk, a device
  // such as /dev/zero, which has no end) is refused from them instead of read to its end.
  constexpr std::size_t kHead = 4096;
  const std::string_view head = without_utf8_bom(in.peek(kHead));
  const std::size_t first = head.find_first_not_of(" \t\r\n");
  if (first != std::string_view::npos && head[first] != '{') {
    return parse_dmp_json(std::string(head), display_name(path));
  }
  std::string text;
  text.reserve(in.size_hint());
  for (std::string_view chunk = in.read(); !chunk.empty(); chunk = in.read()) text.append(chunk);
  return parse_dmp_json(text, display_name(path));
}

const CartesianDmp& find_dmp(const DmpFile& file, const std::string& name,
                             const std::string& file_name) {
  std::vector<std::string> names;
  for (const CartesianDmp& dmp : file.dmps) {
    if (dmp.name == name) return dmp;
    names.push_back(dmp.name);
  }
  throw UsageError(fmt::format("{}: no DMP named \"{}\" (the file has {})", file_name,
                               detail::printable(name), name_list(names)));
}

}  // namespace cdmp::io
