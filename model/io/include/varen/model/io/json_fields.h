#pragma once
// Reading typed fields from recipe JSON with errors that name the file and the key path
// (e.g. "recipe.json: key 'shape_variation.breeds[2].count': expected an integer").

#include <Eigen/Core>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "varen/model/error.h"

namespace varen::model::json_fields {

inline const nlohmann::json& member(const nlohmann::json& object, const std::string& key, const std::string& path,
                                    const std::string& source) {
  if (!object.is_object()) throw key_error(source, path, "expected an object");
  const auto found = object.find(key);
  if (found == object.end()) throw key_error(source, path.empty() ? key : path + "." + key, "missing");
  return *found;
}

inline std::string join(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }

inline double number(const nlohmann::json& value, const std::string& path, const std::string& source) {
  if (!value.is_number()) throw key_error(source, path, "expected a number");
  const double x = value.get<double>();
  if (!std::isfinite(x)) throw key_error(source, path, "expected a finite number");
  return x;
}

inline int integer(const nlohmann::json& value, const std::string& path, const std::string& source) {
  if (!value.is_number_integer()) throw key_error(source, path, "expected an integer");
  return value.get<int>();
}

inline std::string text(const nlohmann::json& value, const std::string& path, const std::string& source) {
  if (!value.is_string()) throw key_error(source, path, "expected a string");
  return value.get<std::string>();
}

inline const nlohmann::json& array(const nlohmann::json& value, const std::string& path, const std::string& source) {
  if (!value.is_array()) throw key_error(source, path, "expected an array");
  return value;
}

inline Eigen::VectorXd numbers(const nlohmann::json& value, int size, const std::string& path, const std::string& source) {
  if (!value.is_array() || (size >= 0 && static_cast<int>(value.size()) != size)) {
    throw key_error(source, path, "expected an array of " + (size >= 0 ? std::to_string(size) + " " : std::string()) + "numbers");
  }
  Eigen::VectorXd out(value.size());
  for (size_t i = 0; i < value.size(); ++i) out(i) = number(value[i], path + "[" + std::to_string(i) + "]", source);
  return out;
}

inline std::vector<std::string> texts(const nlohmann::json& value, const std::string& path, const std::string& source) {
  array(value, path, source);
  std::vector<std::string> out;
  for (size_t i = 0; i < value.size(); ++i) out.push_back(text(value[i], path + "[" + std::to_string(i) + "]", source));
  return out;
}

// A name that selects joints: the joint itself, or both sides of a paired joint when the name
// lacks its side letter ("FLeg1" selects LFLeg1 and RFLeg1, "Ear" LEar and REar).
inline std::vector<int> joints_named(const std::vector<std::string>& joint_names, const std::string& name) {
  std::vector<int> out;
  for (size_t j = 0; j < joint_names.size(); ++j) {
    if (joint_names[j] == name || joint_names[j] == "L" + name || joint_names[j] == "R" + name) {
      out.push_back(static_cast<int>(j));
    }
  }
  return out;
}

}  // namespace varen::model::json_fields
