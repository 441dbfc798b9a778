#include "apps/batch_output.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>

#include "equilibrium/answer_json.hpp"
#include "equilibrium/json_writer.hpp"
#include "equilibrium/output_file.hpp"
#include "common/errors.hpp"

namespace elbow::app {
namespace {

// CSV fields in the shortest text that reads back to the same double.
void csv_number(std::string& out, double x) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  out.append(buf, r.ptr);
  out += ',';
}

void csv_integer(std::string& out, int x) {
  char buf[16];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  out.append(buf, r.ptr);
  out += ',';
}

// The columns of kCsvColumns (cmd_solve.cpp), t first in a series.
void write_csv(const eq::Answer& a, std::string& o) {
  if (a.t) csv_number(o, *a.t);
  for (const double x : {a.theta_deg, a.alpha_b, a.alpha_t, a.force_N, a.moment_Nmm}) csv_number(o, x);
  csv_integer(o, a.iterations);
  o += a.converged ? "1," : "0,";
  o += a.trusted ? "1," : "0,";
  for (const double x : {a.biceps_force_N, a.triceps_force_N, a.error_estimate}) csv_number(o, x);
  o += a.source;
  o += ',';
  csv_integer(o, a.fe_solves);
  o.back() = '\n';
}

// The same columns as printf always wrote them (9 significant digits, M and the error in %e).
void write_text(const eq::Answer& a, std::string& o) {
  char line[512];
  int n = 0;
  if (a.t) n = std::snprintf(line, sizeof line, "%.9g,", *a.t);  // not std::to_string: it prints t = 1e-7 as 0.000000
  n += std::snprintf(line + n, sizeof line - static_cast<std::size_t>(n),
                     "%.9g,%.9g,%.9g,%.9g,%.6e,%d,%d,%d,%.9g,%.9g,%.3e,%s,%d\n", a.theta_deg, a.alpha_b, a.alpha_t,
                     a.force_N, a.moment_Nmm, a.iterations, a.converged ? 1 : 0, a.trusted ? 1 : 0,
                     a.biceps_force_N, a.triceps_force_N, a.error_estimate, a.source.c_str(), a.fe_solves);
  o.append(line, static_cast<std::size_t>(std::min<int>(n, sizeof line - 1)));
}

}  // namespace

void format_answer(BatchFormat format, const eq::Answer& a, std::string& out) {
  switch (format) {
    case BatchFormat::json: {
      {
        eq::JsonWriter w(out);
        eq::write_answer_json(a, w);
      }
      out += '\n';
      return;
    }
    case BatchFormat::csv: return write_csv(a, out);
    case BatchFormat::text: return write_text(a, out);
  }
}

void format_failure(BatchFormat format, std::size_t row, std::string_view message, std::string& out) {
  if (format == BatchFormat::json) {
    eq::JsonWriter w(out);
    w.begin_object();
    w.key("row").integer(static_cast<long long>(row + 1));
    w.key("converged").boolean(false);
    w.key("error").string(message);
    w.end_object();
  } else {
    out += "# row ";
    out += std::to_string(row + 1);
    out += ": ";
    out += message;
  }
  out += '\n';  // after the writer is gone: it trims out
}

BatchOutput::BatchOutput(const std::string& path) : path_(path) {
  if (path_.empty()) {
    file_ = stdout;
    return;
  }
  eq::check_output_path(path_);
  tmp_ = eq::temporary_path(path_);
  file_ = std::fopen(tmp_.c_str(), "wb");
  if (!file_) throw InputError(tmp_ + ": cannot create: " + std::strerror(errno));
}

BatchOutput::~BatchOutput() {
  if (file_ && file_ != stdout) {
    std::fclose(file_);
    std::remove(tmp_.c_str());
  }
}

std::string BatchOutput::where() const { return path_.empty() ? std::string("stdout") : tmp_; }

void BatchOutput::write(std::string_view lines) {
  if (!lines.empty() && std::fwrite(lines.data(), 1, lines.size(), file_) != lines.size())
    throw InputError(where() + ": write failed: " + std::strerror(errno));
}

void BatchOutput::commit() {
  if (std::fflush(file_) != 0) throw InputError(where() + ": write failed: " + std::strerror(errno));
  if (file_ == stdout) return;
  const int rc = std::fclose(file_);
  file_ = nullptr;
  if (rc != 0) {
    std::remove(tmp_.c_str());
    throw InputError(tmp_ + ": write failed: " + std::strerror(errno));
  }
  eq::commit_temporary(tmp_, path_);
}

}  // namespace elbow::app
