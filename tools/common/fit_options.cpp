#include "common/fit_options.hpp"

#include <fmt/format.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "cdmp/detail/printable.hpp"
#include "cdmp/error.hpp"
#include "cdmp/formulation.hpp"
#include "common/cli.hpp"
#include "common/numbers.hpp"

namespace cdmp::cli {

namespace {

// A whole-string number (strtod), or nothing.
std::optional<double> number(const std::string& text) {
  if (text.empty()) return std::nullopt;
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || !std::isfinite(value)) return std::nullopt;
  return value;
}

// "auto" or a number that `accept` takes, else CLI11's error text.
CLI::Validator auto_or(const std::string& what, bool (*accept)(double)) {
  return CLI::Validator(
      [what, accept](std::string& text) -> std::string {
        if (text == "auto") return {};
        const std::optional<double> value = number(text);
        if (value && accept(*value)) return {};
        return "expected auto or " + what + ", got '" + text + "'";
      },
      "auto|" + what);
}

// The bytes this process may allocate at most: the physical memory, or less under a limit of
// its address space (ulimit -v); 0 when unknown.
double memory_available() {
  const long pages = ::sysconf(_SC_PHYS_PAGES);
  const long page = ::sysconf(_SC_PAGESIZE);
  double bytes = pages > 0 && page > 0 ? static_cast<double>(pages) * static_cast<double>(page) : 0;
  struct rlimit limit {};
  if (::getrlimit(RLIMIT_AS, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY) {
    const auto address_space = static_cast<double>(limit.rlim_cur);
    bytes = bytes > 0 ? std::min(bytes, address_space) : address_space;
  }
  return bytes;
}

// Refuses an N whose normal matrix alone (N x N doubles, the least squares of fit(), Eq. 5)
// exceeds the memory the process may use: N = 100000 needs 80 GB, and was "out of memory" after
// the allocation failed.
void check_basis_memory(int n) {
  const double need = 8.0 * static_cast<double>(n) * static_cast<double>(n);
  const double have = memory_available();
  if (have > 0 && need > have) {
    throw UsageError(fmt::format(
        "-N/--basis {}: the fit's normal matrix alone ({} x {} doubles) needs {:.3g} GB, more "
        "than the {:.3g} GB of memory this process may use (RAM, ulimit -v); use fewer basis "
        "functions or --basis auto",
        n, n, n, need / 1e9, have / 1e9));
  }
}

}  // namespace

void check_basis_for(const FitOptions& options, const Trajectory& demo, const std::string& input) {
  // Fewer than fit()'s fewest samples is its DataError, which says more than a smaller N would.
  if (options.basis_search || options.ridge > 0.0 || options.n_basis <= demo.size() ||
      demo.size() < kMinFitSamples) {
    return;
  }
  const std::string name = demo.name.empty()
                               ? std::string()
                               : fmt::format("demo '{}' of ", detail::printable(demo.name));
  throw UsageError(fmt::format(
      "-N/--basis {}: more basis functions than the {} samples of {}{} can determine (the least "
      "squares of their weights, without --ridge, has more unknowns than equations); use -N {} "
      "or fewer, --basis auto, or --ridge > 0",
      options.n_basis, demo.size(), name, input, demo.size()));
}

FitOptions FitArgs::resolve() const {
  FitOptions options = fit;
  if (!beta_z_given) options.constants.beta_z = options.constants.alpha_z / 4.0;
  if (basis == "auto") {
    BasisSearch search;
    if (!fit_tolerance.empty()) {
      const Eigen::VectorXd t = parse_numbers(fit_tolerance, "--fit-tolerance", 2, "rad,m");
      if (!(t.minCoeff() > 0.0) || !t.allFinite()) {
        throw UsageError("--fit-tolerance " + fit_tolerance + ": both must be > 0");
      }
      search.tolerance_rad = t(0);
      search.tolerance_m = t(1);
    }
    options.basis_search = search;
  } else {
    options.n_basis = static_cast<int>(*number(basis));
    check_basis_memory(options.n_basis);
  }
  const std::optional<double> sigma = number(smooth);
  options.smoothing.enabled = !no_smooth && (smooth == "auto" || *sigma > 0.0);
  options.smoothing.automatic = smooth == "auto";
  if (sigma && *sigma > 0.0) options.smoothing.bandwidth_s = *sigma;
  options.use_recorded_derivatives = !no_recorded_derivatives;
  return options;
}

void add_fit_options(CLI::App& app, FitArgs& a) {
  app.add_option("-N,--basis", a.basis,
                 "Number of Gaussian basis functions per DMP (Eq. 5), >= 2, or auto: per demo "
                 "the smallest N from 50 up (at most 2000) whose fit reproduces the demo within "
                 "--fit-tolerance; a database takes the largest its demos need")
      ->type_name("auto|N")
      ->capture_default_str()
      ->check(auto_or("an integer 2..100000",
                      [](double n) { return n == std::floor(n) && n >= 2 && n <= 100000; }));
  app.add_option("--fit-tolerance", a.fit_tolerance,
                 "With --basis auto: the RMS orientation (rad, Eq. 9) and position (m) errors "
                 "within which the fitted DMP must reproduce the (smoothed) demo")
      ->type_name("RAD,M")
      ->default_str(fmt::format("{},{}", BasisSearch{}.tolerance_rad, BasisSearch{}.tolerance_m));
  app.add_option("--alpha-z", a.fit.constants.alpha_z, "Damping alpha_z of both systems")
      ->capture_default_str()
      ->check(cli::kPositiveNumber);
  app.add_option_function<double>(
         "--beta-z",
         [&a](double beta_z) {
           a.fit.constants.beta_z = beta_z;
           a.beta_z_given = true;
         },
         "Stiffness beta_z (default alpha_z/4, critical damping)")
      ->check(cli::kPositiveNumber);
  app.add_option("--alpha-x", a.fit.constants.alpha_x, "Phase decay alpha_x (Eq. 3)")
      ->capture_default_str()
      ->check(cli::kPositiveNumber);
  app.add_option("--ridge", a.fit.ridge,
                 "Ridge regularization of the weights, relative to the mean diagonal of the "
                 "normal matrix; 0 = plain least squares")
      ->capture_default_str()
      ->check(cli::kNonNegativeNumber);
  app.add_option("--smooth", a.smooth,
                 "Smoothing of the poses before their derivatives are estimated (positions in "
                 "time, orientations on S^3): auto chooses the bandwidth per demo, for positions "
                 "and orientations apart, from the noise in the data (none for clean data); or "
                 "sigma in seconds; 0 = no smoothing")
      ->type_name("auto|SECONDS")
      ->capture_default_str()
      ->check(auto_or("a number of seconds >= 0", [](double s) { return s >= 0.0; }));
  app.add_flag("--no-smooth", a.no_smooth, "No smoothing (same as --smooth 0)");
  app.add_option("--smooth-degree", a.fit.smoothing.degree,
                 "Degree of the local polynomial of the smoothing, 0..4")
      ->capture_default_str()
      ->check(CLI::Range(0, 4));
  add_formulation_option(app, a);
}

// --formulation: the transformation systems (cdmp/formulation.hpp), by their names in DMP files.
void add_formulation_option(CLI::App& app, FitArgs& a) {
  std::vector<std::pair<std::string, Formulation>> choices;
  for (const FormulationName& entry : kFormulations) {
    choices.emplace_back(std::string(entry.name), entry.formulation);
  }
  add_choice_option(app, "--formulation", a.fit.formulation, std::move(choices),
                    "Transformation systems of the DMP, stored in the DMP file: the paper's "
                    "(Ude et al. 2014) or Koutras and Doulgeri's (2019, orientation as a DMP of "
                    "the error log(g * conj(q)))");
}

io::DmpSettings fit_settings(const FitRecord& record) {
  io::DmpSettings s;
  s["basis"] = std::int64_t{record.n_basis};
  s["smoothing_position_s"] = record.smoothing.position_s;
  s["smoothing_orientation_s"] = record.smoothing.orientation_s;
  if (!record.recorded_position) s["noise_position_m"] = record.smoothing.noise_position;
  if (!record.recorded_orientation) s["noise_orientation_rad"] = record.smoothing.noise_orientation;
  s["recorded_derivatives_position"] = record.recorded_position;
  s["recorded_derivatives_orientation"] = record.recorded_orientation;
  return s;
}

std::string describe_fit(const std::string& demo, const FitRecord& r) {
  const auto part = [](bool recorded, double sigma, double noise, const char* unit) {
    if (recorded) return std::string("recorded derivatives");
    return fmt::format("smoothing {:.4g} s (noise {:.3g} {})", sigma, noise, unit);
  };
  return fmt::format(
      "demo '{}': N {}, position {}, orientation {}", detail::printable(demo), r.n_basis,
      part(r.recorded_position, r.smoothing.position_s, r.smoothing.noise_position, "m"),
      part(r.recorded_orientation, r.smoothing.orientation_s, r.smoothing.noise_orientation,
           "rad"));
}

void add_recorded_derivatives_option(CLI::App& app, FitArgs& a) {
  app.add_flag("--no-recorded-derivatives", a.no_recorded_derivatives,
               "Estimate velocities and accelerations from the poses even when the file "
               "records them");
}

void add_input_scale_option(CLI::App& app, double& scale) {
  app.add_option("--position-scale", scale,
                 "Multiply positions (and recorded linear velocities and accelerations) by this "
                 "on input, e.g. 0.01 for a file in centimetres; DMPs are in metres")
      ->capture_default_str()
      ->check(cli::kPositiveNumber);
}

void scale_positions(Trajectory& traj, double scale) {
  traj.ps *= scale;
  if (traj.vs) *traj.vs *= scale;
  if (traj.as) *traj.as *= scale;
}

std::optional<std::string> rollout_overflow(const Trajectory& traj) {
  const std::optional<MatrixX3>* derivatives[] = {&traj.vs, &traj.as, &traj.omegas_world,
                                                  &traj.domegas_world};
  for (Eigen::Index j = 0; j < traj.size(); ++j) {
    bool finite = std::isfinite(traj.ts(j)) && traj.ps.row(j).allFinite() &&
                  traj.qs[static_cast<std::size_t>(j)].coeffs().allFinite();
    for (const std::optional<MatrixX3>* values : derivatives) {
      finite = finite && (!*values || (*values)->row(j).allFinite());
    }
    if (finite) continue;
    return fmt::format("DMP '{}': the rollout overflows (not finite) at t = {} s (sample {})",
                       detail::printable(traj.name), traj.ts(j), j);
  }
  return std::nullopt;
}

}  // namespace cdmp::cli
