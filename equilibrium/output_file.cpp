#include "equilibrium/output_file.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "common/errors.hpp"

namespace elbow::eq {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void fail(const std::string& path, const std::string& problem) { throw InputError(path + ": " + problem); }

fs::path directory_of(const std::string& path) {
  const fs::path parent = fs::path(path).parent_path();
  return parent.empty() ? fs::path(".") : parent;
}

// The pid of "<name>.tmp-<digits>", or -1 when entry is not such a file of name.
long temporary_pid(const std::string& entry, const std::string& name) {
  const std::string prefix = name + ".tmp-";
  if (entry.size() <= prefix.size() || entry.compare(0, prefix.size(), prefix) != 0) return -1;
  const std::string digits = entry.substr(prefix.size());
  if (digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos) return -1;
  return std::stol(digits);
}

void sync_fd_of(const std::string& path, int flags, const char* what) {
  const int fd = ::open(path.c_str(), flags | O_CLOEXEC);
  if (fd < 0) fail(path, std::string("cannot open ") + what + " to sync it: " + std::strerror(errno));
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0) fail(path, std::string("cannot fsync ") + what + ": " + std::strerror(err));
}

}  // namespace

void check_output_path(const std::string& path) {
  if (path.empty()) throw InputError("output path is empty");
  struct stat st {};
  if (::lstat(path.c_str(), &st) == 0) {
    if (S_ISLNK(st.st_mode)) fail(path, "is a symbolic link; refusing to replace it (give the target path)");
    if (!S_ISREG(st.st_mode)) fail(path, "exists and is not a regular file; refusing to replace it");
  } else if (errno != ENOENT) {
    fail(path, std::string("cannot inspect output path: ") + std::strerror(errno));
  }
  std::error_code ec;
  if (!fs::is_directory(directory_of(path), ec)) fail(path, "its directory does not exist");
}

std::string temporary_path(const std::string& path) { return path + ".tmp-" + std::to_string(::getpid()); }

int remove_stale_temporaries(const std::string& path) {
  const std::string name = fs::path(path).filename().string();
  std::error_code ec;
  int removed = 0;
  for (const auto& entry : fs::directory_iterator(directory_of(path), ec)) {
    const long pid = temporary_pid(entry.path().filename().string(), name);
    if (pid <= 0 || pid == long(::getpid())) continue;
    struct stat st {};
    if (::lstat(entry.path().c_str(), &st) != 0 || !S_ISREG(st.st_mode)) continue;
    // A live process (or one we may not signal) may still be writing it.
    if (::kill(pid_t(pid), 0) == 0 || errno != ESRCH) continue;
    if (::unlink(entry.path().c_str()) == 0) ++removed;
  }
  return removed;
}

void sync_file(const std::string& path) { sync_fd_of(path, O_RDONLY, "file"); }

void sync_directory_of(const std::string& path) {
  sync_fd_of(directory_of(path).string(), O_RDONLY | O_DIRECTORY, "directory");
}

void commit_temporary(const std::string& tmp, const std::string& path) {
  try {
    sync_file(tmp);
    // Checked again just before the rename: the path may have changed while we computed.
    check_output_path(path);
  } catch (...) {
    ::unlink(tmp.c_str());
    throw;
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    fail(path, std::string("cannot rename temporary file into place: ") + std::strerror(err));
  }
  sync_directory_of(path);
}

}  // namespace elbow::eq
