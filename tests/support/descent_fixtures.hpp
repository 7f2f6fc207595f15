#pragma once
// Small descent set-ups with closed-form answers, shared by the dynamics tests.

#include "dynamics/analytic_aero_model.hpp"
#include "dynamics/trajectory.hpp"

namespace support {

/// The paper's system in a constant atmosphere (rho, g given), fixed added mass 124 kg.
inline dynamics::DescentModel constant_air_descent(dynamics::Formulation formulation,
                                                   double density_kg_m3, double gravity_m_s2) {
  dynamics::DescentModel model;
  model.formulation = formulation;
  model.atmosphere.model = dynamics::AtmosphereModel::constant;
  model.atmosphere.density_kg_m3 = density_kg_m3;
  model.atmosphere.gravity_m_s2 = gravity_m_s2;
  return model;
}

/// c_a constant, c_n = c_n_alpha alpha, without rotation-induced incidence.
inline dynamics::AnalyticAeroOptions simple_aero(double c_a, double c_n_alpha) {
  dynamics::AnalyticAeroOptions aero;
  aero.mach = {0.0};
  aero.c_a = {c_a};
  aero.c_n_alpha_per_rad = c_n_alpha;
  aero.rotation_incidence = false;
  return aero;
}

}  // namespace support
