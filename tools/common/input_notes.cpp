#include "common/input_notes.hpp"

#include <fmt/format.h>

#include <utility>

#include "cdmp/detail/printable.hpp"
#include "cdmp/io/file.hpp"
#include "cdmp/plausibility.hpp"
#include "common/read_options.hpp"

namespace cdmp::cli {

namespace {

// Below these RMS values a derivative is noise at rest, not a movement (m/s, m/s^2, rad/s,
// rad/s^2): a demo that holds still is not compared.
constexpr double kVelocityFloor = 1e-3;
constexpr double kAccelerationFloor = 1e-2;

struct Group {
  const std::optional<DerivativeAgreement>* agreement;
  const char* recorded;  // "velocities"
  const char* samples;   // "positions"
  const char* unit;
  double floor;
};

// "recorded velocities are 1000x the velocities of the positions (RMS 350 against 0.35 m/s)".
std::string describe(const DerivativeAgreement& a, const Group& g) {
  const bool larger = a.recorded_rms > a.differentiated_rms;
  const double ratio =
      larger ? a.recorded_rms / a.differentiated_rms : a.differentiated_rms / a.recorded_rms;
  const std::string factor = a.recorded_rms == 0.0
                                 ? "zero, against"
                                 : fmt::format("{}x {} than",
                                               ratio >= 100.0 ? fmt::format("{:.0f}", ratio)
                                                              : fmt::format("{:.3g}", ratio),
                                               larger ? "larger" : "smaller");
  return fmt::format("recorded {} are {} those of the {} (RMS {:.3g} against {:.3g} {})",
                     g.recorded, factor, g.samples, a.recorded_rms, a.differentiated_rms, g.unit);
}

}  // namespace

void InputNotes::inspect(const Trajectory& demo) {
  const Plausibility p = check_plausibility(demo);
  if (p.largest_position * position_scale_ > largest_position_) {
    largest_position_ = p.largest_position * position_scale_;
    if (largest_position_ > kFarPosition) far_demo_ = demo.name;
  }
  const Group groups[] = {
      {&p.velocity, "velocities", "positions", "m/s", kVelocityFloor},
      {&p.acceleration, "accelerations", "positions", "m/s^2", kAccelerationFloor},
      {&p.angular_velocity, "angular velocities", "orientations", "rad/s", kVelocityFloor},
      {&p.angular_acceleration, "angular accelerations", "orientations", "rad/s^2",
       kAccelerationFloor}};
  for (const Group& g : groups) {
    if (!g.agreement->has_value() || !disagree(**g.agreement, kDerivativeFactor, g.floor)) {
      continue;
    }
    if (disagreeing_++ == 0) {
      first_disagreement_ = demo.name.empty()
                                ? describe(**g.agreement, g)
                                : fmt::format("demo '{}': {}", detail::printable(demo.name),
                                              describe(**g.agreement, g));
    }
  }
}

void InputNotes::print(std::ostream& err, const std::string& tool, const std::string& input,
                       const std::string& scale_hint) const {
  note_normalized(err, tool, input, normalized_);
  const std::string name = io::display_name(input);
  if (skipped_.pandas_index_rows > 0) {
    const std::string column =
        skipped_.pandas_index_column.empty()
            ? std::string("the unnamed first column")
            : fmt::format("field '{}'", detail::printable(skipped_.pandas_index_column));
    err << fmt::format("{}: note: {}: {} holds 0 to {}, pandas' index: skipped\n", tool, name,
                       column, skipped_.pandas_index_rows - 1);
  }
  if (!skipped_.recording_time_topic.empty()) {
    err << fmt::format(
        "{}: note: {}: the header stamps of topic {} are all zero: the times its messages were "
        "recorded are used\n",
        tool, name, detail::printable(skipped_.recording_time_topic));
  }
  if (largest_position_ > kFarPosition) {
    const std::string where =
        far_demo_.empty() ? "" : fmt::format(" (demo '{}')", detail::printable(far_demo_));
    err << fmt::format(
        "{}: note: {}: positions reach {:.3g} m{}, beyond any arm's reach: are "
        "they millimetres or centimetres?{}\n",
        tool, name, largest_position_, where,
        scale_hint.empty() ? "" : " " + scale_hint + " reads millimetres");
  }
  if (disagreeing_ > 0) {
    const std::string more =
        disagreeing_ > 1 ? fmt::format(" (and {} more)", disagreeing_ - 1) : "";
    err << fmt::format("{}: note: {}: {}{}: other units or another frame?\n", tool, name,
                       first_disagreement_, more);
  }
}

}  // namespace cdmp::cli
