#include "rom/indicial.hpp"

#include <cmath>
#include <stdexcept>

#include "held_linear.hpp"
#include "lag_filter.hpp"

namespace rom {
namespace {

double sum(const std::vector<double>& v) {
  double total = 0.0;
  for (double x : v) total += x;
  return total;
}

ExponentialSum blend(const ExponentialSum& lo, const ExponentialSum& hi, double w) {
  ExponentialSum out = lo;
  for (int i = 0; i < lo.terms(); ++i) {
    out.a[i] = (1 - w) * lo.a[i] + w * hi.a[i];
    out.b[i] = (1 - w) * lo.b[i] + w * hi.b[i];  // convex combination keeps b ordered, > 0
  }
  return out;
}

// u_e = (1 - sum a) u + sum a_i w_i
double effective(const ExponentialSum& phi, double u, const double* w) {
  double v = (1.0 - sum(phi.a)) * u;
  for (int i = 0; i < phi.terms(); ++i) v += phi.a[i] * w[i];
  return v;
}

}  // namespace

double ExponentialSum::value(double s) const {
  double v = 1.0;
  for (int i = 0; i < terms(); ++i) v -= a[i] * std::exp(-b[i] * s);
  return v;
}

std::optional<std::string> ExponentialSum::validate() const {
  if (a.size() != b.size()) return "a and b differ in size";
  for (int i = 0; i < terms(); ++i) {
    if (!(b[i] > 0.0)) return "b must be positive";
    if (i > 0 && !(b[i] > b[i - 1])) return "b must increase";
  }
  return std::nullopt;
}

std::vector<double> effective_input(const ExponentialSum& phi, const std::vector<double>& s,
                                    const std::vector<double>& u) {
  std::vector<double> out(u.size());
  std::vector<double> w(phi.terms(), u.empty() ? 0.0 : u[0]);
  for (std::size_t k = 0; k < u.size(); ++k) {
    if (k > 0) {
      for (int i = 0; i < phi.terms(); ++i) {
        w[i] = detail::lag_step(w[i], u[k - 1], u[k], s[k] - s[k - 1], phi.b[i]);
      }
    }
    out[k] = effective(phi, u[k], w.data());
  }
  return out;
}

IndicialModel::IndicialModel(QuasiSteadyTable quasi_steady,
                             std::vector<IndicialParameters> parameters)
    : quasi_steady_(std::move(quasi_steady)), parameters_(std::move(parameters)) {
  if (parameters_.empty()) throw std::invalid_argument("an indicial model needs parameters");
  for (const auto& p : parameters_) {
    for (const auto* phi : {&p.normal, &p.rate, &p.axial}) {
      if (const auto problem = phi->validate()) throw std::invalid_argument(*problem);
    }
    const auto& f = parameters_.front();
    if (p.normal.terms() != f.normal.terms() || p.rate.terms() != f.rate.terms() ||
        p.axial.terms() != f.axial.terms()) {
      throw std::invalid_argument("indicial parameters differ in their numbers of terms");
    }
  }
  for (std::size_t i = 1; i < parameters_.size(); ++i) {
    if (!(parameters_[i].mach > parameters_[i - 1].mach)) {
      throw std::invalid_argument("indicial parameter sets must be in increasing Mach");
    }
  }
}

int IndicialModel::internal_state_count() const {
  const auto& p = parameters_.front();
  return p.normal.terms() + p.rate.terms() + p.axial.terms();
}

IndicialParameters IndicialModel::at_mach(double mach) const {
  return detail::held_linear(
      parameters_, mach, [](const IndicialParameters& p) { return p.mach; },
      [mach](const IndicialParameters& lo, const IndicialParameters& hi, double w) {
        IndicialParameters p;
        p.mach = mach;
        p.normal = blend(lo.normal, hi.normal, w);
        p.rate = blend(lo.rate, hi.rate, w);
        p.axial = blend(lo.axial, hi.axial, w);
        p.rate_derivative = (1 - w) * lo.rate_derivative + w * hi.rate_derivative;
        p.acceleration_derivative =
            (1 - w) * lo.acceleration_derivative + w * hi.acceleration_derivative;
        return p;
      });
}

void IndicialModel::initial_internal_states(const dynamics::AeroInput& input,
                                            std::span<double> states) const {
  const auto& p = parameters_.front();
  const double rate =
      input.speed_m_s > 0.0 ? input.theta_rate_rad_s * input.diameter_m / input.speed_m_s : 0.0;
  int j = 0;
  for (int i = 0; i < p.normal.terms(); ++i) states[j++] = input.angle_of_attack_rad;
  for (int i = 0; i < p.rate.terms(); ++i) states[j++] = rate;
  for (int i = 0; i < p.axial.terms(); ++i) states[j++] = input.angle_of_attack_rad;
}

dynamics::AeroCoefficients IndicialModel::evaluate(const dynamics::AeroInput& input,
                                                   std::span<const double> states,
                                                   std::span<double> state_rates) const {
  // No copy (and no allocation) outside the Mach range or with one training Mach.
  IndicialParameters between;
  const bool inside = parameters_.size() > 1 && input.mach > parameters_.front().mach &&
                      input.mach < parameters_.back().mach;
  if (inside) between = at_mach(input.mach);
  const IndicialParameters& p =
      inside ? between
             : (input.mach <= parameters_.front().mach ? parameters_.front() : parameters_.back());
  // ds/dt = U / D turns the lag equations in s into equations in t.
  const double s_per_t = input.diameter_m > 0.0 ? input.speed_m_s / input.diameter_m : 0.0;
  const double rate = s_per_t > 0.0 ? input.theta_rate_rad_s / s_per_t : 0.0;
  const double alpha = input.angle_of_attack_rad;
  const double* w = states.data();
  int j = 0;
  const double alpha_e = effective(p.normal, alpha, w);
  for (int i = 0; i < p.normal.terms(); ++i, ++j) {
    state_rates[j] = s_per_t * p.normal.b[i] * (alpha - w[j]);
  }
  const double rate_e = effective(p.rate, rate, w + j);
  for (int i = 0; i < p.rate.terms(); ++i, ++j) {
    state_rates[j] = s_per_t * p.rate.b[i] * (rate - w[j]);
  }
  const double alpha_a = effective(p.axial, alpha, w + j);
  for (int i = 0; i < p.axial.terms(); ++i, ++j) {
    state_rates[j] = s_per_t * p.axial.b[i] * (alpha - w[j]);
  }
  const auto normal = quasi_steady_.at(alpha_e, input.mach);
  const double acceleration = s_per_t > 0.0 ? input.theta_accel_rad_s2 / (s_per_t * s_per_t) : 0.0;
  return {quasi_steady_.at(alpha_a, input.mach).c_a,
          normal.c_n + p.rate_derivative * rate_e + p.acceleration_derivative * acceleration,
          normal.c_m};
}

OpenLoopPrediction IndicialModel::predict(const std::vector<double>& s,
                                          const std::vector<double>& alpha,
                                          const std::vector<double>& rate, double mach,
                                          const std::vector<double>& acceleration) const {
  const IndicialParameters p = at_mach(mach);
  const auto alpha_e = effective_input(p.normal, s, alpha);
  const auto rate_e = effective_input(p.rate, s, rate);
  const auto alpha_a = effective_input(p.axial, s, alpha);
  OpenLoopPrediction out;
  out.c_a.resize(s.size());
  out.c_n.resize(s.size());
  out.c_m.resize(s.size());
  for (std::size_t k = 0; k < s.size(); ++k) {
    const auto normal = quasi_steady_.at(alpha_e[k], mach);
    out.c_n[k] = normal.c_n + p.rate_derivative * rate_e[k] +
                 (acceleration.empty() ? 0.0 : p.acceleration_derivative * acceleration[k]);
    out.c_m[k] = normal.c_m;
    out.c_a[k] = quasi_steady_.at(alpha_a[k], mach).c_a;
  }
  return out;
}

}  // namespace rom
