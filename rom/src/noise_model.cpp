#include "rom/noise_model.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace rom {
namespace {

// Whether the AR polynomial's roots lie inside the unit circle with a margin: the companion
// matrix's eigenvalues below 0.999 in modulus.
bool stationary(const Eigen::VectorXd& phi) {
  const auto p = phi.size();
  if (p == 0) return true;
  Eigen::MatrixXd companion = Eigen::MatrixXd::Zero(p, p);
  companion.row(0) = phi.transpose();
  for (Eigen::Index i = 1; i < p; ++i) companion(i, i - 1) = 1.0;
  const Eigen::EigenSolver<Eigen::MatrixXd> eigen(companion, false);
  if (eigen.info() != Eigen::Success) return false;
  return eigen.eigenvalues().cwiseAbs().maxCoeff() < 0.999;
}

std::string fixed(double v, int digits) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", digits, v);
  return text;
}

}  // namespace

std::vector<double> NoiseModel::whiten(std::span<const double> e) const {
  const std::size_t p = ar.size();
  std::vector<double> w(e.size());
  const double scale = start_scale();
  for (std::size_t k = 0; k < e.size(); ++k) {
    if (k < p) {
      w[k] = e[k] * scale;
      continue;
    }
    double v = e[k];
    for (std::size_t j = 0; j < p; ++j) v -= ar[j] * e[k - j - 1];
    w[k] = v;
  }
  return w;
}

double NoiseModel::start_scale() const {
  if (ar.empty() || !(marginal_variance > 0.0)) return 1.0;
  return std::sqrt(std::clamp(innovation_variance / marginal_variance, 0.0, 1.0));
}

std::string NoiseModel::describe() const {
  if (ar.empty()) return "white";
  std::string out = "AR(" + std::to_string(ar.size()) + "): phi ";
  for (std::size_t j = 0; j < ar.size(); ++j) out += (j ? ", " : "") + fixed(ar[j], 3);
  return out;
}

NoiseModel fit_noise_model(const std::vector<std::vector<double>>& runs, int max_order) {
  max_order = std::max(max_order, 0);
  // Every order is scored on the same rows: each run's samples from max_order on.
  const auto q = static_cast<std::size_t>(max_order);
  Eigen::MatrixXd gram = Eigen::MatrixXd::Zero(max_order + 1, max_order + 1);
  double rows = 0.0;
  for (const auto& e : runs) {
    if (e.size() < std::max<std::size_t>(4, q + 1)) continue;
    for (std::size_t k = q; k < e.size(); ++k) {
      // (e_k, e_(k-1), ..., e_(k-q)) outer products: the normal equations of every order.
      for (std::size_t a = 0; a <= q; ++a) {
        for (std::size_t b = a; b <= q; ++b) gram(a, b) += e[k - a] * e[k - b];
      }
      rows += 1.0;
    }
  }
  NoiseModel best;
  if (rows < 2.0 || !(gram(0, 0) > 0.0)) return best;
  gram = gram.selfadjointView<Eigen::Upper>();
  best.marginal_variance = best.innovation_variance = gram(0, 0) / rows;
  double best_bic = rows * std::log(best.innovation_variance);
  for (int p = 1; p <= max_order; ++p) {
    const Eigen::MatrixXd xtx = gram.block(1, 1, p, p);
    const Eigen::VectorXd xty = gram.block(1, 0, p, 1);
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(xtx);
    if (ldlt.info() != Eigen::Success) break;
    const Eigen::VectorXd phi = ldlt.solve(xty);
    if (!phi.allFinite() || !stationary(phi)) continue;
    const double rss = gram(0, 0) - 2.0 * phi.dot(xty) + phi.dot(xtx * phi);
    if (!(rss > 0.0)) continue;
    const double bic = rows * std::log(rss / rows) + p * std::log(rows);
    if (bic < best_bic) {
      best_bic = bic;
      best.ar.assign(phi.data(), phi.data() + p);
      best.innovation_variance = rss / rows;
    }
  }
  return best;
}

double chi_square_95(int dof) {
  if (dof <= 0) return 0.0;
  // Wilson and Hilferty (1931): (X / k)^(1/3) is nearly normal with mean 1 - 2 / (9k) and
  // variance 2 / (9k); z = 1.644854 is the standard normal's 95 % quantile.
  const double k = dof, v = 2.0 / (9.0 * k);
  return k * std::pow(1.0 - v + 1.6448536269514722 * std::sqrt(v), 3.0);
}

WhitenessTest ljung_box(const std::vector<std::vector<double>>& runs, int lags, int fitted_ar) {
  WhitenessTest t;
  double n = 0.0;
  for (const auto& e : runs) n += static_cast<double>(e.size());
  lags = std::min(lags, static_cast<int>(n / 5.0));
  if (lags < 1) return t;
  std::vector<double> c(static_cast<std::size_t>(lags) + 1, 0.0);
  for (const auto& e : runs) {
    for (std::size_t lag = 0; lag < c.size(); ++lag) {
      for (std::size_t k = lag; k < e.size(); ++k) c[lag] += e[k] * e[k - lag];
    }
  }
  if (!(c[0] > 0.0)) return t;
  for (int k = 1; k <= lags; ++k) {
    const double r = c[k] / c[0];
    t.statistic += r * r / (n - k);
  }
  t.statistic *= n * (n + 2.0);
  t.lags = lags;
  t.critical_value = chi_square_95(std::max(lags - fitted_ar, 1));
  t.white = t.statistic <= t.critical_value;
  t.lag1_correlation = c[1] / c[0];
  const double r1 = std::clamp(t.lag1_correlation, -0.999, 0.999);
  t.effective_fraction = std::min(1.0, (1.0 - r1) / (1.0 + r1));
  return t;
}

std::string WhitenessTest::describe() const {
  if (lags == 0) return "Ljung-Box: too few samples";
  char text[160];
  std::snprintf(text, sizeof text, "Ljung-Box Q %.4g %s %.4g (%d lags): %s; lag-1 r %.3f",
                statistic, white ? "<=" : ">", critical_value, lags, white ? "white" : "not white",
                lag1_correlation);
  return text;
}

}  // namespace rom
