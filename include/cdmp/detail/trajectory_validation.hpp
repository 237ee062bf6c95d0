// Internal to the core library: validate() with a caller-supplied way of naming the place of each
// sample, so that a reader can name the line (CSV) or the dataset row (HDF5) of a bad sample
// even though the check runs after parsing.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <unordered_map>
#include <utility>

#include "cdmp/trajectory.hpp"

namespace cdmp::detail {

/// The members of a Trajectory that validate() checks, for naming places.
enum class Member { ts, ps, qs, vs, as, omegas_world, domegas_world, query };

/// The words for `member` in messages: "time", "position", "orientation", ...
const char* member_label(Member member);

/// The place of demo `demo` (its index in the database), member `member`, sample `row`; row -1
/// means the member (or, for Member::ts, the demo) as a whole. The result is a DataError's
/// `where`: "demo.csv:17", "db.h5:/demo_03/orientation, row 17".
using Locate = std::function<std::string(std::size_t demo, Member member, Eigen::Index row)>;

/// validate(Trajectory&, ...) for demo number `demo`, errors placed by `locate`.
void validate(Trajectory& traj, std::size_t demo, const ValidationOptions& options,
              const Locate& locate);

/// The checks of validate(Database&, ...) one demo at a time, for readers that hand each demo
/// over as soon as it is read (io::for_each_trajectory): add() the demos in order; the same
/// errors come in the same order as from validate(Database&, ...).
class DatabaseCheck {
 public:
  DatabaseCheck(const ValidationOptions& options, Locate locate)
      : options_(options), locate_(std::move(locate)) {}
  /// Checks `traj` as demo number `demo` (0, 1, ... in order), and its name and query against
  /// the demos added before it.
  void add(Trajectory& traj, std::size_t demo);

 private:
  ValidationOptions options_;
  Locate locate_;
  std::unordered_map<std::string, std::size_t> seen_;  // names so far
  std::string query_demo_;                             // the first demo with a query
  Eigen::Index query_size_ = -1;                       // its query's size; -1 before it
};

/// validate(Database&, ...) with errors placed by `locate`.
void validate(Database& db, const ValidationOptions& options, const Locate& locate);

}  // namespace cdmp::detail
