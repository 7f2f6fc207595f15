#pragma once
// Small pieces shared by the HTML/Markdown reports: escaping, base64 for embedded PNGs, and
// running gnuplot (a Debian package; the reports say so when it is missing).

#include <filesystem>
#include <ostream>
#include <string>

namespace app {

std::string html_escape(const std::string& text);
std::string base64(const std::string& bytes);
std::string read_bytes(const std::filesystem::path& file);
bool have_gnuplot();
/// Runs a gnuplot script; true when the PNG exists afterwards.
bool gnuplot(const std::filesystem::path& script, const std::filesystem::path& png);
/// The text with quotes and backslashes blanked, for gnuplot titles.
std::string quote(const std::string& s);
/// The colour of a model family in every plot (a gnuplot rgb string such as "#009E73"); grey
/// for a name it does not know.
std::string model_colour(const std::string& model);
/// Writes `text` into `file` through a temporary beside it, renamed when complete: CaseError
/// naming the file when it cannot be written (the old file is then left as it was).
void write_text_file(const std::filesystem::path& file, const std::string& text);
/// A numerical failure's one-line reason (exit 1): on `out` with the rest of the run's report,
/// and on stderr too when `out` is stdout, so that scripts reading stderr see it.
void report_failure(std::ostream& out, const std::string& line);
/// Creates a command's output folder (and its parents) before the command computes anything:
/// CaseError naming it and the reason when it cannot be.
void create_output_folder(const std::filesystem::path& dir);

}  // namespace app
