#include "varen/tools/builder/default_model_builder.h"

#include <fstream>

#include "varen/model/error.h"
#include "varen/model/io/json_config.h"
#include "varen/model/stopwatch.h"
#include "varen/tools/builder/horse_fixed_vertices.h"

namespace varen::tools {

void complete_default_model(model::BodyModel& rig, const nlohmann::json& recipe, DefaultModelReport* report,
                            const std::string& source) {
  DefaultModelReport local_report;
  DefaultModelReport& out = report ? *report : local_report;
  if (recipe.contains("shape_variation")) add_horse_shape_space(rig, recipe, &out.shape, source);
  if (recipe.contains("muscles")) add_horse_muscles(rig, recipe, &out.muscles, source);
  if (recipe.contains("fixed_vertices"))
    rig.fixed_vertices = select_fixed_vertices(rig, recipe["fixed_vertices"], source);
  rig.validate(source);
}

model::BodyModel build_default_model(const nlohmann::json& recipe, DefaultModelReport* report,
                                     const std::string& source) {
  const model::Stopwatch start;
  DefaultModelReport local_report;
  DefaultModelReport& out = report ? *report : local_report;
  model::BodyModel model = build_horse_rig(recipe, &out.rig, source);
  complete_default_model(model, recipe, &out, source);
  out.seconds_total = start.seconds();
  return model;
}

nlohmann::json read_recipe(const std::string& path) { return model::read_json_file(path); }

}  // namespace varen::tools
