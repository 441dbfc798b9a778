#include "tabulate/checkpoint.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <utility>

#include "equilibrium/sha256.hpp"
#include "fe_core/errors.hpp"

namespace elbow::model {
namespace {

constexpr std::size_t kMagicLength = 8;
constexpr std::size_t kDigestLength = 64;
constexpr std::size_t kFrameHeaderLength = sizeof(std::uint64_t) + kDigestLength;

[[noreturn]] void fail(const std::string& path, const std::string& problem) { throw InputError(path + ": " + problem); }

// The first header line that differs, for a message that says why a checkpoint is refused.
std::string first_difference(const std::string& found, const std::string& expected) {
  std::istringstream a(found), b(expected);
  std::string la, lb;
  while (true) {
    const bool ga = bool(std::getline(a, la)), gb = bool(std::getline(b, lb));
    if (!ga && !gb) return "header";
    if (la != lb || ga != gb) {
      const std::string key = (gb ? lb : la).substr(0, (gb ? lb : la).find(" ="));
      return key.empty() ? "header" : key;
    }
  }
}

void write_all(int fd, const std::string& bytes, const std::string& path) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) fail(path, std::string("cannot write checkpoint: ") + std::strerror(errno));
    done += std::size_t(n);
  }
}

void sync(int fd, const std::string& path) {
  if (::fsync(fd) != 0) fail(path, std::string("cannot fsync checkpoint: ") + std::strerror(errno));
}

}  // namespace

std::string checkpoint_frame(const std::string& payload) {
  std::string frame;
  const std::uint64_t n = payload.size();
  frame.append(reinterpret_cast<const char*>(&n), sizeof n);
  frame += eq::sha256_hex(payload);
  frame += payload;
  return frame;
}

CheckpointContents read_checkpoint(const std::string& path, const std::string& expected_header) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open checkpoint");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.compare(0, kMagicLength, kCheckpointMagic) != 0 || bytes.size() < kMagicLength)
    fail(path, "not an elbow tabulate checkpoint");
  CheckpointContents c;
  std::size_t pos = kMagicLength;
  bool have_header = false;
  while (pos < bytes.size()) {
    std::uint64_t n = 0;
    if (bytes.size() - pos < kFrameHeaderLength) break;
    std::memcpy(&n, bytes.data() + pos, sizeof n);
    if (bytes.size() - pos - kFrameHeaderLength < n) break;
    const std::string digest = bytes.substr(pos + sizeof n, kDigestLength);
    std::string payload = bytes.substr(pos + kFrameHeaderLength, n);
    if (eq::sha256_hex(payload) != digest) break;
    pos += kFrameHeaderLength + n;
    if (!have_header) {
      if (payload != expected_header)
        fail(path, "checkpoint belongs to another tabulation (" + first_difference(payload, expected_header) +
                       " differs); delete it or run without --resume");
      have_header = true;
    } else {
      c.records.push_back(std::move(payload));
    }
    c.valid_bytes = pos;
  }
  if (!have_header) fail(path, "checkpoint has no intact header");
  c.dropped_torn_frame = c.valid_bytes < bytes.size();
  return c;
}

CheckpointWriter CheckpointWriter::create(const std::string& path, const std::string& header) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) fail(path, std::string("cannot create checkpoint: ") + std::strerror(errno));
  CheckpointWriter w(path, fd);
  write_all(fd, std::string(kCheckpointMagic, kMagicLength) + checkpoint_frame(header), path);
  sync(fd, path);
  return w;
}

CheckpointWriter CheckpointWriter::resume(const std::string& path, std::uint64_t valid_bytes) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd < 0) fail(path, std::string("cannot reopen checkpoint: ") + std::strerror(errno));
  CheckpointWriter w(path, fd);
  if (::ftruncate(fd, off_t(valid_bytes)) != 0 || ::lseek(fd, off_t(valid_bytes), SEEK_SET) < 0)
    fail(path, std::string("cannot cut the torn end off the checkpoint: ") + std::strerror(errno));
  sync(fd, path);
  return w;
}

CheckpointWriter::CheckpointWriter(CheckpointWriter&& other) noexcept
    : path_(std::move(other.path_)), fd_(std::exchange(other.fd_, -1)) {}

CheckpointWriter::~CheckpointWriter() {
  if (fd_ >= 0) ::close(fd_);
}

void CheckpointWriter::append(const std::string& payload) {
  write_all(fd_, checkpoint_frame(payload), path_);
  sync(fd_, path_);
}

void CheckpointWriter::remove() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  ::unlink(path_.c_str());
}

}  // namespace elbow::model
