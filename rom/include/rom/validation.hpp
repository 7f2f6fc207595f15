#pragma once
// `pararom validate`: every model of a model set against every held-out run of a dataset, as
// free-run (simulation) comparisons only. Forced runs: open loop, the model given the RANS motion
// predicts c_a(t), c_n(t). Free runs: closed loop, the model with the run's structural equation
// from the run's initial conditions predicts theta(t). Each comparison is judged against
// thresholds; predictions outside the training envelope are flagged.

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "datasets/dataset_file.hpp"
#include "rom/metrics.hpp"
#include "rom/model_file.hpp"

namespace rom {

struct ValidationThresholds {
  double c_n_nrmse_percent = 10.0;
  double c_a_nrmse_percent = 20.0;
  double theta_nrmse_percent = 15.0;
  double phase_error_deg = 10.0;
  double amplitude_error_percent = 15.0;
  double period_error_percent = 5.0;
  double damping_ratio_error = 0.02;
  double verdict_tolerance = 0.02;  ///< growth per cycle within 1 +- this: neutral
  /// The models that must pass (the others are reported); empty: all.
  std::vector<std::string> required_models = {"indicial"};
  std::optional<std::string> validate() const;
};

struct Metric {
  std::string name;  ///< e.g. "c_n NRMSE %"
  double value = 0.0;
  double threshold = 0.0;  ///< |value| <= threshold passes; 0: reported only
  bool pass = true;
};

struct Comparison {
  std::string model, run_id, run_kind, mode;  ///< mode: "open loop" | "closed loop" | "steady"
  std::vector<Metric> metrics;
  std::vector<std::string> warnings;  ///< outside the training envelope, not measurable, ...
  bool pass = true;
  bool required = true;  ///< the model is one that must pass
  /// The signals compared (for plots): s, the reference and the prediction of the headline
  /// quantity (theta for free runs, c_n otherwise), and c_a.
  std::string quantity;
  std::vector<double> s, reference, prediction, c_a_reference, c_a_prediction;
};

struct ValidationReport {
  std::vector<Comparison> comparisons;
  std::vector<std::string> skipped;  ///< held-out runs no model could be checked on, and why
  /// Required models that were not checked at all: absent from the model file (not fitted), or
  /// with no held-out run they could be compared on; each makes the verdict fail.
  std::vector<std::string> unchecked_required;
  bool all_required_pass = true;
  int required_failures = 0;
};

/// The verdict in one sentence without a full stop: "every required model passes", or how many
/// comparisons of required models fail and which required models were not checked.
std::string verdict(const ValidationReport& report);

/// Throws std::invalid_argument when the dataset has no complete held-out runs.
ValidationReport validate_models(const ModelSet& models, const datasets::Dataset& dataset,
                                 const ValidationThresholds& thresholds);

}  // namespace rom
