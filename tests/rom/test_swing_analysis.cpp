// Amplitude-dependent damping: the swing analysis against the energy balance in closed form, its
// limit cycle against long closed-loop flights of the same model, and the fitter recovering
// C_Nq(alpha) from sinusoids at several amplitudes.
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>
#include <vector>

#include "dynamics/harmonic_analysis.hpp"
#include "rom/indicial.hpp"
#include "rom/indicial_fit.hpp"
#include "rom/simulation.hpp"
#include "rom/swing_analysis.hpp"
#include "rom/synthetic.hpp"
#include "rom/training_data.hpp"
#include "support/scratch_directory.hpp"

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// (1 / pi) int_0^2pi C_Nq(A sin p) cos(A sin p) cos^2 p dp, C_Nq = d0 + d2 alpha^2: the damping
// part of Eq. (5)'s c_n cos(theta) per unit theta' (midpoint rule, 4000 points: exact to 1e-12
// for this periodic integrand).
double equivalent_damping(double a, double d0, double d2) {
  const int n = 4000;
  double sum = 0.0;
  for (int i = 0; i < n; ++i) {
    const double p = 2.0 * std::numbers::pi * (i + 0.5) / n, x = a * std::sin(p);
    sum += (d0 + d2 * x * x) * std::cos(x) * std::cos(p) * std::cos(p);
  }
  return sum * 2.0 / n;
}

rom::QuasiSteadyTable linear(double c_n_alpha) {
  return rom::QuasiSteadyTable(
      {{"a", 0.3, -1.0, 1.7, -c_n_alpha, 0.0}, {"b", 0.3, 1.0, 1.7, c_n_alpha, 0.0}},
      {.mirror_one_sided = false});
}

}  // namespace

TEST_CASE("The swing analysis gives the energy balance's effective damping and limit cycle") {
  // No lags: c_n = -0.2 alpha + (0.35 - 3 alpha^2) q. Eq. (5) with A1 0.3: small swings grow
  // (0.35 > 0.3) and settle where A1 = the equivalent damping, 14.8 deg (0.35 - 3 A^2 / 4 = 0.3
  // without the cos(theta) of Eq. 5).
  rom::IndicialParameters p{0.3, {}, 0.35, 0.0, {}, {}};
  p.rate_derivative_alpha2 = -3.0;
  const rom::IndicialModel model(linear(-0.2), {p});
  const auto eq = rom::StructuralEquation::from({0.3, 0.8, 1.0, 0.0, 0.0});
  std::vector<double> amplitudes;
  for (int deg = 1; deg <= 30; ++deg) amplitudes.push_back(deg * kDeg);
  const auto swings = rom::analyse_swings(model, eq, 0.3, amplitudes);
  REQUIRE(swings.points.size() == 30);
  for (const auto& pt : swings.points) {
    INFO("A " << pt.amplitude_rad / kDeg << " deg");
    REQUIRE(pt.oscillatory);
    CHECK(pt.effective_damping ==
          Approx(0.3 - equivalent_damping(pt.amplitude_rad, 0.35, -3.0)).margin(2e-5));
  }
  // The limit cycle: where the equivalent damping equals A1 (bisection on the closed form).
  double lo = 10 * kDeg, hi = 20 * kDeg;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (equivalent_damping(mid, 0.35, -3.0) > 0.3 ? lo : hi) = mid;
  }
  REQUIRE(swings.limit_cycles.size() == 1);
  CHECK(swings.limit_cycles[0].stable);
  CHECK(swings.limit_cycles[0].amplitude_rad == Approx(lo).epsilon(2e-3));
  // 14.8 deg without the cos(theta) of Eq. (5), which lowers it to 14.5.
  CHECK(lo / kDeg == Approx(14.49).margin(0.01));
  CHECK(swings.growth_at(5 * kDeg) > 1.0);
  CHECK(swings.growth_at(25 * kDeg) < 1.0);
  CHECK_THAT(swings.describe(), Catch::Contains("a stable limit cycle at 14.") &&
                                    Catch::Contains("small swings grow"));
  // A constant C_Nq above A1 everywhere: growth at every amplitude, no limit cycle.
  p.rate_derivative_alpha2 = 0.0;
  const auto growing =
      rom::analyse_swings(rom::IndicialModel(linear(-0.2), {p}), eq, 0.3, amplitudes);
  CHECK(growing.limit_cycles.empty());
  CHECK_THAT(growing.describe(), Catch::StartsWith("grows at every amplitude"));
}

TEST_CASE(
    "The predicted limit cycle of a model with lags is where its closed-loop flights settle") {
  // The synthetic truth (Jones' lags, C_Nq 0.35, C_Nq2 -3, apparent mass, cubic static curve)
  // in Eq. (5) of A1 0.2, A2 0.8: flown from 6 and from 24 deg, both swings settle on one cycle.
  // (The lags add damping at the swing's k 0.6: 0.06 at 2 deg with A1 0.3, no cycle there.)
  rom::SyntheticOptions o;
  o.rate_derivative_alpha2 = -3.0;
  const rom::IndicialModel model(rom::synthetic_quasi_steady(o), {rom::synthetic_truth(o, 0.3)});
  const rom::Equation5 eq5{0.2, o.a2, o.a3, 0.0, 0.0};
  std::vector<double> amplitudes;
  for (double deg = 2.0; deg <= 30.0; deg += 1.0) amplitudes.push_back(deg * kDeg);
  const auto swings =
      rom::analyse_swings(model, rom::StructuralEquation::from(eq5), 0.3, amplitudes);
  REQUIRE(swings.limit_cycles.size() == 1);
  REQUIRE(swings.limit_cycles[0].stable);
  const double predicted = swings.limit_cycles[0].amplitude_rad;
  std::vector<double> s;
  for (int k = 0; k <= 200000; ++k) s.push_back(0.01 * k);  // 2000 D/U
  for (double start_deg : {6.0, 24.0}) {
    auto eq = eq5;
    eq.theta0_rad = start_deg * kDeg;
    const auto flown = rom::free_response(model, rom::StructuralEquation::from(eq), s, 0.3, 0.02);
    REQUIRE(flown.theta.size() == s.size());
    const auto swing = dynamics::analyse_free_response_about_equilibrium(s, flown.theta).peaks;
    REQUIRE(swing.size() > 20);
    INFO("from " << start_deg << " deg: settles at " << swing.back() / kDeg << " deg, predicted "
                 << predicted / kDeg);
    CHECK(swing.back() == Approx(predicted).epsilon(0.02));
  }
}

TEST_CASE("The fit finds C_Nq(alpha) from sinusoids at three amplitudes") {
  rom::SyntheticOptions o;
  o.rate_derivative_alpha2 = -3.0;
  const support::ScratchDirectory scratch("rom-damping");
  rom::write_synthetic_dataset(scratch / "d.h5", o, datasets::make_provenance({}));
  const auto data = rom::split_dataset(datasets::read_file(scratch / "d.h5"));
  rom::IndicialFitOptions options;
  options.try_rate_lag = false;
  options.max_normal_terms = 2;
  options.max_axial_terms = 1;
  const auto fit =
      rom::fit_indicial(data.train, rom::QuasiSteadyTable(data.steady_train, {}), options);
  const auto& p = fit.per_mach.at(0).parameters;
  const auto& f = fit.per_mach.at(0).normal;
  INFO("C_Nq " << p.rate_derivative << ", C_Nq2 " << p.rate_derivative_alpha2 << ", C_Nq4 "
               << p.rate_derivative_alpha4);
  CHECK(p.rate_derivative_alpha2 == Approx(-3.0).epsilon(0.2));
  CHECK(p.rate_derivative == Approx(0.35).epsilon(0.05));
  bool found = false;
  for (std::size_t i = 0; i < f.parameter_names.size(); ++i) {
    if (f.parameter_names[i] != "C_Nq2") continue;
    found = true;
    CHECK(f.is_determined(i));
    CHECK(std::abs(f.parameters[i] + 3.0) < 3.0 * f.standard_deviation(i));
  }
  CHECK(found);
  // Without sinusoids of other amplitudes the term is not kept: the data cannot see it.
  rom::SyntheticOptions plain;
  const support::ScratchDirectory other("rom-no-damping");
  rom::write_synthetic_dataset(other / "d.h5", plain, datasets::make_provenance({}));
  const auto constant = rom::split_dataset(datasets::read_file(other / "d.h5"));
  const auto fit0 =
      rom::fit_indicial(constant.train, rom::QuasiSteadyTable(constant.steady_train, {}), options);
  for (const auto& c : fit0.normal_candidates) {
    if (c.chosen) CHECK(c.damping_terms == 0);
  }
}
