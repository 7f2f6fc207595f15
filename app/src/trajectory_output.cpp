#include "app/trajectory_output.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <sstream>

#include "datasets/dataset_file.hpp"
#include "report_tools.hpp"

namespace app {

datasets::RunRecord trajectory_record(const std::string& run_id, const SimulateCase& c,
                                      const dynamics::TrajectoryResult& r) {
  datasets::RunRecord run;
  run.id = run_id;
  run.kind = "trajectory";
  run.role = "none";
  run.status = r.termination == dynamics::Termination::failed ? datasets::RunStatus::failed
                                                              : datasets::RunStatus::complete;
  run.failure_message = r.message;
  run.texts["termination"] = dynamics::to_string(r.termination);
  run.texts["formulation"] = dynamics::to_string(c.model.formulation);
  run.texts["atmosphere"] = dynamics::to_string(c.model.atmosphere.model);
  run.texts["aero_model"] = "analytic-quasi-steady";
  run.texts["integrator"] =
      c.trajectory.method == dynamics::IntegrationMethod::bdf ? "cvode-bdf" : "cvode-adams";
  run.numbers["final_time_s"] = r.final_time_s;
  run.numbers["max_abs_theta_rad"] = r.max_abs_theta_rad;
  run.numbers["integrator_steps"] = static_cast<double>(r.steps);
  run.numbers["rhs_evaluations"] = static_cast<double>(r.rhs_evaluations);
  run.numbers["relative_tolerance"] = c.trajectory.relative_tolerance;
  run.numbers["initial_altitude_m"] = c.initial.altitude_m;
  const auto& h = r.history;
  run.series = {
      {"t", "s", h.time_s},
      {"theta", "rad", h.theta_rad},
      {"theta_dot", "rad/s", h.theta_rate_rad_s},
      {"theta_ddot", "rad/s^2", h.theta_accel_rad_s2},
      {"x", "m", h.x_m},
      {"z", "m", h.z_m},
      {"x_dot", "m/s", h.x_rate_m_s},
      {"z_dot", "m/s", h.z_rate_m_s},
      {"altitude", "m", h.altitude_m},
      {"speed", "m/s", h.speed_m_s},
      {"mach", "1", h.mach},
      {"q", "Pa", h.dynamic_pressure_pa},
      {"alpha", "rad", h.angle_of_attack_rad},
      {"c_a", "1", h.c_a},
      {"c_n", "1", h.c_n},
      {"c_m", "1", h.c_m},
      {"diameter", "m", h.diameter_m},
      {"added_mass", "kg", h.added_mass_kg},
  };
  return run;
}

datasets::CaseAttributes case_attributes(const SimulateCase& c) {
  datasets::CaseAttributes a;
  const auto& s = c.model.system;
  a.texts["name"] = c.name;
  a.texts["description"] = c.description;
  a.texts["formulation"] = dynamics::to_string(c.model.formulation);
  a.texts["atmosphere"] = dynamics::to_string(c.model.atmosphere.model);
  a.texts["coefficient_reference"] = "q S, S = pi D^2 / 4 (3D canopy)";
  a.numbers["canopy_diameter_m"] = s.canopy_diameter_m;
  a.numbers["riser_length_m"] = s.riser_length_m;
  a.numbers["canopy_mass_kg"] = s.canopy_mass_kg;
  a.numbers["payload_mass_kg"] = s.payload_mass_kg;
  if (s.added_mass_kg) {
    a.numbers["added_mass_kg"] = *s.added_mass_kg;
  } else {
    a.numbers["added_mass_coefficient"] = s.added_mass_coefficient;
  }
  a.numbers["fabric_modulus_pa"] = s.fabric_modulus_pa;
  a.numbers["poisson_ratio"] = s.poisson_ratio;
  a.numbers["fabric_thickness_m"] = s.fabric_thickness_m;
  a.numbers["flexible"] = c.model.flexible ? 1.0 : 0.0;
  a.numbers["damping_a1_per_s"] = c.model.damping.a1_per_s;
  a.numbers["damping_rayleigh_beta_s"] = c.model.damping.rayleigh_beta_s;
  a.numbers["damping_ratio"] = c.model.damping.damping_ratio;
  a.numbers["density_scale"] = c.model.atmosphere.density_scale;
  return a;
}

void write_csv(const std::filesystem::path& file, const datasets::RunRecord& record) {
  std::ostringstream out;
  size_t rows = 0;
  for (size_t i = 0; i < record.series.size(); ++i) {
    const auto& s = record.series[i];
    out << (i ? "," : "") << s.name << '[' << s.units << ']';
    rows = std::max(rows, s.values.size());
  }
  out << '\n';
  for (size_t r = 0; r < rows; ++r) {
    for (size_t i = 0; i < record.series.size(); ++i) {
      const auto& v = record.series[i].values;
      out << (i ? "," : "");
      if (r < v.size()) out << fmt::format("{:.10g}", v[r]);
    }
    out << '\n';
  }
  write_text_file(file, out.str());  // through a temporary: a failed write leaves no half file
}

}  // namespace app
