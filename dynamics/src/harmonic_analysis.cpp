#include "dynamics/harmonic_analysis.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <tuple>
#include <utility>

namespace dynamics {

double Harmonic::amplitude() const { return std::hypot(in_phase, quadrature); }
double Harmonic::phase() const { return std::atan2(quadrature, in_phase); }

Harmonic first_harmonic(const std::vector<double>& s, const std::vector<double>& y, double k,
                        double s_begin, double s_end) {
  if (s.size() != y.size()) throw std::invalid_argument("first_harmonic: series differ in length");
  std::vector<size_t> rows;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] >= s_begin - 1e-9 && s[i] <= s_end + 1e-9) rows.push_back(i);
  }
  if (rows.size() < 8) {
    throw std::invalid_argument("first_harmonic: fewer than 8 samples in the analysis window");
  }
  // Least squares with the samples weighted by the time each one stands for (trapezoid), so
  // that uneven sampling does not bias the harmonic.
  Eigen::MatrixXd a(rows.size(), 3);
  Eigen::VectorXd b(rows.size());
  for (size_t r = 0; r < rows.size(); ++r) {
    const size_t i = rows[r];
    const double before = r > 0 ? s[i] - s[rows[r - 1]] : 0.0;
    const double after = r + 1 < rows.size() ? s[rows[r + 1]] - s[i] : 0.0;
    const double w = std::sqrt(0.5 * (before + after));
    a(r, 0) = w;
    a(r, 1) = w * std::sin(k * s[i]);
    a(r, 2) = w * std::cos(k * s[i]);
    b(r) = w * y[i];
  }
  const Eigen::Vector3d x = a.colPivHouseholderQr().solve(b);
  Harmonic h;
  h.mean = x(0);
  h.in_phase = x(1);
  h.quadrature = x(2);
  double sum = 0.0, total = 0.0;
  for (size_t r = 0; r < rows.size(); ++r) {
    const double e = (a.row(r).dot(x) - b(r));
    sum += e * e;
    total += a(r, 0) * a(r, 0);
  }
  h.rms_residual = std::sqrt(sum / total);
  return h;
}

int whole_cycles_after_transient(double s_last, double k, double s0, double transient_cycles) {
  const double available = (s_last - s0) * k / (2.0 * std::numbers::pi);
  return static_cast<int>(std::floor(available - transient_cycles + 1e-9));
}

ForcedResponse analyse_forced_sinusoid(const std::vector<double>& s,
                                       const std::vector<double>& theta,
                                       const std::vector<double>& c_n, double k, double s0,
                                       double transient_cycles) {
  if (s.empty() || s.size() != theta.size() || s.size() != c_n.size()) {
    throw std::invalid_argument("forced-response analysis: empty or unequal series");
  }
  if (!(k > 0.0)) throw std::invalid_argument("forced-response analysis: k must be > 0");
  const double period = 2.0 * std::numbers::pi / k;
  const int cycles = whole_cycles_after_transient(s.back(), k, s0, transient_cycles);
  if (cycles < 1) {
    throw std::invalid_argument("forced-response analysis: less than one whole cycle after the " +
                                std::to_string(transient_cycles) + "-cycle transient");
  }
  ForcedResponse r;
  r.reduced_frequency = k;
  r.cycles = cycles;
  r.s_end = s.back();
  r.s_begin = r.s_end - cycles * period;
  // The harmonics are referred to the motion's own phase, sin(k (s - s0)).
  std::vector<double> local(s.size());
  for (size_t i = 0; i < s.size(); ++i) local[i] = s[i] - s0;
  r.theta = first_harmonic(local, theta, k, r.s_begin - s0, r.s_end - s0);
  r.c_n = first_harmonic(local, c_n, k, r.s_begin - s0, r.s_end - s0);
  r.theta_amplitude_rad = r.theta.amplitude();
  if (!(r.theta_amplitude_rad > 0.0)) {
    throw std::invalid_argument("forced-response analysis: theta does not oscillate");
  }
  // c_n's harmonic rotated into theta's phase: the parts along sin and cos of theta's phase,
  // per radian of theta's amplitude.
  auto parts = [](const Harmonic& th, const Harmonic& cn) {
    const double phi = th.phase(), amp = th.amplitude();
    const double along = cn.in_phase * std::cos(phi) + cn.quadrature * std::sin(phi);
    const double across = -cn.in_phase * std::sin(phi) + cn.quadrature * std::cos(phi);
    return std::pair{along / amp, across / amp};
  };
  std::tie(r.in_phase_per_rad, r.out_of_phase_per_rad) = parts(r.theta, r.c_n);
  const double along = r.in_phase_per_rad, across = r.out_of_phase_per_rad;
  for (int c = 0; c < cycles; ++c) {
    const double b = r.s_begin - s0 + c * period;
    const Harmonic th = first_harmonic(local, theta, k, b, b + period);
    if (!(th.amplitude() > 0.0)) {
      throw std::invalid_argument("forced-response analysis: theta does not oscillate");
    }
    r.cycle_a1.push_back(parts(th, first_harmonic(local, c_n, k, b, b + period)).second / k);
  }
  auto wrap = [](double deg) {
    while (deg > 180.0) deg -= 360.0;
    while (deg <= -180.0) deg += 360.0;
    return deg;
  };
  const double lead = std::atan2(across, along) * 180.0 / std::numbers::pi;
  r.phase_lead_deg = wrap(lead);
  r.restoring_phase_lead_deg = wrap(lead - 180.0);
  // theta = A sin(k s) a free solution of theta'' + A1 theta' + A2 theta = c_n with
  // c_n - c_n0 = A (in sin + out cos): -k^2 + A2 = in, A1 k = out.
  r.a2 = k * k + r.in_phase_per_rad;
  r.a1 = r.out_of_phase_per_rad / k;
  return r;
}

double ForcedResponse::cycle_a1_min() const {
  return cycle_a1.empty() ? a1 : *std::min_element(cycle_a1.begin(), cycle_a1.end());
}

double ForcedResponse::cycle_a1_max() const {
  return cycle_a1.empty() ? a1 : *std::max_element(cycle_a1.begin(), cycle_a1.end());
}

std::string to_string(Stability stability) {
  switch (stability) {
    case Stability::converging:
      return "converging";
    case Stability::neutral:
      return "neutral";
    case Stability::diverging:
      return "diverging";
    case Stability::undetermined:
      return "undetermined";
  }
  return "undetermined";
}

Stability stability_of(double growth_per_cycle, double neutral_band) {
  if (!std::isfinite(growth_per_cycle)) return Stability::undetermined;
  if (growth_per_cycle > 1.0 + neutral_band) return Stability::diverging;
  if (growth_per_cycle < 1.0 - neutral_band) return Stability::converging;
  return Stability::neutral;
}

FreeResponse analyse_free_response(const std::vector<double>& s, const std::vector<double>& theta,
                                   double mean, double s_begin) {
  if (s.size() != theta.size()) throw std::invalid_argument("free response: series differ");
  std::vector<double> crossings;
  std::vector<size_t> crossing_index;
  for (size_t i = 1; i < s.size(); ++i) {
    if (s[i - 1] < s_begin) continue;
    const double a = theta[i - 1] - mean, b = theta[i] - mean;
    if ((a > 0.0) != (b > 0.0) && a != b) {
      crossings.push_back(s[i - 1] + (s[i] - s[i - 1]) * a / (a - b));
      crossing_index.push_back(i);
    }
  }
  if (crossings.size() < 3) {
    throw std::invalid_argument("free response: fewer than 3 crossings of its mean (" +
                                std::to_string(crossings.size()) + ")");
  }
  FreeResponse r;
  r.half_cycles = static_cast<int>(crossings.size()) - 1;
  r.period = 2.0 * (crossings.back() - crossings.front()) / r.half_cycles;
  r.equilibrium = mean;
  for (size_t k = 0; k + 1 < crossing_index.size(); ++k) {
    double peak = 0.0, extremum = mean;
    for (size_t i = crossing_index[k]; i < crossing_index[k + 1]; ++i) {
      if (std::abs(theta[i] - mean) > peak) {
        peak = std::abs(theta[i] - mean);
        extremum = theta[i];
      }
    }
    r.peaks.push_back(peak);
    r.extrema.push_back(extremum);
  }
  // Successive half-cycle peaks: ratio per half cycle, squared per cycle.
  double log_sum = 0.0;
  int count = 0;
  for (size_t k = 1; k < r.peaks.size(); ++k) {
    if (r.peaks[k - 1] > 0.0 && r.peaks[k] > 0.0) {
      log_sum += std::log(r.peaks[k] / r.peaks[k - 1]);
      ++count;
    }
  }
  if (count > 0) {
    const double log_growth = 2.0 * log_sum / count;
    r.growth_per_cycle = std::exp(log_growth);
    r.damping_ratio = -log_growth / (2.0 * std::numbers::pi);
  }
  return r;
}

FreeResponse analyse_free_response_about_equilibrium(const std::vector<double>& s,
                                                     const std::vector<double>& theta,
                                                     double s_begin) {
  FreeResponse r;
  try {
    r = analyse_free_response(s, theta, 0.0, s_begin);
  } catch (const std::invalid_argument&) {
    // Too few crossings of 0 (an equilibrium offset by more than the late amplitude): start
    // from the record's mean instead; if it too leaves fewer than 3 crossings, that throws.
    double sum = 0.0;
    size_t count = 0;
    for (size_t i = 0; i < s.size() && i < theta.size(); ++i) {
      if (s[i] >= s_begin) {
        sum += theta[i];
        ++count;
      }
    }
    if (count == 0) throw;
    r = analyse_free_response(s, theta, sum / static_cast<double>(count), s_begin);
  }
  double largest = 0.0;
  for (double p : r.peaks) largest = std::max(largest, p);
  for (int pass = 0; pass < 8 && r.extrema.size() >= 3; ++pass) {
    // Least squares of e_k = c - rho e_(k-1) over the successive pairs.
    const size_t n = r.extrema.size() - 1;
    double sx = 0.0, sy = 0.0, sxx = 0.0, sxy = 0.0;
    for (size_t k = 1; k <= n; ++k) {
      const double x = r.extrema[k - 1], y = r.extrema[k];
      sx += x;
      sy += y;
      sxx += x * x;
      sxy += x * y;
    }
    const double nn = static_cast<double>(n);
    const double det = nn * sxx - sx * sx;
    if (!(std::abs(det) > 0.0)) break;
    const double rho = -(nn * sxy - sx * sy) / det;
    const double c = (sy + rho * sx) / nn;
    if (!(rho > 0.0) || !std::isfinite(rho)) break;  // not an oscillation about one mean
    const double mean = c / (1.0 + rho);
    if (!std::isfinite(mean) || std::abs(mean - r.equilibrium) <= 1e-9 * largest) break;
    FreeResponse next;
    try {
      next = analyse_free_response(s, theta, mean, s_begin);
    } catch (const std::invalid_argument&) {
      break;  // the estimated mean leaves too few crossings: keep the last analysis
    }
    r = std::move(next);
  }
  return r;
}

}  // namespace dynamics
