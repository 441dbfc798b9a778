// The checkpoint file on its own: damaged records in the middle, torn ends, locking, paths
// that are not checkpoints.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "common/errors.hpp"
#include "tabulate/checkpoint.hpp"
#include "tests/scratch_dir.hpp"

namespace elbow::model {
namespace {

const std::string kHeader = "model = abc\ngrid = 1x2\n";

std::string scratch(const std::string& name) {
  static const elbow::testing::ScratchDir dir("elbow_ckpt_tests_");
  return dir.file(name);
}

std::string bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void put_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

// A checkpoint with the header and three records; returns the offset where each record's frame starts.
std::vector<std::size_t> three_records(const std::string& path) {
  std::filesystem::remove(path);
  std::vector<std::size_t> starts;
  std::size_t at = std::strlen(kCheckpointMagic) + checkpoint_frame(kHeader).size();
  CheckpointWriter w = CheckpointWriter::create(path, kHeader);
  for (const std::string p : {"first record", "second record", "third record"}) {
    starts.push_back(at);
    w.append(p);
    at += checkpoint_frame(p).size();
  }
  return starts;
}

TEST(Checkpoint, CorruptPayloadInTheMiddleKeepsTheRecordsAfterIt) {
  const std::string path = scratch("middle_payload.ckpt");
  const auto starts = three_records(path);
  std::string bytes = bytes_of(path);
  bytes[starts[1] + 8 + 64 + 2] ^= 0x10;  // inside "second record"
  put_bytes(path, bytes);
  const CheckpointContents c = read_checkpoint(path, kHeader);
  EXPECT_EQ(c.records, (std::vector<std::string>{"first record", "third record"}));
  EXPECT_EQ(c.corrupt_records, 1u);
  EXPECT_FALSE(c.dropped_torn_frame);
  EXPECT_EQ(c.valid_bytes, bytes.size());
}

TEST(Checkpoint, CorruptLengthInTheMiddleIsResynchronised) {
  const std::string path = scratch("middle_length.ckpt");
  const auto starts = three_records(path);
  std::string bytes = bytes_of(path);
  bytes[starts[1] + 7] = char(0x7f);  // a length of petabytes
  put_bytes(path, bytes);
  const CheckpointContents c = read_checkpoint(path, kHeader);
  EXPECT_EQ(c.records, (std::vector<std::string>{"first record", "third record"}));
  EXPECT_EQ(c.corrupt_records, 1u);
  EXPECT_FALSE(c.dropped_torn_frame);
}

TEST(Checkpoint, TornEndIsDroppedNotCountedAsCorrupt) {
  const std::string path = scratch("torn.ckpt");
  three_records(path);
  std::filesystem::resize_file(path, std::filesystem::file_size(path) - 3);
  const CheckpointContents c = read_checkpoint(path, kHeader);
  EXPECT_EQ(c.records, (std::vector<std::string>{"first record", "second record"}));
  EXPECT_EQ(c.corrupt_records, 0u);
  EXPECT_TRUE(c.dropped_torn_frame);
  // Resuming cuts the torn end and appends after the last intact record.
  {
    CheckpointWriter w = CheckpointWriter::resume(path, c.valid_bytes);
    w.append("fourth record");
  }
  EXPECT_EQ(read_checkpoint(path, kHeader).records,
            (std::vector<std::string>{"first record", "second record", "fourth record"}));
}

TEST(Checkpoint, CorruptMiddleAndTornEndTogether) {
  const std::string path = scratch("both.ckpt");
  const auto starts = three_records(path);
  std::string bytes = bytes_of(path);
  bytes[starts[0] + 8 + 3] ^= 0x01;  // a digest character of the first record
  bytes.resize(bytes.size() - 1);    // and the third is torn
  put_bytes(path, bytes);
  const CheckpointContents c = read_checkpoint(path, kHeader);
  EXPECT_EQ(c.records, (std::vector<std::string>{"second record"}));
  EXPECT_EQ(c.corrupt_records, 1u);
  EXPECT_TRUE(c.dropped_torn_frame);
  EXPECT_EQ(c.valid_bytes, starts[2]);
}

TEST(Checkpoint, ASecondWriterIsRefusedWhileTheFirstHoldsTheLock) {
  const std::string path = scratch("locked.ckpt");
  std::filesystem::remove(path);
  CheckpointWriter first = CheckpointWriter::create(path, kHeader);
  const auto valid = read_checkpoint(path, kHeader).valid_bytes;
  try {
    CheckpointWriter::resume(path, valid);
    ADD_FAILURE() << "a second writer got the checkpoint";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("in use by another running tabulation"), std::string::npos) << e.what();
  }
  first.append("still ours");
  EXPECT_EQ(read_checkpoint(path, kHeader).records, std::vector<std::string>{"still ours"});
}

TEST(Checkpoint, CreateNeverTruncatesAnExistingFile) {
  const std::string path = scratch("exists.ckpt");
  three_records(path);
  const std::string before = bytes_of(path);
  EXPECT_THROW(CheckpointWriter::create(path, kHeader), InputError);
  EXPECT_EQ(bytes_of(path), before);
}

TEST(Checkpoint, ADirectoryOrALinkIsNoCheckpoint) {
  const std::string dir = scratch("a_directory.ckpt");
  std::filesystem::create_directories(dir);
  try {
    read_checkpoint(dir, kHeader);
    ADD_FAILURE() << "a directory was read as a checkpoint";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not a regular file"), std::string::npos) << e.what();
  }
  const std::string real = scratch("real.ckpt"), link = scratch("link.ckpt");
  three_records(real);
  std::filesystem::remove(link);
  std::filesystem::create_symlink(real, link);
  EXPECT_THROW(read_checkpoint(link, kHeader), InputError);
  EXPECT_THROW(CheckpointWriter::resume(link, 8), InputError);
}

TEST(Checkpoint, AForeignCheckpointSaysHowToStartAfresh) {
  const std::string path = scratch("foreign.ckpt");
  three_records(path);
  try {
    read_checkpoint(path, "model = other\ngrid = 1x2\n");
    ADD_FAILURE() << "a foreign checkpoint was accepted";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("model differs"), std::string::npos) << msg;
    EXPECT_NE(msg.find("delete it"), std::string::npos) << msg;
    EXPECT_EQ(msg.find("without --resume"), std::string::npos) << msg;
  }
}

}  // namespace
}  // namespace elbow::model
