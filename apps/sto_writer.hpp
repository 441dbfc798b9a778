#pragma once
// OpenSim storage files (.sto, and .mot, the same format for motions): a header of `name`,
// `version=1`, `nRows=`, `nColumns=` (counting the time column), `inDegrees=`, any further
// `key=value` lines, `endheader`, then one tab-separated line of column labels and the rows.
// The first column is what OpenSim reads as time; its label is `time`.
#include <string>
#include <utility>
#include <vector>

namespace elbow::app {

struct StoTable {
  std::string name;                                         // first header line
  bool in_degrees = true;                                   // angles in the columns are degrees
  std::vector<std::pair<std::string, std::string>> header;  // extra `key=value` lines
  std::vector<std::string> columns;                         // labels, the first is "time"
  std::vector<std::vector<double>> rows;                    // one value per column; NaN is written as NaN
};

// Writes atomically (temporary file + rename). Throws elbow::InputError for a table whose
// rows do not match its columns, a time column that is not finite and strictly increasing,
// labels with tabs or newlines, or an unwritable path.
void write_sto(const std::string& path, const StoTable& table);

}  // namespace elbow::app
