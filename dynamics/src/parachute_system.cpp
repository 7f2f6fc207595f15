#include "dynamics/parachute_system.hpp"

#include <cmath>
#include <numbers>

namespace dynamics {
namespace {
bool positive(double v) { return v > 0.0 && std::isfinite(v); }
}  // namespace

std::optional<std::string> ParachuteSystem::validate() const {
  if (!positive(canopy_diameter_m)) return "canopy_diameter_m must be > 0";
  if (!positive(riser_length_m)) return "riser_length_m must be > 0";
  if (!positive(canopy_mass_kg)) return "canopy_mass_kg must be > 0";
  if (!positive(payload_mass_kg)) return "payload_mass_kg must be > 0";
  if (added_mass_kg && !positive(*added_mass_kg)) return "added_mass_kg must be > 0";
  if (!added_mass_kg && !positive(added_mass_coefficient)) {
    return "added_mass_coefficient must be > 0";
  }
  if (!positive(fabric_modulus_pa)) return "fabric_modulus_pa must be > 0";
  if (!(poisson_ratio >= 0.0 && poisson_ratio < 0.5)) return "poisson_ratio must be in [0, 0.5)";
  if (!positive(fabric_thickness_m)) return "fabric_thickness_m must be > 0";
  if (!positive(canopy_height_ratio)) return "canopy_height_ratio must be > 0";
  return std::nullopt;
}

double ParachuteSystem::added_mass_at(double density_kg_m3) const {
  if (added_mass_kg) return *added_mass_kg;
  const double d = canopy_diameter_m;
  return added_mass_coefficient * density_kg_m3 * std::numbers::pi * d * d * d / 12.0;
}

double ParachuteSystem::reference_area_m2(double diameter_m) {
  return std::numbers::pi * diameter_m * diameter_m / 4.0;
}

MassProperties mass_properties(const ParachuteSystem& system, double density_kg_m3) {
  return {system.canopy_mass_kg, system.payload_mass_kg, system.added_mass_at(density_kg_m3)};
}

}  // namespace dynamics
