#pragma once
// A per-process scratch directory for tests: parallel ctest runs do not collide, and it is
// removed with everything in it when the test process exits, so no test leaves files behind.
#include <filesystem>
#include <string>
#include <system_error>

#include <unistd.h>

namespace elbow::testing {

class ScratchDir {
 public:
  explicit ScratchDir(const std::string& prefix)
      : path_(std::filesystem::temp_directory_path() / (prefix + std::to_string(::getpid()))) {
    std::filesystem::create_directories(path_);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  ~ScratchDir() {
    std::error_code ec;  // nothing useful to do about a failure at exit
    std::filesystem::remove_all(path_, ec);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

}  // namespace elbow::testing
