#pragma once
// Minimal CSV reading for the table importer and the batch/series inputs: a header row,
// comma-separated fields, '#' comment lines and blank lines skipped. No quoting.
#include <string>
#include <vector>

namespace elbow {

class CsvTable {
 public:
  static CsvTable read(const std::string& path);  // throws InputError naming path and line

  // Index of a header column; throws InputError naming the file and the missing column.
  std::size_t column(const std::string& name) const;
  // Field as a number; throws InputError naming file, line and column.
  double number(std::size_t row, std::size_t col) const;
  const std::string& text(std::size_t row, std::size_t col) const { return rows_[row][col]; }
  std::size_t size() const { return rows_.size(); }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
  std::vector<int> line_;  // 1-based source line of each row, for messages
};

}  // namespace elbow
