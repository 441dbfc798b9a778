#include "common/data_files.hpp"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <system_error>
#include <vector>

#include "common/errors.hpp"

namespace elbow {
namespace {

namespace fs = std::filesystem;

constexpr int kParentLevels = 4;

bool holds_default_model(const fs::path& dir) {
  std::error_code ec;
  return fs::is_regular_file(dir / kDefaultModelFile, ec);
}

// The folders of the running program and of the object file holding this function: they
// differ when this code is inside the Python extension.
std::vector<fs::path> binary_folders() {
  std::vector<fs::path> out;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) out.push_back(exe.parent_path());
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&binary_folders), &info) != 0 && info.dli_fname && *info.dli_fname) {
    const fs::path object = fs::weakly_canonical(fs::path(info.dli_fname), ec);
    if (!ec && object.has_parent_path() && (out.empty() || object.parent_path() != out.front())) out.push_back(object.parent_path());
  }
  return out;
}

std::optional<fs::path> search_near_binaries() {
  for (fs::path dir : binary_folders()) {
    for (int level = 0; level <= kParentLevels && !dir.empty(); ++level) {
      const fs::path candidate = dir / "share" / "elbow";
      if (holds_default_model(candidate)) return candidate;
      if (dir == dir.parent_path()) break;
      dir = dir.parent_path();
    }
  }
  return std::nullopt;
}

std::optional<std::string> search_data_dir() {
  if (const char* env = std::getenv("ELBOW_DATA_DIR"); env && *env) {
    std::error_code ec;
    if (!fs::is_directory(env, ec)) return std::nullopt;
    return std::string(env);
  }
  if (auto near = search_near_binaries()) return near->string();
  if (holds_default_model(ELBOW_INSTALL_DATA_DIR)) return std::string(ELBOW_INSTALL_DATA_DIR);
  return std::nullopt;
}

// Through the links of a build tree to the file itself, so that messages and --help name the
// file a user edits, and `calibrate --write` rewrites it rather than refusing a link.
std::string resolved(const std::string& dir, const char* name) {
  std::error_code ec;
  const fs::path path = fs::weakly_canonical(fs::path(dir) / name, ec);
  return ec ? (fs::path(dir) / name).string() : path.string();
}

}  // namespace

// Searched once per process: every command's option defaults ask for it at start-up, and
// neither the environment variable nor the program's place changes while it runs.
std::optional<std::string> find_data_dir() {
  static const std::optional<std::string> found = search_data_dir();
  return found;
}

std::string shipped_file_or_empty(const char* name) {
  const auto dir = find_data_dir();
  return dir ? resolved(*dir, name) : std::string();
}

std::string shipped_file(const char* name) {
  const auto dir = find_data_dir();
  if (dir) return resolved(*dir, name);
  if (const char* env = std::getenv("ELBOW_DATA_DIR"); env && *env)
    throw InputError(std::string("ELBOW_DATA_DIR=") + env + " is not a directory (it should hold " + name + ")");
  throw InputError(std::string("cannot find the shipped ") + name +
                   ": no share/elbow next to the program or its parent folders, nor " + ELBOW_INSTALL_DATA_DIR +
                   "; set ELBOW_DATA_DIR to the folder that holds it");
}

}  // namespace elbow
