#include "rom/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "dynamics/harmonic_analysis.hpp"

namespace rom {

SignalError signal_error(const std::vector<double>& reference,
                         const std::vector<double>& prediction) {
  if (reference.empty() || reference.size() != prediction.size()) {
    throw std::invalid_argument("signals of different lengths or empty");
  }
  const auto [lo, hi] = std::minmax_element(reference.begin(), reference.end());
  SignalError e;
  e.range = *hi - *lo;
  double sum = 0.0, max = 0.0;
  for (std::size_t k = 0; k < reference.size(); ++k) {
    const double d = prediction[k] - reference[k];
    sum += d * d;
    max = std::max(max, std::abs(d));
  }
  const double rms = std::sqrt(sum / static_cast<double>(reference.size()));
  // A flat reference: errors relative to its magnitude instead (or absolute if zero).
  const double scale = e.range > 0.0 ? e.range : std::max(std::abs(*hi), 1.0);
  e.nrmse_percent = 100.0 * rms / scale;
  e.max_error_percent = 100.0 * max / scale;
  return e;
}

HarmonicError harmonic_error(const std::vector<double>& s, const std::vector<double>& reference,
                             const std::vector<double>& prediction, double k, double s_begin,
                             double s_end) {
  const auto r = dynamics::first_harmonic(s, reference, k, s_begin, s_end);
  const auto p = dynamics::first_harmonic(s, prediction, k, s_begin, s_end);
  HarmonicError e;
  e.amplitude_reference = r.amplitude();
  e.amplitude_prediction = p.amplitude();
  e.amplitude_error_percent =
      e.amplitude_reference > 0.0
          ? 100.0 * (e.amplitude_prediction - e.amplitude_reference) / e.amplitude_reference
          : 0.0;
  double d = (p.phase() - r.phase()) * 180.0 / std::numbers::pi;
  while (d > 180.0) d -= 360.0;
  while (d <= -180.0) d += 360.0;
  e.phase_error_deg = d;
  return e;
}

std::string stability_verdict(double growth_per_cycle, double tolerance) {
  if (growth_per_cycle > 1.0 + tolerance) return "unstable";
  if (growth_per_cycle < 1.0 - tolerance) return "stable";
  return "neutral";
}

ResponseComparison compare_free_responses(const std::vector<double>& s,
                                          const std::vector<double>& reference,
                                          const std::vector<double>& prediction,
                                          std::optional<double> mean, double verdict_tolerance) {
  ResponseComparison c;
  dynamics::FreeResponse r, p;
  const auto analyse = [&](const std::vector<double>& theta) {
    return mean ? dynamics::analyse_free_response(s, theta, *mean)
                : dynamics::analyse_free_response_about_equilibrium(s, theta);
  };
  try {
    r = analyse(reference);
  } catch (const std::invalid_argument& e) {
    c.message = std::string("the reference's period and damping not measured: ") + e.what();
    return c;
  }
  c.reference_measured = true;
  c.verdict_reference = stability_verdict(r.growth_per_cycle, verdict_tolerance);
  try {
    p = analyse(prediction);
  } catch (const std::invalid_argument& e) {
    c.message = std::string("the prediction does not oscillate like the reference: ") + e.what();
    c.verdict_prediction = "aperiodic";
    return c;
  }
  c.equilibrium_reference = r.equilibrium;
  c.equilibrium_prediction = p.equilibrium;
  c.period_reference = r.period;
  c.period_prediction = p.period;
  c.period_error_percent = 100.0 * (p.period - r.period) / r.period;
  c.growth_reference = r.growth_per_cycle;
  c.growth_prediction = p.growth_per_cycle;
  c.damping_ratio_reference = r.damping_ratio;
  c.damping_ratio_prediction = p.damping_ratio;
  c.damping_ratio_error = p.damping_ratio - r.damping_ratio;
  const std::size_t n = std::min(r.peaks.size(), p.peaks.size());
  double largest = 0.0, worst = 0.0;
  for (double v : r.peaks) largest = std::max(largest, v);
  for (std::size_t i = 0; i < n; ++i) worst = std::max(worst, std::abs(p.peaks[i] - r.peaks[i]));
  c.envelope_error_percent = largest > 0.0 ? 100.0 * worst / largest : 0.0;
  c.verdict_reference = stability_verdict(r.growth_per_cycle, verdict_tolerance);
  c.verdict_prediction = stability_verdict(p.growth_per_cycle, verdict_tolerance);
  c.verdicts_agree = c.verdict_reference == c.verdict_prediction;
  return c;
}

}  // namespace rom
