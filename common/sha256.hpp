#pragma once
// SHA-256 (FIPS 180-4) of bytes or of a file, as lowercase hex. Used for model_sha256:
// the table importer hashes its CSV, the trust check hashes a given model file.
#include <string>
#include <string_view>

namespace elbow {

std::string sha256_hex(std::string_view bytes);
std::string sha256_file_hex(const std::string& path);  // throws InputError if unreadable

}  // namespace elbow
