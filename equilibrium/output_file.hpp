#pragma once
// The rules every file elbow writes follows (docs/equilibrium.md, "Table file"): it is written to a temporary
// file "<path>.tmp-<pid>" next to it, fsync'd, renamed over path and the directory fsync'd, so
// a reader sees either the old file or the whole new one; and it only ever replaces a regular
// file, never a device, a directory or whatever a symlink points to.
#include <string>

namespace elbow::eq {

// Throws InputError("<path>: ...") if path exists and is a symlink or not a regular file, or
// if its directory does not exist. Call it before any work whose result goes to path.
void check_output_path(const std::string& path);

// "<path>.tmp-<pid of this process>".
std::string temporary_path(const std::string& path);

// Removes "<path>.tmp-<pid>" regular files whose process no longer exists: what a killed
// writer of the same output left behind. Returns how many it removed.
int remove_stale_temporaries(const std::string& path);

// fsync(2) on the regular file at path, then (after a rename) on its directory; throws
// InputError naming path when the system refuses.
void sync_file(const std::string& path);
void sync_directory_of(const std::string& path);

// Renames tmp over path (after sync_file(tmp)) and syncs the directory; removes tmp and
// throws InputError if the rename fails.
void commit_temporary(const std::string& tmp, const std::string& path);

}  // namespace elbow::eq
