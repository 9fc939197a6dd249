#include "varen/registration/correspondences.h"

#include <Eigen/Geometry>
#include <flann/flann.hpp>

#include <cmath>

#include "varen/model/error.h"
#include "varen/model/parallel_for.h"
#include "varen/model/spatial/triangle_tree.h"

namespace varen::registration {
namespace {

// Barycentric coordinates of `p` (a point of triangle abc) with respect to a, b, c.
Eigen::Vector3d barycentric_of(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                               const Eigen::Vector3d& c) {
  const Eigen::Vector3d e0 = b - a, e1 = c - a, d = p - a;
  const double d00 = e0.dot(e0), d01 = e0.dot(e1), d11 = e1.dot(e1);
  const double d20 = d.dot(e0), d21 = d.dot(e1);
  const double denominator = d00 * d11 - d01 * d01;
  if (!(denominator > 0.0)) return Eigen::Vector3d(1.0, 0.0, 0.0);  // Degenerate face: its first corner.
  const double v = (d11 * d20 - d01 * d21) / denominator;
  const double w = (d00 * d21 - d01 * d20) / denominator;
  Eigen::Vector3d weights(1.0 - v - w, v, w);
  // The closest point lies on the closed triangle; clamp round-off outside it.
  weights = weights.cwiseMax(0.0);
  return weights / weights.sum();
}

}  // namespace

std::vector<SurfacePoint> closest_surface_points(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces,
                                                 const Eigen::MatrixX3d& scan, const std::vector<int>& scan_rows,
                                                 int threads) {
  if (faces.rows() == 0) throw Error("closest_surface_points: the mesh has no faces");
  const model::TriangleTree tree(vertices, faces);

  const Eigen::Index count = scan_rows.empty() ? scan.rows() : static_cast<Eigen::Index>(scan_rows.size());
  std::vector<SurfacePoint> result(static_cast<size_t>(count));
  model::parallel_for(
      count, threads,
      [&](long long i) {
        const int row = scan_rows.empty() ? static_cast<int>(i) : scan_rows[static_cast<size_t>(i)];
        const auto [p, face] = tree.closest_point(scan.row(row).transpose());
        SurfacePoint& out = result[static_cast<size_t>(i)];
        out.scan_point = row;
        out.corners = faces.row(face).transpose();
        out.barycentric =
            barycentric_of(p, vertices.row(out.corners[0]).transpose(), vertices.row(out.corners[1]).transpose(),
                           vertices.row(out.corners[2]).transpose());
        out.distance = (scan.row(row).transpose() - p).norm();
      },
      1000);
  return result;
}

Eigen::MatrixX3d vertex_normals(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces) {
  Eigen::MatrixX3d normals = Eigen::MatrixX3d::Zero(vertices.rows(), 3);
  for (Eigen::Index f = 0; f < faces.rows(); ++f) {
    const Eigen::Vector3d a = vertices.row(faces(f, 0)), b = vertices.row(faces(f, 1)), c = vertices.row(faces(f, 2));
    const Eigen::RowVector3d area_normal = (b - a).cross(c - a).transpose();  // Length = twice the area.
    for (int k = 0; k < 3; ++k) normals.row(faces(f, k)) += area_normal;
  }
  for (Eigen::Index v = 0; v < normals.rows(); ++v) {
    const double length = normals.row(v).norm();
    if (length > 0.0) normals.row(v) /= length;
  }
  return normals;
}

struct ScanIndex::Tree {
  std::vector<double> storage;  // Row-major copy FLANN indexes into.
  flann::Matrix<double> dataset;
  flann::Index<flann::L2_Simple<double>> index;
  explicit Tree(const Eigen::MatrixX3d& points)
      : storage(static_cast<size_t>(points.size())),
        dataset(storage.data(), static_cast<size_t>(points.rows()), 3),
        index(flann::KDTreeSingleIndexParams(15)) {
    for (Eigen::Index r = 0; r < points.rows(); ++r)
      for (int c = 0; c < 3; ++c) storage[static_cast<size_t>(3 * r + c)] = points(r, c);
    index.buildIndex(dataset);
  }
};

ScanIndex::ScanIndex(const Eigen::MatrixX3d& points, const Eigen::MatrixX3d& normals)
    : points_(points), normals_(normals) {
  if (points.rows() == 0) throw Error("ScanIndex: the scan has no points");
  tree_ = std::make_unique<Tree>(points_);
}

ScanIndex::~ScanIndex() = default;

void ScanIndex::nearest(const Eigen::MatrixX3d& queries, std::vector<int>& rows, std::vector<double>& distances) const {
  const size_t n = static_cast<size_t>(queries.rows());
  std::vector<double> query_storage(3 * n);
  for (size_t r = 0; r < n; ++r)
    for (int c = 0; c < 3; ++c)
      query_storage[3 * r + static_cast<size_t>(c)] = queries(static_cast<Eigen::Index>(r), c);
  std::vector<size_t> indices(n);
  std::vector<double> squared(n);
  flann::Matrix<double> query_matrix(query_storage.data(), n, 3);
  flann::Matrix<size_t> index_matrix(indices.data(), n, 1);
  flann::Matrix<double> distance_matrix(squared.data(), n, 1);
  flann::SearchParams params;
  params.checks = flann::FLANN_CHECKS_UNLIMITED;  // Exact search: the single k-d tree is exact then.
  tree_->index.knnSearch(query_matrix, index_matrix, distance_matrix, 1, params);
  rows.resize(n);
  distances.resize(n);
  for (size_t r = 0; r < n; ++r) {
    rows[r] = static_cast<int>(indices[r]);
    distances[r] = std::sqrt(squared[r]);
  }
}

std::vector<VertexMatch> ScanIndex::match_vertices(const std::vector<int>& vertex_ids,
                                                   const Eigen::MatrixX3d& positions, const Eigen::MatrixX3d& normals,
                                                   const NearestScanOptions& options) const {
  std::vector<int> rows;
  std::vector<double> distances;
  nearest(positions, rows, distances);
  const bool check_normals = has_normals() && normals.rows() == positions.rows();
  const double min_cosine = std::cos(options.max_normal_angle_deg * M_PI / 180.0);
  std::vector<VertexMatch> matches;
  matches.reserve(rows.size());
  for (size_t r = 0; r < rows.size(); ++r) {
    if (distances[r] > options.max_distance) continue;
    const Eigen::Index i = static_cast<Eigen::Index>(r);
    if (check_normals && normals.row(i).dot(normals_.row(rows[r])) < min_cosine) continue;
    matches.push_back({vertex_ids[r], rows[r], distances[r]});
  }
  return matches;
}

}  // namespace varen::registration
