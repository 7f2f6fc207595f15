#pragma once
// The noise model of a fit's residuals, for uncertainty that holds when the noise is coloured
// (RANS load histories and their wakes are anything but white): an autoregressive model of the
// residual sequences, the filter that whitens them, and the Ljung-Box test of whiteness.
//
// With AR(p) noise e_k = phi_1 e_(k-1) + ... + phi_p e_(k-p) + w_k, least squares on the
// filtered residuals w_k (prewhitening; generalised least squares with the fitted noise model)
// gives estimates whose covariance sigma_w^2 (J_w' J_w)^-1 is honest, where the plain fit's
// sigma_e^2 (J'J)^-1 can be too small by the factor (1 + rho) / (1 - rho) for AR(1).

#include <span>
#include <string>
#include <vector>

namespace rom {

/// e_k = sum_j ar[j - 1] e_(k-j) + w_k with var(w) = innovation_variance.
struct NoiseModel {
  std::vector<double> ar;  ///< phi_1..phi_p; empty: white
  double innovation_variance = 0.0;
  double marginal_variance = 0.0;  ///< var(e)
  int order() const { return static_cast<int>(ar.size()); }
  /// w_k = e_k - sum_j phi_j e_(k-j) for k >= p; the first p samples scaled by
  /// sqrt(innovation / marginal variance) (their variance then matches the innovations').
  std::vector<double> whiten(std::span<const double> residuals) const;
  /// sqrt(innovation_variance / marginal_variance), 1 for white noise.
  double start_scale() const;
  /// "white" or "AR(2): phi 0.91, -0.12".
  std::string describe() const;
};

/// Fits an AR(p) model to residual sequences (one per run, each with its own start) for
/// p = 0..max_order by least squares conditional on each run's first p samples, and keeps the
/// order of least BIC. Orders whose model is not stationary (a root on or outside the unit
/// circle) are not kept. Sequences shorter than 4 (max_order + 1) samples are left out.
NoiseModel fit_noise_model(const std::vector<std::vector<double>>& runs, int max_order = 4);

/// The Ljung-Box portmanteau test over residual sequences: Q = n (n + 2) sum_k r_k^2 / (n - k)
/// for lags 1..h, with r_k the pooled autocorrelation (each run's lagged products within the
/// run), against the chi-square quantile of 95 % with h - fitted_ar degrees of freedom (the
/// Wilson-Hilferty approximation, within 1 % for 10 or more degrees of freedom).
struct WhitenessTest {
  double statistic = 0.0;
  int lags = 0;
  double critical_value = 0.0;  ///< chi-square 95 % quantile
  bool white = true;            ///< statistic <= critical_value
  double lag1_correlation = 0.0;
  /// n (1 - r_1) / (1 + r_1) / n: the fraction of the samples that count as independent for a
  /// slowly varying regressor under AR(1) noise.
  double effective_fraction = 1.0;
  std::string describe() const;  ///< "Ljung-Box Q 812 > 31.4 (20 lags): not white"
};
WhitenessTest ljung_box(const std::vector<std::vector<double>>& runs, int lags = 20,
                        int fitted_ar = 0);

/// The chi-square distribution's 95 % quantile with `dof` degrees of freedom (Wilson-Hilferty).
double chi_square_95(int dof);

}  // namespace rom
