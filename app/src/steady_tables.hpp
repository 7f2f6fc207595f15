#pragma once
// The [case], [mesh], [flow], [solver] and [unsteady] tables shared by steady cases and
// campaigns (private to the app).

#include <toml++/toml.h>

#include <filesystem>
#include <string>
#include <string_view>

#include "app/steady_case.hpp"

namespace app {

/// Reads the steady-case tables of an already parsed file (the caller checks the top level).
/// `campaign`: [unsteady] takes no steps or average_from_step (each run has its duration).
SteadyCase parse_steady_tables(const toml::table& root, std::string_view text,
                               const std::string& source_name,
                               const std::filesystem::path& base_dir, bool campaign);

}  // namespace app
