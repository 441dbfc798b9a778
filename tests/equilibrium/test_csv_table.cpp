// CSV inputs (import-table, batch, series): byte-order marks, duplicated columns, non-files.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "common/csv_table.hpp"
#include "common/errors.hpp"
#include "fixtures.hpp"

namespace elbow::eq {
namespace {

using testing::scratch;

std::string write_csv(const std::string& name, const std::string& text) {
  const std::string path = scratch(name);
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

std::string rejection(const std::string& path) {
  try {
    CsvTable::read(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(CsvTable, AByteOrderMarkIsNotPartOfTheFirstColumn) {
  const CsvTable t = CsvTable::read(write_csv("bom.csv", "\xEF\xBB\xBF" "alpha_b,alpha_t,force_N\n0.5,0,10\n"));
  EXPECT_EQ(t.column("alpha_b"), 0u);
  EXPECT_EQ(t.number(0, t.column("alpha_b")), 0.5);
}

TEST(CsvTable, ADuplicatedColumnIsRefused) {
  const std::string path = write_csv("dup.csv", "alpha_b,alpha_t,alpha_b,force_N\n0.5,0,0.7,10\n");
  const std::string msg = rejection(path);
  EXPECT_EQ(msg, path + ":1: column \"alpha_b\" appears twice in the header");
}

TEST(CsvTable, ADirectoryOrDeviceIsNoCsv) {
  const std::string dir = scratch("dir.csv");
  std::filesystem::create_directories(dir);
  EXPECT_NE(rejection(dir).find("not a regular file"), std::string::npos);
  EXPECT_NE(rejection("/dev/zero").find("not a regular file"), std::string::npos);
}

}  // namespace
}  // namespace elbow::eq
