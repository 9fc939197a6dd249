#include "varen/tools/simulator/part_vertices.h"

#include <algorithm>

#include "varen/model/error.h"

namespace varen::tools {

std::vector<int> part_vertices(const model::BodyModel& model, const std::vector<std::string>& names) {
  std::vector<bool> chosen(model.joint_names.size(), false);
  std::vector<std::string> chosen_parts;
  for (const std::string& name : names) {
    if (model.parts.count(name) == 0) {
      std::string known;
      for (const auto& [part, vertices] : model.parts) known += (known.empty() ? "" : ", ") + part;
      throw Error("model '" + model.name + "': '" + name + "' is not a part (known: " + known + ")");
    }
    chosen_parts.push_back(name);
    const auto joint = std::find(model.joint_names.begin(), model.joint_names.end(), name);
    if (joint != model.joint_names.end()) chosen[static_cast<std::size_t>(joint - model.joint_names.begin())] = true;
  }
  // Parents come before their children (BodyModel::validate), so one pass marks all descendants.
  for (std::size_t j = 1; j < model.parents.size() && j < chosen.size(); ++j) {
    if (model.parents[j] >= 0 && chosen[static_cast<std::size_t>(model.parents[j])] && !chosen[j]) {
      chosen[j] = true;
      if (model.parts.count(model.joint_names[j]) > 0) chosen_parts.push_back(model.joint_names[j]);
    }
  }
  std::vector<int> vertices;
  for (const std::string& part : chosen_parts) {
    const auto& ids = model.parts.at(part);
    vertices.insert(vertices.end(), ids.begin(), ids.end());
  }
  std::sort(vertices.begin(), vertices.end());
  vertices.erase(std::unique(vertices.begin(), vertices.end()), vertices.end());
  return vertices;
}

}  // namespace varen::tools
