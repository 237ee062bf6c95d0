// Notes that prevent silent mistakes with what was read (issue 13, item 8): one line each on
// stderr, never an error. What the reading normalized (read_options.hpp's report), positions
// beyond a robot's reach (millimetres read as metres?), recorded derivatives that disagree with
// their samples by more than a factor of 10 (other units, another frame?). The measurements are
// core's (cdmp/plausibility.hpp); the wording and the thresholds are the tools'.
#pragma once

#include <cstddef>
#include <ostream>
#include <string>

#include "cdmp/io/trajectory_io.hpp"
#include "cdmp/trajectory.hpp"

namespace cdmp::cli {

/// Positions beyond this norm, m, get a note: no arm reaches 10 m, so they are most likely
/// millimetres or centimetres read as metres.
inline constexpr double kFarPosition = 10.0;
/// Recorded and differentiated derivatives further apart than this factor get a note.
inline constexpr double kDerivativeFactor = 10.0;

/// What one input's demos showed, gathered demo by demo as they are read.
class InputNotes {
 public:
  /// Notes for demos whose positions the tool multiplies by `position_scale` after reading
  /// (--position-scale): the far-position note is about the scaled positions.
  explicit InputNotes(double position_scale = 1.0) : position_scale_(position_scale) {}

  /// Measures one demo of the input (validated).
  void inspect(const Trajectory& demo);

  /// The quaternions the reading normalized: ReadArgs::options fills it.
  NormalizationReport* normalized() { return &normalized_; }
  /// What the reading skipped (a pandas index column): ReadArgs::options fills it.
  io::ReadNotes* skipped() { return &skipped_; }

  /// The notes on `err`, "<tool>: note: <input>: ...", one line each; nothing when all is well.
  /// `scale_hint` is what the tool offers for far positions ("--position-scale 0.001"), or
  /// empty when it has no such option.
  void print(std::ostream& err, const std::string& tool, const std::string& input,
             const std::string& scale_hint) const;

 private:
  NormalizationReport normalized_;
  io::ReadNotes skipped_;
  double position_scale_;
  double largest_position_ = 0.0;
  std::string far_demo_;  // the demo of the largest position beyond kFarPosition
  std::size_t disagreeing_ = 0;
  std::string first_disagreement_;  // "demo 'a': recorded velocities are 1000x ..."
};

}  // namespace cdmp::cli
