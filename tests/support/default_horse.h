#pragma once
// The default horse model as tools/scripts/build-default-model.sh writes it into the build tree
// (<build>/share/models/horse-default/model.npz), for tests that check the model users get.
// Building it takes seconds, loading it a fraction of that, so tests load the built file and
// only the determinism test builds in-process.

#include <nlohmann/json.hpp>
#include <string>

#include "varen/model/body_model.h"

namespace varen::testing {

// The committed recipe, share/models/horse-default/recipe.json of the source tree.
std::string default_horse_recipe_path();
const nlohmann::json& default_horse_recipe();

// <build>/share/models/horse-default/model.npz after running tools/scripts/build-default-model.sh on
// the build tree (a no-op when the file is newer than the recipe and the CLI). Throws
// varen::Error when the script fails.
std::string built_default_horse_path();

// The model at built_default_horse_path(), loaded once per process.
const model::BodyModel& built_default_horse();

}  // namespace varen::testing
