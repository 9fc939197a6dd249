#pragma once
// The geometry and rig of the default horse, generated from its recipe
// (share/models/horse-default/recipe.json, parsed by horse_recipe.h):
//   1. the skin is the implicit surface of the recipe's primitives (implicit_body.h), meshed by
//      CGAL and isotropically remeshed to the low-resolution vertex count (implicit_surface_mesher.h);
//   2. one midpoint subdivision keeps those vertices as the prefix and puts the new ones on the
//      implicit surface: the full-resolution mesh (about 4x the vertices);
//   3. bone-heat skinning weights on the full mesh (bone_heat_weights.h), parts = dominant joint;
//   4. a non-negative joint regressor over rings of low-resolution vertices (joint_regressor_fit.h),
//      so both resolutions regress the same joints;
//   5. landmarks picked by the recipe's rules among the low-resolution vertices.
// The result has no shape space (shapedirs is 3V x 0) and no muscles: default_model_builder.h adds them.

#include <nlohmann/json.hpp>
#include <string>

#include "varen/model/body_model.h"

namespace varen::tools {

// What a rig build produced and measured (for the CLI report and the tests).
struct HorseRigReport {
  int mesher_vertices = 0;   // Vertices of the CGAL Surface_mesher output.
  double edge_length = 0.0;  // Isotropic-remeshing target edge length (metres).
  int low_res_vertices = 0;
  int full_res_vertices = 0;
  double max_regressor_error = 0.0;  // Largest |J_regressor v_template - recipe joint| (metres).
  double withers_height = 0.0;       // y of landmark "withers" (metres).
  double body_length = 0.0;          // x of "lshoulder_point" minus x of "lbuttock_point" (metres), 0 when absent.
  double lowest_vertex = 0.0;        // Minimum y over the vertices (metres; the soles are at 0).
  double seconds_meshing = 0.0;
  double seconds_skinning = 0.0;
  double seconds_regressor = 0.0;
};

// Builds the rig from the recipe JSON. `source` names the recipe in errors. Throws varen::Error
// for a bad recipe (naming the key) or when meshing, skinning or the regressor fails.
// Deterministic: the same recipe gives the same model, bit for bit.
model::BodyModel build_horse_rig(const nlohmann::json& recipe, HorseRigReport* report = nullptr,
                                 const std::string& source = "recipe");

}  // namespace varen::tools
