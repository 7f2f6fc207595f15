#pragma once
// Version and git revision of this build, for provenance.

#include <string>

#include "datasets/dataset_file.hpp"

namespace app {
const char* program_version();
const char* git_revision();

/// The provenance of a file this program writes: version, revision, the case and the command.
inline datasets::Provenance provenance_of(const std::string& case_text,
                                          const std::string& case_path,
                                          const std::string& command_line) {
  datasets::Provenance p;
  p.program_version = program_version();
  p.git_revision = git_revision();
  p.case_text = case_text;
  p.case_path = case_path;
  p.command = command_line;
  return datasets::make_provenance(p);
}
}  // namespace app
