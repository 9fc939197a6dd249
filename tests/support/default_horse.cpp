#include "support/default_horse.h"

#include <cstdlib>
#include <fstream>

#include "varen/model/error.h"
#include "varen/model/io/model_files.h"

namespace varen::testing {

std::string default_horse_recipe_path() {
  return std::string(VAREN_SOURCE_DIR) + "/share/models/horse-default/recipe.json";
}

const nlohmann::json& default_horse_recipe() {
  static const nlohmann::json recipe = [] {
    std::ifstream in(default_horse_recipe_path());
    if (!in) throw file_error(default_horse_recipe_path(), "cannot open the recipe");
    return nlohmann::json::parse(in);
  }();
  return recipe;
}

std::string built_default_horse_path() {
  static const std::string path = [] {
    const std::string command =
        std::string(VAREN_SOURCE_DIR) + "/tools/scripts/build-default-model.sh " + VAREN_BINARY_DIR + " > /dev/null";
    if (std::system(command.c_str()) != 0) throw Error("building the default model failed: " + command);
    return std::string(VAREN_BINARY_DIR) + "/share/models/horse-default/model.npz";
  }();
  return path;
}

const model::BodyModel& built_default_horse() {
  static const model::BodyModel model = model::load_model(built_default_horse_path());
  return model;
}

}  // namespace varen::testing
