#include "varen/tools/builder/horse_fixed_vertices.h"

#include <algorithm>

#include "varen/model/io/json_fields.h"

namespace varen::tools {

using namespace model::json_fields;

std::vector<int> select_fixed_vertices(const model::BodyModel& model, const nlohmann::json& rules,
                                       const std::string& source) {
  const std::string key = "fixed_vertices";
  array(rules, key, source);
  std::vector<int> selected;
  for (size_t r = 0; r < rules.size(); ++r) {
    const std::string at = key + "[" + std::to_string(r) + "]";
    const Eigen::Vector3d near = numbers(member(rules[r], "near", at, source), 3, join(at, "near"), source);
    const double radius = number(member(rules[r], "radius", at, source), join(at, "radius"), source);
    if (!(radius > 0.0)) throw key_error(source, join(at, "radius"), "expected a positive length (metres)");
    std::vector<int> candidates;
    if (rules[r].contains("part")) {
      const std::string part = text(rules[r]["part"], join(at, "part"), source);
      const auto found = model.parts.find(part);
      if (found == model.parts.end()) throw key_error(source, join(at, "part"), "no part named '" + part + "'");
      candidates = found->second;
    } else {
      for (int v = 0; v < model.num_vertices(); ++v) candidates.push_back(v);
    }
    const size_t before = selected.size();
    for (int v : candidates) {
      if ((model.v_template.row(v).transpose() - near).norm() <= radius) selected.push_back(v);
    }
    if (selected.size() == before) throw key_error(source, at, "selects no vertex");
  }
  std::sort(selected.begin(), selected.end());
  selected.erase(std::unique(selected.begin(), selected.end()), selected.end());
  return selected;
}

}  // namespace varen::tools
