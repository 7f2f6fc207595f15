#pragma once
// The linear frequency-domain model: from each forced sinusoid the first harmonics of c_n give
// the in-phase (stiffness) and out-of-phase (damping) derivatives at that Mach number and reduced
// frequency k = omega D / U, and with them the coefficients A1, A2 of the paper's Eq. (5). As an
// AeroModel it is the linear model
//   c_n = c_n0 + C_N,alpha(k*) (alpha - alpha0) + C_Nq(k*) q,   C_Nq = out-of-phase / k = A1,
// at one chosen reduced frequency k* (the derivatives of a bluff body depend on k; a free motion
// has one frequency, so k* is the expected frequency of the motion), interpolated in k and Mach.

#include <optional>
#include <string>
#include <vector>

#include "dynamics/aero_model.hpp"
#include "rom/quasi_steady.hpp"
#include "rom/training_data.hpp"

namespace rom {

/// The first-harmonic numbers of one forced sinusoid.
struct HarmonicPoint {
  std::string run_id;
  double mach = 0.0;
  double reduced_frequency = 0.0;
  double amplitude_rad = 0.0;
  double theta_mean_rad = 0.0;
  double c_n_mean = 0.0, c_a_mean = 0.0;
  double in_phase_per_rad = 0.0, out_of_phase_per_rad = 0.0;
  double phase_lead_deg = 0.0;
  double a1 = 0.0, a2 = 0.0;      ///< Eq. (5) in s with A3 = 1
  double c_n_rms_residual = 0.0;  ///< what c_n's first harmonic misses over the window
  int cycles = 0;
};

/// The harmonic numbers of every forced sinusoid in `runs` (after `transient_cycles`); runs of
/// other motions are skipped. A sinusoid with less than one whole cycle after the transient gives
/// no point: with `notes` it is named there (the other fitters still use it as a time history),
/// without, it is an error (std::invalid_argument naming the run).
std::vector<HarmonicPoint> harmonic_points(const std::vector<RunSignals>& runs,
                                           double transient_cycles = 1.0,
                                           std::vector<std::string>* notes = nullptr);

class FrequencyDomainModel final : public dynamics::AeroModel {
 public:
  /// Throws std::invalid_argument without points. `reference_k` <= 0 picks the lowest trained k.
  /// Points at the same Mach and k (sines of several amplitudes) enter as their mean.
  /// `quasi_steady` (may be empty) gives c_a(alpha); otherwise c_a is the runs' mean.
  FrequencyDomainModel(std::vector<HarmonicPoint> points, double reference_k,
                       QuasiSteadyTable quasi_steady);
  std::string name() const override { return "frequency-domain"; }
  int internal_state_count() const override { return 0; }
  void initial_internal_states(const dynamics::AeroInput&, std::span<double>) const override {}
  dynamics::AeroCoefficients evaluate(const dynamics::AeroInput& input, std::span<const double>,
                                      std::span<double>) const override;

  /// The derivatives at (k, Mach): linear in k between the points of the nearest Machs, held
  /// outside, then linear in Mach.
  HarmonicPoint at(double reduced_frequency, double mach) const;
  double reference_k() const { return reference_k_; }
  const std::vector<HarmonicPoint>& points() const { return points_; }
  /// Open loop on sampled alpha and q = d theta / d s at reduced frequency k (a forced sinusoid's
  /// own; <= 0: the reference k).
  std::vector<double> predict_c_n(const std::vector<double>& alpha, const std::vector<double>& rate,
                                  double mach, double k = 0.0) const;
  std::vector<double> predict_c_a(const std::vector<double>& alpha, double mach) const;

 private:
  std::vector<HarmonicPoint> points_;                ///< sorted by Mach, then k
  std::vector<std::vector<HarmonicPoint>> by_mach_;  ///< points_ grouped (within 1e-3 in Mach)
  double reference_k_ = 0.0;
  QuasiSteadyTable quasi_steady_;
};

}  // namespace rom
