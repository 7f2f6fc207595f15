#include "rom/quasi_steady.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rom {
namespace {

double sign(double v) { return v > 0.0 ? 1.0 : (v < 0.0 ? -1.0 : 0.0); }

}  // namespace

MonotoneCurve::MonotoneCurve(std::vector<double> x, std::vector<double> y)
    : x_(std::move(x)), y_(std::move(y)) {
  const auto n = x_.size();
  if (n == 0 || y_.size() != n) throw std::invalid_argument("a curve needs matching x and y");
  for (std::size_t i = 1; i < n; ++i) {
    if (!(x_[i] > x_[i - 1])) throw std::invalid_argument("curve breakpoints must increase");
  }
  d_.assign(n, 0.0);
  if (n == 1) return;
  std::vector<double> h(n - 1), delta(n - 1);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    h[i] = x_[i + 1] - x_[i];
    delta[i] = (y_[i + 1] - y_[i]) / h[i];
  }
  if (n == 2) {
    d_[0] = d_[1] = delta[0];
    return;
  }
  // Fritsch-Carlson: a weighted harmonic mean of the neighbouring secants where they agree in
  // sign, zero at local extrema, so that the interpolant adds no wiggles to monotone data.
  for (std::size_t i = 1; i + 1 < n; ++i) {
    if (delta[i - 1] * delta[i] <= 0.0) continue;
    const double w1 = 2.0 * h[i] + h[i - 1], w2 = h[i] + 2.0 * h[i - 1];
    d_[i] = (w1 + w2) / (w1 / delta[i - 1] + w2 / delta[i]);
  }
  // End slopes: the three-point formula, limited to keep the end intervals shape-preserving.
  const auto end_slope = [](double h0, double h1, double d0, double d1) {
    double d = ((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
    if (sign(d) != sign(d0)) {
      d = 0.0;
    } else if (sign(d0) != sign(d1) && std::abs(d) > 3.0 * std::abs(d0)) {
      d = 3.0 * d0;
    }
    return d;
  };
  d_[0] = end_slope(h[0], h[1], delta[0], delta[1]);
  d_[n - 1] = end_slope(h[n - 2], h[n - 3], delta[n - 2], delta[n - 3]);
}

int MonotoneCurve::interval(double x) const {
  const auto it = std::upper_bound(x_.begin(), x_.end(), x);
  const int i = static_cast<int>(it - x_.begin()) - 1;
  return std::clamp(i, 0, static_cast<int>(x_.size()) - 2);
}

double MonotoneCurve::value(double x) const { return evaluate(x).value; }

double MonotoneCurve::slope(double x) const { return evaluate(x).slope; }

CurvePoint MonotoneCurve::evaluate(double x) const {
  if (x_.empty()) return {};
  if (x_.size() == 1) return {y_[0], 0.0};
  if (x <= x_.front()) return {y_.front() + d_.front() * (x - x_.front()), d_.front()};
  if (x >= x_.back()) return {y_.back() + d_.back() * (x - x_.back()), d_.back()};
  const int i = interval(x);
  const double h = x_[i + 1] - x_[i], t = (x - x_[i]) / h;
  const double t2 = t * t, t3 = t2 * t;
  return {(2 * t3 - 3 * t2 + 1) * y_[i] + (t3 - 2 * t2 + t) * h * d_[i] +
              (-2 * t3 + 3 * t2) * y_[i + 1] + (t3 - t2) * h * d_[i + 1],
          (6 * t2 - 6 * t) / h * y_[i] + (3 * t2 - 4 * t + 1) * d_[i] +
              (-6 * t2 + 6 * t) / h * y_[i + 1] + (3 * t2 - 2 * t) * d_[i + 1]};
}

QuasiSteadyTable::QuasiSteadyTable(const std::vector<SteadyPoint>& points,
                                   const QuasiSteadyOptions& options) {
  if (points.empty()) throw std::invalid_argument("no steady runs for a quasi-steady table");
  std::vector<SteadyPoint> sorted = points;
  std::sort(sorted.begin(), sorted.end(),
            [](const SteadyPoint& a, const SteadyPoint& b) { return a.mach < b.mach; });
  std::vector<std::vector<SteadyPoint>> groups;
  for (const auto& p : sorted) {
    if (groups.empty() || p.mach - groups.back().front().mach > options.mach_tolerance) {
      groups.emplace_back();
    }
    groups.back().push_back(p);
  }
  bool all_one_sided = true;
  for (const auto& g : groups) {
    for (const auto& p : g) all_one_sided = all_one_sided && p.alpha_rad >= 0.0;
  }
  mirrored_ = options.mirror_one_sided && all_one_sided;
  for (auto& g : groups) {
    if (mirrored_) {
      const std::size_t n = g.size();
      for (std::size_t i = 0; i < n; ++i) {
        if (g[i].alpha_rad <= 0.0) continue;
        SteadyPoint m = g[i];
        m.alpha_rad = -m.alpha_rad;
        m.c_n = -m.c_n;
        m.c_m = -m.c_m;
        g.push_back(m);
      }
    }
    std::sort(g.begin(), g.end(),
              [](const SteadyPoint& a, const SteadyPoint& b) { return a.alpha_rad < b.alpha_rad; });
    std::vector<double> alpha, c_a, c_n, c_m;
    for (const auto& p : g) {
      if (!alpha.empty() && std::abs(p.alpha_rad - alpha.back()) < 1e-12) {
        throw std::invalid_argument("two steady runs at the same incidence and Mach (" + p.run_id +
                                    ")");
      }
      alpha.push_back(p.alpha_rad);
      c_a.push_back(p.c_a);
      c_n.push_back(p.c_n);
      c_m.push_back(p.c_m);
    }
    double mach = 0.0;
    for (const auto& p : g) mach += p.mach / static_cast<double>(g.size());
    slices_.push_back(
        {mach, MonotoneCurve(alpha, c_a), MonotoneCurve(alpha, c_n), MonotoneCurve(alpha, c_m)});
  }
}

QuasiSteadyTable::QuasiSteadyTable(std::vector<QuasiSteadySlice> slices, bool mirrored)
    : slices_(std::move(slices)), mirrored_(mirrored) {}

namespace {
dynamics::AeroCoefficients mix(const dynamics::AeroCoefficients& lo,
                               const dynamics::AeroCoefficients& hi, double w) {
  return {(1 - w) * lo.c_a + w * hi.c_a, (1 - w) * lo.c_n + w * hi.c_n,
          (1 - w) * lo.c_m + w * hi.c_m};
}
CurvePoint mix(const CurvePoint& lo, const CurvePoint& hi, double w) {
  return {(1 - w) * lo.value + w * hi.value, (1 - w) * lo.slope + w * hi.slope};
}
}  // namespace

template <typename F>
auto QuasiSteadyTable::blend(double mach, F&& evaluate) const {
  using Result = decltype(evaluate(slices_.front()));
  if (slices_.empty()) return Result{};
  if (slices_.size() == 1 || mach <= slices_.front().mach) return evaluate(slices_.front());
  if (mach >= slices_.back().mach) return evaluate(slices_.back());
  std::size_t i = 1;
  while (slices_[i].mach < mach) ++i;
  const double w = (mach - slices_[i - 1].mach) / (slices_[i].mach - slices_[i - 1].mach);
  return mix(evaluate(slices_[i - 1]), evaluate(slices_[i]), w);
}

dynamics::AeroCoefficients QuasiSteadyTable::at(double alpha_rad, double mach) const {
  return blend(mach, [alpha_rad](const QuasiSteadySlice& s) {
    return dynamics::AeroCoefficients{s.c_a.value(alpha_rad), s.c_n.value(alpha_rad),
                                      s.c_m.value(alpha_rad)};
  });
}

dynamics::AeroCoefficients QuasiSteadyTable::slope(double alpha_rad, double mach) const {
  return blend(mach, [alpha_rad](const QuasiSteadySlice& s) {
    return dynamics::AeroCoefficients{s.c_a.slope(alpha_rad), s.c_n.slope(alpha_rad),
                                      s.c_m.slope(alpha_rad)};
  });
}

CurvePoint QuasiSteadyTable::evaluate(Coefficient coefficient, double alpha_rad,
                                      double mach) const {
  return blend(mach, [coefficient, alpha_rad](const QuasiSteadySlice& s) {
    const MonotoneCurve& curve = coefficient == Coefficient::c_a   ? s.c_a
                                 : coefficient == Coefficient::c_n ? s.c_n
                                                                   : s.c_m;
    return curve.evaluate(alpha_rad);
  });
}

double QuasiSteadyTable::alpha_min() const {
  double v = 0.0;
  for (const auto& s : slices_) v = std::min(v, s.c_n.x().front());
  return v;
}
double QuasiSteadyTable::alpha_max() const {
  double v = 0.0;
  for (const auto& s : slices_) v = std::max(v, s.c_n.x().back());
  return v;
}
double QuasiSteadyTable::mach_min() const { return slices_.empty() ? 0.0 : slices_.front().mach; }
double QuasiSteadyTable::mach_max() const { return slices_.empty() ? 0.0 : slices_.back().mach; }

}  // namespace rom
