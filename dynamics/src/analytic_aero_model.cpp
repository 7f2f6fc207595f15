#include "dynamics/analytic_aero_model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace dynamics {

std::optional<std::string> AnalyticAeroOptions::validate() const {
  if (mach.empty() || mach.size() != c_a.size()) {
    return "mach and c_a must be non-empty and of the same length";
  }
  for (size_t i = 0; i < mach.size(); ++i) {
    if (!(mach[i] >= 0.0) || !std::isfinite(mach[i])) return "mach breakpoints must be >= 0";
    if (i > 0 && !(mach[i] > mach[i - 1])) return "mach breakpoints must increase";
    if (!std::isfinite(c_a[i])) return "c_a values must be finite";
  }
  if (!std::isfinite(c_n_alpha_per_rad)) return "c_n_alpha_per_rad must be finite";
  if (!std::isfinite(c_m_alpha_per_rad)) return "c_m_alpha_per_rad must be finite";
  return std::nullopt;
}

AnalyticQuasiSteadyModel::AnalyticQuasiSteadyModel(AnalyticAeroOptions options)
    : options_(std::move(options)) {
  if (const auto problem = options_.validate()) throw std::invalid_argument(*problem);
}

double AnalyticQuasiSteadyModel::axial_coefficient(double mach) const {
  const auto& m = options_.mach;
  const auto& c = options_.c_a;
  if (mach <= m.front()) return c.front();
  if (mach >= m.back()) return c.back();
  const size_t i = static_cast<size_t>(std::upper_bound(m.begin(), m.end(), mach) - m.begin());
  const double w = (mach - m[i - 1]) / (m[i] - m[i - 1]);
  return (1.0 - w) * c[i - 1] + w * c[i];
}

AeroCoefficients AnalyticQuasiSteadyModel::evaluate(const AeroInput& input, std::span<const double>,
                                                    std::span<double>) const {
  const PointFlow flow = flow_for(input);
  const double alpha = flow.angle_of_attack_rad;
  return {axial_coefficient(flow.mach), options_.c_n_alpha_per_rad * alpha,
          options_.c_m_alpha_per_rad * alpha};
}

}  // namespace dynamics
