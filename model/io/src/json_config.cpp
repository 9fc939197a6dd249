#include "varen/model/io/json_config.h"

#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <set>

#include "varen/model/io/atomic_file.h"

namespace varen::model {
namespace {

using nlohmann::json;

// Follows the parser through the document so a failure can say which key it stopped at, and
// rejects a key repeated within one object (nlohmann-json keeps the last one).
class KeyPathTracker {
 public:
  KeyPathTracker(const std::string& source, const std::string& root) : source_(source), root_(root) {}

  bool operator()(int /*depth*/, json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
        frames_.emplace_back();
        break;
      case json::parse_event_t::array_start:
        frames_.emplace_back();
        frames_.back().array = true;
        break;
      case json::parse_event_t::key: {
        Frame& frame = frames_.back();
        const std::string key = parsed.get<std::string>();
        if (!frame.keys.insert(key).second) {
          const std::string where = path();
          throw key_error(source_, where.empty() ? key : where + "." + key, "duplicate key");
        }
        frame.key = key;
        frame.in_value = true;
        break;
      }
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        frames_.pop_back();
        element_done();
        break;
      case json::parse_event_t::value:
        element_done();
        break;
    }
    return true;
  }

  // The key path of the value being parsed (the root's path at the top level or between keys of
  // the root).
  std::string path() const {
    std::string out = root_;
    for (const Frame& frame : frames_) {
      if (frame.array) {
        out += "[" + std::to_string(frame.index) + "]";
      } else if (frame.in_value) {
        out += (out.empty() ? "" : ".") + frame.key;
      }
    }
    return out;
  }

 private:
  struct Frame {
    bool array = false;
    size_t index = 0;  // Arrays: the element being parsed.
    std::string key;   // Objects: the key whose value is being parsed, when in_value.
    bool in_value = false;
    std::set<std::string> keys;
  };

  void element_done() {
    if (frames_.empty()) return;
    Frame& frame = frames_.back();
    if (frame.array)
      ++frame.index;
    else
      frame.in_value = false;
  }

  const std::string& source_;
  const std::string& root_;
  std::vector<Frame> frames_;
};

// nlohmann's what() without its "[json.exception.parse_error.101] " prefix.
std::string reason_of(const json::exception& error) {
  const std::string what = error.what();
  const size_t end = what.find("] ");
  return what.rfind("[json.exception.", 0) == 0 && end != std::string::npos ? what.substr(end + 2) : what;
}

std::string shown(const json& value) {
  const std::string text = value.dump();
  return text.size() > 60 ? text.substr(0, 57) + "..." : text;
}

}  // namespace

json parse_json(const std::string& text, const std::string& source, const std::string& root) {
  KeyPathTracker tracker(source, root);
  try {
    return json::parse(text, std::ref(tracker));
  } catch (const json::exception& error) {
    std::string reason = "invalid JSON: " + reason_of(error);
    if (const auto* parse_error = dynamic_cast<const json::parse_error*>(&error)) {
      // Python's json.dump writes NaN and Infinity for non-finite floats.
      const size_t at = parse_error->byte;
      const auto token_is = [&](const char* word) { return at > 0 && text.compare(at - 1, std::strlen(word), word) == 0; };
      if (token_is("NaN") || token_is("Infinity")) reason += " (NaN and Infinity are not JSON numbers)";
    }
    const std::string where = tracker.path();
    throw where.empty() ? file_error(source, reason) : key_error(source, where, reason);
  }
}

json read_json_file(const std::string& path) { return parse_json(read_file(path), path); }

std::string known_names(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& name : names) out += (out.empty() ? "" : ", ") + name;
  return out;
}

std::string unknown_name_message(const std::string& kind, const std::string& name,
                                 const std::vector<std::string>& known) {
  return "unknown " + kind + " '" + name + "' (known: " + known_names(known) + ")";
}

JsonField::JsonField(const json& value, std::string source, std::string path)
    : value_(&value), source_(std::move(source)), path_(std::move(path)) {}

Error JsonField::error(const std::string& message) const {
  return path_.empty() ? file_error(source_, message) : key_error(source_, path_, message);
}

std::string JsonField::child_path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

void JsonField::expect_keys(const std::vector<std::string>& known) const {
  if (!value_->is_object()) throw error("expected an object, got " + shown(*value_));
  for (const auto& item : value_->items()) {
    bool found = false;
    for (const std::string& name : known) found = found || name == item.key();
    if (!found) throw key_error(source_, child_path(item.key()), "unknown key (known: " + known_names(known) + ")");
  }
}

bool JsonField::has(const std::string& key) const {
  if (!value_->is_object()) throw error("expected an object, got " + shown(*value_));
  return value_->contains(key);
}

JsonField JsonField::operator[](const std::string& key) const {
  if (!has(key)) throw key_error(source_, child_path(key), "missing");
  return JsonField(value_->at(key), source_, child_path(key));
}

std::vector<std::pair<std::string, JsonField>> JsonField::members() const {
  if (!value_->is_object()) throw error("expected an object, got " + shown(*value_));
  std::vector<std::pair<std::string, JsonField>> out;
  for (const auto& item : value_->items())
    out.emplace_back(item.key(), JsonField(item.value(), source_, child_path(item.key())));
  return out;
}

std::vector<JsonField> JsonField::elements() const {
  if (!value_->is_array()) throw error("expected an array, got " + shown(*value_));
  std::vector<JsonField> out;
  for (size_t i = 0; i < value_->size(); ++i)
    out.emplace_back((*value_)[i], source_, path_ + "[" + std::to_string(i) + "]");
  return out;
}

JsonField JsonField::operator[](size_t index) const {
  if (!value_->is_array()) throw error("expected an array, got " + shown(*value_));
  if (index >= value_->size())
    throw error("expected at least " + std::to_string(index + 1) + " elements, got " + std::to_string(value_->size()));
  return JsonField((*value_)[index], source_, path_ + "[" + std::to_string(index) + "]");
}

double JsonField::number() const {
  if (!value_->is_number()) throw error("expected a number, got " + shown(*value_));
  const double x = value_->get<double>();
  if (!std::isfinite(x)) throw error("expected a finite number, got " + shown(*value_));
  return x;
}

int JsonField::integer() const {
  if (!value_->is_number_integer()) throw error("expected an integer, got " + shown(*value_));
  const bool fits = value_->is_number_unsigned() ? value_->get<unsigned long long>() <=
                                                       static_cast<unsigned long long>(std::numeric_limits<int>::max())
                                                 : value_->get<long long>() >= std::numeric_limits<int>::min() &&
                                                       value_->get<long long>() <= std::numeric_limits<int>::max();
  if (!fits) throw error("expected an integer that fits 32 bits, got " + shown(*value_));
  return value_->get<int>();
}

bool JsonField::boolean() const {
  if (!value_->is_boolean()) throw error("expected true or false, got " + shown(*value_));
  return value_->get<bool>();
}

std::string JsonField::text() const {
  if (!value_->is_string()) throw error("expected a string, got " + shown(*value_));
  return value_->get<std::string>();
}

std::vector<std::string> JsonField::texts() const {
  std::vector<std::string> out;
  for (const JsonField& element : elements()) out.push_back(element.text());
  return out;
}

Eigen::VectorXd JsonField::numbers(int size) const {
  if (!value_->is_array() || (size >= 0 && static_cast<int>(value_->size()) != size))
    throw error("expected an array of " + (size >= 0 ? std::to_string(size) + " " : std::string()) + "numbers, got " +
                shown(*value_));
  const std::vector<JsonField> items = elements();
  Eigen::VectorXd out(static_cast<Eigen::Index>(items.size()));
  for (size_t i = 0; i < items.size(); ++i) out(static_cast<Eigen::Index>(i)) = items[i].number();
  return out;
}

}  // namespace varen::model
