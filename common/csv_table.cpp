#include "common/csv_table.hpp"

#include <charconv>
#include <filesystem>
#include <fstream>

#include "common/errors.hpp"

namespace elbow {
namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const auto comma = line.find(',', start);
    out.push_back(trim(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start)));
    if (comma == std::string::npos) return out;
    start = comma + 1;
  }
}

}  // namespace

CsvTable CsvTable::read(const std::string& path) {
  // A device or FIFO (/dev/zero) would be read without end.
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path + ": not a regular file (or missing)");
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open CSV file");
  CsvTable t;
  t.path_ = path;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    // Spreadsheet programs start UTF-8 files with a byte-order mark; it is not part of the header.
    if (n == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);
    const std::string s = trim(line);
    if (s.empty() || s[0] == '#') continue;
    auto fields = split(s);
    if (t.header_.empty()) {
      for (std::size_t i = 0; i < fields.size(); ++i)
        for (std::size_t j = 0; j < i; ++j)
          if (fields[i] == fields[j])
            throw InputError(path + ":" + std::to_string(n) + ": column \"" + fields[i] +
                             "\" appears twice in the header");
      t.header_ = std::move(fields);
      continue;
    }
    if (fields.size() != t.header_.size())
      throw InputError(path + ":" + std::to_string(n) + ": has " + std::to_string(fields.size()) +
                       " fields, header has " + std::to_string(t.header_.size()));
    t.rows_.push_back(std::move(fields));
    t.line_.push_back(n);
  }
  if (t.header_.empty()) throw InputError(path + ": no header row");
  return t;
}

std::size_t CsvTable::column(const std::string& name) const {
  for (std::size_t i = 0; i < header_.size(); ++i)
    if (header_[i] == name) return i;
  throw InputError(path_ + ": missing column \"" + name + "\" in the header");
}

double CsvTable::number(std::size_t row, std::size_t col) const {
  const std::string& s = rows_[row][col];
  double v = 0.0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size())
    throw InputError(path_ + ":" + std::to_string(line_[row]) + ": column \"" + header_[col] + "\" value \"" + s +
                     "\" is not a number");
  return v;
}

}  // namespace elbow
