#pragma once
// The signals the fitters and the validation read from a dataset: runs as nondimensional time
// histories (s = t U / D, incidence, rate q = d theta / d s, loads), split by role. Fitters see
// only the `train` runs; the `heldout` ones are kept for validation.

#include <string>
#include <vector>

#include "datasets/dataset_file.hpp"
#include "rom/quasi_steady.hpp"
#include "rom/simulation.hpp"

namespace rom {

struct RunSignals {
  std::string id, kind, role;
  std::string motion_kind;  ///< forced runs: sinusoid, step, ramp, chirp, 3211
  double mach = 0.0;
  double wall_time_s = 0.0;        ///< the RANS run's own wall time (0 when the dataset lacks it)
  double reduced_frequency = 0.0;  ///< forced sinusoids and chirps (start value)
  double amplitude_rad = 0.0;
  double start_time = 0.0;  ///< s at which the forced motion starts
  std::vector<double> s, theta, alpha, rate, c_a, c_n, c_m;
  std::vector<double> acceleration;  ///< d2 theta / ds2
  /// Free runs: the structural equation (Eq. 5, or the pendulum's Eq. 1 rebuilt from the case's
  /// masses) with the run's initial conditions; `equation` is empty for runs a ROM cannot fly
  /// here (free runs with translation), and `why_not` says why.
  std::string equation;  ///< "eq5" | "pendulum" | ""
  StructuralEquation structure;
  /// Pendulum runs with translation (in a constant atmosphere): Eqs. (2)-(3) as the run flew
  /// them, and the RANS speed relative to the air over the initial speed.
  bool translating = false;
  TranslationEquation translation;
  std::vector<double> speed_ratio;
  std::string why_not;
  double a1 = 0.0, a2 = 0.0, a3 = 1.0, theta0_rad = 0.0, rate0 = 0.0;
  /// A held-out free run whose RANS run failed (a response that diverged until the flow solver
  /// stopped): where and why. Its history up to the failure is compared, with this as a note.
  std::string ended_early;
};

struct SplitDataset {
  std::vector<SteadyPoint> steady_train, steady_heldout;
  std::vector<RunSignals> train, heldout;  ///< forced and free runs
  /// Runs left out, each with the reason (failed, incomplete, no loads, ...).
  std::vector<std::string> skipped;
};

/// Reads the complete runs of a dataset, and the history of held-out free runs that failed
/// (RunSignals::ended_early); throws std::invalid_argument with a one-line reason for a complete
/// run whose series are inconsistent (lengths differ, no time axis).
SplitDataset split_dataset(const datasets::Dataset& dataset);

/// A motion's excursion about its own centre: half the range of `angle` (a +-3 deg 3211 gives
/// 3 deg whichever sample it starts from); 0 for an empty series.
double excursion_about_centre(const std::vector<double>& angle);

}  // namespace rom
