#pragma once
// Case files (TOML) parsed, once and at the edge, into the validated option structs of the
// libraries. Every problem is a CaseError whose message names the file, the line, the key, the
// value and what is allowed; nothing runs on a silent default for a value that was given wrong.

#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

#include "dynamics/analytic_aero_model.hpp"
#include "dynamics/trajectory.hpp"

namespace app {

/// A bad case file: what() is the one-line reason.
class CaseError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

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

/// Parses case text; `source_name` is the file name used in messages.
SimulateCase parse_simulate_case(std::string_view text, const std::string& source_name);
/// Reads and parses a case file.
SimulateCase load_simulate_case(const std::filesystem::path& file);

}  // namespace app
