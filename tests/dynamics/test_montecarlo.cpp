#include <catch2/catch.hpp>
#include <cmath>
#include <set>

#include "dynamics/montecarlo.hpp"
#include "support/descent_fixtures.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;
using dynamics::Distribution;

namespace {

dynamics::Dispersion dispersion(const std::string& input, Distribution d, double a, double b,
                                double lo = 0.0, double hi = 0.0, double mode = 0.0) {
  dynamics::Dispersion x;
  x.input = input;
  x.distribution = d;
  x.mean = a;
  x.sd = b;
  x.low = lo;
  x.high = hi;
  x.mode = mode;
  return x;
}

// A study's flight: no end altitude, no outputs (as pararom montecarlo), tight tolerances.
dynamics::TrajectoryOptions study_flight(double end_time_s) {
  dynamics::TrajectoryOptions flight;
  flight.end_time_s = end_time_s;
  flight.end_altitude_m.reset();
  flight.output_interval_s = 0.0;
  flight.relative_tolerance = 1e-10;
  return flight;
}

// Sample mean and variance of n draws of one dispersion (samples 0 ... n-1, seed 7).
std::pair<double, double> moments(const dynamics::Dispersion& d, int n) {
  double sum = 0.0, squares = 0.0;
  for (int i = 0; i < n; ++i) {
    dynamics::SampleRandom random(7, static_cast<std::uint64_t>(i));
    const double v = random.draw(d);
    sum += v;
    squares += v * v;
  }
  const double mean = sum / n;
  return {mean, squares / n - mean * mean};
}

}  // namespace

TEST_CASE("Dispersions draw their distributions' closed-form moments") {
  // 200 000 draws: the sample mean's standard error is sd / 447; tolerances are 4-5 of them.
  const int n = 200000;
  SECTION("normal: mean 2, sd 3") {
    const auto [m, v] = moments(dispersion("theta_deg", Distribution::normal, 2.0, 3.0), n);
    CHECK_THAT(m, WithinAbs(2.0, 0.03));
    CHECK_THAT(v, WithinRel(9.0, 0.01));
  }
  SECTION("uniform on [1, 4]: mean 2.5, variance 9/12") {
    const auto [m, v] = moments(dispersion("speed_m_s", Distribution::uniform, 0, 0, 1.0, 4.0), n);
    CHECK_THAT(m, WithinAbs(2.5, 0.01));
    CHECK_THAT(v, WithinRel(0.75, 0.01));
  }
  SECTION("triangular (0, 1, 3): mean 4/3, variance (a^2+b^2+c^2-ab-ac-bc)/18 = 7/18") {
    const auto [m, v] =
        moments(dispersion("payload_mass_kg", Distribution::triangular, 0, 0, 0.0, 3.0, 1.0), n);
    CHECK_THAT(m, WithinAbs(4.0 / 3.0, 0.01));
    CHECK_THAT(v, WithinRel(7.0 / 18.0, 0.01));
  }
  SECTION("normal truncated to [0, inf) of mean 0, sd 1: the half-normal, mean sqrt(2/pi)") {
    const auto [m, v] = moments(
        dispersion("theta_rate_deg_s", Distribution::truncated_normal, 0.0, 1.0, 0.0, 50.0), n);
    CHECK_THAT(m, WithinAbs(std::sqrt(2.0 / M_PI), 0.01));
    CHECK_THAT(v, WithinRel(1.0 - 2.0 / M_PI, 0.01));
    for (int i = 0; i < 1000; ++i) {
      dynamics::SampleRandom random(1, static_cast<std::uint64_t>(i));
      const double x = random.draw(
          dispersion("theta_rate_deg_s", Distribution::truncated_normal, 0.0, 1.0, -0.5, 0.5));
      REQUIRE(x >= -0.5);
      REQUIRE(x <= 0.5);
    }
  }
}

TEST_CASE("Each sample's draws depend only on the seed and its index") {
  dynamics::SampleRandom a(42, 17), b(42, 17), c(42, 18), d(43, 17);
  const double first = a.uniform();
  CHECK(first == b.uniform());
  CHECK(first != c.uniform());
  CHECK(first != d.uniform());
}

TEST_CASE("Bad dispersions are refused with the reason") {
  CHECK(dispersion("nonsense", Distribution::normal, 0, 1).validate()->find("unknown input") !=
        std::string::npos);
  CHECK(dispersion("theta_deg", Distribution::normal, 0, -1).validate());
  CHECK(dispersion("theta_deg", Distribution::uniform, 0, 0, 2.0, 1.0).validate());
  CHECK(dispersion("theta_deg", Distribution::triangular, 0, 0, 0.0, 1.0, 2.0).validate());
  // A window 10 sd away from the mean holds nothing of the normal.
  CHECK(dispersion("theta_deg", Distribution::truncated_normal, 0, 1, 10.0, 11.0).validate());
  CHECK_FALSE(dispersion("theta_deg", Distribution::truncated_normal, 0, 1, -1.0, 1.0).validate());
}

TEST_CASE("Samples needed to show a success level at an observed success rate") {
  // The beta form of the Clopper-Pearson bound, for whole numbers of successes, is the binomial
  // form's (two independent computations: a continued fraction against binomial sums).
  for (const auto& [k, n] : {std::pair{8L, 10L}, std::pair{95L, 100L}, std::pair{9950L, 10000L}}) {
    CHECK_THAT(
        dynamics::success_lower_bound_at(static_cast<double>(k), static_cast<double>(n), 0.9),
        WithinAbs(dynamics::success_lower_bound(k, n, 0.9), 1e-9));
  }
  // I_x(1, 1) = x and I_x(a, 1) = x^a (closed forms).
  CHECK_THAT(dynamics::regularised_beta(0.3, 1.0, 1.0), WithinAbs(0.3, 1e-14));
  CHECK_THAT(dynamics::regularised_beta(0.7, 3.5, 1.0), WithinRel(std::pow(0.7, 3.5), 1e-12));
  // The definition: the returned n shows the level (n f successes give a bound >= level) and
  // n - 1 does not. At rate 1 it is the all-success count; at or below the level no n shows it.
  // Its scale: the Wald interval, n ~ z^2 f (1 - f) / (f - level)^2 (z = 1.2816 for 90 %),
  // asks 31 for f = 0.95 and level 0.9, a bound the exact one must exceed; a normal
  // approximation of the Beta(n f, n (1 - f) + 1) quantile (mean minus z sd) puts it near 75.
  for (const auto& [level, rate] :
       {std::pair{0.9, 0.95}, std::pair{0.99, 0.995}, std::pair{0.9, 0.999}}) {
    const long n = dynamics::samples_needed_at_rate(level, 0.9, rate);
    INFO("level " << level << ", rate " << rate << ": n " << n);
    REQUIRE(n > 1);
    const auto shown = [&](long m) {
      const double dm = static_cast<double>(m);
      return dynamics::success_lower_bound_at(rate * dm, dm, 0.9) >= level;
    };
    CHECK(shown(n));
    CHECK_FALSE(shown(n - 1));
    CHECK(n >= dynamics::samples_needed(level, 0.9));
  }
  const long n = dynamics::samples_needed_at_rate(0.9, 0.9, 0.95);
  CHECK(n > 31);
  CHECK(n < 100);
  CHECK(dynamics::samples_needed_at_rate(0.99, 0.9, 1.0) == dynamics::samples_needed(0.99, 0.9));
  CHECK(dynamics::samples_needed_at_rate(0.99, 0.9, 0.99) == -1);
  CHECK(dynamics::samples_needed_at_rate(0.99, 0.9, 0.9) == -1);
}

TEST_CASE("Order-statistic confidence on success levels") {
  // All n succeed: the bound is (1 - c)^(1/n) (closed form); 230 samples show 99 % with 90 %
  // confidence (0.99^230 = 0.0991 < 0.1, 0.99^229 = 0.1001).
  CHECK_THAT(dynamics::success_lower_bound(100, 100, 0.9), WithinRel(std::pow(0.1, 0.01), 1e-12));
  CHECK(dynamics::samples_needed(0.99, 0.9) == 230);
  CHECK(dynamics::samples_needed(0.999, 0.95) == 2995);
  CHECK(dynamics::success_lower_bound(0, 100, 0.9) == 0.0);
  // k of n: the bound p_L solves I_{p_L}(k, n - k + 1) = 1 - c, the regularised incomplete beta
  // function; checked by integrating the Beta(k, n - k + 1) density from 0 to p_L (Simpson),
  // independently of the binomial sums behind the bound.
  for (const auto& [k, n] : {std::pair{8L, 10L}, std::pair{95L, 100L}, std::pair{301L, 400L}}) {
    const double p = dynamics::success_lower_bound(k, n, 0.9);
    const double a = static_cast<double>(k), b = static_cast<double>(n - k + 1);
    const double log_norm = std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b);
    const int m = 20000;
    double integral = 0.0;
    for (int i = 0; i <= m; ++i) {
      const double x = p * i / m;
      const double f =
          x <= 0.0 ? 0.0 : std::exp(log_norm + (a - 1) * std::log(x) + (b - 1) * std::log1p(-x));
      integral += f * (i == 0 || i == m ? 1.0 : (i % 2 == 1 ? 4.0 : 2.0));
    }
    integral *= p / (3.0 * m);
    INFO(k << " of " << n << ": bound " << p);
    CHECK_THAT(integral, WithinAbs(0.1, 1e-6));
    CHECK(p < static_cast<double>(k) / static_cast<double>(n));
  }
  CHECK_THAT(dynamics::binomial_cdf(3, 10, 0.5), WithinAbs(176.0 / 1024.0, 1e-12));
  CHECK_THAT(dynamics::binomial_cdf(8, 10, 0.5), WithinAbs(1.0 - 11.0 / 1024.0, 1e-12));
}

TEST_CASE("Outcome statistics: percentiles by interpolation, NaNs left out") {
  const auto s = dynamics::outcome_statistics({5.0, 1.0, NAN, 3.0, 2.0, 4.0});
  CHECK(s.count == 5);
  CHECK_THAT(s.mean, WithinAbs(3.0, 1e-15));
  CHECK_THAT(s.sd, WithinAbs(std::sqrt(2.5), 1e-15));
  CHECK_THAT(s.p50, WithinAbs(3.0, 1e-15));
  CHECK_THAT(s.p95, WithinAbs(4.8, 1e-12));
  CHECK(s.min == 1.0);
  CHECK(s.max == 5.0);
}

TEST_CASE(
    "Monte-Carlo descents: each sample's terminal speed is its closed form, and the results "
    "do not depend on threads or shards") {
  // A vertical constant-drag descent in a constant atmosphere whose density is dispersed: each
  // sample ends at v_t = sqrt(W / k), k = rho s c_a S / 2 (the closed form of
  // test_trajectory.cpp), with its own density scale s.
  const double rho = 1.0, g = 9.81, c_a = 0.8;
  const auto model = support::constant_air_descent(dynamics::Formulation::consistent, rho, g);
  const dynamics::AnalyticQuasiSteadyModel aero(support::simple_aero(c_a, 0.0));
  const dynamics::TrajectoryOptions flight = study_flight(120.0);
  dynamics::InitialConditions initial;
  initial.altitude_m = 20000.0;
  initial.speed_m_s = 5.0;
  const std::vector<dynamics::Dispersion> dispersions = {
      dispersion("density_scale", Distribution::uniform, 0, 0, 0.8, 1.2),
      dispersion("speed_m_s", Distribution::triangular, 0, 0, 3.0, 8.0, 5.0)};
  dynamics::MonteCarloOptions options;
  options.seed = 11;
  options.samples = 60;
  const auto all = dynamics::run_montecarlo(model, initial, aero, flight, dispersions, options);
  REQUIRE(all.size() == 60);
  const auto m = dynamics::mass_properties(model.system, rho);
  for (const auto& r : all) {
    REQUIRE(r.failure.empty());
    REQUIRE(r.termination == dynamics::Termination::end_time);
    const double k =
        0.5 * rho * r.inputs[0] * c_a * dynamics::ParachuteSystem::reference_area_m2(4.4);
    CHECK_THAT(r.final_speed_m_s, WithinRel(std::sqrt(m.structural_kg() * g / k), 1e-6));
    CHECK(r.success);
  }
#ifdef _OPENMP
  // One thread against three, whatever OMP_NUM_THREADS the suite runs with (1 under ctest):
  // the same samples, bit for bit.
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const auto serial = dynamics::run_montecarlo(model, initial, aero, flight, dispersions, options);
  omp_set_num_threads(3);
  const auto three = dynamics::run_montecarlo(model, initial, aero, flight, dispersions, options);
  omp_set_num_threads(threads);
  REQUIRE(serial.size() == three.size());
  for (size_t i = 0; i < serial.size(); ++i) {
    CHECK(serial[i].index == three[i].index);
    CHECK(serial[i].inputs == three[i].inputs);
    CHECK(serial[i].final_speed_m_s == three[i].final_speed_m_s);
    CHECK(serial[i].max_abs_theta_rad == three[i].max_abs_theta_rad);
    CHECK(serial[i].final_time_s == three[i].final_time_s);
    CHECK(serial[i].termination == three[i].termination);
    CHECK(serial[i].stability == three[i].stability);
  }
#endif
  // Shards 0/3, 1/3, 2/3 together are the whole study, sample for sample.
  std::set<long> seen;
  for (long shard = 0; shard < 3; ++shard) {
    options.first = shard;
    options.stride = 3;
    for (const auto& r :
         dynamics::run_montecarlo(model, initial, aero, flight, dispersions, options)) {
      REQUIRE(seen.insert(r.index).second);
      CHECK(r.final_speed_m_s == all[r.index].final_speed_m_s);
    }
  }
  CHECK(seen.size() == all.size());
}

TEST_CASE("A sample with invalid inputs is recorded as failed with the reason, not dropped") {
  const auto model = support::constant_air_descent(dynamics::Formulation::consistent, 1.0, 9.81);
  const dynamics::AnalyticQuasiSteadyModel aero(support::simple_aero(0.8, 0.0));
  dynamics::TrajectoryOptions flight;
  flight.end_time_s = 5.0;
  flight.output_interval_s = 0.0;
  dynamics::InitialConditions initial;
  initial.altitude_m = 1000.0;
  initial.speed_m_s = 5.0;
  // Payload masses N(1, 2) kg: about a third are negative.
  const std::vector<dynamics::Dispersion> dispersions = {
      dispersion("payload_mass_kg", Distribution::normal, 1.0, 2.0)};
  dynamics::MonteCarloOptions options;
  options.samples = 40;
  const auto results = dynamics::run_montecarlo(model, initial, aero, flight, dispersions, options);
  REQUIRE(results.size() == 40);
  int failed = 0;
  for (const auto& r : results) {
    if (r.inputs[0] <= 0.0) {
      ++failed;
      CHECK(r.termination == dynamics::Termination::failed);
      CHECK(r.failure.find("invalid sample") != std::string::npos);
      CHECK_FALSE(r.success);
    } else {
      CHECK(r.failure.empty());
    }
  }
  CHECK(failed > 0);
}

TEST_CASE(
    "Each descent's stability flag follows the damping of its oscillation: the damped "
    "pendulum's closed-form growth per cycle") {
  // With c_n = 0 in a constant atmosphere theta obeys theta'' + c theta' + k sin(theta) = 0
  // (Eq. 1 with the structural damping c = a1 of StructuralDamping): from 0.2 deg, small
  // enough for sin(theta) = theta to 0.02 % over 30 s, its extrema grow by exp(-c pi / omega_d)
  // per cycle, omega_d = sqrt(k - c^2 / 4), k the gravity stiffness (about 5 cycles).
  // a1 is dispersed over [-0.15, 0.15] 1/s: growing swings are "diverging", decaying ones
  // "converging", those within the 2 % band "neutral". The extrema come from the integrator's
  // root finding with no outputs at all, as in a study.
  const double rho = 1.0, g = 9.81;
  const auto model = support::constant_air_descent(dynamics::Formulation::consistent, rho, g);
  const dynamics::AnalyticQuasiSteadyModel aero(support::simple_aero(0.8, 0.0));
  const dynamics::TrajectoryOptions flight = study_flight(30.0);
  dynamics::InitialConditions initial;
  initial.altitude_m = 20000.0;
  initial.speed_m_s = 10.0;
  initial.theta_rad = 0.2 * 0.017453292519943295;
  const std::vector<dynamics::Dispersion> dispersions = {
      dispersion("a1_per_s", Distribution::uniform, 0, 0, -0.15, 0.15)};
  dynamics::MonteCarloOptions options;
  options.seed = 5;
  options.samples = 24;
  const auto results = dynamics::run_montecarlo(model, initial, aero, flight, dispersions, options);
  const auto m = dynamics::mass_properties(model.system, rho);
  const double k = dynamics::pendulum_stiffness_per_s2(m, model.system.riser_length_m, g);
  int counts[3] = {0, 0, 0};
  for (const auto& r : results) {
    REQUIRE(r.failure.empty());
    const double c = r.inputs[0];
    const double expected = std::exp(-c * std::acos(-1.0) / std::sqrt(k - 0.25 * c * c));
    INFO("sample " << r.index << ": a1 " << c << " 1/s, growth per cycle " << r.growth_per_cycle
                   << " (closed form " << expected << ")");
    CHECK_THAT(r.growth_per_cycle, WithinRel(expected, 5e-3));
    CHECK(r.stability == dynamics::stability_of(expected, options.neutral_band));
    ++counts[static_cast<int>(r.stability)];
    // The largest swing is found between the (absent) outputs: for a growing swing it is the
    // last extremum's, above both the start and the end.
    if (expected > 1.1) {
      CHECK(r.max_abs_theta_rad > 1.5 * initial.theta_rad);
    }
  }
  CHECK(counts[0] > 0);  // converging
  CHECK(counts[2] > 0);  // diverging
}

TEST_CASE("A dispersed Mach number is the initial speed in each sample's own air") {
  // mach is declared before altitude_m, and still applied after it: each sample starts at its
  // Mach number times the US76 speed of sound at its own altitude (303.8 m/s at 9 km, 336.4 at
  // 1 km: a 10 % spread that a speed taken at the base altitude would miss). The descents last
  // 1 us (drag decelerates them by at most 500 m/s^2), so the final speed is the initial one to
  // 1e-5.
  auto model = support::constant_air_descent(dynamics::Formulation::consistent, 1.0, 9.81);
  model.atmosphere.model = dynamics::AtmosphereModel::us76;
  const dynamics::AnalyticQuasiSteadyModel aero(support::simple_aero(0.8, 0.0));
  dynamics::TrajectoryOptions flight;
  flight.end_time_s = 1e-6;
  flight.end_altitude_m.reset();
  flight.output_interval_s = 0.0;
  dynamics::InitialConditions initial;
  initial.altitude_m = 5000.0;
  initial.speed_m_s = 100.0;
  const std::vector<dynamics::Dispersion> dispersions = {
      dispersion("mach", Distribution::uniform, 0, 0, 0.3, 0.5),
      dispersion("altitude_m", Distribution::uniform, 0, 0, 1000.0, 9000.0)};
  dynamics::MonteCarloOptions options;
  options.samples = 16;
  const auto results = dynamics::run_montecarlo(model, initial, aero, flight, dispersions, options);
  const dynamics::Atmosphere air(model.atmosphere);
  for (const auto& r : results) {
    REQUIRE(r.failure.empty());
    const double expected = r.inputs[0] * air.at(r.inputs[1]).speed_of_sound_m_s;
    CHECK_THAT(r.final_speed_m_s, WithinRel(expected, 1e-4));
  }
}

TEST_CASE("Every dispersion input reaches the descent, in the direction its physics says") {
  // The paper's system over US76 with breathing (Eq. 4), the added mass following the air (so
  // that its coefficient counts) and a little structural damping (so that the growth per cycle
  // of the gravity pendulum, exp(-c pi / omega_d), responds to the stiffness and the damping).
  // Each input is set to a low and a high value (a normal of sd 0 draws its mean) and one outcome
  // must move the way the physics says: +1 rises, -1 falls, 0 moves (by more than 1e-6
  // relative) in a direction this test does not claim. The table must name every input.
  auto model = support::constant_air_descent(dynamics::Formulation::consistent, 1.0, 9.81);
  model.atmosphere.model = dynamics::AtmosphereModel::us76;
  model.flexible = true;
  model.system.added_mass_kg.reset();
  model.damping.a1_per_s = 0.03;
  // c_n = -c_a alpha: the load is about a drag along the velocity (c_n = 0 would leave a load
  // along the riser alone, which can feed a sideways drift and climb at large swings).
  const dynamics::AnalyticQuasiSteadyModel aero(support::simple_aero(0.8, -0.8));
  const dynamics::TrajectoryOptions flight = study_flight(40.0);
  dynamics::InitialConditions initial;
  initial.altitude_m = 3000.0;
  initial.speed_m_s = 13.0;  // about the terminal speed: no deceleration to excite the swing
  initial.theta_rad = 2.0 * 0.017453292519943295;
  enum Outcome { max_theta, final_speed, final_altitude, growth };
  struct Expectation {
    const char* input;
    double low, high;
    Outcome outcome;
    int direction;
  };
  const auto& s = model.system;
  const std::vector<Expectation> table = {
      {"theta_deg", 1.0, 3.0, max_theta, +1},
      {"theta_rate_deg_s", 0.0, 3.0, max_theta, +1},
      {"speed_m_s", 10.0, 30.0, final_altitude, -1},  // more height lost in the first seconds
      {"mach", 0.03, 0.09, final_altitude, -1},
      {"altitude_m", 3000.0, 4000.0, final_altitude, +1},
      {"canopy_mass_kg", 0.8 * s.canopy_mass_kg, 1.2 * s.canopy_mass_kg, final_speed, +1},
      {"payload_mass_kg", 0.8 * s.payload_mass_kg, 1.2 * s.payload_mass_kg, final_speed, +1},
      // a longer pendulum swings slower: more decay per cycle
      {"riser_length_m", 0.8 * s.riser_length_m, 1.2 * s.riser_length_m, growth, -1},
      {"added_mass_kg", 50.0, 200.0, growth, 0},
      {"added_mass_coefficient", 0.5, 1.5, growth, 0},
      {"a1_per_s", 0.02, 0.1, growth, -1},
      {"rayleigh_beta_s", 0.01, 0.1, growth, -1},
      {"damping_ratio", 0.01, 0.1, growth, -1},
      {"fabric_modulus_pa", 30e6, 300e6, final_speed, 0},
      {"fabric_thickness_m", 0.5e-4, 2e-4, final_speed, 0},
      {"density_scale", 0.8, 1.2, final_speed, -1},
  };
  std::set<std::string> named;
  for (const auto& e : table) named.insert(e.input);
  for (const auto& [input, unit] : dynamics::dispersion_inputs()) {
    INFO("input " << input << " (" << unit << ")");
    CHECK(named.count(input) == 1);
  }
  CHECK(named.size() == dynamics::dispersion_inputs().size());
  dynamics::MonteCarloOptions options;
  options.samples = 1;
  auto outcome = [&](const Expectation& e, double value) {
    const auto r =
        dynamics::run_montecarlo(model, initial, aero, flight,
                                 {dispersion(e.input, Distribution::normal, value, 0.0)}, options);
    REQUIRE(r.size() == 1);
    INFO(e.input << " = " << value << ": " << r[0].failure);
    REQUIRE(r[0].failure.empty());
    REQUIRE(r[0].inputs[0] == value);
    switch (e.outcome) {
      case max_theta:
        return r[0].max_abs_theta_rad;
      case final_speed:
        return r[0].final_speed_m_s;
      case final_altitude:
        return r[0].final_altitude_m;
      case growth:
        return r[0].growth_per_cycle;
    }
    return 0.0;
  };
  for (const auto& e : table) {
    const double low = outcome(e, e.low), high = outcome(e, e.high);
    INFO(e.input << ": " << low << " at " << e.low << ", " << high << " at " << e.high);
    REQUIRE(std::isfinite(low));
    REQUIRE(std::isfinite(high));
    CHECK(std::abs(high - low) > 1e-6 * std::max(std::abs(low), std::abs(high)));
    if (e.direction != 0) CHECK((high - low) * e.direction > 0.0);
  }
}
