#pragma once
// Restart points of long runs: named arrays, numbers and texts in one small HDF5 file, written
// like the datasets (a private copy renamed over the file), so that a killed writer leaves the
// previous checkpoint whole and a reader never sees half of one.

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace datasets {

struct Checkpoint {
  std::map<std::string, std::vector<double>> arrays;
  std::map<std::string, double> numbers;
  std::map<std::string, std::string> texts;
};

/// Writes (or replaces) `file` atomically. Throws FormatError.
void write_checkpoint(const std::filesystem::path& file, const Checkpoint& checkpoint);
/// Reads a checkpoint; throws FormatError with a one-line reason for a missing, truncated or
/// foreign file.
Checkpoint read_checkpoint(const std::filesystem::path& file);

}  // namespace datasets
