#pragma once
// Atmospheres of the descent: US Standard Atmosphere 1976 (Earth), the NASA Glenn simple Mars
// model, and a constant one. Each comes with its planet's gravity and gas properties.

#include <optional>
#include <string>

namespace dynamics {

/// Local properties of the atmosphere at one altitude (SI).
struct AtmosphereState {
  double density_kg_m3 = 0.0;
  double pressure_pa = 0.0;
  double temperature_k = 0.0;
  double speed_of_sound_m_s = 0.0;
  double dynamic_viscosity_pa_s = 0.0;
  double gravity_m_s2 = 0.0;
};

enum class AtmosphereModel { us76, mars, constant };

struct AtmosphereOptions {
  AtmosphereModel model = AtmosphereModel::us76;
  /// Multiplies the density of any model (a dispersion input); pressure follows, T does not.
  double density_scale = 1.0;
  // Used by the constant model only; the defaults are sea-level air.
  double density_kg_m3 = 1.225;
  double temperature_k = 288.15;
  double gravity_m_s2 = 9.80665;
  double gamma = 1.4;
  double gas_constant_j_kg_k = 287.053;
  /// Empty when valid, otherwise the name of the bad field and why.
  std::optional<std::string> validate() const;
};

/// Name used in case files and reports ("us76", "mars", "constant").
std::string to_string(AtmosphereModel model);

class Atmosphere {
 public:
  explicit Atmosphere(const AtmosphereOptions& options);

  /// Properties at a geometric altitude above the reference surface. US76 is defined from
  /// -5 km to 86 km and the Mars model from 0 to 40 km; outside, the nearest layer is extended.
  AtmosphereState at(double altitude_m) const;
  double gamma() const { return gamma_; }
  double gas_constant_j_kg_k() const { return gas_constant_; }
  const AtmosphereOptions& options() const { return options_; }
  /// Upper altitude of the model's validity range.
  double ceiling_m() const;

 private:
  AtmosphereOptions options_;
  double gamma_;
  double gas_constant_;
};

}  // namespace dynamics
