#pragma once
// The parsed form of share/models/horse-default/recipe.json: the skeleton, the implicit surface
// primitives the skin is made of, and the meshing, skinning, regressor and landmark settings.
// Units are metres; the frame is x forward, y up, z to the horse's right (left side at z < 0).
// Keys this parser does not know (e.g. "shape_variation", "muscles", which the shape-space and
// muscle builders read) are left alone.

#include <Eigen/Core>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace varen::tools {

// One joint of the kinematic tree. A joint rotates the segment from `position` to `bone_end`
// (its bone) and everything below it.
struct RecipeJoint {
  std::string name;
  int parent = -1;           // Index of the parent joint; -1 for the root.
  Eigen::Vector3d position;  // Rest position (metres).
  Eigen::Vector3d bone_end;  // Distal end of the bone (a child joint or an explicit point).
  // Farthest skin that takes this bone as its nearest bone in the skinning weights; the bone moves
  // no skin beyond twice it (metres, BoneSegment::reach). Infinite: any. A mirrored joint has its
  // original's.
  double skin_reach = std::numeric_limits<double>::infinity();
};

enum class PrimitiveOperation { kUnion, kSubtract };

// A skin primitive: a segment with an elliptical cross-section whose two radii vary piecewise
// linearly along it and ellipsoidal end caps, or (when `is_ellipsoid`) an axis-aligned ellipsoid.
struct SkinPrimitive {
  std::string name;
  bool is_ellipsoid = false;
  Eigen::Vector3d from = Eigen::Vector3d::Zero();   // Segment start, or the ellipsoid centre.
  Eigen::Vector3d to = Eigen::Vector3d::Zero();     // Segment end (unused for ellipsoids).
  Eigen::Vector3d radii = Eigen::Vector3d::Ones();  // Ellipsoid radii along x, y, z.
  // Cross-sections (t in [0, 1] along the segment, radius in the sagittal direction perpendicular
  // to the segment, radius along the lateral direction), sorted by t.
  std::vector<Eigen::Vector3d> sections;
  // Axial radii of the start and end caps; a negative value means "the smaller section radius there".
  double cap_start = -1.0;
  double cap_end = -1.0;
  // Smooth-union (or smooth-subtraction) blend radius with everything listed before (metres).
  double blend = 0.0;
  PrimitiveOperation operation = PrimitiveOperation::kUnion;
};

// Surface meshing settings (recipe "mesh").
struct RecipeMeshSettings {
  // CGAL Surface_mesher criteria: minimum facet angle (degrees), maximum Delaunay ball radius and
  // maximum centre-to-surface distance (metres). The distance bound is what keeps ears and tail tip.
  double mesher_angle_deg = 30.0;
  double mesher_radius = 0.02;
  double mesher_distance = 0.002;
  // Wanted number of low-resolution vertices; the isotropic-remeshing edge length is derived from it.
  int low_res_vertices = 3600;
  int remesh_iterations = 6;
  // Newton steps that put remeshed and subdivided vertices back on the implicit surface.
  int projection_iterations = 4;
};

// Skinning settings (recipe "skinning").
struct RecipeSkinningSettings {
  int max_influences = 4;      // Non-zero weights kept per vertex.
  double heat_constant = 1.0;  // c of bone heat (Baran & Popovic 2007): H_ii = c / d_i^2.
};

// Joint regressor settings (recipe "regressor").
struct RecipeRegressorSettings {
  double slab_half_width = 0.02;  // Initial half width of the vertex band across each bone (metres).
  double max_radius = 0.45;       // Band vertices farther than this from the joint are not used (metres).
  double max_error = 0.0002;      // Largest accepted joint reproduction error (metres).
};

// How a landmark vertex is chosen among the low-resolution vertices of `part` (all of them when
// `part` is empty): the one nearest to the point `near`, or the one furthest along `extreme`.
struct RecipeLandmark {
  std::string name;
  std::string part;  // Empty: any vertex.
  bool use_extreme = false;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // `near` point or `extreme` direction.
};

struct HorseRecipe {
  std::string name;
  double target_withers_height = 1.60;  // Metres.
  double target_body_length = 1.65;     // Point of shoulder to point of buttock (metres).
  double target_tolerance = 0.03;
  std::vector<RecipeJoint> joints;  // In model joint order.
  std::vector<SkinPrimitive> primitives;
  double ground_blend = 0.01;  // Blend of the y >= 0 ground clip that flattens the soles.
  RecipeMeshSettings mesh;
  RecipeSkinningSettings skinning;
  RecipeRegressorSettings regressor;
  std::vector<RecipeLandmark> landmarks;

  int joint_index(const std::string& name) const;  // -1 when absent.
};

// Parses the recipe. `source` names the file in error messages. Throws varen::Error naming the
// key and what was expected (unknown parent, a joint listed after its child, a bad coordinate...).
HorseRecipe parse_horse_recipe(const nlohmann::json& recipe, const std::string& source = "recipe");

}  // namespace varen::tools
