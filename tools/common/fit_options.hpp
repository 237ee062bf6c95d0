// The fit options cdmp-fit and lwr-generalize share (lwr-generalize fits every demo of its
// database the same way): declared once, so that both spell, describe, check and default them
// alike (man/cdmp-fit.1, man/lwr-generalize.1).
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "cdmp/fit.hpp"
#include "cdmp/io/dmp_json.hpp"
#include "cdmp/trajectory.hpp"

namespace cdmp::cli {

/// The command-line form of FitOptions, as add_fit_options fills it.
struct FitArgs {
  FitOptions fit;               ///< --alpha-z, --beta-z, --alpha-x, --ridge, --smooth-degree,
                                ///< --formulation
  bool beta_z_given = false;    ///< else beta_z = alpha_z / 4 (critical damping)
  std::string basis = "auto";   ///< -N/--basis: "auto" or N
  std::string smooth = "auto";  ///< --smooth: "auto" or sigma in seconds
  std::string fit_tolerance;    ///< --fit-tolerance RAD,M (empty: BasisSearch's)
  bool no_smooth = false;
  bool no_recorded_derivatives = false;  ///< only where add_recorded_derivatives_option added it

  /// The FitOptions the options stand for: beta_z defaults to alpha_z / 4; --basis auto sets
  /// basis_search (with --fit-tolerance), a number n_basis; --smooth auto chooses the smoothing
  /// from the data, a number of seconds fixes it, --smooth 0 or --no-smooth turn it off. An N
  /// whose N x N normal matrix exceeds the memory the process may use is a UsageError.
  FitOptions resolve() const;
};

/// Refuses (UsageError, before the fit allocates) a fixed N that `demo`, read from `input` (its
/// name in messages), has too few samples to determine: without a ridge, N > T kernels make the
/// least squares of the weights singular (rank <= T), which fit() found only after it had
/// allocated and filled the N x N normal matrix. --basis auto (capped at T / 2) and a ridge > 0
/// pass.
void check_basis_for(const FitOptions& options, const Trajectory& demo, const std::string& input);

/// -N/--basis, --fit-tolerance, --alpha-z, --beta-z, --alpha-x, --ridge, --smooth, --no-smooth,
/// --smooth-degree, and --formulation (add_formulation_option).
void add_fit_options(CLI::App& app, FitArgs& args);

/// --formulation NAME (FitOptions::formulation), one of kFormulations' names.
void add_formulation_option(CLI::App& app, FitArgs& args);

/// The settings of a DMP file's entry (its "fit" object) saying what fit() used (FitRecord):
/// N, the smoothing sigmas (0 = none) and noise estimates, and which derivatives were recorded.
io::DmpSettings fit_settings(const FitRecord& record);

/// One line for --verbose: "demo 'NAME': N 50, smoothing position 0 s (noise 2e-09 m),
/// orientation 0.021 s (noise 0.0087 rad), derivatives estimated".
std::string describe_fit(const std::string& demo, const FitRecord& record);

/// --no-recorded-derivatives (cdmp-fit).
void add_recorded_derivatives_option(CLI::App& app, FitArgs& args);

/// --position-scale for input trajectories: positions, and recorded linear velocities and
/// accelerations, are multiplied by it on input (scale_positions).
void add_input_scale_option(CLI::App& app, double& scale);

/// Multiplies the positions of `traj`, and its linear velocities and accelerations when it has
/// them, by `scale` (--position-scale of cdmp-fit, lwr-generalize and cdmp-run).
void scale_positions(Trajectory& traj, double scale);

/// What is wrong with a rollout with a number that overflowed (a start, goal or start velocity
/// near the largest double), "DMP 'NAME': the rollout overflows (not finite) at t = T s (sample
/// J)", or nothing: such a rollout is no movement, and every reader refuses what is not finite
/// (cdmp-formats(5)), so cdmp-run and cdmp-plot refuse it.
std::optional<std::string> rollout_overflow(const Trajectory& traj);

}  // namespace cdmp::cli
