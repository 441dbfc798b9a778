#include "apps/sto_writer.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <unistd.h>

#include "common/errors.hpp"

namespace elbow::app {
namespace {

bool is_label(const std::string& s) { return !s.empty() && s.find_first_of("\t\r\n") == std::string::npos; }

void check(const std::string& path, const StoTable& t) {
  if (!is_label(t.name)) throw InputError(path + ": the storage name must be one non-empty line");
  if (t.columns.empty() || t.columns.front() != "time")
    throw InputError(path + ": the first storage column must be 'time'");
  for (const auto& c : t.columns)
    if (!is_label(c)) throw InputError(path + ": storage column label '" + c + "' is empty or holds a tab");
  for (const auto& [key, value] : t.header)
    if (!is_label(key) || key.find('=') != std::string::npos || value.find_first_of("\r\n") != std::string::npos)
      throw InputError(path + ": storage header line '" + key + "' is not a single key=value line");
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    if (t.rows[r].size() != t.columns.size())
      throw InputError(path + ": storage row " + std::to_string(r + 1) + " has " + std::to_string(t.rows[r].size()) +
                       " values for " + std::to_string(t.columns.size()) + " columns");
    const double time = t.rows[r].front();
    if (!std::isfinite(time) || (r > 0 && !(time > t.rows[r - 1].front())))
      throw InputError(path + ": storage time must be finite and strictly increasing (row " + std::to_string(r + 1) + ")");
  }
}

std::string format_value(double v) {
  if (std::isnan(v)) return "NaN";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

}  // namespace

void write_sto(const std::string& path, const StoTable& t) {
  check(path, t);
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
  {
    std::ofstream out(tmp);
    if (!out) throw InputError(path + ": cannot write storage file");
    out << t.name << "\nversion=1\nnRows=" << t.rows.size() << "\nnColumns=" << t.columns.size()
        << "\ninDegrees=" << (t.in_degrees ? "yes" : "no") << "\n";
    for (const auto& [key, value] : t.header) out << key << '=' << value << '\n';
    out << "endheader\n";
    for (std::size_t c = 0; c < t.columns.size(); ++c) out << (c ? "\t" : "") << t.columns[c];
    out << '\n';
    for (const auto& row : t.rows) {
      for (std::size_t c = 0; c < row.size(); ++c) out << (c ? "\t" : "") << format_value(row[c]);
      out << '\n';
    }
    out.close();
    if (!out) {
      std::filesystem::remove(tmp);
      throw InputError(path + ": writing the storage file failed");
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp);
    throw InputError(path + ": cannot move the storage file into place: " + ec.message());
  }
}

}  // namespace elbow::app
