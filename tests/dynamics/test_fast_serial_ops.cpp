// The compiled vector kernels that replace SUNDIALS' serial ones (dynamics/src/fast_serial_ops)
// against SUNDIALS' own serial implementation, operation by operation, on the same data: the
// same arithmetic, so the results agree to a few units of round-off (1e-14 relative; the order
// of the sums is the same, FMA contraction may differ in the last bit).
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <vector>

#include "fast_serial_ops.hpp"

namespace {

class Vectors {
 public:
  explicit Vectors(sunindextype n) : n_(n) { SUNContext_Create(nullptr, &context_); }
  ~Vectors() {
    for (N_Vector v : made_) N_VDestroy(v);
    SUNContext_Free(&context_);
  }
  /// A pair (stock, fast) holding the same values.
  std::pair<N_Vector, N_Vector> pair(const std::vector<double>& values) {
    N_Vector stock = N_VNew_Serial(n_, context_), fast = N_VNew_Serial(n_, context_);
    dynamics::cvode::install_fast_serial_ops(fast);
    for (sunindextype i = 0; i < n_; ++i) NV_Ith_S(stock, i) = NV_Ith_S(fast, i) = values[i];
    made_.push_back(stock);
    made_.push_back(fast);
    return {stock, fast};
  }

 private:
  sunindextype n_;
  SUNContext context_ = nullptr;
  std::vector<N_Vector> made_;
};

void require_same(N_Vector stock, N_Vector fast) {
  for (sunindextype i = 0; i < NV_LENGTH_S(stock); ++i) {
    REQUIRE(NV_Ith_S(fast, i) == Approx(NV_Ith_S(stock, i)).epsilon(1e-14).margin(1e-300));
  }
}

}  // namespace

TEST_CASE("The compiled serial vector kernels give SUNDIALS' serial results", "[dynamics][cvode]") {
  const sunindextype n = GENERATE(1, 9, 37);
  std::mt19937 random(42);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  const auto draw = [&] {
    std::vector<double> v(static_cast<size_t>(n));
    for (double& x : v) x = u(random);
    return v;
  };
  Vectors vectors(n);
  auto [xs, xf] = vectors.pair(draw());
  auto [ys, yf] = vectors.pair(draw());
  auto [zs, zf] = vectors.pair(draw());
  auto [ws, wf] = vectors.pair(draw());
  std::vector<double> codes(static_cast<size_t>(n)), mask(static_cast<size_t>(n));
  for (sunindextype i = 0; i < n; ++i) {
    codes[i] = static_cast<double>(i % 5) - 2.0;  // constraint codes -2 .. 2
    mask[i] = i % 3 == 0 ? 0.0 : 1.0;
  }
  auto [cs, cf] = vectors.pair(codes);
  auto [ms, mf] = vectors.pair(mask);

  SECTION("element-wise operations") {
    N_VLinearSum(0.7, xs, -1.3, ys, zs);
    N_VLinearSum(0.7, xf, -1.3, yf, zf);
    require_same(zs, zf);
    N_VLinearSum(1.0, xs, 2.0, zs, zs);  // output aliasing an input
    N_VLinearSum(1.0, xf, 2.0, zf, zf);
    require_same(zs, zf);
    N_VProd(xs, ys, zs);
    N_VProd(xf, yf, zf);
    require_same(zs, zf);
    N_VDiv(xs, ys, zs);
    N_VDiv(xf, yf, zf);
    require_same(zs, zf);
    N_VScale(-3.5, xs, zs);
    N_VScale(-3.5, xf, zf);
    require_same(zs, zf);
    N_VAbs(ys, zs);
    N_VAbs(yf, zf);
    require_same(zs, zf);
    N_VInv(ys, zs);
    N_VInv(yf, zf);
    require_same(zs, zf);
    N_VAddConst(xs, 0.25, zs);
    N_VAddConst(xf, 0.25, zf);
    require_same(zs, zf);
    N_VCompare(1.0, xs, zs);
    N_VCompare(1.0, xf, zf);
    require_same(zs, zf);
    N_VConst(4.5, zs);
    N_VConst(4.5, zf);
    require_same(zs, zf);
  }

  SECTION("reductions") {
    CHECK(N_VDotProd(xf, yf) == Approx(N_VDotProd(xs, ys)).epsilon(1e-14));
    CHECK(N_VMaxNorm(xf) == N_VMaxNorm(xs));
    CHECK(N_VWrmsNorm(xf, wf) == Approx(N_VWrmsNorm(xs, ws)).epsilon(1e-14));
    CHECK(N_VWrmsNormMask(xf, wf, mf) == Approx(N_VWrmsNormMask(xs, ws, ms)).epsilon(1e-14));
    CHECK(N_VMin(xf) == N_VMin(xs));
    CHECK(N_VWL2Norm(xf, wf) == Approx(N_VWL2Norm(xs, ws)).epsilon(1e-14));
    CHECK(N_VL1Norm(xf) == Approx(N_VL1Norm(xs)).epsilon(1e-14));
    CHECK(N_VMinQuotient(xf, yf) == N_VMinQuotient(xs, ys));
    CHECK(N_VMinQuotientLocal(xf, mf) == N_VMinQuotientLocal(xs, ms));  // zeros skipped
    CHECK(N_VWSqrSumLocal(xf, wf) == Approx(N_VWSqrSumLocal(xs, ws)).epsilon(1e-14));
    CHECK(N_VWSqrSumMaskLocal(xf, wf, mf) ==
          Approx(N_VWSqrSumMaskLocal(xs, ws, ms)).epsilon(1e-14));
    CHECK(N_VConstrMask(cf, xf, zf) == N_VConstrMask(cs, xs, zs));
    require_same(zs, zf);
    // A vector with a zero: the inverse test fails and leaves that element alone.
    N_VConst(7.0, zs);
    N_VConst(7.0, zf);
    CHECK(N_VInvTest(mf, zf) == N_VInvTest(ms, zs));
    CHECK(N_VInvTest(mf, zf) == SUNFALSE);  // element 0 of the mask is zero
    require_same(zs, zf);
  }

  SECTION("fused and vector-array operations") {
    double c[3] = {0.5, -1.25, 2.0};
    N_Vector xs3[3] = {xs, ys, ws}, xf3[3] = {xf, yf, wf};
    N_VLinearCombination(3, c, xs3, zs);
    N_VLinearCombination(3, c, xf3, zf);
    require_same(zs, zf);
    N_VLinearCombination(3, c, xs3, xs);  // the output is the first input
    N_VLinearCombination(3, c, xf3, xf);
    require_same(xs, xf);

    auto [as, af] = vectors.pair(draw());
    auto [bs, bf] = vectors.pair(draw());
    N_Vector ys2[2] = {ys, ws}, yf2[2] = {yf, wf}, zs2[2] = {zs, as}, zf2[2] = {zf, af};
    N_VScaleAddMulti(2, c, xs, ys2, zs2);
    N_VScaleAddMulti(2, c, xf, yf2, zf2);
    require_same(zs, zf);
    require_same(as, af);

    double ds[2], df[2];
    N_VDotProdMulti(2, xs, ys2, ds);
    N_VDotProdMulti(2, xf, yf2, df);
    CHECK(df[0] == Approx(ds[0]).epsilon(1e-14));
    CHECK(df[1] == Approx(ds[1]).epsilon(1e-14));

    N_Vector xs2[2] = {xs, bs}, xf2[2] = {xf, bf};
    N_VLinearSumVectorArray(2, 0.3, xs2, -0.6, ys2, zs2);
    N_VLinearSumVectorArray(2, 0.3, xf2, -0.6, yf2, zf2);
    require_same(zs, zf);
    require_same(as, af);
    N_VScaleVectorArray(2, c, xs2, zs2);
    N_VScaleVectorArray(2, c, xf2, zf2);
    require_same(zs, zf);
    require_same(as, af);
    N_VWrmsNormVectorArray(2, xs2, ys2, ds);
    N_VWrmsNormVectorArray(2, xf2, yf2, df);
    CHECK(df[0] == Approx(ds[0]).epsilon(1e-14));
    CHECK(df[1] == Approx(ds[1]).epsilon(1e-14));
    N_VWrmsNormMaskVectorArray(2, xs2, ys2, ms, ds);
    N_VWrmsNormMaskVectorArray(2, xf2, yf2, mf, df);
    CHECK(df[0] == Approx(ds[0]).epsilon(1e-14));
    CHECK(df[1] == Approx(ds[1]).epsilon(1e-14));

    // Z[k][j] = a[k] X[j] + Y[k][j] and Z[j] = sum_k c[k] X[k][j], two vectors, two sums.
    N_Vector* ys22[2] = {ys2, xs2};
    N_Vector* yf22[2] = {yf2, xf2};
    N_Vector zs_b[2], zf_b[2];
    auto [ps, pf] = vectors.pair(draw());
    auto [qs, qf] = vectors.pair(draw());
    zs_b[0] = ps;
    zs_b[1] = qs;
    zf_b[0] = pf;
    zf_b[1] = qf;
    N_Vector* zs22[2] = {zs2, zs_b};
    N_Vector* zf22[2] = {zf2, zf_b};
    N_VScaleAddMultiVectorArray(2, 2, c, xs2, ys22, zs22);
    N_VScaleAddMultiVectorArray(2, 2, c, xf2, yf22, zf22);
    for (int k = 0; k < 2; ++k) {
      require_same(zs22[k][0], zf22[k][0]);
      require_same(zs22[k][1], zf22[k][1]);
    }
    N_Vector* xs22[2] = {ys2, xs2};
    N_Vector* xf22[2] = {yf2, xf2};
    N_VLinearCombinationVectorArray(2, 2, c, xs22, zs_b);
    N_VLinearCombinationVectorArray(2, 2, c, xf22, zf_b);
    require_same(ps, pf);
    require_same(qs, qf);
  }

  SECTION("a clone keeps the compiled kernels") {
    N_Vector clone = N_VClone(xf);
    CHECK(clone->ops->nvlinearsum == xf->ops->nvlinearsum);
    CHECK(clone->ops->nvlinearsum != xs->ops->nvlinearsum);
    N_VDestroy(clone);
  }
}
