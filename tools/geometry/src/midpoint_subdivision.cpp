#include "varen/tools/geometry/midpoint_subdivision.h"

#include <algorithm>
#include <unordered_map>

namespace varen::tools {

Subdivision subdivide_midpoints(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces) {
  const Eigen::Index V = vertices.rows();
  std::unordered_map<long long, int> edge_index;
  std::vector<Eigen::Vector2i> endpoints;
  auto midpoint = [&](int a, int b) {
    const long long key = static_cast<long long>(std::min(a, b)) * V + std::max(a, b);
    auto [it, inserted] = edge_index.emplace(key, static_cast<int>(V + endpoints.size()));
    if (inserted) endpoints.emplace_back(a, b);
    return it->second;
  };
  Subdivision result;
  result.faces.resize(4 * faces.rows(), 3);
  for (Eigen::Index f = 0; f < faces.rows(); ++f) {
    const int a = faces(f, 0), b = faces(f, 1), c = faces(f, 2);
    const int ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
    result.faces.row(4 * f + 0) << a, ab, ca;
    result.faces.row(4 * f + 1) << ab, b, bc;
    result.faces.row(4 * f + 2) << ca, bc, c;
    result.faces.row(4 * f + 3) << ab, bc, ca;
  }
  result.vertices.resize(V + static_cast<Eigen::Index>(endpoints.size()), 3);
  result.vertices.topRows(V) = vertices;
  result.edge_endpoints.resize(static_cast<Eigen::Index>(endpoints.size()), 2);
  for (size_t e = 0; e < endpoints.size(); ++e) {
    result.edge_endpoints.row(e) = endpoints[e].transpose();
    result.vertices.row(V + e) = 0.5 * (vertices.row(endpoints[e].x()) + vertices.row(endpoints[e].y()));
  }
  return result;
}

}  // namespace varen::tools
