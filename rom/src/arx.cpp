#include "rom/arx.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace rom {
namespace {

using Matrix = Eigen::MatrixXd;
using Vector = Eigen::VectorXd;

// Uniform sample step of a run, or 0 when the steps differ by more than 1e-6 relative.
double uniform_step(const RunSignals& r) {
  if (r.s.size() < 2) return 0.0;
  const double h = r.s[1] - r.s[0];
  for (std::size_t k = 2; k < r.s.size(); ++k) {
    if (std::abs(r.s[k] - r.s[k - 1] - h) > 1e-6 * h) return 0.0;
  }
  return h;
}

// The least-squares ARX parameters of order n: theta = (a_1..a_n, b_0..b_n, g_0, c0). The rate
// enters at the current sample only: its earlier samples are (nearly) differences of the alpha
// samples, and with both the regression is singular (huge cancelling coefficients).
int parameter_count(int n) { return n + (n + 1) + 2; }

// x filtered by 1 / A(z), A(z) = 1 - sum a_i z^-i (no filter for empty a).
std::vector<double> inverse_filter(const std::vector<double>& x, const std::vector<double>& a) {
  std::vector<double> out(x.size());
  for (std::size_t k = 0; k < x.size(); ++k) {
    double v = x[k];
    for (std::size_t i = 1; i <= a.size() && i <= k; ++i) v += a[i - 1] * out[k - i];
    out[k] = v;
  }
  return out;
}

// With `prefilter` (the a_i of the previous estimate) this is one Steiglitz-McBride step: the
// equation error of signals filtered by 1 / A_previous is the output error, so iterating removes
// the bias of plain least squares toward fast poles when the output is noisy.
Vector least_squares(const std::vector<const RunSignals*>& runs, int n,
                     const std::vector<double>& prefilter) {
  const int p = parameter_count(n);
  int rows = 0;
  for (const auto* r : runs) rows += std::max(0, static_cast<int>(r->s.size()) - n);
  Matrix phi(rows, p);
  Vector y(rows);
  int row = 0;
  for (const auto* r : runs) {
    const auto c_n = inverse_filter(r->c_n, prefilter);
    const auto alpha = inverse_filter(r->alpha, prefilter);
    const auto rate = inverse_filter(r->rate, prefilter);
    const auto one = inverse_filter(std::vector<double>(r->s.size(), 1.0), prefilter);
    for (int k = n; k < static_cast<int>(r->s.size()); ++k, ++row) {
      int col = 0;
      for (int i = 1; i <= n; ++i) phi(row, col++) = c_n[k - i];
      for (int j = 0; j <= n; ++j) phi(row, col++) = alpha[k - j];
      phi(row, col++) = rate[k];
      phi(row, col++) = one[k];
      y(row) = c_n[k];
    }
  }
  return phi.colPivHouseholderQr().solve(y);
}

// All roots of z^n - a_1 z^(n-1) - ... - a_n inside the unit circle.
bool discrete_stable(const std::vector<double>& a) {
  const int n = static_cast<int>(a.size());
  Matrix companion = Matrix::Zero(n, n);
  for (int i = 0; i < n; ++i) {
    companion(0, i) = a[i];
    if (i + 1 < n) companion(i + 1, i) = 1.0;
  }
  const Eigen::EigenSolver<Matrix> eig(companion);
  for (int i = 0; i < n; ++i) {
    if (!(std::abs(eig.eigenvalues()(i)) < 1.0)) return false;
  }
  return true;
}

ArxFit unpack(const Vector& theta, int n) {
  ArxFit f;
  f.order = n;
  int col = 0;
  for (int i = 0; i < n; ++i) f.a.push_back(theta(col++));
  for (int j = 0; j <= n; ++j) f.b_alpha.push_back(theta(col++));
  f.b_rate.push_back(theta(col++));
  f.bias = theta(col);
  return f;
}

// Observer-canonical discrete realisation, then the bilinear transform to continuous time:
// A = (2/h)(A_d - I)(A_d + I)^-1, B = (2/h)(A_d + I)^-1 B_d, C = 2 C_d (A_d + I)^-1,
// D = D_d - C_d (A_d + I)^-1 B_d. False when the continuous system is not stable.
bool realise(ArxFit& f) {
  const int n = f.order;
  Matrix ad = Matrix::Zero(n, n), bd(n, 3);
  Vector cd = Vector::Zero(n);
  cd(0) = 1.0;
  const Eigen::RowVector3d b0(f.b_alpha[0], f.b_rate[0], 0.0);
  for (int i = 0; i < n; ++i) {
    ad(i, 0) = f.a[i];
    if (i + 1 < n) ad(i, i + 1) = 1.0;
    const Eigen::RowVector3d bi(f.b_alpha[i + 1], 0.0, i == 0 ? f.bias : 0.0);
    bd.row(i) = bi + f.a[i] * b0;
  }
  const Eigen::RowVector3d dd = b0;
  const Matrix identity = Matrix::Identity(n, n);
  const Eigen::FullPivLU<Matrix> plus(ad + identity);
  if (!plus.isInvertible()) return false;
  const Matrix inverse = plus.inverse();
  const double h = f.sample_step;
  const Matrix a = (2.0 / h) * (ad - identity) * inverse;
  const Matrix b = (2.0 / h) * inverse * bd;
  const Eigen::RowVectorXd c = 2.0 * cd.transpose() * inverse;
  const Eigen::RowVector3d d = dd - cd.transpose() * inverse * bd;
  // Stable, and no pole beyond the sampling's Nyquist rate pi / h: a discrete pole near -1 (a
  // sample-to-sample oscillation, noise) becomes a huge, meaningless continuous one.
  const Eigen::EigenSolver<Matrix> eig(a);
  for (int i = 0; i < n; ++i) {
    const auto lambda = eig.eigenvalues()(i);
    if (!(lambda.real() < 0.0) || std::abs(lambda) > std::numbers::pi / h) return false;
  }
  f.A.resize(n * n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) f.A[i * n + j] = a(i, j);
  }
  f.B.resize(3 * n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < 3; ++j) f.B[i * 3 + j] = b(i, j);
  }
  f.C.assign(c.data(), c.data() + n);
  f.D = {d(0), d(1), d(2)};
  return true;
}

}  // namespace

std::optional<std::string> ArxOptions::validate() const {
  if (max_order < 1 || max_order > 8) return "max_order must be 1 to 8";
  if (sample_step < 0.0) return "sample_step must be >= 0";
  return std::nullopt;
}

std::vector<double> simulate_arx(const ArxFit& f, const RunSignals& r) {
  const int n = f.order;
  std::vector<double> y(r.s.size());
  for (int k = 0; k < static_cast<int>(r.s.size()); ++k) {
    if (k < n) {
      y[k] = r.c_n[k];
      continue;
    }
    double v = f.bias;
    for (int i = 1; i <= n; ++i) v += f.a[i - 1] * y[k - i];
    for (int j = 0; j <= n; ++j) v += f.b_alpha[j] * r.alpha[k - j];
    v += f.b_rate[0] * r.rate[k];
    y[k] = v;
  }
  return y;
}

ArxFit fit_arx(const std::vector<RunSignals>& train, const ArxOptions& options) {
  if (const auto problem = options.validate()) throw std::invalid_argument(*problem);
  std::vector<const RunSignals*> forced;
  for (const auto& r : train) {
    if (r.kind == "forced" && r.role == "train") forced.push_back(&r);
  }
  if (forced.empty()) throw std::invalid_argument("no forced training runs for the ARX model");
  const double mach = std::min_element(forced.begin(), forced.end(),
                                       [](auto* a, auto* b) { return a->mach < b->mach; })[0]
                          ->mach;
  std::vector<const RunSignals*> rich, all;
  for (const auto* r : forced) {
    if (std::abs(r->mach - mach) > 1e-3) continue;
    all.push_back(r);
    if (r->motion_kind == "chirp" || r->motion_kind == "3211") rich.push_back(r);
  }
  std::vector<const RunSignals*> chosen = rich.empty() ? all : rich;
  const double native = uniform_step(*chosen.front());
  std::erase_if(chosen, [native](const RunSignals* r) {
    return native <= 0.0 || std::abs(uniform_step(*r) - native) > 1e-6 * native;
  });
  if (chosen.empty()) {
    throw std::invalid_argument("the ARX model needs forced runs sampled at one uniform step");
  }
  // Decimated copies at the model's step.
  const int every = options.sample_step > native
                        ? static_cast<int>(std::lround(options.sample_step / native))
                        : 1;
  const double h = native * every;
  std::vector<RunSignals> decimated;
  for (const auto* r : chosen) {
    RunSignals d = *r;
    for (auto* v : {&d.s, &d.theta, &d.alpha, &d.rate, &d.c_a, &d.c_n, &d.c_m}) {
      std::vector<double> kept;
      for (std::size_t k = 0; k < v->size(); k += every) kept.push_back((*v)[k]);
      *v = std::move(kept);
    }
    decimated.push_back(std::move(d));
  }
  std::vector<const RunSignals*> runs;
  for (const auto& d : decimated) runs.push_back(&d);
  ArxFit best;
  double best_bic = std::numeric_limits<double>::infinity();
  std::vector<ArxOrderCandidate> candidates;
  for (int n = 1; n <= options.max_order; ++n) {
    int samples = 0;
    for (const auto* r : runs) samples += static_cast<int>(r->s.size());
    const auto simulation_rss = [&](const ArxFit& f) {
      double rss = 0.0;
      for (const auto* r : runs) {
        const auto y = simulate_arx(f, *r);
        for (std::size_t k = 0; k < y.size(); ++k) {
          const double e = y[k] - r->c_n[k];
          rss += std::isfinite(e) ? e * e : 1e300;
        }
      }
      return rss;
    };
    // Plain least squares, then Steiglitz-McBride iterates; the one that simulates best is kept.
    Vector theta = least_squares(runs, n, {});
    ArxFit f = unpack(theta, n);
    double rss = simulation_rss(f);
    for (int iteration = 0; iteration < 20; ++iteration) {
      const std::vector<double> previous(theta.data(), theta.data() + n);
      if (!discrete_stable(previous)) break;
      const Vector next = least_squares(runs, n, previous);
      const double change = (next - theta).norm() / std::max(theta.norm(), 1e-300);
      theta = next;
      const ArxFit candidate = unpack(theta, n);
      const double candidate_rss = simulation_rss(candidate);
      if (candidate_rss < rss) {
        f = candidate;
        rss = candidate_rss;
      }
      if (change < 1e-10) break;
    }
    f.mach = mach;
    f.sample_step = h;
    ArxOrderCandidate c;
    c.order = n;
    c.stable = realise(f);
    c.simulation_rss = rss;
    const int p = parameter_count(n);
    c.bic =
        samples * std::log(std::max(c.simulation_rss, 1e-300) / samples) + p * std::log(samples);
    if (c.stable && c.bic < best_bic) {
      best_bic = c.bic;
      best = f;
      best.simulation_rms = std::sqrt(c.simulation_rss / samples);
    }
    candidates.push_back(c);
  }
  if (best.order == 0)
    throw std::invalid_argument("no stable ARX model of order 1 to " +
                                std::to_string(options.max_order));
  for (auto& c : candidates) c.chosen = c.order == best.order;
  best.candidates = candidates;
  for (const auto* r : runs) best.runs.push_back(r->id);
  return best;
}

ArxModel::ArxModel(ArxFit fit, QuasiSteadyTable quasi_steady)
    : fit_(std::move(fit)), quasi_steady_(std::move(quasi_steady)) {
  const auto n = static_cast<std::size_t>(fit_.order);
  if (fit_.order < 1 || fit_.A.size() != n * n || fit_.B.size() != 3 * n || fit_.C.size() != n ||
      fit_.D.size() != 3) {
    throw std::invalid_argument("an ARX model needs its continuous realisation");
  }
}

void ArxModel::initial_internal_states(const dynamics::AeroInput& input,
                                       std::span<double> states) const {
  // Equilibrium with the input held: x = -A^-1 B u.
  const int n = fit_.order;
  const double rate =
      input.speed_m_s > 0.0 ? input.theta_rate_rad_s * input.diameter_m / input.speed_m_s : 0.0;
  const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> a(
      fit_.A.data(), n, n),
      b(fit_.B.data(), n, 3);
  const Eigen::Vector3d u(input.angle_of_attack_rad, rate, 1.0);
  const Vector x = a.fullPivLu().solve(-b * u);
  for (int i = 0; i < n; ++i) states[i] = x(i);
}

dynamics::AeroCoefficients ArxModel::evaluate(const dynamics::AeroInput& input,
                                              std::span<const double> states,
                                              std::span<double> state_rates) const {
  const int n = fit_.order;
  const double s_per_t = input.diameter_m > 0.0 ? input.speed_m_s / input.diameter_m : 0.0;
  const double rate = s_per_t > 0.0 ? input.theta_rate_rad_s / s_per_t : 0.0;
  const double u[3] = {input.angle_of_attack_rad, rate, 1.0};
  double c_n = 0.0;
  for (int i = 0; i < n; ++i) {
    double dx = 0.0;
    for (int j = 0; j < n; ++j) dx += fit_.A[i * n + j] * states[j];
    for (int j = 0; j < 3; ++j) dx += fit_.B[i * 3 + j] * u[j];
    state_rates[i] = s_per_t * dx;
    c_n += fit_.C[i] * states[i];
  }
  for (int j = 0; j < 3; ++j) c_n += fit_.D[j] * u[j];
  dynamics::AeroCoefficients c;
  c.c_n = c_n;
  if (!quasi_steady_.empty()) {
    const auto qs = quasi_steady_.at(input.angle_of_attack_rad, input.mach);
    c.c_a = qs.c_a;
    c.c_m = qs.c_m;
  }
  return c;
}

}  // namespace rom
