#pragma once
// Pointwise physics of the Spalart-Allmaras turbulence model in its SA-neg form, as the NASA
// Turbulence Modeling Resource defines it (standard SA with the ft2 term and without the trip
// term; Allmaras, Johnson & Spalart, ICCFD7-1902, 2012, for the branch of negative nu~ and the
// modified vorticity). Variables are the solver's nondimensional ones (viscosities on a_inf and
// the mesh unit), in which the model's equation has no explicit Reynolds number.

#include <algorithm>
#include <cmath>

namespace rans {

struct SpalartAllmaras {
  static constexpr double cb1 = 0.1355, cb2 = 0.622, sigma = 2.0 / 3.0, kappa = 0.41;
  static constexpr double cw2 = 0.3, cw3 = 2.0, cv1 = 7.1, ct3 = 1.2, ct4 = 0.5;
  static constexpr double cv2 = 0.7, cv3 = 0.9, cn1 = 16.0, r_max = 10.0;
  static constexpr double turbulent_prandtl = 0.9;
  static constexpr double cw1 = cb1 / (kappa * kappa) + (1.0 + cb2) / sigma;

  static double fv1(double chi) {
    const double c3 = chi * chi * chi;
    return c3 / (c3 + cv1 * cv1 * cv1);
  }
  /// mu_t = rho nu~ fv1 for nu~ >= 0 and 0 for nu~ < 0 (SA-neg), from the laminar mu.
  static double eddy_viscosity(double rho, double nu_tilde, double mu) {
    if (!(nu_tilde > 0.0)) return 0.0;
    return rho * nu_tilde * fv1(rho * nu_tilde / mu);
  }
  /// nu + nu~ fn: the diffusion coefficient of the model's equation (fn = 1 for nu~ >= 0).
  static double diffusivity(double nu_tilde, double nu) {
    if (nu_tilde >= 0.0) return nu + nu_tilde;
    const double x = nu_tilde / nu, c3 = x * x * x;
    return nu + nu_tilde * (cn1 + c3) / (cn1 - c3);
  }

  /// Production minus destruction per unit volume (rho (P - D)) and an approximation of
  /// d(P - D)/d nu~ with fw, S~ and ft2 frozen (for the implicit operator), from the density,
  /// nu~, the laminar kinematic viscosity, the vorticity magnitude and the wall distance.
  struct Source {
    double value = 0.0;
    double derivative = 0.0;
  };
  static Source source(double rho, double nu_tilde, double nu, double vorticity, double d) {
    const double chi = nu_tilde / nu;
    const double d2 = d * d, k2d2 = kappa * kappa * d2;
    if (nu_tilde < 0.0) {
      // SA-neg: P = cb1 (1 - ct3) Omega nu~, D = -cw1 (nu~/d)^2.
      const double p_coef = cb1 * (1.0 - ct3) * vorticity;
      const double d_coef = -cw1 / d2;
      return {rho * (p_coef * nu_tilde - d_coef * nu_tilde * nu_tilde),
              p_coef - 2.0 * d_coef * nu_tilde};
    }
    const double f1 = fv1(chi);
    const double fv2 = 1.0 - chi / (1.0 + chi * f1);
    const double s_bar = nu_tilde * fv2 / k2d2;
    // Modified vorticity kept positive (ICCFD7-1902, Eq. 11).
    const double s_tilde = s_bar >= -cv2 * vorticity
                               ? vorticity + s_bar
                               : vorticity + vorticity * (cv2 * cv2 * vorticity + cv3 * s_bar) /
                                                 ((cv3 - 2.0 * cv2) * vorticity - s_bar);
    const double ft2 = ct3 * std::exp(-ct4 * chi * chi);
    double r = r_max;
    if (s_tilde > 0.0) r = std::min(nu_tilde / (s_tilde * k2d2), r_max);
    // Integer powers by multiplication (std::pow's general algorithm was 3 % of an iteration).
    const double r3 = r * r * r, g = r + cw2 * (r3 * r3 - r), g3 = g * g * g;
    const double c3 = cw3 * cw3 * cw3, c6 = c3 * c3;
    // x^(1/6) as the cube root of the square root: a few ulp from std::pow, whose general
    // algorithm cost 1 % more of an iteration's instructions on the canopy.
    const double fw = g * std::cbrt(std::sqrt((1.0 + c6) / (g3 * g3 + c6)));
    const double p_coef = cb1 * (1.0 - ft2) * s_tilde;
    const double d_coef = (cw1 * fw - cb1 / (kappa * kappa) * ft2) / d2;
    return {rho * (p_coef * nu_tilde - d_coef * nu_tilde * nu_tilde),
            p_coef - 2.0 * d_coef * nu_tilde};
  }
};

}  // namespace rans
