#pragma once
// Runs of another flow solver (3D RANS of OVERFLOW, FUN3D, SU2, OpenFOAM, ...) as dataset
// records that the fitters and the validation read as they read pararom's own campaigns:
// time-accurate load histories of forced and free motions, and steady points. The command line
// reads the files (`pararom import`, a CSV per run and a TOML naming them); this turns one run's
// values into its record, with every attribute the ROM half of the pipeline needs.

#include <optional>
#include <string>
#include <vector>

#include "datasets/run_record.hpp"

namespace rom {

struct ImportedRun {
  std::string id;
  std::string role = "train";   ///< "train" | "heldout"
  std::string kind = "forced";  ///< "steady" | "forced" | "free"
  /// Forced runs: "step", "ramp", "sinusoid", "chirp", "3211" (the fitters choose runs by it).
  std::string motion_kind;
  /// The motion's parameters as far as it has them (radians, s = t U / D for times and k).
  double amplitude_rad = 0.0, mean_rad = 0.0, reduced_frequency = 0.0,
         final_reduced_frequency = 0.0, start_time = 0.0, rise_time = 0.0, unit_time = 0.0;
  /// The flight condition of the run: Mach number and speed are required, density and
  /// temperature recorded when given (0: not given).
  double mach = 0.0, speed_m_s = 0.0, density_kg_m3 = 0.0, temperature_k = 0.0;
  double reference_length_m = 0.0;  ///< D: s = t U / D
  /// Free runs: the structure of Eq. (5), theta'' + A1 theta' + A2 theta = A3 c_n in s.
  double a1 = 0.0, a2 = 0.0, a3 = 1.0;
  /// Steady runs: the angle and the loads.
  double theta_rad = 0.0, steady_c_n = 0.0, steady_c_a = 0.0;
  std::optional<double> steady_c_m;
  /// Forced and free runs: the histories in seconds and radians; theta_dot and theta_ddot may be
  /// empty (the fitters differentiate theta), c_m may be empty.
  std::vector<double> t, theta, theta_dot, theta_ddot, c_n, c_a, c_m;

  /// Empty when the run can be recorded, otherwise what is wrong (the run named).
  std::optional<std::string> validate() const;
};

/// The run's dataset record (complete, with s = (t - t_0) U / D beside t). Throws
/// std::invalid_argument with `validate()`'s message for a run that cannot be recorded.
datasets::RunRecord imported_record(const ImportedRun& run);

}  // namespace rom
