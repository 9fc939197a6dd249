#pragma once
// The default horse's muscles: per-vertex muscle labels over the VAREN muscle parts and a
// hand-designed muscle deformer in the VAREN format (body_model.h MuscleDeformer, FORMATS.md
// section 2), so the default model exercises the same code paths as the learned VAREN deformer.
//
// Regions. Each muscle has seeds: points on the surface found by casting a ray from a point of a
// bone (joint, fraction along the bone towards its main child) in a direction given as
// (forward, up, lateral towards the muscle's side); the seed is the nearest corner of the face
// where the ray first leaves the skin (CGAL AABB tree), and it lies in that vertex's part, which
// need not be the bone's own part (the chest skin below Spine2 belongs to the legs' parts).
// A multi-source Dijkstra over the mesh edges
// grows all muscles at once; a muscle may only claim vertices of the parts its seeds lie in (and
// of the extra parts it lists), so every vertex of a muscle part ends up in the muscle whose seed
// is nearest along the surface. "paired" muscles are defined for the left side and mirrored
// (L <-> R joint names, lateral negated); the left side is found from the rig's L/R joint pairs.
//
// Deformer (paper Eq. 3-5, with b = (q_1 .. q_37 as w, x, y, z; betas 0, 1)):
//   A(i, joint k's four columns) = 1 for k in N(parts of muscle i) (the parts, their parents and
//     their children; the root has no feature), as the paper initialises A; betas are not selected;
//   W_m(i, x/y/z of k) = c_ik = exp(-(|centroid_i - J_k| / influence_radius)^2), normalised so the
//     most influential joint has 1, then scaled down when needed so sum_k c_ik <= max_total_influence;
//     W_m is 0 on w (w - 1 is second order and w = 1 at rest);
//   D_i row (vertex v, coordinate c), column (x/y/z component a of joint k) =
//     amplitude / sin(22.5 deg) * f_v * n_v[c] * (nbar_i . (e_a x bone_k)),
//   with n_v the template normal, nbar_i the muscle's mean normal, bone_k the direction of joint
//   k's bone (bone_scaling.h) and f_v the falloff: smoothstep(d_v / falloff_width), with d_v the
//   geodesic distance to the region's border, smoothed by a few Jacobi averaging steps with the
//   border held at 0 and rescaled to its unsmoothed peak, so f is 0 on the border (no steps
//   between neighbouring muscles) and rises smoothly inside, by at most 1.5 edge / falloff_width
//   per edge: to 1 in regions wider than 2 falloff_width, to less in narrower ones.
// Flexing joint k by theta about axis a moves its bone tip towards a x bone_k: muscles facing
// that side bulge along their normals, muscles on the other side flatten, by up to
// amplitude * c_ik * sin(theta / 2) / sin(22.5 deg): `amplitude` at 45 degrees. Over any pose
// whose joints all turn by at most theta, a vertex moves by at most
// amplitude * max_total_influence * sin(theta / 2) / sin(22.5 deg).
//
// Recipe keys, under "muscles":
//   parts                   the muscle parts (VAREN's list, FORMATS.md section 2): I_i = vertices
//                           labelled i in these parts
//   amplitude_at_45_degrees metres (about 0.01)
//   falloff_width           metres of geodesic distance from a region's border to full strength
//   influence_radius        metres: reach of a joint's influence on a muscle (see W_m)
//   falloff_smoothing_iterations  Jacobi steps that round the falloff (0: the plain distance ramp)
//   max_total_influence     cap on sum_k c_ik (1.5 keeps every pose with joints within 60 degrees
//                           under 2 cm for a 1 cm amplitude)
//   regions                 [{name, paired: bool, seeds: [[joint, t, [forward, up, lateral]], ...],
//                             parts: [extra joint names] (optional)}]

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "varen/model/body_model.h"
#include "varen/tools/builder/horse_muscle_recipe.h"

namespace varen::tools {

struct HorseMusclesReport {
  std::vector<std::string> muscle_names;  // In muscle index order.
  int labelled_vertices = 0;              // Vertices with a muscle label.
  int muscle_vertices = 0;                // Vertices in some I_i (labelled and in a muscle part).
};

// Sets rig.muscle_labels and rig.muscles from the parsed "muscles" recipe. Needs the rig's template,
// faces, skinning weights, parts (joint names), parents and joint regressor. `source` names the
// recipe in errors. Throws varen::Error naming the key for an unknown joint, a seed whose ray
// leaves the skin outside the muscle parts (or not at all), or a muscle that ends up with no vertices.
void add_horse_muscles(model::BodyModel& rig, const HorseMuscleRecipe& muscles, HorseMusclesReport* report = nullptr,
                       const std::string& source = "recipe");

// The same from the whole recipe: parses its "muscles" object (parse_horse_muscle_recipe) first,
// so also throws for a missing or malformed field there.
void add_horse_muscles(model::BodyModel& rig, const nlohmann::json& recipe, HorseMusclesReport* report = nullptr,
                       const std::string& source = "recipe");

}  // namespace varen::tools
