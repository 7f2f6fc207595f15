#include "rom/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <span>

namespace rom {
namespace {

dynamics::AeroInput input_at(double s, double alpha, double rate, double mach,
                             double acceleration = 0.0) {
  dynamics::AeroInput in;
  in.theta_accel_rad_s2 = acceleration;
  in.time_s = s;
  in.theta_rad = alpha;
  in.angle_of_attack_rad = alpha;
  in.theta_rate_rad_s = rate;
  in.mach = mach;
  in.speed_m_s = 1.0;
  in.diameter_m = 1.0;
  in.dynamic_pressure_pa = 1.0;
  return in;
}

// One RK4 step of y' = f(s, y).
template <typename F>
void rk4(std::vector<double>& y, double s, double h, F&& f) {
  const std::size_t n = y.size();
  std::vector<double> k1(n), k2(n), k3(n), k4(n), tmp(n);
  f(s, y, k1);
  for (std::size_t i = 0; i < n; ++i) tmp[i] = y[i] + 0.5 * h * k1[i];
  f(s + 0.5 * h, tmp, k2);
  for (std::size_t i = 0; i < n; ++i) tmp[i] = y[i] + 0.5 * h * k2[i];
  f(s + 0.5 * h, tmp, k3);
  for (std::size_t i = 0; i < n; ++i) tmp[i] = y[i] + h * k3[i];
  f(s + h, tmp, k4);
  for (std::size_t i = 0; i < n; ++i) y[i] += h / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
}

// RK4 from each sample s[k-1] to the next in sub-steps of at most max_step; after each sample
// interval keep(s[k]) records it, or returns false to stop the march.
template <typename F, typename Keep>
void march(const std::vector<double>& s, double max_step, std::vector<double>& y, F&& f,
           Keep&& keep) {
  for (std::size_t k = 1; k < s.size(); ++k) {
    const double h_total = s[k] - s[k - 1];
    const int sub = std::max(1, static_cast<int>(std::ceil(h_total / max_step)));
    const double h = h_total / sub;
    for (int j = 0; j < sub; ++j) rk4(y, s[k - 1] + j * h, h, f);
    if (!keep(s[k])) break;
  }
}

void record(SimulatedLoads& out, double theta, double rate, double acceleration,
            const dynamics::AeroCoefficients& c) {
  out.theta.push_back(theta);
  out.rate.push_back(rate);
  out.acceleration.push_back(acceleration);
  out.c_a.push_back(c.c_a);
  out.c_n.push_back(c.c_n);
  out.c_m.push_back(c.c_m);
}

}  // namespace

SimulatedLoads open_loop(const dynamics::AeroModel& model, const std::vector<double>& s,
                         const std::vector<double>& alpha, const std::vector<double>& rate,
                         double mach, const std::vector<double>& acceleration, double max_step) {
  const auto accel = [&acceleration](std::size_t k) {
    return acceleration.empty() ? 0.0 : acceleration[k];
  };
  SimulatedLoads out;
  if (s.empty()) return out;
  const int n = model.internal_state_count();
  std::vector<double> x(n), dx(n);
  model.initial_internal_states(input_at(s[0], alpha[0], rate[0], mach), x);
  record(out, alpha[0], rate[0], accel(0),
         model.evaluate(input_at(s[0], alpha[0], rate[0], mach, accel(0)), x, dx));
  for (std::size_t k = 1; k < s.size(); ++k) {
    const double h_total = s[k] - s[k - 1];
    const int sub = std::max(1, static_cast<int>(std::ceil(h_total / max_step)));
    const double h = h_total / sub;
    const auto inputs = [&](double sv) {
      const double w = (sv - s[k - 1]) / h_total;
      return input_at(sv, (1 - w) * alpha[k - 1] + w * alpha[k],
                      (1 - w) * rate[k - 1] + w * rate[k], mach);
    };
    for (int j = 0; j < sub; ++j) {
      if (n > 0) {
        rk4(x, s[k - 1] + j * h, h,
            [&](double sv, const std::vector<double>& y, std::vector<double>& dy) {
              model.evaluate(inputs(sv), y, dy);
            });
      }
    }
    record(out, alpha[k], rate[k], accel(k),
           model.evaluate(input_at(s[k], alpha[k], rate[k], mach, accel(k)), x, dx));
  }
  return out;
}

StructuralEquation StructuralEquation::from(const Equation5& eq) {
  StructuralEquation e;
  e.damping = eq.a1;
  e.stiffness = eq.a2;
  const double a3 = eq.a3;
  e.gain = [a3](double theta) { return a3 * std::cos(theta); };
  e.theta0_rad = eq.theta0_rad;
  e.rate0 = eq.rate0;
  return e;
}

SimulatedLoads free_equation5(const dynamics::AeroModel& model, const Equation5& eq,
                              const std::vector<double>& s, double mach, double max_step) {
  return free_response(model, StructuralEquation::from(eq), s, mach, max_step);
}

SimulatedLoads free_response(const dynamics::AeroModel& model, const StructuralEquation& eq,
                             const std::vector<double>& s, double mach, double max_step) {
  SimulatedLoads out;
  if (s.empty()) return out;
  const int n = model.internal_state_count();
  // y = theta, theta', lag states
  std::vector<double> y(2 + n), scratch(n);
  y[0] = eq.theta0_rad;
  y[1] = eq.rate0;
  std::vector<double> x(n);
  model.initial_internal_states(input_at(s[0], y[0], y[1], mach), x);
  std::copy(x.begin(), x.end(), y.begin() + 2);
  const double apparent = model.c_n_per_acceleration(mach);
  const auto rhs = [&](double sv, const std::vector<double>& yv, std::vector<double>& dy) {
    const std::span<const double> states(yv.data() + 2, n);
    const std::span<double> rates(dy.data() + 2, n);
    const auto c = model.evaluate(input_at(sv, yv[0], yv[1], mach), states, rates);
    const double gain = eq.gain ? eq.gain(yv[0]) : 1.0;
    const double offset = eq.offset ? eq.offset(yv[0]) : 0.0;
    dy[0] = yv[1];
    dy[1] = (-eq.damping * yv[1] - eq.stiffness * yv[0] + offset + gain * c.c_n) /
            (1.0 - gain * apparent);
  };
  std::vector<double> dy(2 + n);
  const auto loads_now = [&](double sv) {
    rhs(sv, y, dy);  // the acceleration, for the apparent-mass part of the recorded c_n
    return model.evaluate(input_at(sv, y[0], y[1], mach, dy[1]),
                          std::span<const double>(y.data() + 2, n), scratch);
  };
  {
    const auto c = loads_now(s[0]);
    record(out, y[0], y[1], dy[1], c);
  }
  march(s, max_step, y, rhs, [&](double sv) {
    if (!std::isfinite(y[0]) || std::abs(y[0]) > std::numbers::pi) return false;
    const auto c = loads_now(sv);
    record(out, y[0], y[1], dy[1], c);
    return true;
  });
  return out;
}

SimulatedLoads free_response(const dynamics::AeroModel& model, const StructuralEquation& eq,
                             const TranslationEquation& tr, const std::vector<double>& s,
                             double mach0, double max_step) {
  SimulatedLoads out;
  if (s.empty()) return out;
  const int n = model.internal_state_count();
  // y = theta, theta', X, X', Y, Y', lag states (all in mesh units and s = t U0 / D)
  constexpr int kRigid = 6;
  std::vector<double> y(kRigid + n, 0.0), scratch(n);
  y[0] = eq.theta0_rad;
  y[1] = eq.rate0;
  struct Flight {
    dynamics::AeroInput input;
    double v = 1.0;
    double q = 1.0;  ///< the dynamic pressure over q0: (rho / rho0) v^2
    double density = 1.0;
  };
  const auto flight = [&](double sv, const std::vector<double>& yv) {
    Flight f;
    const double ux = 1.0 - yv[3], uy = -yv[5];  // the air's velocity at the body, over U0
    f.v = std::hypot(ux, uy);
    const AirRatios air = tr.air ? tr.air(sv - yv[2]) : AirRatios{};
    f.density = air.density;
    f.q = air.density * f.v * f.v;
    f.input.time_s = sv;
    f.input.theta_rad = yv[0];
    f.input.angle_of_attack_rad = yv[0] - std::atan2(uy, ux);
    f.input.theta_rate_rad_s = yv[1];
    // theta_accel_rad_s2 stays 0: the apparent-mass load is moved to the equation's left side.
    f.input.mach = mach0 * f.v / air.sound_speed;
    f.input.speed_m_s = f.v;  // time unit D / U0, length unit D
    f.input.diameter_m = 1.0;
    f.input.dynamic_pressure_pa = f.q;
    return f;
  };
  {
    std::vector<double> x(n);
    model.initial_internal_states(flight(s[0], y).input, x);
    std::copy(x.begin(), x.end(), y.begin() + kRigid);
  }
  // The loads of a state: the model's at theta'' = 0, and its apparent-mass load C theta'' / v^2
  // (C per nondimensional acceleration on the current speed) moved to the pitch equation's left
  // side: theta'' (1 - gain sigma C) = -c theta' - k theta + offset + gain sigma v^2 c_n,rest,
  // sigma = rho / rho0.
  struct Loads {
    dynamics::AeroCoefficients c;
    double theta_acceleration = 0.0, v = 1.0, q = 1.0;
  };
  const auto loads = [&](double sv, const std::vector<double>& yv, std::span<double> rates) {
    const Flight f = flight(sv, yv);
    const std::span<const double> states(yv.data() + kRigid, n);
    Loads l;
    l.v = f.v;
    l.q = f.q;
    l.c = model.evaluate(f.input, states, rates);
    const double gain = eq.gain ? eq.gain(yv[0]) : 1.0;
    const double offset = eq.offset ? eq.offset(yv[0]) : 0.0;
    const double apparent = model.c_n_per_acceleration(f.input.mach);
    l.theta_acceleration =
        (-eq.damping * yv[1] - eq.stiffness * yv[0] + offset + gain * f.q * l.c.c_n) /
        (1.0 - gain * f.density * apparent);
    l.c.c_n += apparent * l.theta_acceleration / (f.v * f.v);
    return l;
  };
  const auto rhs = [&](double sv, const std::vector<double>& yv, std::vector<double>& dy) {
    const Loads l = loads(sv, yv, std::span<double>(dy.data() + kRigid, n));
    const double c = std::cos(yv[0]), sn = std::sin(yv[0]);
    const double c_x = l.q * (l.c.c_a * c - l.c.c_n * sn), c_y = l.q * (l.c.c_a * sn + l.c.c_n * c);
    dy[0] = yv[1];
    dy[1] = l.theta_acceleration;
    dy[2] = yv[3];
    dy[3] = tr.gravity + tr.force_per_coefficient * c_x;
    dy[4] = yv[5];
    dy[5] = tr.force_per_coefficient * c_y;
  };
  const auto sample = [&](double sv) {
    const Loads l = loads(sv, y, scratch);
    record(out, y[0], y[1], l.theta_acceleration, l.c);
    out.speed_ratio.push_back(l.v);
  };
  sample(s[0]);
  march(s, max_step, y, rhs, [&](double sv) {
    if (!std::isfinite(y[0]) || std::abs(y[0]) > std::numbers::pi || !(y[3] < 1.0)) return false;
    sample(sv);
    return true;
  });
  return out;
}

}  // namespace rom
