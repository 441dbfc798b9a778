#pragma once
// Crash-safe record of finished tabulation columns, next to the output (OUT.h5.ckpt).
//
// File: the 8 bytes "ELBCKPT1", then frames. A frame is a u64 payload length (host order),
// the payload's SHA-256 as 64 hex characters, then the payload. The first frame is the job
// header (text: model hash and grid, see TabulationJob::checkpoint_header); every further
// frame is one encoded column (column_solver.hpp). Each frame is written, flushed and
// fsync'd before the next column is taken as done, so after SIGKILL or power loss the file
// holds every reported column and at most one torn frame at its end, which the reader
// detects (short frame or checksum mismatch) and drops. A damaged frame followed by intact
// ones (a disk error, not a crash) is skipped and counted; the frames after it are kept.
// The writer holds an exclusive flock(2) on the file, so two runs never write one checkpoint.
#include <cstdint>
#include <string>
#include <vector>

namespace elbow::model {

struct CheckpointContents {
  std::vector<std::string> records;  // column payloads, in file order
  std::uint64_t valid_bytes = 0;     // end of the last intact frame; a resumed run appends here
  bool dropped_torn_frame = false;   // bytes after valid_bytes that are no whole frame
  std::size_t corrupt_records = 0;   // damaged frames followed by intact ones, skipped
};

// Reads a checkpoint; throws InputError if the file is not a checkpoint or its header is not
// expected_header (another model, grid, muscle set or field choice), naming what differs.
CheckpointContents read_checkpoint(const std::string& path, const std::string& expected_header);

class CheckpointWriter {
 public:
  // Starts a new checkpoint holding only the header; refuses if a file exists at path.
  static CheckpointWriter create(const std::string& path, const std::string& header);
  // Continues a checkpoint after its last intact frame, cutting off a torn end.
  static CheckpointWriter resume(const std::string& path, std::uint64_t valid_bytes);

  CheckpointWriter(CheckpointWriter&& other) noexcept;
  CheckpointWriter& operator=(CheckpointWriter&&) = delete;
  CheckpointWriter(const CheckpointWriter&) = delete;
  ~CheckpointWriter();

  // Appends one frame and returns once it is on disk.
  void append(const std::string& payload);
  // Closes and deletes the file (after the table that supersedes it is in place).
  void remove();

 private:
  CheckpointWriter(std::string path, int fd) : path_(std::move(path)), fd_(fd) {}
  std::string path_;
  int fd_ = -1;
};

// Test hook: the raw frame for payload, to build torn or foreign files through the one format.
std::string checkpoint_frame(const std::string& payload);
inline constexpr const char* kCheckpointMagic = "ELBCKPT1";

}  // namespace elbow::model
