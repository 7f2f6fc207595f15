#pragma once
// A data-driven linear state-space model of c_n, independent of the indicial family: an ARX model
//   c_n[k] = sum_{i=1..n} a_i c_n[k-i] + sum_{j=0..n} b_j alpha[k-j] + g_0 q[k] + c0
// identified by least squares refined by Steiglitz-McBride iterations (an output-error estimate,
// free of the equation-error bias noise causes) from the chirp and 3211 training runs (all forced
// runs when there are none), its order chosen by the information criterion of its simulation (not
// one-step-ahead) error, and realised in continuous time by the bilinear (Tustin) transform of
// its observer-canonical form, so that CVODE can fly it. c_a comes from the quasi-steady curve.

#include <optional>
#include <string>
#include <vector>

#include "dynamics/aero_model.hpp"
#include "rom/quasi_steady.hpp"
#include "rom/training_data.hpp"

namespace rom {

struct ArxOrderCandidate {
  int order = 0;
  double simulation_rss = 0.0;
  double bic = 0.0;
  bool stable = false;  ///< continuous poles in the left half plane, below pi / h
  bool chosen = false;
};

struct ArxFit {
  double mach = 0.0;
  double sample_step = 0.0;  ///< in s
  int order = 0;
  std::vector<double> a;                ///< a_1..a_n
  std::vector<double> b_alpha, b_rate;  ///< b_0..b_n; g_0
  double bias = 0.0;
  std::vector<std::string> runs;
  std::vector<ArxOrderCandidate> candidates;
  double simulation_rms = 0.0;  ///< of the chosen order over its training runs
  /// The continuous realisation x' = A x + B u, c_n = C x + D u with u = (alpha, q, 1), in s;
  /// A row-major n x n, B row-major n x 3.
  std::vector<double> A, B, C, D;
};

struct ArxOptions {
  int max_order = 4;
  /// The ARX model's sample step in s: the runs are decimated to it (every m-th sample, m the
  /// nearest whole ratio), so that its poles describe the aerodynamics and not the noise between
  /// RANS steps; 0 keeps the runs' own step.
  double sample_step = 0.5;
  std::optional<std::string> validate() const;
};

/// Simulates the discrete ARX recursion on a run sampled at the fit's step (its first n outputs
/// taken from the run).
std::vector<double> simulate_arx(const ArxFit& fit, const RunSignals& run);

/// Fits the ARX model at the first training Mach number's forced runs that share one sample
/// step. Throws std::invalid_argument when there are no usable runs or no stable order.
ArxFit fit_arx(const std::vector<RunSignals>& train, const ArxOptions& options);

class ArxModel final : public dynamics::AeroModel {
 public:
  /// `quasi_steady` gives c_a (may be empty: c_a = 0, and `models_axial()` false).
  ArxModel(ArxFit fit, QuasiSteadyTable quasi_steady);
  std::string name() const override { return "arx"; }
  int internal_state_count() const override { return fit_.order; }
  void initial_internal_states(const dynamics::AeroInput& input,
                               std::span<double> states) const override;
  dynamics::AeroCoefficients evaluate(const dynamics::AeroInput& input,
                                      std::span<const double> states,
                                      std::span<double> state_rates) const override;
  const ArxFit& fit() const { return fit_; }
  /// Whether c_a (and c_m) come from a quasi-steady curve; false: they are 0, not a model.
  bool models_axial() const { return !quasi_steady_.empty(); }

 private:
  ArxFit fit_;
  QuasiSteadyTable quasi_steady_;
};

}  // namespace rom
