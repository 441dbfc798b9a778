#include "tabulate/checkpoint.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <sstream>
#include <string_view>
#include <utility>

#include "equilibrium/output_file.hpp"
#include "common/sha256.hpp"
#include "common/errors.hpp"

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
  frame += sha256_hex(payload);
  frame += payload;
  return frame;
}

namespace {

// A whole frame at pos whose checksum holds: its payload and the position after it.
std::optional<std::pair<std::string, std::size_t>> frame_at(const std::string& bytes, std::size_t pos) {
  if (bytes.size() - pos < kFrameHeaderLength) return std::nullopt;
  std::uint64_t n = 0;
  std::memcpy(&n, bytes.data() + pos, sizeof n);
  if (bytes.size() - pos - kFrameHeaderLength < n) return std::nullopt;
  const std::string_view digest(bytes.data() + pos + sizeof n, kDigestLength);
  std::string payload = bytes.substr(pos + kFrameHeaderLength, n);
  if (sha256_hex(payload) != digest) return std::nullopt;
  return std::pair{std::move(payload), pos + kFrameHeaderLength + std::size_t(n)};
}

bool is_hex_digest(const std::string& bytes, std::size_t at) {
  for (std::size_t k = 0; k < kDigestLength; ++k) {
    const char c = bytes[at + k];
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  }
  return true;
}

// The next intact frame after a damaged one at pos: a corrupt length gives no jump to trust,
// so every later offset whose 64 digest bytes are hex is tried.
std::size_t next_intact_frame(const std::string& bytes, std::size_t pos) {
  for (std::size_t p = pos + 1; p + kFrameHeaderLength <= bytes.size(); ++p)
    if (is_hex_digest(bytes, p + sizeof(std::uint64_t)) && frame_at(bytes, p)) return p;
  return std::string::npos;
}

}  // namespace

CheckpointContents read_checkpoint(const std::string& path, const std::string& expected_header) {
  std::error_code ec;
  if (std::filesystem::is_symlink(path, ec) || !std::filesystem::is_regular_file(path, ec))
    fail(path, "checkpoint is not a regular file; delete or move it");
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open checkpoint");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.size() < kMagicLength || bytes.compare(0, kMagicLength, kCheckpointMagic) != 0)
    fail(path, "not an elbow tabulate checkpoint");
  CheckpointContents c;
  std::size_t pos = kMagicLength;
  auto first = frame_at(bytes, pos);
  if (!first) fail(path, "checkpoint has no intact header");
  if (first->first != expected_header)
    fail(path, "checkpoint belongs to another tabulation (" + first_difference(first->first, expected_header) +
                   " differs); delete it to start afresh, or tabulate to another --out");
  pos = c.valid_bytes = first->second;
  while (pos < bytes.size()) {
    if (auto frame = frame_at(bytes, pos)) {
      c.records.push_back(std::move(frame->first));
      pos = c.valid_bytes = frame->second;
      continue;
    }
    // A damaged frame: corrupt in the middle if an intact one follows, else the torn end.
    const std::size_t next = next_intact_frame(bytes, pos);
    if (next == std::string::npos) break;
    ++c.corrupt_records;
    pos = next;
  }
  c.dropped_torn_frame = c.valid_bytes < bytes.size();
  return c;
}

// Held for the writer's lifetime: a second run on the same output fails at once instead of
// interleaving its frames with ours.
void lock(int fd, const std::string& path) {
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    ::close(fd);
    fail(path, err == EWOULDBLOCK ? "checkpoint is in use by another running tabulation"
                                  : std::string("cannot lock checkpoint: ") + std::strerror(err));
  }
}

CheckpointWriter CheckpointWriter::create(const std::string& path, const std::string& header) {
  // O_EXCL: never truncate a checkpoint another run created since we looked (nor follow a link).
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0)
    fail(path, errno == EEXIST ? "checkpoint appeared meanwhile (another tabulation of the same --out?)"
                               : std::string("cannot create checkpoint: ") + std::strerror(errno));
  lock(fd, path);
  CheckpointWriter w(path, fd);
  write_all(fd, std::string(kCheckpointMagic, kMagicLength) + checkpoint_frame(header), path);
  sync(fd, path);
  eq::sync_directory_of(path);
  return w;
}

CheckpointWriter CheckpointWriter::resume(const std::string& path, std::uint64_t valid_bytes) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) fail(path, std::string("cannot reopen checkpoint: ") + std::strerror(errno));
  lock(fd, path);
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
  ::unlink(path_.c_str());  // while still locked, so no other run takes up the old file
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

}  // namespace elbow::model
