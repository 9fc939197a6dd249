#pragma once
// The default model's landmarks on a foreign horse: for each name (lfront_foot_tip, lear_tip,
// nose, withers, leye, ...) the vertex of the foreign skin at the same anatomical point, so that
// a foreign scan is annotated as a scan of a real horse would be.

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "varen/model/mesh.h"
#include "varen/tools/foreign/skeleton.h"

namespace varen::tools {

// The landmark names the foreign horse can place.
std::vector<std::string> foreign_landmark_names();

// Landmark name -> vertex of `rest` (the rest-pose skin, V x 3 metres), using `dominant_bone`
// (V entries, the bone each vertex follows most). Throws varen::Error when a bone a landmark
// needs dominates no vertex.
std::map<std::string, int> foreign_landmark_vertices(const ForeignSkeleton& skeleton, const ForeignTrunk& trunk,
                                                     const model::TriangleMesh& rest,
                                                     const std::vector<int>& dominant_bone);

}  // namespace varen::tools
