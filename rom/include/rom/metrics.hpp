#pragma once
// How far a prediction is from the RANS signal it should reproduce: errors in percent of the
// reference signal's range, first-harmonic amplitude and phase errors, and for free responses the
// period, damping, envelope and the stable / neutral / unstable verdict.

#include <optional>
#include <string>
#include <vector>

namespace rom {

struct SignalError {
  double range = 0.0;          ///< max - min of the reference
  double nrmse_percent = 0.0;  ///< RMS error / range x 100
  double max_error_percent = 0.0;
};

/// Over the common samples; throws std::invalid_argument for different lengths or no samples.
SignalError signal_error(const std::vector<double>& reference,
                         const std::vector<double>& prediction);

struct HarmonicError {
  double amplitude_reference = 0.0, amplitude_prediction = 0.0;
  double amplitude_error_percent = 0.0;
  double phase_error_deg = 0.0;  ///< prediction minus reference, wrapped to (-180, 180]
};

/// The first harmonics at reduced frequency k over [s_begin, s_end].
HarmonicError harmonic_error(const std::vector<double>& s, const std::vector<double>& reference,
                             const std::vector<double>& prediction, double k, double s_begin,
                             double s_end);

/// "unstable" when the amplitude grows by more than `tolerance` per cycle, "stable" when it
/// decays by more, "neutral" otherwise.
std::string stability_verdict(double growth_per_cycle, double tolerance);

struct ResponseComparison {
  double period_reference = 0.0, period_prediction = 0.0, period_error_percent = 0.0;
  double growth_reference = 1.0, growth_prediction = 1.0;  ///< per cycle
  double damping_ratio_reference = 0.0, damping_ratio_prediction = 0.0;
  double damping_ratio_error = 0.0;     ///< prediction minus reference
  double envelope_error_percent = 0.0;  ///< peaks' largest difference / reference's largest peak
  /// The means each response was analysed about (estimated from its extrema, or the given one).
  double equilibrium_reference = 0.0, equilibrium_prediction = 0.0;
  std::string verdict_reference, verdict_prediction;
  bool verdicts_agree = false;
  std::string message;  ///< why a part could not be measured (too few cycles), empty otherwise
  /// The reference's period and damping could be measured (the comparison then fails if the
  /// prediction's cannot: it does not oscillate like the reference).
  bool reference_measured = false;
};

/// Period, damping and envelope of two free responses, each analysed about `mean`, or, without
/// one, each about its own equilibrium (dynamics::analyse_free_response_about_equilibrium): a RANS
/// run that settles about an offset and a model that settles about 0 are then compared on their
/// oscillations, and the offset is reported apart.
ResponseComparison compare_free_responses(const std::vector<double>& s,
                                          const std::vector<double>& reference,
                                          const std::vector<double>& prediction,
                                          std::optional<double> mean, double verdict_tolerance);

}  // namespace rom
