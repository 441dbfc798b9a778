#include "common/csv_table.hpp"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "common/errors.hpp"

namespace elbow {
namespace {

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

// [b, e) without the blanks at either end.
void trim(const std::string& s, std::size_t& b, std::size_t& e) {
  while (b < e && is_blank(s[b])) ++b;
  while (e > b && is_blank(s[e - 1])) --e;
}

std::string slurp(const std::string& path) {
  const std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!f) throw InputError(path + ": cannot open CSV file");
  // Read in place, in one piece of the file's size (it may still grow or shrink meanwhile).
  std::error_code ec;
  const auto expected = std::filesystem::file_size(path, ec);
  std::string data(ec ? std::size_t(1) << 16 : static_cast<std::size_t>(expected) + 1, '\0');
  std::size_t size = 0;
  for (std::size_t n; (n = std::fread(data.data() + size, 1, data.size() - size, f.get())) > 0;) {
    size += n;
    if (size == data.size()) data.resize(2 * data.size());
  }
  if (std::ferror(f.get())) throw InputError(path + ": cannot read CSV file");
  data.resize(size);
  return data;
}

}  // namespace

CsvTable CsvTable::read(const std::string& path) {
  // A device or FIFO (/dev/zero) would be read without end.
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path + ": not a regular file (or missing)");
  CsvTable t;
  t.path_ = path;
  t.data_ = slurp(path);
  const std::string& d = t.data_;
  // Spreadsheet programs start UTF-8 files with a byte-order mark; it is not part of the header.
  std::size_t pos = d.rfind("\xEF\xBB\xBF", 0) == 0 ? 3 : 0;
  std::vector<Span> fields;
  // Rows are about 20 bytes and more: one allocation for the usual batch file.
  bool reserved = false;
  for (int n = 1; pos < d.size(); ++n) {
    const std::size_t nl = d.find('\n', pos);
    std::size_t b = pos, e = nl == std::string::npos ? d.size() : nl;
    pos = nl == std::string::npos ? d.size() : nl + 1;
    trim(d, b, e);
    if (b == e || d[b] == '#') continue;
    fields.clear();
    for (std::size_t start = b;;) {
      const std::size_t comma = d.find(',', start);
      const std::size_t stop = comma == std::string::npos || comma > e ? e : comma;
      std::size_t fb = start, fe = stop;
      trim(d, fb, fe);
      fields.push_back({fb, fe - fb});
      if (stop == e) break;
      start = stop + 1;
    }
    if (t.header_.empty()) {
      for (const Span& s : fields) t.header_.push_back(d.substr(s.begin, s.size));
      for (std::size_t i = 0; i < t.header_.size(); ++i)
        for (std::size_t j = 0; j < i; ++j)
          if (t.header_[i] == t.header_[j])
            throw InputError(path + ":" + std::to_string(n) + ": column \"" + t.header_[i] +
                             "\" appears twice in the header");
      continue;
    }
    if (!reserved) {
      reserved = true;
      const std::size_t rows = std::min<std::size_t>(d.size() / 20 + 1, std::size_t(1) << 22);
      t.line_.reserve(rows);
      t.fields_.reserve(rows * t.header_.size());
    }
    if (fields.size() != t.header_.size())
      throw InputError(path + ":" + std::to_string(n) + ": has " + std::to_string(fields.size()) +
                       " fields, header has " + std::to_string(t.header_.size()));
    t.fields_.insert(t.fields_.end(), fields.begin(), fields.end());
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

std::string_view CsvTable::text(std::size_t row, std::size_t col) const {
  const Span s = fields_[row * header_.size() + col];
  return std::string_view(data_).substr(s.begin, s.size);
}

double CsvTable::number(std::size_t row, std::size_t col) const {
  const std::string_view s = text(row, col);
  double v = 0.0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size())
    throw InputError(path_ + ":" + std::to_string(line_[row]) + ": column \"" + header_[col] + "\" value \"" +
                     std::string(s) + "\" is not a number");
  return v;
}

}  // namespace elbow
