#pragma once
// Small hierarchical HDF5 files (models, checkpoints): a tree of groups, each with numeric and
// text attributes and 1-D float64 arrays, under a root attribute `format` that names the kind of
// file. Written like the datasets (a private copy renamed over the file), so that a killed
// writer leaves the previous file whole and a reader never sees half of one.

#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace datasets {

struct Document {
  std::map<std::string, double> numbers;              ///< numeric attributes (unit in the name)
  std::map<std::string, std::string> texts;           ///< text attributes
  std::map<std::string, std::vector<double>> arrays;  ///< 1-D datasets
  std::map<std::string, Document> groups;             ///< child groups

  /// The number `key`, or `fallback` when absent.
  double number_or(const std::string& key, double fallback) const;
  /// The text `key`, or `fallback` when absent.
  std::string text_or(const std::string& key, const std::string& fallback) const;
};

/// Writes (or replaces) `file` atomically with root attribute format = `format`. Throws
/// FormatError.
void write_document(const std::filesystem::path& file, std::string_view format,
                    const Document& document);
/// Reads a document whose root attribute `format` equals `format`; throws FormatError with a
/// one-line reason for a missing, truncated or foreign file.
Document read_document(const std::filesystem::path& file, std::string_view format);

}  // namespace datasets
