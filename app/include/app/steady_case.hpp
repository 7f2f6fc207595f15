#pragma once
// Steady flow cases (TOML) for `pararom steady`: a mesh, the flow conditions and the solver
// settings, parsed and validated at the edge like every case file.

#include <filesystem>
#include <optional>
#include <string>

#include "rans/canopy_mesh.hpp"
#include "rans/discretisation.hpp"
#include "rans/loads.hpp"
#include "rans/steady_solver.hpp"
#include "rans/structured_meshes.hpp"
#include "rans/unsteady_solver.hpp"

namespace app {

struct SteadyCase {
  std::string name;
  std::string description;
  std::filesystem::path mesh_file;  ///< resolved against the case file's folder; empty if generated
  /// [mesh] generator = "flat-plate": the TMR flat plate built in memory instead of a file.
  std::optional<rans::FlatPlateGeometry> flat_plate;
  /// [mesh] generator = "canopy": generated with gmsh into the output folder (mesh.msh), the first
  /// cell sized by the flow's Reynolds number (on reference_length = D).
  std::optional<rans::CanopyMeshOptions> canopy;
  std::string flow_model = "euler";
  rans::FreestreamConditions freestream;
  rans::SpatialOptions spatial;
  rans::SteadyOptions solver;
  /// [solver] start_ramp_length: start from Discretisation::ramped_state (in reference lengths;
  /// 0: the uniform free stream).
  double start_ramp_length = 0.0;
  rans::LoadReference reference;
  /// Time-accurate continuation ([unsteady]): after the steady iterations, `steps` dual-time
  /// steps; loads are averaged over the steps from `average_from_step` on.
  struct Unsteady {
    rans::DualTimeOptions dual_time;       ///< time_step in solver units (mesh unit / a_inf)
    double time_step_convective = 0.0131;  ///< dt U / L_ref as given in the case
    int steps = 100;
    int average_from_step = 1;
    /// [unsteady] start_alpha_deg: the steady iterations run at this angle of attack and the
    /// time-accurate steps at the case's (a sudden change of the free stream's direction, a
    /// finite perturbation of the steady wake: does it come back or start to shed?).
    std::optional<double> start_alpha_rad;
  };
  std::optional<Unsteady> unsteady;
  std::string source_name;
  std::string text;
};

/// A mesh-generation case for `pararom mesh`: [case] name, [mesh] generator = "canopy" and its
/// options.
struct MeshCase {
  std::string name;
  rans::CanopyMeshOptions canopy;
  std::string source_name;
};

MeshCase parse_mesh_case(std::string_view text, const std::string& source_name);
MeshCase load_mesh_case(const std::filesystem::path& file);

SteadyCase parse_steady_case(std::string_view text, const std::string& source_name,
                             const std::filesystem::path& base_dir);
SteadyCase load_steady_case(const std::filesystem::path& file);

}  // namespace app
