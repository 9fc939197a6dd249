// `varen model build --recipe R --out model.npz`: builds the default horse model from its recipe.

#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "output_check.h"
#include "varen/model/io/model_files.h"
#include "varen/tools/builder/default_model_builder.h"

namespace varen::cli {
namespace {

struct BuildFlags {
  std::string recipe_path, out_path;
  bool quiet = false;
};

nlohmann::json build_summary(const tools::DefaultModelReport& report, const model::BodyModel& body) {
  const tools::HorseRigReport& rig = report.rig;
  return {{"name", body.name},
          {"vertices",
           {{"low_res", rig.low_res_vertices}, {"full_res", rig.full_res_vertices}, {"mesher", rig.mesher_vertices}}},
          {"faces", {{"low_res", body.faces_low.rows()}, {"full_res", body.faces.rows()}}},
          {"joints", body.num_joints()},
          {"betas", body.num_betas()},
          {"muscles", body.has_muscles() ? body.muscles->num_muscles() : 0},
          {"edge_length_m", rig.edge_length},
          {"withers_height_m", rig.withers_height},
          {"body_length_m", rig.body_length},
          {"max_regressor_error_m", rig.max_regressor_error},
          {"seconds",
           {{"meshing", rig.seconds_meshing},
            {"skinning", rig.seconds_skinning},
            {"regressor", rig.seconds_regressor},
            {"total", report.seconds_total}}}};
}

}  // namespace

void add_model_build_command(CLI::App& model_group) {
  auto flags = std::make_shared<BuildFlags>();
  CLI::App* build = model_group.add_subcommand(
      "build", "Build the default horse model from its recipe (share/models/horse-default/recipe.json) into a .npz");
  build->add_option("--recipe", flags->recipe_path, "Recipe JSON")->required();
  build->add_option("--out", flags->out_path, "Output model archive (.npz)")->required();
  build->add_flag("--quiet", flags->quiet, "Do not print the build summary");
  build->callback([flags] {
    check_outputs({flags->recipe_path}, {{flags->out_path, flags->recipe_path}});
    const nlohmann::json recipe = tools::read_recipe(flags->recipe_path);
    tools::DefaultModelReport report;
    const model::BodyModel body = tools::build_default_model(recipe, &report, flags->recipe_path);
    model::save_model_npz(body, flags->out_path);
    if (!flags->quiet) std::cout << build_summary(report, body).dump(2) << "\n";
  });
}

}  // namespace varen::cli
