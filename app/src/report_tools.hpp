#pragma once
// Small pieces shared by the HTML/Markdown reports: escaping, base64 for embedded PNGs, and
// running gnuplot (a Debian package; the reports say so when it is missing).

#include <filesystem>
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

}  // namespace app
