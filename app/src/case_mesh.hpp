#pragma once
// The mesh of a flow case, shared by `pararom steady` and `pararom generate` (private to the
// app).

#include <filesystem>
#include <iosfwd>
#include <string>

#include "app/steady_case.hpp"
#include "rans/mesh.hpp"

namespace app {

/// The case's mesh: the flat plate built in memory, the canopy generated into
/// OUTPUT_DIR/`generated_name` (with a line on `out` from `pararom <command>`), or the user's
/// file; `mesh_name` says which. Processes that share OUTPUT_DIR at once (MPI ranks, job-array
/// shards) must each give their own `generated_name`: two writers of one file let a reader see
/// it half written.
rans::Mesh build_case_mesh(const SteadyCase& c, const std::filesystem::path& output_dir,
                           std::string& mesh_name, const std::string& command, std::ostream& out,
                           const std::string& generated_name = "mesh.msh");

}  // namespace app
