#pragma once
// The validation report of `pararom validate`: a self-contained HTML page (plots embedded) and a
// Markdown summary, with gnuplot plots of every held-out comparison, the frequency responses, the
// fit residuals, the metrics with pass/fail, the parameters with their uncertainties and the
// data lineage.

#include <filesystem>
#include <string>

#include "rom/model_file.hpp"
#include "rom/validation.hpp"

namespace app {

/// Writes OUTPUT_DIR/report.html, report.md, metrics.csv and plots/; returns the HTML's path.
/// Plots are left out (and the page says so) when gnuplot is missing.
std::filesystem::path write_rom_report(const std::filesystem::path& output_dir,
                                       const rom::ModelSet& models,
                                       const rom::ValidationReport& report,
                                       const rom::ValidationThresholds& thresholds,
                                       const std::filesystem::path& model_file,
                                       const std::filesystem::path& dataset_file,
                                       const std::string& command_line);

}  // namespace app
