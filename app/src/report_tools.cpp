#include "report_tools.hpp"

#include <fmt/format.h>

#include <cstdlib>
#include <fstream>
#include <iostream>
#include <iterator>
#include <system_error>

#include "app/case_file.hpp"

namespace app {
namespace fs = std::filesystem;

std::string html_escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string base64(const std::string& bytes) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) |
                       (static_cast<unsigned char>(bytes[i + 1]) << 8) |
                       static_cast<unsigned char>(bytes[i + 2]);
    for (int s = 18; s >= 0; s -= 6) out += table[(v >> s) & 63];
  }
  if (i < bytes.size()) {
    unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) v |= static_cast<unsigned char>(bytes[i + 1]) << 8;
    out += table[(v >> 18) & 63];
    out += table[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? table[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::string read_bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

bool have_gnuplot() { return std::system("command -v gnuplot > /dev/null 2>&1") == 0; }

bool gnuplot(const fs::path& script, const fs::path& png) {
  const std::string command = fmt::format("gnuplot '{}' > /dev/null 2>&1", script.string());
  return std::system(command.c_str()) == 0 && fs::exists(png);
}

void write_text_file(const fs::path& file, const std::string& text) {
  const fs::path temporary = file.string() + ".tmp";
  {
    std::ofstream out(temporary, std::ios::binary);
    out << text;
    out.close();
    if (!out) {
      std::error_code ignored;
      fs::remove(temporary, ignored);
      throw CaseError(fmt::format("{}: cannot write the file", file.string()));
    }
  }
  std::error_code error;
  fs::rename(temporary, file, error);
  if (error) {
    std::error_code ignored;
    fs::remove(temporary, ignored);
    throw CaseError(fmt::format("{}: cannot write the file ({})", file.string(), error.message()));
  }
}

void report_failure(std::ostream& out, const std::string& line) {
  out << line << '\n';
  out.flush();
  if (&out == &std::cout) std::cerr << line << '\n';
}

void create_output_folder(const fs::path& dir) {
  if (dir.empty()) return;
  std::error_code error;
  fs::create_directories(dir, error);
  if (error || !fs::is_directory(dir)) {
    throw CaseError(fmt::format("{}: cannot create the output folder ({})", dir.string(),
                                error ? error.message() : "a file of that name exists"));
  }
}

std::string quote(const std::string& s) {
  std::string out;
  for (char c : s) out += (c == '"' || c == '\\') ? ' ' : c;
  return out;
}

std::string model_colour(const std::string& model) {
  // Colour-blind-safe (Okabe and Ito), one per family, the same in every plot.
  static const std::pair<const char*, const char*> kColours[] = {
      {"quasi-steady", "#E69F00"},    {"frequency-domain", "#56B4E9"},
      {"indicial", "#009E73"},        {"arx", "#D55E00"},
      {"wake-oscillator", "#CC79A7"}, {"analytic-quasi-steady", "#0072B2"}};
  for (const auto& [name, colour] : kColours) {
    if (model == name) return colour;
  }
  return "#999999";
}

}  // namespace app
