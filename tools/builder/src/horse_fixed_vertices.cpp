#include "varen/tools/builder/horse_fixed_vertices.h"

#include <algorithm>

#include "varen/model/io/json_config.h"

namespace varen::tools {

std::vector<int> select_fixed_vertices(const model::BodyModel& model, const nlohmann::json& rules,
                                       const std::string& source) {
  std::vector<int> selected;
  for (const model::JsonField& rule : model::JsonField(rules, source, "fixed_vertices").elements()) {
    rule.expect_keys({"near", "radius", "part"});
    const Eigen::Vector3d near = rule["near"].numbers(3);
    const double radius = rule["radius"].number();
    if (!(radius > 0.0)) throw rule["radius"].error("expected a positive length (metres)");
    std::vector<int> candidates;
    if (rule.has("part")) {
      const std::string part = rule["part"].text();
      const auto found = model.parts.find(part);
      if (found == model.parts.end()) throw rule["part"].error("no part named '" + part + "'");
      candidates = found->second;
    } else {
      for (int v = 0; v < model.num_vertices(); ++v) candidates.push_back(v);
    }
    const size_t before = selected.size();
    for (int v : candidates) {
      if ((model.v_template.row(v).transpose() - near).norm() <= radius) selected.push_back(v);
    }
    if (selected.size() == before) throw rule.error("selects no vertex");
  }
  std::sort(selected.begin(), selected.end());
  selected.erase(std::unique(selected.begin(), selected.end()), selected.end());
  return selected;
}

}  // namespace varen::tools
