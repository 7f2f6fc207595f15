#pragma once
// An analytic quasi-steady AeroModel: c_a(M_C) tabulated in Mach, c_n = c_n_alpha * alpha_C, with
// alpha_C and M_C the incidence and Mach number of the flow the canopy itself sees (canopy_flow in
// aero_model.hpp), and the loads on the canopy's dynamic pressure.
// The stand-in until ROMs are fitted from RANS; also the model of the analytic tests.

#include <optional>
#include <string>
#include <vector>

#include "dynamics/aero_model.hpp"

namespace dynamics {

struct AnalyticAeroOptions {
  std::vector<double> mach = {
      0.0};  ///< increasing breakpoints; c_a is linear between, held outside
  std::vector<double> c_a = {0.6};
  /// dC_N/d alpha (1/rad); negative is statically stable (restoring, by the sign of F_N).
  double c_n_alpha_per_rad = -0.15;
  double c_m_alpha_per_rad = 0.0;
  /// Take the canopy's own flow (incidence, Mach, dynamic pressure), which carries the rotation
  /// (the pendulum's aerodynamic damping); false: the reference point's flow.
  bool rotation_incidence = true;
  std::optional<std::string> validate() const;
};

class AnalyticQuasiSteadyModel final : public AeroModel {
 public:
  explicit AnalyticQuasiSteadyModel(AnalyticAeroOptions options);
  std::string name() const override { return "analytic-quasi-steady"; }
  int internal_state_count() const override { return 0; }
  void initial_internal_states(const AeroInput&, std::span<double>) const override {}
  AeroCoefficients evaluate(const AeroInput& input, std::span<const double> states,
                            std::span<double> state_rates) const override;
  FlowPoint flow_point() const override {
    return options_.rotation_incidence ? FlowPoint::canopy : FlowPoint::reference;
  }
  /// c_a at a Mach number (the table, linear between breakpoints).
  double axial_coefficient(double mach) const;

 private:
  AnalyticAeroOptions options_;
};

}  // namespace dynamics
