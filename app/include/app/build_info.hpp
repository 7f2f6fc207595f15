#pragma once
// Version and git revision of this build, for provenance.

namespace app {
const char* program_version();
const char* git_revision();
}  // namespace app
