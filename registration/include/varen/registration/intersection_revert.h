#pragma once
// Undoing the self-intersections a deformation made: the deformed mesh is blended back towards
// the mesh it was deformed from around every face pair that intersects in the deformed mesh but
// not in the reference, widening the blend until no such pair is left.
//
// The refinement (refine.h) uses it as its last step. A refinement that folds the surface where
// the model fit was far leaves lumps that pass through neighbouring parts (an inner thigh into the
// other leg, the barrel into an elbow); a training alignment must not carry them, and the model fit
// itself is free of them by construction (its intersections are the reference's). So the
// refinement gives up its detail locally, smoothly, and says where (reverted_vertices).
// Vertices are V x 3 (metres), faces F x 3 indices into them; both meshes share the faces.

#include <Eigen/Core>

namespace varen::registration {

struct IntersectionRevertOptions {
  // Width of the first blend in vertex rings around the faces of the new intersections: full
  // reversion within half of it, then a linear fall to none at its edge. Each later round
  // doubles it; after `max_rounds` every vertex is reverted (to the blend target, then to the
  // reference), which the reference cannot fail.
  int rings = 4;
  int max_rounds = 5;
};

struct IntersectionRevertResult {
  Eigen::MatrixX3d vertices;  // V x 3: the deformed mesh with the blends applied.
  // Face pairs intersecting in the deformed mesh and not in the reference, before and after the
  // blends; both -1 when the faces are not a polygon mesh CGAL can check (vertices unchanged then).
  int new_self_intersections_before = 0;
  int new_self_intersections = 0;
  int reference_self_intersections = 0;  // Pairs of the reference (-1 as above).
  int reverted_vertices = 0;             // Vertices moved back towards the reference, wholly or partly.
  int rounds = 0;                        // Blends applied (0 when there was nothing to undo).
};

// `blend_target` (V x 3, or nullptr for `reference`) is what the blends move towards: a mesh
// between the two that is closer to the data than the reference, such as the refinement's coarse
// result. When blending wholly to it still leaves new pairs (it has some itself), every vertex
// returns to `reference`. Throws varen::Error when the meshes differ in vertex count or a face
// index is outside them.
IntersectionRevertResult revert_new_self_intersections(const Eigen::MatrixX3d& reference,
                                                       const Eigen::MatrixX3d& deformed, const Eigen::MatrixX3i& faces,
                                                       const IntersectionRevertOptions& options = {},
                                                       const Eigen::MatrixX3d* blend_target = nullptr);

}  // namespace varen::registration
