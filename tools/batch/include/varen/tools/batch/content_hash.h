#pragma once
// Short fingerprints of the inputs a batch run depends on (the model file, the configs), written
// into its outputs so a resumed run can tell outputs of the same inputs from stale ones. CRC-32
// (zlib) detects changed files; it is not a defence against deliberate collisions.

#include <string>

namespace varen::tools {

// CRC-32 of `bytes` as 8 lower-case hex digits.
std::string crc32_hex(const std::string& bytes);

// CRC-32 of the file's bytes; throws varen::Error naming the file when it cannot be read.
std::string file_crc32_hex(const std::string& path);

// CRC-32 of a file, or of a folder's regular files (names and bytes, in name order) such as the
// official VAREN download. Throws varen::Error naming the path when it cannot be read.
std::string path_crc32_hex(const std::string& path);

}  // namespace varen::tools
