#pragma once
// The nonlinear indicial model. The response of a coefficient to a unit step of an input u
// (the incidence alpha, or the nondimensional rate q = theta' D / U) in nondimensional time
// s = t U / D is phi(s) = 1 - sum_i a_i exp(-b_i s), b_i > 0 ordered. By Duhamel's integral the
// response to any input history is that of an effective input
//   u_e(s) = (1 - sum a_i) u(s) + sum a_i w_i(s),   w_i' = b_i (u - w_i),
// i.e. the convolution realised as first-order aerodynamic lag states w_i (so CVODE can carry
// them). The loads are then
//   c_n = C_N,qs(alpha_e, M) + C_Nq(alpha, M) q_e + C_Nqdot(M) q',
//   c_a = C_A,qs(alpha_e^A, M),   c_m = C_m,qs(alpha_e, M)
// with the quasi-steady curves giving the amplitude nonlinearity. Between two training Mach
// numbers the model's output is the linear blend in Mach of the two Mach numbers' own outputs,
// each with its own lag states (every set's lags run all the time, so the states are ready
// when the Mach number moves): the i-th lag of one Mach number and the i-th of the next are in
// general unrelated terms, and blending their parameters would make a lag neither has.

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "dynamics/aero_model.hpp"
#include "rom/quasi_steady.hpp"

namespace rom {

/// phi(s) = 1 - sum a_i exp(-b_i s); an empty sum is an instantaneous (quasi-steady) response.
struct ExponentialSum {
  std::vector<double> a, b;
  int terms() const { return static_cast<int>(a.size()); }
  double value(double s) const;
  /// Empty when b_i > 0, increasing, and the sizes agree.
  std::optional<std::string> validate() const;
};

/// The effective input of a sampled history u(s) (piecewise linear between the samples, the
/// lag states starting in equilibrium with u(s_0)): the exact solution of the lag equations.
std::vector<double> effective_input(const ExponentialSum& phi, const std::vector<double>& s,
                                    const std::vector<double>& u);

/// The model's parameters at one training Mach number.
struct IndicialParameters {
  double mach = 0.0;
  ExponentialSum normal;         ///< c_n's response to alpha
  double rate_derivative = 0.0;  ///< C_Nq: c_n per unit q = theta' D / U
  /// C_Nqdot: c_n per unit dq/ds = theta'' (D / U)^2, the apparent-mass (non-circulatory) load
  /// of an accelerating body, instantaneous.
  double acceleration_derivative = 0.0;
  ExponentialSum rate;   ///< the lag of q (often empty)
  ExponentialSum axial;  ///< c_a's response to alpha
  /// The pitch damping's change with the incidence, C_Nq(alpha) = C_Nq + C_Nq2 alpha^2 +
  /// C_Nq4 alpha^4: the amplitude-dependent damping of blunt bodies and canopies, whose swings
  /// grow or decay with their size and settle on limit cycles (0, 0: a constant C_Nq).
  double rate_derivative_alpha2 = 0.0, rate_derivative_alpha4 = 0.0;
  double rate_derivative_at(double alpha) const {
    const double a2 = alpha * alpha;
    return rate_derivative + a2 * (rate_derivative_alpha2 + a2 * rate_derivative_alpha4);
  }
};

/// Sampled inputs and the predicted loads of an open-loop run.
struct OpenLoopPrediction {
  std::vector<double> c_a, c_n, c_m;
};

class IndicialModel final : public dynamics::AeroModel {
 public:
  /// Parameter sets in increasing Mach, each with its own numbers of terms
  /// (std::invalid_argument otherwise).
  IndicialModel(QuasiSteadyTable quasi_steady, std::vector<IndicialParameters> parameters);
  std::string name() const override { return "indicial"; }
  int internal_state_count() const override;
  void initial_internal_states(const dynamics::AeroInput& input,
                               std::span<double> states) const override;
  dynamics::AeroCoefficients evaluate(const dynamics::AeroInput& input,
                                      std::span<const double> states,
                                      std::span<double> state_rates) const override;

  /// The two parameter sets whose outputs make the model's at a Mach number and the weight of
  /// the second: (lo, hi, w) with the output (1 - w) lo + w hi; outside the training range the
  /// end set alone (w = 0, lo = hi).
  struct Bracket {
    std::size_t lo = 0, hi = 0;
    double w = 0.0;
  };
  Bracket bracket(double mach) const;
  /// The response of c_n to a unit step of alpha at a Mach number, phi(s) blended as the output
  /// is (the linear part of the model).
  double normal_step_response(double s, double mach) const;
  /// Open loop on sampled s, alpha, q = d theta / d s, q' = d2 theta / ds2 (empty: 0) and Mach
  /// (constant over the run).
  OpenLoopPrediction predict(const std::vector<double>& s, const std::vector<double>& alpha,
                             const std::vector<double>& rate, double mach,
                             const std::vector<double>& acceleration = {}) const;
  double c_n_per_acceleration(double mach) const override;

  const QuasiSteadyTable& quasi_steady() const { return quasi_steady_; }
  const std::vector<IndicialParameters>& parameters() const { return parameters_; }

 private:
  /// One set's loads for its own lag states `w` (and their rates into `w_rate`).
  dynamics::AeroCoefficients set_loads(const IndicialParameters& p, const dynamics::AeroInput& in,
                                       double s_per_t, const double* w, double* w_rate) const;

  QuasiSteadyTable quasi_steady_;
  std::vector<IndicialParameters> parameters_;
  std::vector<int> offsets_;  ///< each set's first state; back() the state count
};

}  // namespace rom
