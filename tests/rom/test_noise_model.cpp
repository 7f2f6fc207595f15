// The residual noise model: the chi-square quantile against its table, AR coefficients recovered
// from sequences of known colour, the whitening filter, and the Ljung-Box test's size and power.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <vector>

#include "rom/noise_model.hpp"

namespace {

// Sequences of a known AR process from a stationary-enough start (a burn-in of 500 samples).
std::vector<std::vector<double>> ar_sequences(const std::vector<double>& phi, int runs, int length,
                                              std::uint64_t seed) {
  std::mt19937_64 engine(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<std::vector<double>> out;
  for (int r = 0; r < runs; ++r) {
    std::vector<double> e(phi.size(), 0.0);
    for (int k = 0; k < length + 500; ++k) {
      double v = normal(engine);
      for (std::size_t j = 0; j < phi.size(); ++j) v += phi[j] * e[e.size() - 1 - j];
      e.push_back(v);
    }
    out.emplace_back(e.end() - length, e.end());
  }
  return out;
}

}  // namespace

TEST_CASE(
    "The chi-square 95 % quantile matches its table within 0.5 % from 10 degrees of freedom") {
  // Abramowitz and Stegun, Table 26.8: 18.307 (10), 31.410 (20), 43.773 (30), 67.505 (50).
  CHECK(rom::chi_square_95(10) == Approx(18.307).epsilon(0.005));
  CHECK(rom::chi_square_95(20) == Approx(31.410).epsilon(0.005));
  CHECK(rom::chi_square_95(30) == Approx(43.773).epsilon(0.005));
  CHECK(rom::chi_square_95(50) == Approx(67.505).epsilon(0.005));
  CHECK(rom::chi_square_95(0) == 0.0);
}

TEST_CASE("The AR noise model recovers known coefficients and calls white noise white") {
  const auto red = rom::fit_noise_model(ar_sequences({0.95}, 10, 2000, 1));
  REQUIRE(red.order() == 1);
  CHECK(red.ar[0] == Approx(0.95).margin(0.01));
  CHECK(red.innovation_variance == Approx(1.0).epsilon(0.05));
  CHECK(red.marginal_variance == Approx(1.0 / (1.0 - 0.95 * 0.95)).epsilon(0.25));
  CHECK(red.start_scale() == Approx(std::sqrt(1.0 - 0.95 * 0.95)).epsilon(0.1));
  const auto two = rom::fit_noise_model(ar_sequences({0.6, 0.3}, 10, 2000, 2));
  REQUIRE(two.order() == 2);
  CHECK(two.ar[0] == Approx(0.6).margin(0.03));
  CHECK(two.ar[1] == Approx(0.3).margin(0.03));
  CHECK_THAT(two.describe(), Catch::StartsWith("AR(2): phi 0.") && Catch::Contains(", 0."));
  const auto white = rom::fit_noise_model(ar_sequences({}, 10, 2000, 3));
  CHECK(white.order() == 0);
  CHECK(white.describe() == "white");
  CHECK(white.start_scale() == 1.0);
}

TEST_CASE("Whitening an AR sequence by its model leaves white innovations") {
  const auto runs = ar_sequences({0.9}, 4, 3000, 4);
  const auto plain = rom::ljung_box(runs);
  CHECK_FALSE(plain.white);
  CHECK(plain.lag1_correlation == Approx(0.9).margin(0.02));
  CHECK(plain.effective_fraction == Approx(0.1 / 1.9).epsilon(0.2));
  const auto model = rom::fit_noise_model(runs);
  std::vector<std::vector<double>> whitened;
  for (const auto& e : runs) whitened.push_back(model.whiten(e));
  const auto after = rom::ljung_box(whitened, 20, model.order());
  CHECK(after.white);
  CHECK(std::abs(after.lag1_correlation) < 0.03);
  // The filter by hand on a short sequence: w_0 = e_0 sqrt(1 - phi^2) at phi = 0.5, then e_k - 0.5
  // e_(k-1).
  const rom::NoiseModel half{{0.5}, 0.75, 1.0};
  const auto w = half.whiten(std::vector<double>{2.0, 1.0, 3.0});
  CHECK(w[0] == Approx(2.0 * std::sqrt(0.75)));
  CHECK(w[1] == Approx(0.0).margin(1e-15));
  CHECK(w[2] == Approx(2.5));
}

TEST_CASE("The Ljung-Box test rejects white noise about 5 % of the time and sees weak colour") {
  int rejected = 0;
  const int trials = 300;
  for (int t = 0; t < trials; ++t) {
    if (!rom::ljung_box(ar_sequences({}, 1, 500, 100 + t)).white) ++rejected;
  }
  // Binomial(300, 0.05): mean 15, standard deviation 3.8.
  CHECK(rejected >= 5);
  CHECK(rejected <= 27);
  CHECK_FALSE(rom::ljung_box(ar_sequences({0.2}, 1, 2000, 5)).white);
  CHECK(rom::ljung_box({{1.0, 2.0}}).lags == 0);  // too short to test
}
