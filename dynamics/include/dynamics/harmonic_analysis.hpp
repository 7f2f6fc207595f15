#pragma once
// Frequency-domain processing of forced sinusoidal runs: the first harmonic of a signal over
// whole cycles after the transient, the in-phase and out-of-phase parts of the normal force
// relative to theta, its phase lead, and the coefficients A1, A2 of the paper's Eq. (5),
//   theta'' + A1 theta' + A2 theta = A3 c_n cos(theta),
// that make the forced motion a free solution (a neutral response) with A3 = 1.

#include <optional>
#include <string>
#include <vector>

namespace dynamics {

/// y(s) ~ mean + in_phase sin(k s) + quadrature cos(k s): the least-squares fit over the window.
struct Harmonic {
  double mean = 0.0;
  double in_phase = 0.0;    ///< coefficient of sin(k s)
  double quadrature = 0.0;  ///< coefficient of cos(k s)
  double amplitude() const;
  /// Phase of the harmonic (rad): y ~ mean + amplitude sin(k s + phase).
  double phase() const;
  double rms_residual = 0.0;  ///< of the fit, a measure of what the first harmonic misses
};

/// The first harmonic of (s, y) at reduced frequency k over the samples with s in
/// [s_begin, s_end]. Throws std::invalid_argument when the window holds fewer than 8 samples.
Harmonic first_harmonic(const std::vector<double>& s, const std::vector<double>& y, double k,
                        double s_begin, double s_end);

struct ForcedResponse {
  double reduced_frequency = 0.0;
  int cycles = 0;  ///< whole cycles analysed
  double s_begin = 0.0, s_end = 0.0;
  double theta_amplitude_rad = 0.0;
  Harmonic theta, c_n;
  /// c_n's first harmonic relative to theta's: c_n ~ c_n0 + (in_phase_per_rad (theta - mean) +
  /// out_of_phase_per_rad (theta' / k)), i.e. per radian of theta amplitude.
  double in_phase_per_rad = 0.0;
  double out_of_phase_per_rad = 0.0;
  /// Phase of c_n's harmonic minus theta's (deg), wrapped to (-180, 180]: positive when c_n
  /// leads the motion.
  double phase_lead_deg = 0.0;
  /// The same lead measured from the restoring direction (-theta): c_n of a statically stable
  /// body is against theta, so its lead on the restoring force is what damps or drives.
  double restoring_phase_lead_deg = 0.0;
  /// Eq. (5) with A3 = 1 in nondimensional time s: theta = A sin(k s) solves
  /// theta'' + A1 theta' + A2 theta = c_n when A2 = k^2 + in_phase_per_rad and
  /// A1 = out_of_phase_per_rad / k.
  double a1 = 0.0, a2 = 0.0;
  /// A1 of each whole cycle of the window on its own, in order: their spread says how far the
  /// response is from periodic, i.e. how well the window's A1 is known. (With the motion's
  /// period a whole number of uniform steps, the window's A1 is their mean.)
  std::vector<double> cycle_a1;
  double cycle_a1_min() const;
  double cycle_a1_max() const;
};

/// The number of whole cycles of 2 pi / k between `transient_cycles` cycles after the motion's
/// start `s0` and the last sample `s_last` (may be 0 or negative for a short run).
int whole_cycles_after_transient(double s_last, double k, double s0, double transient_cycles);

/// Analyses a forced sinusoid: whole cycles of 2 pi / k ending at the last sample and starting
/// after `transient_cycles` cycles from the motion's start `s0` (at least one cycle is used).
/// Throws std::invalid_argument when less than one whole cycle remains.
ForcedResponse analyse_forced_sinusoid(const std::vector<double>& s,
                                       const std::vector<double>& theta,
                                       const std::vector<double>& c_n, double k, double s0,
                                       double transient_cycles = 1.0);

/// A free response theta(s): its period from the zero crossings of theta - mean and the growth
/// of its peaks (log decrement), for neutral / diverging / converging verdicts.
struct FreeResponse {
  int half_cycles = 0;          ///< zero crossings found, minus one
  double period = 0.0;          ///< 2 x the mean spacing of the crossings, in units of s
  std::vector<double> peaks;    ///< |theta - mean| at each half cycle's extremum, in order
  std::vector<double> extrema;  ///< theta at each half cycle's extremum (signed), in order
  double equilibrium = 0.0;     ///< the mean the response was analysed about
  /// Geometric-mean ratio of successive peaks per whole cycle (1: neutral, > 1: growing).
  double growth_per_cycle = 1.0;
  /// -ln(growth) / (2 pi): the damping ratio of the response (negative when it grows).
  double damping_ratio = 0.0;
};

/// A free oscillation's verdict from the growth of its extrema (a Monte-Carlo descent's, a
/// free RANS run's): "converging" when they
/// shrink by more than the neutral band per cycle, "diverging" when they grow by more, "neutral"
/// otherwise; "undetermined" with fewer than four extrema (less than about one and a half
/// cycles), and for a failed sample.
enum class Stability { converging, neutral, diverging, undetermined };
/// "converging", "neutral", "diverging", "undetermined".
std::string to_string(Stability stability);
/// The verdict for a growth per cycle (geometric mean of successive peaks' ratios, squared per
/// half cycle) and a neutral band (0.02: within 2 % per cycle).
Stability stability_of(double growth_per_cycle, double neutral_band);

/// Analyses theta(s) after s_begin about `mean`; throws std::invalid_argument when fewer than
/// two whole half cycles (three zero crossings) are present.
FreeResponse analyse_free_response(const std::vector<double>& s, const std::vector<double>& theta,
                                   double mean = 0.0, double s_begin = 0.0);

/// The same about the response's own equilibrium, estimated from its extrema: a decaying (or
/// growing) oscillation about m has e_k - m = -rho (e_(k-1) - m) for successive extrema, so a
/// least-squares line e_k = c - rho e_(k-1) through three or more extrema gives m = c / (1 + rho).
/// The crossings are then those of m (iterated, starting from 0, or from the record's mean when
/// theta crosses 0 fewer than three times). A free run whose flow carries a
/// steady side force at theta = 0 (an asymmetric wake) settles about m != 0; analysed about 0 its
/// peaks alternate in size and its damping ratio measures the offset, not the damping. With fewer
/// than three extrema the equilibrium stays 0.
FreeResponse analyse_free_response_about_equilibrium(const std::vector<double>& s,
                                                     const std::vector<double>& theta,
                                                     double s_begin = 0.0);

}  // namespace dynamics
