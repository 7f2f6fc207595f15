#include "rom/indicial.hpp"

#include <cmath>
#include <stdexcept>
#include <utility>

#include "lag_filter.hpp"

namespace rom {
namespace {

double sum(const std::vector<double>& v) {
  double total = 0.0;
  for (double x : v) total += x;
  return total;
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
  offsets_.push_back(0);
  for (const auto& p : parameters_) {
    for (const auto* phi : {&p.normal, &p.rate, &p.axial}) {
      if (const auto problem = phi->validate()) throw std::invalid_argument(*problem);
    }
    offsets_.push_back(offsets_.back() + p.normal.terms() + p.rate.terms() + p.axial.terms());
  }
  for (std::size_t i = 1; i < parameters_.size(); ++i) {
    if (!(parameters_[i].mach > parameters_[i - 1].mach)) {
      throw std::invalid_argument("indicial parameter sets must be in increasing Mach");
    }
  }
}

int IndicialModel::internal_state_count() const { return offsets_.back(); }

IndicialModel::Bracket IndicialModel::bracket(double mach) const {
  const std::size_t n = parameters_.size();
  if (n == 1 || !(mach > parameters_.front().mach)) return {0, 0, 0.0};
  if (!(mach < parameters_.back().mach)) return {n - 1, n - 1, 0.0};
  std::size_t hi = 1;
  while (parameters_[hi].mach < mach) ++hi;
  const double lo_mach = parameters_[hi - 1].mach;
  return {hi - 1, hi, (mach - lo_mach) / (parameters_[hi].mach - lo_mach)};
}

double IndicialModel::normal_step_response(double s, double mach) const {
  const Bracket b = bracket(mach);
  return (1.0 - b.w) * parameters_[b.lo].normal.value(s) + b.w * parameters_[b.hi].normal.value(s);
}

double IndicialModel::c_n_per_acceleration(double mach) const {
  const Bracket b = bracket(mach);
  return (1.0 - b.w) * parameters_[b.lo].acceleration_derivative +
         b.w * parameters_[b.hi].acceleration_derivative;
}

void IndicialModel::initial_internal_states(const dynamics::AeroInput& input,
                                            std::span<double> states) const {
  const double rate =
      input.speed_m_s > 0.0 ? input.theta_rate_rad_s * input.diameter_m / input.speed_m_s : 0.0;
  int j = 0;
  for (const auto& p : parameters_) {
    for (int i = 0; i < p.normal.terms(); ++i) states[j++] = input.angle_of_attack_rad;
    for (int i = 0; i < p.rate.terms(); ++i) states[j++] = rate;
    for (int i = 0; i < p.axial.terms(); ++i) states[j++] = input.angle_of_attack_rad;
  }
}

dynamics::AeroCoefficients IndicialModel::set_loads(const IndicialParameters& p,
                                                    const dynamics::AeroInput& input,
                                                    double s_per_t, const double* w,
                                                    double* w_rate) const {
  const double rate = s_per_t > 0.0 ? input.theta_rate_rad_s / s_per_t : 0.0;
  const double alpha = input.angle_of_attack_rad;
  int j = 0;
  const double alpha_e = effective(p.normal, alpha, w);
  for (int i = 0; i < p.normal.terms(); ++i, ++j) {
    w_rate[j] = s_per_t * p.normal.b[i] * (alpha - w[j]);
  }
  const double rate_e = effective(p.rate, rate, w + j);
  for (int i = 0; i < p.rate.terms(); ++i, ++j) {
    w_rate[j] = s_per_t * p.rate.b[i] * (rate - w[j]);
  }
  const double alpha_a = effective(p.axial, alpha, w + j);
  for (int i = 0; i < p.axial.terms(); ++i, ++j) {
    w_rate[j] = s_per_t * p.axial.b[i] * (alpha - w[j]);
  }
  const auto normal = quasi_steady_.at(alpha_e, input.mach);
  const double acceleration = s_per_t > 0.0 ? input.theta_accel_rad_s2 / (s_per_t * s_per_t) : 0.0;
  return {quasi_steady_.at(alpha_a, input.mach).c_a,
          normal.c_n + p.rate_derivative_at(input.angle_of_attack_rad) * rate_e +
              p.acceleration_derivative * acceleration,
          normal.c_m};
}

dynamics::AeroCoefficients IndicialModel::evaluate(const dynamics::AeroInput& input,
                                                   std::span<const double> states,
                                                   std::span<double> state_rates) const {
  // ds/dt = U / D turns the lag equations in s into equations in t.
  const double s_per_t = input.diameter_m > 0.0 ? input.speed_m_s / input.diameter_m : 0.0;
  const Bracket b = bracket(input.mach);
  dynamics::AeroCoefficients out{0.0, 0.0, 0.0};
  for (std::size_t i = 0; i < parameters_.size(); ++i) {
    const auto c = set_loads(parameters_[i], input, s_per_t, states.data() + offsets_[i],
                             state_rates.data() + offsets_[i]);
    const double weight = (i == b.lo ? 1.0 - b.w : 0.0) + (i == b.hi ? b.w : 0.0);
    if (weight == 0.0) continue;
    out.c_a += weight * c.c_a;
    out.c_n += weight * c.c_n;
    out.c_m += weight * c.c_m;
  }
  return out;
}

OpenLoopPrediction IndicialModel::predict(const std::vector<double>& s,
                                          const std::vector<double>& alpha,
                                          const std::vector<double>& rate, double mach,
                                          const std::vector<double>& acceleration) const {
  const Bracket b = bracket(mach);
  OpenLoopPrediction out;
  out.c_a.assign(s.size(), 0.0);
  out.c_n.assign(s.size(), 0.0);
  out.c_m.assign(s.size(), 0.0);
  for (const auto& [index, weight] : {std::pair{b.lo, 1.0 - b.w}, std::pair{b.hi, b.w}}) {
    if (weight == 0.0) continue;
    const IndicialParameters& p = parameters_[index];
    const auto alpha_e = effective_input(p.normal, s, alpha);
    const auto rate_e = effective_input(p.rate, s, rate);
    const auto alpha_a = effective_input(p.axial, s, alpha);
    for (std::size_t k = 0; k < s.size(); ++k) {
      const auto normal = quasi_steady_.at(alpha_e[k], mach);
      out.c_n[k] +=
          weight * (normal.c_n + p.rate_derivative_at(alpha[k]) * rate_e[k] +
                    (acceleration.empty() ? 0.0 : p.acceleration_derivative * acceleration[k]));
      out.c_m[k] += weight * normal.c_m;
      out.c_a[k] += weight * quasi_steady_.at(alpha_a[k], mach).c_a;
    }
  }
  return out;
}

}  // namespace rom
