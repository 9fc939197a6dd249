#include "varen/model/io/config_names.h"

#include <iostream>
#include <mutex>
#include <set>
#include <tuple>

#include "varen/model/error.h"
#include "varen/model/io/json_config.h"
#include "varen/model/io/model_preparation.h"

namespace varen::model {
namespace {

// In the conventions file's order.
const std::vector<std::string>& varen_name_list() {
  static const std::vector<std::string> names = [] {
    const std::string path = shipped_model_conventions_path();
    const nlohmann::json document = read_json_file(path);
    return JsonField(document, path)["varen_names"].texts();
  }();
  return names;
}

const std::set<std::string>& varen_names() {
  static const std::set<std::string> names(varen_name_list().begin(), varen_name_list().end());
  return names;
}

const std::set<std::string>& defined_landmarks() {
  static const std::set<std::string> names = [] {
    std::set<std::string> defined;
    for (const LandmarkRule& rule : read_landmark_rules(shipped_landmark_rules_path())) defined.insert(rule.name);
    return defined;
  }();
  return names;
}

// Prints the skip once per (file, model, name), since configs are read again for every frame of
// a run; a landmark once per (model, name), with the first file naming it, since every scan has
// a landmark file of its own.
void report_skipped(const BodyModel& model, const std::string& kind, const std::string& name,
                    const std::string& source, const std::string& key) {
  static std::mutex mutex;
  static std::set<std::tuple<std::string, std::string, std::string, std::string>> reported;
  const std::lock_guard<std::mutex> lock(mutex);
  if (!reported.emplace(kind == "landmark" ? "" : source, model.name, kind, name).second) return;
  std::cerr << "warning: " << source << ": key '" << key << "': model '" << model.name << "' has no " << kind
            << " '" << name << "'; skipped\n";
}

std::string unknown_name(const std::string& kind, const std::string& name, const BodyModel& model,
                         const std::vector<std::string>& known) {
  return "unknown " + kind + " '" + name + "' of model '" + model.name + "' (known: " + known_names(known) + ")";
}

}  // namespace

bool is_varen_name(const std::string& name) { return varen_names().count(name) > 0; }

std::vector<std::string> missing_varen_joints(const BodyModel& model) {
  const std::set<std::string> joints(model.joint_names.begin(), model.joint_names.end());
  std::vector<std::string> missing;
  for (const std::string& name : varen_name_list())
    if (!joints.count(name)) missing.push_back(name);
  return missing;
}

std::vector<std::string> missing_varen_parts(const BodyModel& model) {
  std::vector<std::string> missing;
  for (const std::string& name : varen_name_list())
    if (!model.parts.count(name)) missing.push_back(name);
  return missing;
}

int config_joint(const BodyModel& model, const std::string& name, const std::string& source, const std::string& key) {
  for (size_t j = 0; j < model.joint_names.size(); ++j)
    if (model.joint_names[j] == name) return static_cast<int>(j);
  if (!is_varen_name(name))
    throw key_error(source, key, unknown_name("joint", name, model, model.joint_names));
  report_skipped(model, "joint", name, source, key);
  return -1;
}

const std::vector<int>* config_part(const BodyModel& model, const std::string& name, const std::string& source,
                                    const std::string& key) {
  const auto found = model.parts.find(name);
  if (found != model.parts.end()) return &found->second;
  if (!is_varen_name(name)) {
    std::vector<std::string> known;
    for (const auto& [part, ids] : model.parts) known.push_back(part);
    throw key_error(source, key, unknown_name("part", name, model, known));
  }
  report_skipped(model, "part", name, source, key);
  return nullptr;
}

std::vector<std::string> config_parts(const BodyModel& model, const std::vector<std::string>& names,
                                      const std::string& source, const std::string& key) {
  std::vector<std::string> present;
  for (const std::string& name : names)
    if (config_part(model, name, source, key)) present.push_back(name);
  return present;
}

bool config_landmark(const BodyModel& model, const std::string& name, const std::string& source,
                     const std::string& key) {
  if (model.landmarks.count(name)) return true;
  if (!defined_landmarks().count(name)) {
    try {
      model.landmark_vertex(name);  // Throws the message that lists the known names.
    } catch (const Error& error) {
      throw key_error(source, key, error.what());
    }
  }
  report_skipped(model, "landmark", name, source, key);
  return false;
}

}  // namespace varen::model
