#include "rom/frequency_domain.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "dynamics/harmonic_analysis.hpp"
#include "held_linear.hpp"

namespace rom {
namespace {

HarmonicPoint mix(const HarmonicPoint& lo, const HarmonicPoint& hi, double w) {
  HarmonicPoint p = lo;
  const auto f = [w](double a, double b) { return (1 - w) * a + w * b; };
  p.mach = f(lo.mach, hi.mach);
  p.reduced_frequency = f(lo.reduced_frequency, hi.reduced_frequency);
  p.amplitude_rad = f(lo.amplitude_rad, hi.amplitude_rad);
  p.theta_mean_rad = f(lo.theta_mean_rad, hi.theta_mean_rad);
  p.c_n_mean = f(lo.c_n_mean, hi.c_n_mean);
  p.c_a_mean = f(lo.c_a_mean, hi.c_a_mean);
  p.in_phase_per_rad = f(lo.in_phase_per_rad, hi.in_phase_per_rad);
  p.out_of_phase_per_rad = f(lo.out_of_phase_per_rad, hi.out_of_phase_per_rad);
  p.phase_lead_deg = f(lo.phase_lead_deg, hi.phase_lead_deg);
  p.a1 = f(lo.a1, hi.a1);
  p.a2 = f(lo.a2, hi.a2);
  p.run_id.clear();
  return p;
}

// Linear in k over the points of one Mach (sorted by k), held outside.
HarmonicPoint along_k(const std::vector<HarmonicPoint>& at_mach, double k) {
  return detail::held_linear(
      at_mach, k, [](const HarmonicPoint& p) { return p.reduced_frequency; }, mix);
}

}  // namespace

std::vector<HarmonicPoint> harmonic_points(const std::vector<RunSignals>& runs,
                                           double transient_cycles,
                                           std::vector<std::string>* notes) {
  std::vector<HarmonicPoint> points;
  for (const auto& r : runs) {
    if (r.kind != "forced" || r.motion_kind != "sinusoid" || !(r.reduced_frequency > 0.0)) continue;
    if (notes != nullptr && !r.s.empty() &&
        dynamics::whole_cycles_after_transient(r.s.back(), r.reduced_frequency, r.start_time,
                                               transient_cycles) < 1) {
      std::ostringstream note;
      note.precision(3);
      note << "frequency-domain: run " << r.id << " (k " << r.reduced_frequency << ") has "
           << (r.s.back() - r.start_time) * r.reduced_frequency / (2.0 * std::numbers::pi)
           << " cycles, less than one whole cycle after the " << transient_cycles
           << "-cycle transient: no harmonic point; the time-history fits use it";
      notes->push_back(note.str());
      continue;
    }
    dynamics::ForcedResponse response;
    try {
      response = dynamics::analyse_forced_sinusoid(r.s, r.theta, r.c_n, r.reduced_frequency,
                                                   r.start_time, transient_cycles);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("run " + r.id + ": " + e.what());  // which run is too short
    }
    const auto c_a =
        dynamics::first_harmonic(r.s, r.c_a, r.reduced_frequency, response.s_begin, response.s_end);
    HarmonicPoint p;
    p.run_id = r.id;
    p.mach = r.mach;
    p.reduced_frequency = r.reduced_frequency;
    p.amplitude_rad = response.theta_amplitude_rad;
    p.theta_mean_rad = response.theta.mean;
    p.c_n_mean = response.c_n.mean;
    p.c_a_mean = c_a.mean;
    p.in_phase_per_rad = response.in_phase_per_rad;
    p.out_of_phase_per_rad = response.out_of_phase_per_rad;
    p.phase_lead_deg = response.phase_lead_deg;
    p.a1 = response.a1;
    p.a2 = response.a2;
    p.cycles = response.cycles;
    p.c_n_rms_residual = response.c_n.rms_residual;
    points.push_back(p);
  }
  return points;
}

FrequencyDomainModel::FrequencyDomainModel(std::vector<HarmonicPoint> points, double reference_k,
                                           QuasiSteadyTable quasi_steady)
    : points_(std::move(points)),
      reference_k_(reference_k),
      quasi_steady_(std::move(quasi_steady)) {
  if (points_.empty()) {
    throw std::invalid_argument("no forced sinusoids to build a frequency-domain model from");
  }
  std::sort(points_.begin(), points_.end(), [](const HarmonicPoint& a, const HarmonicPoint& b) {
    return a.mach != b.mach ? a.mach < b.mach : a.reduced_frequency < b.reduced_frequency;
  });
  if (!(reference_k_ > 0.0)) {
    reference_k_ = points_.front().reduced_frequency;
    for (const auto& p : points_) reference_k_ = std::min(reference_k_, p.reduced_frequency);
  }
  // Sines at the same Mach and k (an amplitude sweep) are one point of the model, their mean: it
  // has no amplitude dependence, and interpolation in k needs distinct frequencies.
  int merged = 1;  // points in by_mach_.back().back()
  for (const auto& p : points_) {
    if (by_mach_.empty() || p.mach - by_mach_.back().front().mach > 1e-3) {
      by_mach_.emplace_back();
    } else if (std::abs(p.reduced_frequency - by_mach_.back().back().reduced_frequency) <=
               1e-9 * p.reduced_frequency) {
      HarmonicPoint& mean = by_mach_.back().back();
      ++merged;
      mean = mix(mean, p, 1.0 / merged);
      continue;
    }
    by_mach_.back().push_back(p);
    merged = 1;
  }
}

HarmonicPoint FrequencyDomainModel::at(double reduced_frequency, double mach) const {
  std::vector<HarmonicPoint> per_mach;
  for (const auto& g : by_mach_) per_mach.push_back(along_k(g, reduced_frequency));
  return detail::held_linear(
      per_mach, mach, [](const HarmonicPoint& p) { return p.mach; }, mix);
}

dynamics::AeroCoefficients FrequencyDomainModel::evaluate(const dynamics::AeroInput& input,
                                                          std::span<const double>,
                                                          std::span<double>) const {
  const auto p = at(reference_k_, input.mach);
  const double rate =
      input.speed_m_s > 0.0 ? input.theta_rate_rad_s * input.diameter_m / input.speed_m_s : 0.0;
  dynamics::AeroCoefficients c;
  c.c_n = p.c_n_mean + p.in_phase_per_rad * (input.angle_of_attack_rad - p.theta_mean_rad) +
          p.out_of_phase_per_rad / p.reduced_frequency * rate;
  c.c_a = quasi_steady_.empty() ? p.c_a_mean
                                : quasi_steady_.at(input.angle_of_attack_rad, input.mach).c_a;
  return c;
}

std::vector<double> FrequencyDomainModel::predict_c_n(const std::vector<double>& alpha,
                                                      const std::vector<double>& rate, double mach,
                                                      double k_run) const {
  const auto p = at(k_run > 0.0 ? k_run : reference_k_, mach);
  std::vector<double> out(alpha.size());
  for (std::size_t k = 0; k < alpha.size(); ++k) {
    out[k] = p.c_n_mean + p.in_phase_per_rad * (alpha[k] - p.theta_mean_rad) +
             p.out_of_phase_per_rad / p.reduced_frequency * rate[k];
  }
  return out;
}

std::vector<double> FrequencyDomainModel::predict_c_a(const std::vector<double>& alpha,
                                                      double mach) const {
  const auto p = at(reference_k_, mach);
  std::vector<double> out(alpha.size());
  for (std::size_t k = 0; k < alpha.size(); ++k) {
    out[k] = quasi_steady_.empty() ? p.c_a_mean : quasi_steady_.at(alpha[k], mach).c_a;
  }
  return out;
}

}  // namespace rom
