#pragma once
// The wake-oscillator model: the indicial model's forced response plus the wake's own,
// self-excited side force, a van der Pol oscillator coupled to the motion (in the manner of the
// wake oscillators of vortex-induced vibration, e.g. Facchinetti, de Langre and Biolley 2004).
// In nondimensional time s = t U / D, with q = theta' and q' = theta'':
//   c_n = c_n,indicial(alpha, q, q') + (C / 2) y,
//   y'' + eps w (y^2 - 1) y' + w^2 y = G_q q + G_a q',
// y the wake variable (a limit cycle of amplitude near 2 when uncoupled, so that C is the
// amplitude of the wake's c_n), w its angular frequency (the Strouhal number St = w / 2 pi in
// D / U), eps the nonlinearity (how fast the wake returns to its cycle), G_q and G_a the
// coupling of the motion's rate and acceleration into the wake (lock-in). c_a and c_m are the
// indicial model's. The wake starts from a given (y, y') (by default at its cycle's crest).

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "rom/indicial.hpp"
#include "rom/indicial_fit.hpp"
#include "rom/training_data.hpp"

namespace rom {

struct WakeParameters {
  double mach = 0.0;
  double frequency = 0.0;  ///< w, per unit s; the uncoupled cycle's frequency is w (1 - eps^2/16)
  double amplitude = 0.0;  ///< C: the wake's c_n amplitude on its cycle
  double epsilon = 0.0;
  double rate_coupling = 0.0;          ///< G_q
  double acceleration_coupling = 0.0;  ///< G_a
};

/// The wake's state at the start of a run: y and dy/ds.
struct WakeState {
  double y = 2.0, rate = 0.0;
};

class WakeOscillatorModel final : public dynamics::AeroModel {
 public:
  /// One parameter set per training Mach of the forced model, increasing (linear between them).
  WakeOscillatorModel(IndicialModel forced, std::vector<WakeParameters> wake,
                      WakeState initial = {});
  std::string name() const override { return "wake-oscillator"; }
  int internal_state_count() const override { return forced_.internal_state_count() + 2; }
  void initial_internal_states(const dynamics::AeroInput& input,
                               std::span<double> states) const override;
  dynamics::AeroCoefficients evaluate(const dynamics::AeroInput& input,
                                      std::span<const double> states,
                                      std::span<double> state_rates) const override;
  double c_n_per_acceleration(double mach) const override {
    return forced_.c_n_per_acceleration(mach);
  }

  WakeParameters at_mach(double mach) const;
  const IndicialModel& forced() const { return forced_; }
  const std::vector<WakeParameters>& wake() const { return wake_; }
  /// The same model with the wake starting from `initial`.
  WakeOscillatorModel starting_from(WakeState initial) const;
  /// The wake's state that makes its load (C / 2) y and that load's slope match `load` and
  /// `slope` (the part of c_n the forced model does not explain at a run's start, and its
  /// d / ds), kept within y^2 + (y' / w)^2 <= 9 (1.5 times the cycle's radius).
  WakeState state_for(double load, double slope, double mach) const;

 private:
  IndicialModel forced_;
  std::vector<WakeParameters> wake_;
  WakeState initial_;
};

/// The wake's state at the start of a forced or free run of `signals`: the c_n that the forced
/// model does not explain over the run's first samples (value and slope by a line through those
/// within 0.3 of the start), as WakeOscillatorModel::state_for. The first samples of a held-out
/// run thus set the wake's phase, as its first theta and rate set the motion's.
WakeState initial_wake_state(const WakeOscillatorModel& model, const RunSignals& signals);

struct WakeFitOptions {
  /// Sinusoids at k above this fraction of the shedding frequency are the lock-in runs: the
  /// forced part is fitted without them, and they set the coupling.
  double lock_in_fraction = 0.6;
  /// Samples this long after a run's start are left out of the shedding's statistics (the
  /// forced motion's start transient).
  double transient = 5.0;
  /// A shedding must leave an rms of at least this fraction of a run's c_n range: sub-percent
  /// ripple of a model's misfit (noise-free data) is no wake.
  double least_fluctuation = 0.01;
  std::optional<std::string> validate() const;
};

/// What the fitted model does on a forced training run: the wake's envelope, and for sinusoids
/// the first harmonic at the forcing frequency against RANS and what that harmonic leaves.
struct WakeRunMatch {
  std::string run_id, motion_kind;
  double reduced_frequency = 0.0, amplitude_rad = 0.0;
  bool lock_in = false;  ///< one of the runs left out of the forced part
  /// The largest rms of the unexplained c_n over one shedding period (RANS), and the rms of the
  /// model's error in that envelope over the run's periods.
  double envelope_rms = 0.0, envelope_error = 0.0;
  /// Sinusoids only (NaN for the other motions), per radian of forcing.
  double in_phase = NAN, out_of_phase = NAN;                  ///< RANS
  double model_in_phase = NAN, model_out_of_phase = NAN;      ///< the wake model's
  double forced_in_phase = NAN, forced_out_of_phase = NAN;    ///< its forced part alone
  double fluctuation_rms = NAN, model_fluctuation_rms = NAN;  ///< what the harmonic leaves
  double shedding_frequency = 0.0;  ///< the spectral peak of the unexplained c_n, per unit s
};

struct WakeMachFit {
  double mach = 0.0;
  WakeParameters parameters;
  /// The shedding's angular frequency per unit s as measured (the median spectral peak; the
  /// oscillator's cycle has it, so St = shedding_frequency / 2 pi).
  double shedding_frequency = 0.0;
  /// The saturated wake's rms (the upper quartile of the envelopes away from lock-in), from
  /// which C started.
  double fluctuation_rms = 0.0;
  std::string coupling;        ///< "rate" or "acceleration": the one that matched the runs best
  double harmonic_cost = 0.0;  ///< sum over the sines of |H_model - H_RANS|^2
  double envelope_cost = 0.0;  ///< sum over the forced runs of the envelope's mean square error
  /// The runs whose unexplained c_n gave the shedding's frequency and amplitude.
  std::vector<std::string> shedding_runs;
  std::vector<WakeRunMatch> runs;
};

struct WakeFit {
  IndicialFit forced;  ///< the forced part, without the lock-in runs
  std::vector<std::string> forced_runs, lock_in_runs;
  std::vector<WakeMachFit> per_mach;
  double fit_time_s = 0.0;
  WakeOscillatorModel model(const QuasiSteadyTable& table) const;
};

/// Fits the model to the forced training runs of `train`:
///  1. the shedding frequency w is the median spectral peak (Hann window, parabolic peak) of the
///     c_n that `reference` (the indicial model of all the training runs) leaves, over the runs
///     whose forcing is away from that peak; C is sqrt(2) times the median of their rms;
///  2. the forced part is the indicial model refitted without the lock-in sinusoids (k above
///     lock_in_fraction w), so that it does not also carry what the wake does at lock-in;
///  3. eps, C and the coupling (rate or acceleration) by what every forced training run does,
///     simulated open loop from the run's wake state: the sinusoids' first harmonics of c_n
///     and every run's envelope (the wake's rms over each shedding period, which shows how the
///     wake grows from the run's start and where it saturates); a grid search in eps and the
///     gain, then a pattern search in eps, the gain and C.
/// Throws std::invalid_argument with a reason when the runs cannot show a shedding (no forced
/// run with 64 samples after the transient, no spectral peak below the Nyquist frequency, no
/// sinusoid).
WakeFit fit_wake_oscillator(const std::vector<RunSignals>& train, const QuasiSteadyTable& table,
                            const IndicialModel& reference, const IndicialFitOptions& indicial,
                            const WakeFitOptions& options);

/// The largest peak of a periodogram.
struct SpectralPeak {
  double frequency = 0.0;      ///< angular, per unit s; 0 when there is none
  double band_fraction = 0.0;  ///< of the power above `lowest`, within 0.8..1.25 of the peak
  /// The mean power between 0.4 and 0.6 of the peak's frequency (above `lowest`) over the mean
  /// within 0.9..1.1 of it (infinite when that lower band lies wholly below `lowest`).
  double side_ratio = 0.0;
  /// A peak that stands out: at least 30 % of the power near it and a quarter or less of its
  /// power density at half its frequency (white noise spreads its power evenly, red noise has
  /// more at the lower frequencies: neither has such a peak).
  bool prominent() const { return frequency > 0.0 && band_fraction >= 0.3 && side_ratio <= 0.25; }
};

/// The largest peak above `lowest` of x's periodogram on the uniform sample step ds (mean
/// removed, Hann window, zero-padded fourfold, the peak refined by a parabola through the log
/// powers).
SpectralPeak spectral_peak(const std::vector<double>& x, double ds, double lowest);

}  // namespace rom
