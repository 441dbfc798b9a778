#pragma once
// Minimal CSV reading for the table importer and the batch/series inputs: a header row,
// comma-separated fields, '#' comment lines and blank lines skipped. No quoting. The file is
// read whole into one buffer and every field is a span of it, so a batch of 10⁵ rows costs
// no allocation per row (`elbow solve --batch`, docs/equilibrium.md "Batch speed").
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace elbow {

class CsvTable {
 public:
  static CsvTable read(const std::string& path);  // throws InputError naming path and line

  // Index of a header column; throws InputError naming the file and the missing column.
  std::size_t column(const std::string& name) const;
  // Field as a number; throws InputError naming file, line and column.
  double number(std::size_t row, std::size_t col) const;
  std::string_view text(std::size_t row, std::size_t col) const;
  std::size_t size() const { return line_.size(); }
  const std::string& path() const { return path_; }

 private:
  struct Span {
    std::size_t begin = 0, size = 0;
  };
  std::string path_;
  std::string data_;  // the whole file
  std::vector<std::string> header_;
  std::vector<Span> fields_;  // row r's fields at [r * header_.size(), (r + 1) * header_.size())
  std::vector<int> line_;     // 1-based source line of each row, for messages
};

}  // namespace elbow
