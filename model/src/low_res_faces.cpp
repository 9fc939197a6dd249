#include "varen/model/low_res_faces.h"

#include <algorithm>
#include <array>
#include <functional>
#include <limits>
#include <queue>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "varen/model/error.h"

namespace varen::model {
namespace {

// The prefix vertex each vertex is nearest to along the mesh's edges (itself for a prefix
// vertex; -1 for a vertex no edge path joins to the prefix). Ties go to the lower prefix id, so
// the result does not depend on the order of the queue.
std::vector<int> nearest_prefix_vertex(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces, int prefix) {
  const int V = static_cast<int>(vertices.rows());
  std::vector<std::vector<int>> neighbours(V);
  for (Eigen::Index f = 0; f < faces.rows(); ++f)
    for (int c = 0; c < 3; ++c) {
      const int a = faces(f, c), b = faces(f, (c + 1) % 3);
      neighbours[a].push_back(b);
      neighbours[b].push_back(a);
    }
  std::vector<double> distance(V, std::numeric_limits<double>::infinity());
  std::vector<int> owner(V, -1);
  using Entry = std::pair<std::pair<double, int>, int>;  // ((distance, owner), vertex)
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> queue;
  for (int v = 0; v < prefix; ++v) {
    distance[v] = 0.0;
    owner[v] = v;
    queue.push({{0.0, v}, v});
  }
  while (!queue.empty()) {
    const auto [key, v] = queue.top();
    queue.pop();
    if (key.first != distance[v] || key.second != owner[v]) continue;
    for (int n : neighbours[v]) {
      const double through = distance[v] + (vertices.row(n) - vertices.row(v)).norm();
      if (through < distance[n] || (through == distance[n] && owner[v] < owner[n])) {
        distance[n] = through;
        owner[n] = owner[v];
        queue.push({{through, owner[n]}, n});
      }
    }
  }
  return owner;
}

}  // namespace

Eigen::MatrixX3i derive_low_res_faces(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces, int prefix) {
  const int V = static_cast<int>(vertices.rows());
  if (prefix < 1 || prefix > V)
    throw Error("low-resolution prefix " + std::to_string(prefix) + " outside [1, " + std::to_string(V) + "]");
  if (prefix == V) return faces;
  const std::vector<int> owner = nearest_prefix_vertex(vertices, faces, prefix);
  std::set<std::array<int, 3>> seen;
  std::vector<Eigen::Vector3i> kept;
  for (Eigen::Index f = 0; f < faces.rows(); ++f) {
    const Eigen::Vector3i corners(owner[faces(f, 0)], owner[faces(f, 1)], owner[faces(f, 2)]);
    if (corners.minCoeff() < 0 || corners[0] == corners[1] || corners[1] == corners[2] || corners[0] == corners[2])
      continue;
    std::array<int, 3> key = {corners[0], corners[1], corners[2]};
    std::sort(key.begin(), key.end());
    if (seen.insert(key).second) kept.push_back(corners);
  }
  if (kept.empty())
    throw Error("no full-resolution face spans three regions of the " + std::to_string(prefix) +
                "-vertex low-resolution prefix");
  Eigen::MatrixX3i low(static_cast<Eigen::Index>(kept.size()), 3);
  for (size_t r = 0; r < kept.size(); ++r) low.row(static_cast<Eigen::Index>(r)) = kept[r].transpose();
  return low;
}

}  // namespace varen::model
