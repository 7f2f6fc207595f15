#pragma once
// Prescribed motions theta(s) of forced runs, in the nondimensional time s = t U / D of the
// flow: a sinusoid of reduced frequency k = omega D / U, a smoothed step in theta and one in
// rate (the indicial inputs), a linear chirp and a 3211 multistep. Each gives theta and its
// first two derivatives with respect to s, so that the mesh moves smoothly and the dataset
// records the rate and acceleration the flow saw.

#include <optional>
#include <string>

namespace dynamics {

enum class MotionKind { sinusoid, step, ramp, chirp, multistep_3211 };

/// "sinusoid", "step", "ramp", "chirp", "3211".
std::string to_string(MotionKind kind);
std::optional<MotionKind> motion_kind_from_string(const std::string& text);

struct MotionProfile {
  MotionKind kind = MotionKind::sinusoid;
  double mean_rad = 0.0;       ///< theta before the motion starts (and the sinusoid's mean)
  double amplitude_rad = 0.0;  ///< sinusoid, chirp: amplitude; step, 3211: size of one step
  /// sinusoid: k; chirp: k at s = 0.
  double reduced_frequency = 0.1;
  double final_reduced_frequency = 0.5;  ///< chirp: k at s = duration
  double duration = 50.0;                ///< chirp: sweep length in s (constant k after)
  /// step: theta rises by amplitude over rise_time (a C2 quintic, so that the grid accelerates
  /// smoothly); ramp: the rate rises to `rate` over rise_time; 3211: each switch takes it.
  double rise_time = 0.5;
  double rate = 0.01;       ///< ramp: d theta / ds after the rise (rad per unit s)
  double unit_time = 2.0;   ///< 3211: the length of the "1" pulse in s
  double start_time = 0.0;  ///< the motion begins at this s (theta = mean before)

  std::optional<std::string> validate() const;

  struct Value {
    double theta = 0.0;         ///< rad
    double rate = 0.0;          ///< d theta / ds
    double acceleration = 0.0;  ///< d2 theta / ds2
  };
  Value at(double s) const;
  /// A one-line description for logs and datasets ("sinusoid k 0.1, amplitude 5 deg").
  std::string describe() const;
};

}  // namespace dynamics
