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
/// OUTPUT_DIR/mesh.msh (with a line on `out` from `pararom <command>`), or the user's file;
/// `mesh_name` says which.
rans::Mesh build_case_mesh(const SteadyCase& c, const std::filesystem::path& output_dir,
                           std::string& mesh_name, const std::string& command, std::ostream& out);

}  // namespace app
