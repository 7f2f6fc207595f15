#pragma once
// Flow fields as legacy VTK unstructured grids (ParaView, VisIt): cell data density, velocity,
// pressure, Mach number and pressure coefficient, in the solver's nondimensional variables.

#include <filesystem>

#include "rans/discretisation.hpp"

namespace rans {

/// Writes atomically (temporary file, then rename); throws std::runtime_error on I/O failure.
void write_vtk(const std::filesystem::path& file, const Discretisation& discretisation,
               const FlowState& state);

}  // namespace rans
