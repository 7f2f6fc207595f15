#pragma once
// The exact step of one aerodynamic lag state w' = b (u - w) over [s_k, s_k + h] with u linear
// there (first-order hold), templated so that the fitter can differentiate through it:
//   e = w - u obeys e' = -b e - du/ds, so e_{k+1} = E e_k - (du/ds) (1 - E) / b, E = exp(-b h).

#include <cmath>

namespace rom::detail {

/// The step's factors for one b and h: 1 - E and (1 - E) / (b h). A run sampled at a constant
/// step computes them once (the exponential is most of a step's cost for a Jet).
template <typename T>
struct LagFactors {
  T one_minus_e, ratio;
};

template <typename T>
LagFactors<T> lag_factors(double h, const T& b) {
  using std::exp;
  using std::expm1;
  const T bh = b * h;
  const T one_minus_e = -expm1(-bh);  // 1 - E, accurate for small b h
  // (1 - E) / (b h) -> 1 as b h -> 0.
  const T ratio = bh > T(1e-12) ? one_minus_e / bh : T(1.0) - bh / 2.0;
  return {one_minus_e, ratio};
}

template <typename T>
T lag_step(const T& w, double u0, double u1, const LagFactors<T>& f) {
  return u1 + (T(1.0) - f.one_minus_e) * (w - u0) - (u1 - u0) * f.ratio;
}

template <typename T>
T lag_step(const T& w, double u0, double u1, double h, const T& b) {
  return lag_step(w, u0, u1, lag_factors(h, b));
}

}  // namespace rom::detail
