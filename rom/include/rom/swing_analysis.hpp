#pragma once
// Whether a free swing grows or decays at each amplitude, and where it settles: the describing-
// function (harmonic balance) analysis of a structural equation with a model's loads. At an
// amplitude A the model is driven by theta = A sin(k s) at the swing's own frequency, and the
// first harmonic of the generalised force offset(theta) + gain(theta) c_n splits into a part in
// phase with theta (a stiffness, which sets k^2 = stiffness - in) and one in phase with theta'
// (a damping): the swing's effective damping is damping - out / k. Where it changes sign the
// swing has a limit cycle: stable where it grows below and decays above. This is the energy
// balance over a cycle that Schoenenberger and Queen ("Limit cycle analysis applied to the
// oscillations of decelerating blunt-body entry vehicles", NATO RTO-MP-AVT-152, 2008) apply to
// entry vehicles: for a damping curve C_Nq(alpha) = d0 + d2 alpha^2 the effective damping at
// amplitude A is d0 + d2 A^2 / 4. It holds for any AeroModel, lags included, and is exact for
// swings that stay nearly sinusoidal (growth per cycle near 1).

#include <string>
#include <vector>

#include "dynamics/aero_model.hpp"
#include "rom/simulation.hpp"

namespace rom {

struct SwingPoint {
  double amplitude_rad = 0.0;
  bool oscillatory = false;        ///< false: no restoring stiffness at this amplitude
  double reduced_frequency = 0.0;  ///< k of the swing, in s = t U / D
  double effective_damping = 0.0;  ///< per unit s; > 0 decays
  double growth_per_cycle = 1.0;   ///< amplitude ratio over one period, exp(-pi c / k)
};

struct LimitCycle {
  double amplitude_rad = 0.0;
  bool stable = false;  ///< swings below grow to it and swings above decay to it
};

struct SwingAnalysis {
  std::vector<SwingPoint> points;  ///< in increasing amplitude
  std::vector<LimitCycle> limit_cycles;
  /// The growth per cycle at an amplitude (linear between the points, held outside); 0 when no
  /// point is oscillatory.
  double growth_at(double amplitude_rad) const;
  /// "decays at every amplitude from 0.5 to 30 deg", "grows below 14.8 deg, a stable limit
  /// cycle at 14.8 deg", ...
  std::string describe() const;
};

/// The analysis at each of `amplitudes_rad` (increasing) at the Mach number `mach`.
SwingAnalysis analyse_swings(const dynamics::AeroModel& model, const StructuralEquation& equation,
                             double mach, const std::vector<double>& amplitudes_rad);

}  // namespace rom
