#pragma once
// The fitted models of one dataset (`model.h5`): the quasi-steady table, the frequency-domain
// derivatives, the indicial model with its fit (residuals, BIC table, parameter covariance), the
// training envelope and the lineage (which runs trained, which were held out). `fit_models` is
// the whole of `pararom fit`; the file is a datasets::Document with format "pararom-model".

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "datasets/dataset_file.hpp"
#include "rom/arx.hpp"
#include "rom/frequency_domain.hpp"
#include "rom/indicial_fit.hpp"
#include "rom/quasi_steady.hpp"
#include "rom/wake_oscillator.hpp"

namespace rom {

/// Where the training data lay: predictions outside it are extrapolations.
struct TrainingEnvelope {
  double mach_min = 0.0, mach_max = 0.0;
  double alpha_min_rad = 0.0, alpha_max_rad = 0.0;  ///< steady sweep and forced motions
  double amplitude_max_rad = 0.0;                   ///< largest forced excursion about its centre
  double reduced_frequency_min = 0.0, reduced_frequency_max = 0.0;  ///< forced sinusoids
  double rate_max = 0.0;  ///< largest |d theta / ds| of the forced runs
};

/// A steady training point predicted by the quasi-steady curve through the other points.
struct QuasiSteadyLeaveOneOut {
  std::string run_id;
  double alpha_rad = 0.0, mach = 0.0;
  double c_n_error = 0.0, c_a_error = 0.0;  ///< NaN when too few points remain
};

struct FitOptions {
  IndicialFitOptions indicial;
  ArxOptions arx;
  QuasiSteadyOptions quasi_steady;
  WakeFitOptions wake;
  double reference_reduced_frequency = 0.0;  ///< frequency-domain model's k*; <= 0: lowest
  std::optional<std::string> validate() const {
    if (auto problem = indicial.validate()) return problem;
    return wake.validate();
  }
};

struct ModelSet {
  datasets::Provenance provenance;  ///< of the model file
  std::string dataset_path, dataset_created_utc, dataset_git_revision;
  std::string dataset_case_text;  ///< the dataset's case, for the validation thresholds
  std::vector<std::string> train_runs, heldout_runs, skipped_runs;
  TrainingEnvelope envelope;
  QuasiSteadyTable quasi_steady;
  std::vector<QuasiSteadyLeaveOneOut> quasi_steady_leave_one_out;  ///< one per steady run
  std::vector<HarmonicPoint> harmonics;
  double reference_reduced_frequency = 0.0;
  std::optional<IndicialFit> indicial;
  std::optional<ArxFit> arx;
  /// The indicial model refitted without the lock-in runs, with the wake's oscillator (when
  /// the training runs show a shedding).
  std::optional<WakeFit> wake;
  std::vector<std::string> notes;  ///< model families not fitted, and why
  double fit_time_s = 0.0;

  /// The models the set holds, each flyable by the trajectory simulator: quasi-steady,
  /// frequency-domain (when there were sinusoids), indicial, arx and wake-oscillator (when fitted).
  std::vector<std::shared_ptr<const dynamics::AeroModel>> models() const;
};

/// Fits every model family the training runs of `dataset` allow. Throws std::invalid_argument
/// with a one-line reason when the dataset has no held-out runs or nothing to fit from.
ModelSet fit_models(const datasets::Dataset& dataset, const std::string& dataset_path,
                    const FitOptions& options);

void write_model_file(const std::filesystem::path& file, const ModelSet& models);
/// Throws datasets::FormatError for a missing, truncated or foreign file.
ModelSet read_model_file(const std::filesystem::path& file);

}  // namespace rom
