#include "fast_serial_ops.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace dynamics::cvode {
namespace {

using Real = sunrealtype;
using Index = sunindextype;

Real* data(N_Vector v) { return NV_DATA_S(v); }
Index length(N_Vector v) { return NV_LENGTH_S(v); }

// Each kernel reads element i of every input before it writes element i of its output, so an
// output may be any of its inputs (CVODE passes, for example, z == x to linearsum).

void linear_sum(Real a, N_Vector x, Real b, N_Vector y, N_Vector z) {
  const Real *xd = data(x), *yd = data(y);
  Real* zd = data(z);
  for (Index i = 0, n = length(z); i < n; ++i) zd[i] = a * xd[i] + b * yd[i];
}

void constant(Real c, N_Vector z) { std::fill_n(data(z), length(z), c); }

void product(N_Vector x, N_Vector y, N_Vector z) {
  const Real *xd = data(x), *yd = data(y);
  Real* zd = data(z);
  for (Index i = 0, n = length(z); i < n; ++i) zd[i] = xd[i] * yd[i];
}

void divide(N_Vector x, N_Vector y, N_Vector z) {
  const Real *xd = data(x), *yd = data(y);
  Real* zd = data(z);
  for (Index i = 0, n = length(z); i < n; ++i) zd[i] = xd[i] / yd[i];
}

void scale(Real c, N_Vector x, N_Vector z) {
  const Real* xd = data(x);
  Real* zd = data(z);
  for (Index i = 0, n = length(z); i < n; ++i) zd[i] = c * xd[i];
}

void absolute(N_Vector x, N_Vector z) {
  const Real* xd = data(x);
  Real* zd = data(z);
  for (Index i = 0, n = length(z); i < n; ++i) zd[i] = std::abs(xd[i]);
}

void inverse(N_Vector x, N_Vector z) {
  const Real* xd = data(x);
  Real* zd = data(z);
  for (Index i = 0, n = length(z); i < n; ++i) zd[i] = Real(1) / xd[i];
}

void add_constant(N_Vector x, Real b, N_Vector z) {
  const Real* xd = data(x);
  Real* zd = data(z);
  for (Index i = 0, n = length(z); i < n; ++i) zd[i] = xd[i] + b;
}

Real dot(N_Vector x, N_Vector y) {
  const Real *xd = data(x), *yd = data(y);
  Real sum = 0;
  for (Index i = 0, n = length(x); i < n; ++i) sum += xd[i] * yd[i];
  return sum;
}

Real max_norm(N_Vector x) {
  const Real* xd = data(x);
  Real m = 0;
  for (Index i = 0, n = length(x); i < n; ++i) m = std::max(m, std::abs(xd[i]));
  return m;
}

Real weighted_square_sum(N_Vector x, N_Vector w) {
  const Real *xd = data(x), *wd = data(w);
  Real sum = 0;
  for (Index i = 0, n = length(x); i < n; ++i) {
    const Real p = xd[i] * wd[i];
    sum += p * p;
  }
  return sum;
}

Real weighted_square_sum_masked(N_Vector x, N_Vector w, N_Vector id) {
  const Real *xd = data(x), *wd = data(w), *idd = data(id);
  Real sum = 0;
  for (Index i = 0, n = length(x); i < n; ++i) {
    if (idd[i] > Real(0)) {
      const Real p = xd[i] * wd[i];
      sum += p * p;
    }
  }
  return sum;
}

Real wrms_norm(N_Vector x, N_Vector w) {
  return std::sqrt(weighted_square_sum(x, w) / static_cast<Real>(length(x)));
}

Real wrms_norm_masked(N_Vector x, N_Vector w, N_Vector id) {
  return std::sqrt(weighted_square_sum_masked(x, w, id) / static_cast<Real>(length(x)));
}

Real minimum(N_Vector x) {
  const Real* xd = data(x);
  Real m = xd[0];
  for (Index i = 1, n = length(x); i < n; ++i) m = std::min(m, xd[i]);
  return m;
}

Real wl2_norm(N_Vector x, N_Vector w) { return std::sqrt(weighted_square_sum(x, w)); }

Real l1_norm(N_Vector x) {
  const Real* xd = data(x);
  Real sum = 0;
  for (Index i = 0, n = length(x); i < n; ++i) sum += std::abs(xd[i]);
  return sum;
}

void compare(Real c, N_Vector x, N_Vector z) {
  const Real* xd = data(x);
  Real* zd = data(z);
  for (Index i = 0, n = length(z); i < n; ++i) zd[i] = std::abs(xd[i]) >= c ? Real(1) : Real(0);
}

booleantype inverse_test(N_Vector x, N_Vector z) {
  const Real* xd = data(x);
  Real* zd = data(z);
  booleantype no_zero = SUNTRUE;
  for (Index i = 0, n = length(x); i < n; ++i) {
    if (xd[i] == Real(0)) {
      no_zero = SUNFALSE;
    } else {
      zd[i] = Real(1) / xd[i];
    }
  }
  return no_zero;
}

// The constraint codes of CVODE: c = ±2 asks x c > 0, c = ±1 asks x c >= 0, c = 0 nothing.
booleantype constraint_mask(N_Vector c, N_Vector x, N_Vector m) {
  const Real *cd = data(c), *xd = data(x);
  Real* md = data(m);
  booleantype all_met = SUNTRUE;
  for (Index i = 0, n = length(x); i < n; ++i) {
    md[i] = Real(0);
    if (cd[i] == Real(0)) continue;
    const Real product = xd[i] * cd[i];
    const bool violated = (std::abs(cd[i]) > Real(1.5) && product <= Real(0)) ||
                          (std::abs(cd[i]) > Real(0.5) && product < Real(0));
    if (violated) {
      all_met = SUNFALSE;
      md[i] = Real(1);
    }
  }
  return all_met;
}

Real min_quotient(N_Vector num, N_Vector denom) {
  const Real *nd = data(num), *dd = data(denom);
  Real m = std::numeric_limits<Real>::max();  // SUNDIALS' BIG_REAL when no denominator is nonzero
  for (Index i = 0, n = length(num); i < n; ++i) {
    if (dd[i] != Real(0)) m = std::min(m, nd[i] / dd[i]);
  }
  return m;
}

int linear_combination(int count, Real* c, N_Vector* x, N_Vector z) {
  Real* zd = data(z);
  for (Index i = 0, n = length(z); i < n; ++i) {
    Real sum = 0;
    for (int j = 0; j < count; ++j) sum += c[j] * data(x[j])[i];
    zd[i] = sum;
  }
  return 0;
}

int scale_add_multi(int count, Real* a, N_Vector x, N_Vector* y, N_Vector* z) {
  const Real* xd = data(x);
  const Index n = length(x);
  for (int j = 0; j < count; ++j) {
    const Real* yd = data(y[j]);
    Real* zd = data(z[j]);
    for (Index i = 0; i < n; ++i) zd[i] = a[j] * xd[i] + yd[i];
  }
  return 0;
}

int dot_multi(int count, N_Vector x, N_Vector* y, Real* d) {
  for (int j = 0; j < count; ++j) d[j] = dot(x, y[j]);
  return 0;
}

int linear_sum_array(int count, Real a, N_Vector* x, Real b, N_Vector* y, N_Vector* z) {
  for (int j = 0; j < count; ++j) linear_sum(a, x[j], b, y[j], z[j]);
  return 0;
}

int scale_array(int count, Real* c, N_Vector* x, N_Vector* z) {
  for (int j = 0; j < count; ++j) scale(c[j], x[j], z[j]);
  return 0;
}

int constant_array(int count, Real c, N_Vector* z) {
  for (int j = 0; j < count; ++j) constant(c, z[j]);
  return 0;
}

int wrms_norm_array(int count, N_Vector* x, N_Vector* w, Real* norms) {
  for (int j = 0; j < count; ++j) norms[j] = wrms_norm(x[j], w[j]);
  return 0;
}

int wrms_norm_masked_array(int count, N_Vector* x, N_Vector* w, N_Vector id, Real* norms) {
  for (int j = 0; j < count; ++j) norms[j] = wrms_norm_masked(x[j], w[j], id);
  return 0;
}

// Z[k][j] = a[k] X[j] + Y[k][j] for the vectors j and the sums k.
int scale_add_multi_array(int vectors, int sums, Real* a, N_Vector* x, N_Vector** y, N_Vector** z) {
  for (int j = 0; j < vectors; ++j) {
    const Real* xd = data(x[j]);
    const Index n = length(x[j]);
    for (int k = 0; k < sums; ++k) {
      const Real* yd = data(y[k][j]);
      Real* zd = data(z[k][j]);
      for (Index i = 0; i < n; ++i) zd[i] = a[k] * xd[i] + yd[i];
    }
  }
  return 0;
}

// Z[j] = sum over k of c[k] X[k][j].
int linear_combination_array(int vectors, int sums, Real* c, N_Vector** x, N_Vector* z) {
  for (int j = 0; j < vectors; ++j) {
    Real* zd = data(z[j]);
    for (Index i = 0, n = length(z[j]); i < n; ++i) {
      Real sum = 0;
      for (int k = 0; k < sums; ++k) sum += c[k] * data(x[k][j])[i];
      zd[i] = sum;
    }
  }
  return 0;
}

}  // namespace

void install_fast_serial_ops(N_Vector v) {
  N_Vector_Ops ops = v->ops;
  ops->nvlinearsum = linear_sum;
  ops->nvconst = constant;
  ops->nvprod = product;
  ops->nvdiv = divide;
  ops->nvscale = scale;
  ops->nvabs = absolute;
  ops->nvinv = inverse;
  ops->nvaddconst = add_constant;
  ops->nvdotprod = dot;
  ops->nvmaxnorm = max_norm;
  ops->nvwrmsnorm = wrms_norm;
  ops->nvwrmsnormmask = wrms_norm_masked;
  ops->nvmin = minimum;
  ops->nvwl2norm = wl2_norm;
  ops->nvl1norm = l1_norm;
  ops->nvcompare = compare;
  ops->nvinvtest = inverse_test;
  ops->nvconstrmask = constraint_mask;
  ops->nvminquotient = min_quotient;

  ops->nvlinearcombination = linear_combination;
  ops->nvscaleaddmulti = scale_add_multi;
  ops->nvdotprodmulti = dot_multi;
  ops->nvlinearsumvectorarray = linear_sum_array;
  ops->nvscalevectorarray = scale_array;
  ops->nvconstvectorarray = constant_array;
  ops->nvwrmsnormvectorarray = wrms_norm_array;
  ops->nvwrmsnormmaskvectorarray = wrms_norm_masked_array;
  ops->nvscaleaddmultivectorarray = scale_add_multi_array;
  ops->nvlinearcombinationvectorarray = linear_combination_array;

  ops->nvdotprodlocal = dot;
  ops->nvmaxnormlocal = max_norm;
  ops->nvminlocal = minimum;
  ops->nvl1normlocal = l1_norm;
  ops->nvinvtestlocal = inverse_test;
  ops->nvconstrmasklocal = constraint_mask;
  ops->nvminquotientlocal = min_quotient;
  ops->nvwsqrsumlocal = weighted_square_sum;
  ops->nvwsqrsummasklocal = weighted_square_sum_masked;
}

}  // namespace dynamics::cvode
