#pragma once
// Case files (TOML) parsed, once and at the edge, into the validated option structs of the
// libraries. Every problem is a CaseError whose message names the file, the line, the key, the
// value and what is allowed; nothing runs on a silent default for a value that was given wrong.

#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "dynamics/analytic_aero_model.hpp"
#include "dynamics/montecarlo.hpp"
#include "dynamics/trajectory.hpp"

namespace app {

/// A bad case file: what() is the one-line reason.
class CaseError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Whether `name` can name a file or folder of the output (a case's name, a run's id): 1-200
/// letters, digits, '-', '_' or '.', not beginning with '.' (no path separators, no "..").
bool valid_file_name(const std::string& name);
/// The rule of valid_file_name, for messages.
inline constexpr const char* kFileNameRule =
    "use 1-200 letters, digits, '-', '_' or '.', not beginning with '.'";

/// A trajectory case: the system and its flight, an aerodynamic model, integration settings.
struct SimulateCase {
  std::string name;
  std::string description;
  dynamics::DescentModel model;
  dynamics::AnalyticAeroOptions aero;
  dynamics::InitialConditions initial;
  dynamics::TrajectoryOptions trajectory;
  std::string source_name;  ///< file name used in messages
  std::string text;         ///< the full case text, for provenance
};

/// A Monte-Carlo study: the descent of a simulate case (without [aero]: the ROM comes from the
/// model file), its dispersions and sampling, and the success criterion.
struct MonteCarloCase {
  SimulateCase descent;
  std::vector<dynamics::Dispersion> dispersions;
  dynamics::MonteCarloOptions options;
  std::string model_family = "indicial";
  /// The ROM's own parameters: as fitted, or drawn per sample from their covariance.
  bool disperse_rom_parameters = false;
  double confidence = 0.9;
  /// Success levels to state with `confidence` ("|theta| < limit in 99 % of descents").
  std::vector<double> success_levels = {0.9, 0.99, 0.999};
};

/// Parses case text; `source_name` is the file name used in messages.
SimulateCase parse_simulate_case(std::string_view text, const std::string& source_name);
/// Reads and parses a case file.
SimulateCase load_simulate_case(const std::filesystem::path& file);
MonteCarloCase parse_montecarlo_case(std::string_view text, const std::string& source_name);
MonteCarloCase load_montecarlo_case(const std::filesystem::path& file);

}  // namespace app
