#include <algorithm>
#include <cmath>

#include "datasets/run_record.hpp"

namespace datasets {
namespace {

// Attribute names the file layout uses itself (SCHEMA.md); metadata may not reuse them.
constexpr std::string_view kReservedNames[] = {"kind", "role", "status", "failure_message"};

bool is_valid_name(std::string_view name) {
  if (name.empty() || name.size() > 200) return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' ||
           c == '_' || c == '.';
  });
}

template <typename Range>
bool contains(const Range& range, std::string_view word) {
  return std::find(std::begin(range), std::end(range), word) != std::end(range);
}

}  // namespace

std::string_view to_string(RunStatus status) {
  switch (status) {
    case RunStatus::running:
      return "running";
    case RunStatus::complete:
      return "complete";
    case RunStatus::failed:
      return "failed";
  }
  return "running";
}

std::optional<RunStatus> run_status_from_string(std::string_view text) {
  if (text == "running") return RunStatus::running;
  if (text == "complete") return RunStatus::complete;
  if (text == "failed") return RunStatus::failed;
  return std::nullopt;
}

const Series* RunRecord::find(std::string_view name) const {
  for (const auto& s : series) {
    if (s.name == name) return &s;
  }
  return nullptr;
}

std::optional<std::string> RunRecord::validate() const {
  if (!is_valid_name(id)) {
    return "run id '" + id + "' must be 1-200 letters, digits, '-', '_' or '.'";
  }
  if (!contains(kRunKinds, kind)) return "run " + id + ": unknown kind '" + kind + "'";
  if (!contains(kRunRoles, role)) return "run " + id + ": unknown role '" + role + "'";
  for (const auto& [key, value] : numbers) {
    if (!is_valid_name(key) || contains(kReservedNames, key)) {
      return "run " + id + ": bad metadata name '" + key + "'";
    }
  }
  for (const auto& [key, value] : texts) {
    if (!is_valid_name(key) || contains(kReservedNames, key) || numbers.count(key) > 0) {
      return "run " + id + ": bad or repeated metadata name '" + key + "'";
    }
  }
  for (size_t i = 0; i < series.size(); ++i) {
    if (!is_valid_name(series[i].name)) {
      return "run " + id + ": bad series name '" + series[i].name + "'";
    }
    for (size_t j = 0; j < i; ++j) {
      if (series[j].name == series[i].name) {
        return "run " + id + ": series '" + series[i].name + "' appears twice";
      }
    }
  }
  return std::nullopt;
}

}  // namespace datasets
