#pragma once
// A fresh, empty folder for one test under the system's temporary directory, removed with its
// contents when the test's scope ends (also when a REQUIRE fails: Catch2 unwinds the scope).
// The process id keeps ctest's parallel test processes apart.

#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>

namespace support {

class ScratchDirectory {
 public:
  explicit ScratchDirectory(const std::string& name)
      : path_(std::filesystem::temp_directory_path() /
              ("pararom-" + name + "-" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDirectory() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  ScratchDirectory(const ScratchDirectory&) = delete;
  ScratchDirectory& operator=(const ScratchDirectory&) = delete;

  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

}  // namespace support
