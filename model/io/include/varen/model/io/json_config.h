#pragma once
// Reading JSON config and input files with one error wording. Every error is a varen::Error of one
// line naming the file and the key path of the value at fault:
//   "configs/tracking.json: key 'stages[2].weights.scan_to_mesh': expected a number, got \"high\""
//   "configs/tracking.json: key 'stages[0].iterations': unknown key (known: free, name, weights)"
//   "configs/tracking.json: key 'robust_loss': unknown name 'tukey' (known: none, huber, cauchy)"
// The parse itself rejects what nlohmann-json would silently accept or report without the file:
// a key given twice in one object, a number outside the range of a double (1e400), a truncated file.

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "varen/model/error.h"

namespace varen::model {

// Parses `text`. Throws varen::Error naming `source` and, when known, the key path where the parse
// stopped: invalid JSON (including truncation and NaN/Infinity, which JSON lacks), a number that
// overflows a double, or a key that appears twice in the same object. `root` is the key path of
// the document itself when it is one value of a larger file (a model archive's "meta"), and
// prefixes every path named.
nlohmann::json parse_json(const std::string& text, const std::string& source, const std::string& root = "");

// Reads and parses the file at `path`; errors name `path`. Throws varen::Error if it cannot be read.
nlohmann::json read_json_file(const std::string& path);

// "a, b, c": the wording of every list of known names.
std::string known_names(const std::vector<std::string>& names);

// "unknown <kind> '<name>' (known: a, b, c)".
std::string unknown_name_message(const std::string& kind, const std::string& name,
                                 const std::vector<std::string>& known);

// One value of a parsed JSON document, with the file it came from (`source`) and its key path
// ("stages[2].weights"; empty for the document itself). The value must outlive the field. Every
// accessor throws varen::Error naming the source and the path when the value is not what it expects.
class JsonField {
 public:
  JsonField(const nlohmann::json& value, std::string source, std::string path = "");

  const nlohmann::json& value() const { return *value_; }
  const std::string& source() const { return source_; }
  const std::string& path() const { return path_; }

  // The error "<source>: key '<path>': <message>" ("<source>: <message>" for the document itself).
  Error error(const std::string& message) const;

  // Objects. `expect_keys` checks this is an object whose keys are all in `known`.
  void expect_keys(const std::vector<std::string>& known) const;
  bool has(const std::string& key) const;                          // Throws unless this is an object.
  JsonField operator[](const std::string& key) const;              // Throws "missing" when absent.
  std::vector<std::pair<std::string, JsonField>> members() const;  // In the document's key order.

  // Arrays.
  std::vector<JsonField> elements() const;
  JsonField operator[](size_t index) const;  // Throws unless an array with more than `index` elements.

  // Scalars.
  double number() const;  // Any finite number.
  int integer() const;    // An integer that fits an int.
  bool boolean() const;
  std::string text() const;
  std::vector<std::string> texts() const;
  // An array of finite numbers; of exactly `size` of them unless `size` is negative.
  Eigen::VectorXd numbers(int size = -1) const;

  // The value paired with the string this field holds; otherwise "unknown <kind> '<text>' (known: ...)".
  template <typename T>
  T name_of(const std::vector<std::pair<std::string, T>>& names, const std::string& kind = "name") const {
    const std::string name = text();
    std::vector<std::string> known;
    for (const auto& [candidate, value] : names) {
      if (candidate == name) return value;
      known.push_back(candidate);
    }
    throw error(unknown_name_message(kind, name, known));
  }

 private:
  std::string child_path(const std::string& key) const;

  const nlohmann::json* value_;
  std::string source_;
  std::string path_;
};

}  // namespace varen::model
