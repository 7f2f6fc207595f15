#pragma once
// Monte-Carlo descent studies: dispersed physical inputs (initial attitude and rate, speed,
// altitude, masses, riser length, added mass, structural damping, fabric, atmospheric density)
// drawn per sample from a counter-based seed, so that sample i has the same inputs and result
// whatever the number of threads, ranks or shards; each sample flown by the trajectory simulator
// with one aerodynamic model; per-sample summaries and their statistics, with order-statistic
// (binomial) confidence on success levels.

#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "dynamics/aero_model.hpp"
#include "dynamics/harmonic_analysis.hpp"
#include "dynamics/trajectory.hpp"

namespace dynamics {

enum class Distribution { normal, truncated_normal, uniform, triangular };

/// "normal", "truncated-normal", "uniform", "triangular".
std::string to_string(Distribution distribution);
std::optional<Distribution> distribution_from_string(const std::string& name);

/// One dispersed input. `input` names what it sets (dispersion_inputs() lists them); the
/// parameters used: normal (mean, sd), truncated normal (mean, sd, low, high), uniform (low,
/// high), triangular (low, mode, high).
struct Dispersion {
  std::string input;
  Distribution distribution = Distribution::normal;
  double mean = 0.0, sd = 0.0, low = 0.0, high = 0.0, mode = 0.0;
  std::optional<std::string> validate() const;
};

/// The inputs a dispersion may set, with their units: theta_deg, theta_rate_deg_s, speed_m_s,
/// mach (the speed at the sample's initial altitude, applied after the others), altitude_m,
/// canopy_mass_kg, payload_mass_kg, riser_length_m, added_mass_kg, added_mass_coefficient,
/// a1_per_s, rayleigh_beta_s, damping_ratio, fabric_modulus_pa, fabric_thickness_m, density_scale.
const std::vector<std::pair<std::string, std::string>>& dispersion_inputs();

/// A deterministic stream of uniform and normal variates for one sample: splitmix64 seeded from
/// (seed, sample), so draws do not depend on any other sample.
class SampleRandom {
 public:
  SampleRandom(std::uint64_t seed, std::uint64_t sample);
  double uniform();  ///< in (0, 1)
  double normal();   ///< standard normal (Box-Muller)
  double draw(const Dispersion& d);

 private:
  std::uint64_t state_;
  std::uint64_t next();
  std::optional<double> spare_;
};

/// What counts as a successful descent.
struct SuccessCriterion {
  double max_abs_theta_rad = 0.2617993877991494;  ///< |theta| stays below (15 deg)
};

struct MonteCarloOptions {
  std::uint64_t seed = 1;
  long samples = 1000;
  /// Samples first, first + stride, ... below `samples` (shards / ranks: first = i, stride = N).
  long first = 0, stride = 1;
  SuccessCriterion success;
  /// Amplitude change per cycle within which a descent counts as neutral (the free responses'
  /// verdicts of `pararom generate` use the same 2 %).
  double neutral_band = 0.02;
  std::optional<std::string> validate() const;
};

/// One sample's inputs and outcome. Failed samples (invalid inputs, integrator failure) are kept
/// with their reason.
struct SampleResult {
  long index = 0;
  std::vector<double> inputs;  ///< one value per dispersion, in the order given
  Termination termination = Termination::failed;
  std::string failure;  ///< empty unless failed
  double max_abs_theta_rad = 0.0;
  double final_time_s = 0.0;
  double final_speed_m_s = 0.0;
  double final_altitude_m = 0.0;
  /// Time at which the end altitude was reached (NaN when the descent ended otherwise).
  double time_to_end_altitude_s = 0.0;
  bool success = false;  ///< not failed and |theta| below the criterion throughout
  /// Growth of theta's oscillation per cycle (its extrema about their own equilibrium; NaN when
  /// undetermined) and the verdict from it.
  double growth_per_cycle = std::numeric_limits<double>::quiet_NaN();
  Stability stability = Stability::undetermined;
};

/// Applies the sample's drawn values to a copy of the base model and initial conditions; throws
/// std::invalid_argument naming the input for an unknown one.
void apply_dispersion(const std::string& input, double value, DescentModel& model,
                      InitialConditions& initial);

/// A sample's own aerodynamic model (a ROM with its parameters dispersed), drawn from the
/// sample's stream after its physical inputs.
using SampleModel = std::function<std::shared_ptr<const AeroModel>(SampleRandom& random)>;

/// Flies the samples of `options` (OpenMP over samples; each thread its own simulator), calling
/// `progress(done, total)` from one thread now and then. Results are in sample order. With
/// `sample_model`, each sample flies the model it returns instead of `aero`.
std::vector<SampleResult> run_montecarlo(
    const DescentModel& model, const InitialConditions& initial, const AeroModel& aero,
    const TrajectoryOptions& trajectory, const std::vector<Dispersion>& dispersions,
    const MonteCarloOptions& options,
    const std::function<void(long done, long total)>& progress = {},
    const SampleModel& sample_model = {});

/// Summary statistics of one outcome over the samples that have it.
struct OutcomeStatistics {
  long count = 0;
  double mean = 0.0, sd = 0.0, min = 0.0, max = 0.0;
  double p01 = 0.0, p05 = 0.0, p50 = 0.0, p95 = 0.0, p99 = 0.0;
};
/// Percentiles by linear interpolation between order statistics (Hyndman & Fan type 7); NaNs
/// are left out.
OutcomeStatistics outcome_statistics(std::vector<double> values);

/// P(X <= k) for X ~ Binomial(n, p).
double binomial_cdf(long k, long n, double p);
/// The one-sided lower confidence bound on a success probability from `successes` of `n`
/// (Clopper-Pearson: the smallest p0 that the data do not reject at level 1 - confidence).
double success_lower_bound(long successes, long n, double confidence);
/// Samples needed, all successful, to show success probability >= level with `confidence`
/// (n = ln(1 - confidence) / ln(level)).
long samples_needed(double level, double confidence);
/// The regularised incomplete beta function I_x(a, b) (continued fraction, modified Lentz).
double regularised_beta(double x, double a, double b);
/// The Clopper-Pearson lower bound in its beta form, for a real number of successes: p_L with
/// I_(p_L)(s, n - s + 1) = 1 - confidence (for whole s, success_lower_bound).
double success_lower_bound_at(double successes, double n, double confidence);
/// Samples needed to show success probability >= level with `confidence` when a fraction
/// `success_fraction` of them succeeds (the observed rate): the smallest n whose n fraction
/// successes give a Clopper-Pearson bound >= level (success_lower_bound_at). -1 when the
/// fraction is not above the level (no n suffices) or n would exceed `cap`.
long samples_needed_at_rate(double level, double confidence, double success_fraction,
                            long cap = 10000000);

}  // namespace dynamics
