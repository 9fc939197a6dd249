#pragma once
// The extension of a file path in lower case ("scan.PLY" -> ".ply"), which the readers and
// writers dispatch on.

#include <string>

namespace varen::model {

// The extension of `path` with its dot, lower-cased; empty when the file name has none.
std::string lower_extension(const std::string& path);

}  // namespace varen::model
