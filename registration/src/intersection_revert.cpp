#include "varen/registration/intersection_revert.h"

#include <algorithm>
#include <deque>
#include <iterator>
#include <string>
#include <utility>
#include <vector>

#include "varen/model/error.h"
#include "varen/registration/mesh_checks.h"

namespace varen::registration {
namespace {

using FacePairs = std::vector<std::pair<int, int>>;

std::vector<std::vector<int>> vertex_neighbours(const Eigen::MatrixX3i& faces, Eigen::Index vertex_count) {
  std::vector<std::vector<int>> neighbours(static_cast<std::size_t>(vertex_count));
  for (Eigen::Index f = 0; f < faces.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      neighbours[static_cast<std::size_t>(faces(f, k))].push_back(faces(f, (k + 1) % 3));
      neighbours[static_cast<std::size_t>(faces(f, (k + 1) % 3))].push_back(faces(f, k));
    }
  for (std::vector<int>& list : neighbours) {
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
  }
  return neighbours;
}

FacePairs added_pairs(const FacePairs& reference, const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces) {
  const FacePairs now = self_intersecting_face_pairs(vertices, faces);
  FacePairs added;
  std::set_difference(now.begin(), now.end(), reference.begin(), reference.end(), std::back_inserter(added));
  return added;
}

// Ring distance (edges) of every vertex from the corners of the faces in `pairs`, up to `radius`;
// farther vertices get radius + 1.
std::vector<int> ring_distances(const FacePairs& pairs, const Eigen::MatrixX3i& faces,
                                const std::vector<std::vector<int>>& neighbours, int radius) {
  std::vector<int> distance(neighbours.size(), radius + 1);
  std::deque<int> queue;
  for (const auto& [f, g] : pairs)
    for (const int face : {f, g})
      for (int k = 0; k < 3; ++k) {
        const int v = faces(face, k);
        if (distance[static_cast<std::size_t>(v)] == 0) continue;
        distance[static_cast<std::size_t>(v)] = 0;
        queue.push_back(v);
      }
  while (!queue.empty()) {
    const int v = queue.front();
    queue.pop_front();
    const int next = distance[static_cast<std::size_t>(v)] + 1;
    if (next > radius) continue;
    for (const int n : neighbours[static_cast<std::size_t>(v)])
      if (distance[static_cast<std::size_t>(n)] > next) {
        distance[static_cast<std::size_t>(n)] = next;
        queue.push_back(n);
      }
  }
  return distance;
}

}  // namespace

IntersectionRevertResult revert_new_self_intersections(const Eigen::MatrixX3d& reference,
                                                       const Eigen::MatrixX3d& deformed, const Eigen::MatrixX3i& faces,
                                                       const IntersectionRevertOptions& options,
                                                       const Eigen::MatrixX3d* blend_target) {
  const Eigen::MatrixX3d& toward = blend_target != nullptr ? *blend_target : reference;
  if (reference.rows() != deformed.rows() || toward.rows() != deformed.rows())
    throw Error("intersection revert: the reference has " + std::to_string(reference.rows()) +
                " vertices, the deformed mesh " + std::to_string(deformed.rows()) + " and the blend target " +
                std::to_string(toward.rows()));
  if (faces.size() > 0 && (faces.minCoeff() < 0 || faces.maxCoeff() >= reference.rows()))
    throw Error("intersection revert: a face index is outside the mesh's " + std::to_string(reference.rows()) +
                " vertices");
  IntersectionRevertResult result;
  result.vertices = deformed;
  FacePairs reference_pairs, added;
  try {
    reference_pairs = self_intersecting_face_pairs(reference, faces);
    added = added_pairs(reference_pairs, deformed, faces);
  } catch (const Error&) {
    result.reference_self_intersections = result.new_self_intersections_before = result.new_self_intersections = -1;
    return result;
  }
  result.reference_self_intersections = static_cast<int>(reference_pairs.size());
  result.new_self_intersections_before = static_cast<int>(added.size());
  if (added.empty()) return result;

  const std::vector<std::vector<int>> neighbours = vertex_neighbours(faces, reference.rows());
  // Share of each vertex's displacement taken back; only ever grows, so a later round cannot
  // undo an earlier one's repair.
  Eigen::VectorXd reverted = Eigen::VectorXd::Zero(reference.rows());
  int radius = std::max(options.rings, 1);
  while (!added.empty()) {
    ++result.rounds;
    if (result.rounds > options.max_rounds + 1) {
      // The blend target itself intersects: only the reference is sure to be free of new pairs.
      reverted.setOnes();
      result.vertices = reference;
      break;
    }
    if (result.rounds > options.max_rounds) {
      reverted.setOnes();
    } else {
      const std::vector<int> distance = ring_distances(added, faces, neighbours, radius);
      const double full = 0.5 * radius;
      for (std::size_t v = 0; v < distance.size(); ++v) {
        const double d = distance[v];
        const double share = d <= full ? 1.0 : std::max(0.0, (radius + 1 - d) / (radius + 1 - full));
        reverted[static_cast<Eigen::Index>(v)] = std::max(reverted[static_cast<Eigen::Index>(v)], share);
      }
      radius *= 2;
    }
    result.vertices = toward + (1.0 - reverted.array()).matrix().asDiagonal() * (deformed - toward);
    added = added_pairs(reference_pairs, result.vertices, faces);
  }
  result.new_self_intersections = 0;
  result.reverted_vertices = static_cast<int>((reverted.array() > 0.0).count());
  return result;
}

}  // namespace varen::registration
