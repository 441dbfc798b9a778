#pragma once
// Where the shipped data files live: the default model (upper_limb.toml), the default force
// table (elbow_table.h5), the paper's force tables (paper_force_tables.csv) and the Table 5
// series (table5_series.csv). Nothing is baked in as a source-tree path, so a build tree, an
// installed copy and a moved install all find their own files. The data directory is, first
// match:
//   1. $ELBOW_DATA_DIR, when set (it must then be a directory; nothing else is tried);
//   2. share/elbow in the folder of the running program or of the library holding this code
//      (the Python module), or in one of their four nearest parent folders: build/share/elbow
//      in a build tree (links to the sources' files), PREFIX/share/elbow after
//      `cmake --install`, wherever that prefix was moved to;
//   3. the data folder that `cmake --install` was configured for (for a Python module
//      installed into the system's site-packages, away from its prefix).
#include <optional>
#include <string>

namespace elbow {

// The shipped files, by name.
inline constexpr const char* kDefaultModelFile = "upper_limb.toml";
inline constexpr const char* kDefaultTableFile = "elbow_table.h5";
inline constexpr const char* kPaperTablesFile = "paper_force_tables.csv";
inline constexpr const char* kTable5SeriesFile = "table5_series.csv";

// The data directory, or nothing when no candidate holds the default model.
std::optional<std::string> find_data_dir();

// data_dir/name when the data directory is found, else an empty string (for option defaults
// shown in --help; use shipped_file() where the file is needed).
std::string shipped_file_or_empty(const char* name);

// data_dir/name; InputError (one line naming where it looked and ELBOW_DATA_DIR) when there
// is no data directory. The file itself is not checked: its reader reports it.
std::string shipped_file(const char* name);

}  // namespace elbow
