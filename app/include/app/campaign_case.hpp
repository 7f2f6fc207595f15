#pragma once
// Campaign cases (TOML) for `pararom generate`: the flow case of `pararom steady` (mesh, flow,
// solver, unsteady tables) plus the body's frame and scales ([system]) and the list of runs
// ([[runs]]), each a steady point, a forced motion or a free response, with its role (train or
// heldout).

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "app/steady_case.hpp"
#include "coupling/free_pitch.hpp"
#include "dynamics/atmosphere.hpp"
#include "dynamics/equations_of_motion.hpp"
#include "dynamics/motion_profile.hpp"

namespace app {

struct CampaignRun {
  std::string id;
  std::string kind;                   ///< "steady", "forced", "free"
  std::string role;                   ///< "train", "heldout", "none"
  double theta0_rad = 0.0;            ///< steady angle; forced motion's start; free release angle
  dynamics::MotionProfile motion;     ///< forced (its mean is theta0)
  double duration = 0.0;              ///< forced, free: length in s = t U / D
  double time_step_convective = 0.0;  ///< the run's own dt U / D (0: the campaign's [unsteady])
  /// Steps between flow snapshots of a forced or free run (VTK and a Mach picture, with a
  /// ParaView collection over time; 0: none).
  int snapshot_every = 0;
  // Free runs: "eq5" (theta'' + A1 theta' + A2 theta = A3 c_n cos theta, nondimensional s) or
  // "pendulum" (the paper's Eq. 1 with the [system] masses, dimensional).
  std::string equation = "eq5";
  double a1 = 0.0, a2 = 0.0, a3 = 1.0;
  double rate0 = 0.0;  ///< d theta / ds at release
  /// Pendulum runs: the system's mass centre moves too (Eqs. 2-3 in the chosen formulation), so
  /// the flow's speed, Mach number and dynamic pressure follow the trajectory.
  bool translation = false;
  coupling::Coupling coupling = coupling::Coupling::strong;
  coupling::Relaxation relaxation = coupling::Relaxation::aitken;  ///< strong coupling's
};

struct CampaignCase {
  SteadyCase flow;  ///< [case], [mesh], [flow], [solver], [unsteady] (required here)
  // [system]: the pivot (system mass centre) in mesh units, and the dimensional scales that turn
  // s = t U / D into seconds and coefficients into forces.
  double pivot_x = 0.0, pivot_y = 0.0;
  double diameter_m = 4.4;
  double gas_constant = 287.05;  ///< J/(kg K), with [flow] gamma and temperature_k for U
  double speed_m_s = 0.0;        ///< U = M sqrt(gamma R T)
  double density_kg_m3 = 1.225;  ///< for q (pendulum runs)
  double riser_length_m = 8.4, canopy_mass_kg = 7.0, payload_mass_kg = 91.0, added_mass_kg = 124.0,
         gravity_m_s2 = 9.80665;
  std::string formulation = "paper";
  /// Canopy breathing in free runs (Eq. 4 with the current q and c_d, the patch wall_canopy
  /// scaled about the rim centre, volume kept): fabric E, nu, t.
  bool flexible = false;
  double fabric_modulus_pa = 90e6, poisson_ratio = 0.2, fabric_thickness_m = 1e-4;
  int checkpoint_every = 50;  ///< steps between checkpoints of forced and free runs
  /// [damping] of pendulum runs: Eq. (1)'s c = a1 + beta k + 2 zeta sqrt(k) (1/s; the paper's
  /// "Rayleigh-type damping of 90 % of the stiffness" read as rayleigh_beta_s = 0.9).
  dynamics::StructuralDamping damping;
  /// [system] atmosphere = "us76" | "mars" with altitude_m: the free stream (speed from the
  /// Mach number, density, gas constant) at the release altitude, and in trajectory runs the
  /// far field's density and pressure at the current altitude every step.
  std::optional<dynamics::AtmosphereOptions> atmosphere;
  double altitude_m = 0.0;
  std::vector<CampaignRun> runs;
  std::string text;
  std::string source_name;
};

CampaignCase parse_campaign_case(std::string_view text, const std::string& source_name,
                                 const std::filesystem::path& base_dir);
CampaignCase load_campaign_case(const std::filesystem::path& file);

}  // namespace app
