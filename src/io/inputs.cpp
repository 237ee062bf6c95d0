// Several trajectory files read as one database, and the manifest that lists them with their
// names and queries (cdmp/io/trajectory_io.hpp, InputFile; man/cdmp-formats.5, "MANY FILES").
#include <fmt/format.h>
#include <sys/stat.h>

#include <filesystem>
#include <map>
#include <utility>

#include "cdmp/detail/printable.hpp"
#include "cdmp/error.hpp"
#include "cdmp/io/file.hpp"
#include "cdmp/io/trajectory_io.hpp"
#include "input_stream.hpp"
#include "layouts.hpp"
#include "names.hpp"

namespace cdmp::io {

namespace {

// Where an input was given, for messages: its manifest row, or the file itself.
std::string place_of(const InputFile& input) {
  return input.place.empty() ? display_name(input.path) : input.place;
}

// The name a file's only demo takes when nothing names it: the file name's stem, which must be a
// demo name as every reader takes it back.
std::string stem_of(const std::string& path) {
  if (path == "-") return "stdin";
  // A folder (a ROS 2 recording's) given as "rec/" is named as "rec" is.
  const std::size_t end = path.find_last_not_of('/');
  const std::string file = end == std::string::npos ? path : path.substr(0, end + 1);
  std::string stem = std::filesystem::path(file).stem().string();
  if (!is_demo_name(stem)) {
    throw DataError(display_name(path),
                    fmt::format("the file name's stem '{}', the name of its demo, is not a demo "
                                "name ({}); name the demo with --name or in a --manifest",
                                detail::printable(stem), kDemoNameRule));
  }
  return stem;
}

// The name and the query that `input` gives its demos, checked: a name or a query is for a file
// of one demo.
void apply(const InputFile& input, bool several, Database& db) {
  const bool names = !input.name.empty();
  const bool queries = input.query.size() > 0;
  if ((names || queries) && db.size() != 1) {
    const std::string what = names ? (input.place.empty() ? "--name" : "a name") : "a query";
    const std::string file =
        input.place.empty() ? std::string() : display_name(input.path) + " ";  // the row's file
    throw DataError(place_of(input), fmt::format("{}holds {} demos; {} is for a file of one demo",
                                                 file, db.size(), what));
  }
  if (names && !is_demo_name(input.name)) {  // a manifest's names are checked as it is read
    throw UsageError(fmt::format("--name '{}' is not a demo name ({})",
                                 detail::printable(input.name), kDemoNameRule));
  }
  if (names) db.front().name = input.name;
  if (!names && (several || input.path != "-") && db.size() == 1 && db.front().name.empty()) {
    db.front().name = stem_of(input.path);
  }
  if (queries) {
    if (db.front().query.size() > 0) {
      throw DataError(place_of(input),
                      fmt::format("{} has a query of its own; give the query in one place",
                                  display_name(input.path)));
    }
    db.front().query = input.query;
  }
}

// The demos of all inputs, checked as they come: names unique, queries of one dimension, each
// error naming both files.
class Merged {
 public:
  void check(const Trajectory& demo, const InputFile& input) {
    const std::string file = display_name(input.path);
    const auto [it, inserted] = files_.emplace(demo.name, file);
    if (!inserted) {
      throw DataError(place_of(input),
                      fmt::format("demo '{}' is also in {}; names must be unique (give one with "
                                  "--name or a manifest's name column)",
                                  detail::printable(demo.name), it->second));
    }
    if (demo.query.size() > 0) {
      if (query_size_ >= 0 && demo.query.size() != query_size_) {
        throw DataError(place_of(input),
                        fmt::format("demo '{}' has a query of dimension {}, demo '{}' of {} "
                                    "({}); all queries have one dimension",
                                    detail::printable(demo.name), demo.query.size(),
                                    detail::printable(query_demo_), query_size_, query_file_));
      }
      query_size_ = demo.query.size();
      query_demo_ = demo.name;
      query_file_ = file;
    }
  }

 private:
  std::map<std::string, std::string> files_;  // demo name -> its file
  Eigen::Index query_size_ = -1;
  std::string query_demo_, query_file_;
};

}  // namespace

namespace {

// for_each_trajectory of `inputs`, input i read from sources[i] when that is given and not empty
// (its copy), else from its path; named by its path in messages either way.
void for_each_input(const std::vector<InputFile>& inputs, const std::vector<std::string>& sources,
                    const ReadOptions& options, const DemoSink& sink) {
  if (inputs.empty()) throw UsageError("no input files");
  const auto source = [&](std::size_t i) {
    return i < sources.size() && !sources[i].empty() ? sources[i] : inputs[i].path;
  };
  const InputFile& first = inputs.front();
  if (inputs.size() == 1 && first.name.empty() && first.query.size() == 0) {
    // Streamed as the file is read; a file (not stdin) of one unnamed demo names it by its stem.
    // A CSV file streams with count 0: its first demo is unnamed only without a demo column, and
    // then it is the file's one demo.
    for_each_trajectory_named(source(0), display_name(first.path), options,
                              [&](std::size_t index, std::size_t count, Trajectory&& demo) {
                                const bool only = count == 1 || (count == 0 && index == 0);
                                if (only && demo.name.empty() && first.path != "-") {
                                  demo.name = stem_of(first.path);
                                }
                                sink(index, count, std::move(demo));
                              });
    return;
  }
  Merged merged;
  std::size_t index = 0;
  for (std::size_t k = 0; k < inputs.size(); ++k) {
    const InputFile& input = inputs[k];
    Database db;
    for_each_trajectory_named(source(k), display_name(input.path), options,
                              [&db](std::size_t, std::size_t count, Trajectory&& demo) {
                                db.reserve(count);
                                db.push_back(std::move(demo));
                              });
    apply(input, inputs.size() > 1, db);
    for (Trajectory& demo : db) {
      merged.check(demo, input);
      sink(index++, 0, std::move(demo));
    }
  }
}

// Whether `path` is read as it streams only, so once: stdin, a pipe, a device.
bool read_once(const std::string& path) {
  if (path == "-") return true;
  struct stat info {};
  return ::stat(path.c_str(), &info) == 0 && !S_ISREG(info.st_mode) && !S_ISDIR(info.st_mode);
}

}  // namespace

void for_each_trajectory(const std::vector<InputFile>& inputs, const ReadOptions& options,
                         const DemoSink& sink) {
  for_each_input(inputs, {}, options, sink);
}

ReplayableInputs::ReplayableInputs(std::vector<InputFile> inputs, TrajectoryFormat layout)
    : inputs_(std::move(inputs)) {
  sources_.resize(inputs_.size());
  for (std::size_t i = 0; i < inputs_.size(); ++i) {
    if (!read_once(inputs_[i].path)) continue;
    InputStream in(inputs_[i].path);
    refuse_stream_before_copy(in, in.name(), layout);
    spools_.push_back(std::make_unique<SpooledInput>(in));
    sources_[i] = spools_.back()->path();
  }
}

ReplayableInputs::~ReplayableInputs() = default;

void ReplayableInputs::for_each_trajectory(const ReadOptions& options, const DemoSink& sink) const {
  for_each_input(inputs_, sources_, options, sink);
}

Database read_trajectories(const std::vector<InputFile>& inputs, const ReadOptions& options) {
  Database db;
  for_each_trajectory(inputs, options, [&db](std::size_t, std::size_t count, Trajectory&& demo) {
    db.reserve(count);
    db.push_back(std::move(demo));
  });
  return db;
}

std::string inputs_name(const std::vector<InputFile>& inputs) {
  std::vector<std::string> names;
  for (const InputFile& input : inputs) names.push_back(display_name(input.path));
  return fmt::format("{}", fmt::join(names, ", "));
}

}  // namespace cdmp::io
