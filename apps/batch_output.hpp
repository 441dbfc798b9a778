#pragma once
// The lines of `elbow solve forward|inverse --batch`: JSON lines, CSV (--csv) or the default
// text, formatted with std::to_chars into buffers and written in large blocks, to stdout or
// (--out FILE) to a temporary file that replaces FILE only when the batch is complete
// (equilibrium/output_file.hpp). No iostreams: at 10⁵ queries the formatting is most of the
// cost beside the solve (docs/equilibrium.md, "Batch speed").
#include <cstdio>
#include <string>
#include <string_view>

#include "equilibrium/engine.hpp"

namespace elbow::app {

enum class BatchFormat { text, csv, json };

// One answer's line (with its '\n') appended to out.
void format_answer(BatchFormat format, const eq::Answer& a, std::string& out);
// A failed row's line: {"row": n, "converged": false, "error": ...} or "# row n: ..."; row 0-based.
void format_failure(BatchFormat format, std::size_t row, std::string_view message, std::string& out);

class BatchOutput {
 public:
  // path empty: stdout. Otherwise checks path (eq::check_output_path) and opens its temporary.
  explicit BatchOutput(const std::string& path);
  ~BatchOutput();  // without commit(): the temporary is removed, path is untouched
  BatchOutput(const BatchOutput&) = delete;
  BatchOutput& operator=(const BatchOutput&) = delete;

  void write(std::string_view lines);
  // Flushes; with a path, syncs the temporary and renames it over path.
  void commit();

 private:
  std::string where() const;

  std::string path_, tmp_;
  std::FILE* file_ = nullptr;
};

}  // namespace elbow::app
