#pragma once
// The one exception type of the toolkit. Its message is a single line meant for a user:
// the file, the field or key, and what was expected, e.g.
//   "models/VAREN.pkl: key 'shapedirs': expected shape (13873, 3, B), got (13873, 3)".
// The CLI prints what() after "error: " and exits non-zero.

#include <stdexcept>
#include <string>

namespace varen {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

// Builds "<file>: <message>" (or just the message when file is empty).
inline Error file_error(const std::string& file, const std::string& message) {
  return Error(file.empty() ? message : file + ": " + message);
}

// Builds "<file>: key '<key>': <message>".
inline Error key_error(const std::string& file, const std::string& key, const std::string& message) {
  return file_error(file, "key '" + key + "': " + message);
}

}  // namespace varen
