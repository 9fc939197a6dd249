#pragma once
// Correspondences between a scan and the posed model surface (paper section 3.1).
//
//  - scan-to-mesh: each scan point to its closest point on the posed triangles (model::TriangleTree,
//    rebuilt for every new pose). The closest point is kept as a face and barycentric
//    coordinates, so the residual stays differentiable in the vertex positions;
//  - mesh-to-scan: each model vertex to its nearest scan point (FLANN k-d tree over the scan,
//    built once per scan), dropped when farther than a cut-off or when the normals disagree, so
//    holes and missing ears in the scan do not pull the model.
// Units are metres; all points are in one frame (the scan's).

#include <Eigen/Core>
#include <memory>
#include <vector>

namespace varen::registration {

// A scan point attached to a point of the posed surface.
struct SurfacePoint {
  int scan_point = 0;           // Row of the scan point.
  Eigen::Vector3i corners;      // The face's three vertex ids (into the mesh's numbering).
  Eigen::Vector3d barycentric;  // Weights of `corners`, summing to one.
  double distance = 0.0;        // |scan point - closest surface point| (metres).
};

// Closest points on the triangle mesh (vertices V x 3, faces F x 3) for the scan rows listed in
// `scan_rows` (all rows when empty), in that order. One tree, queried on `threads` threads
// (model::resolve_threads; 0 = every core); the answers do not depend on the thread count.
// Throws varen::Error when the mesh has no faces.
std::vector<SurfacePoint> closest_surface_points(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces,
                                                 const Eigen::MatrixX3d& scan, const std::vector<int>& scan_rows = {},
                                                 int threads = 1);

// Area-weighted per-vertex unit normals of a triangle mesh (right-hand rule on the face order);
// vertices without faces get a zero normal.
Eigen::MatrixX3d vertex_normals(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces);

struct NearestScanOptions {
  // Vertices whose nearest scan point is farther than this are skipped (metres). Default 5 cm:
  // farther than the model's initial misfit after rigid alignment, closer than a missing leg.
  double max_distance = 0.05;
  // When both the vertex and the scan point have normals, pairs whose normals make a larger angle
  // are skipped (degrees). 60 keeps the far side of thin parts (ears, tail) from matching.
  double max_normal_angle_deg = 60.0;
};

// A model vertex attached to its nearest scan point.
struct VertexMatch {
  int vertex = 0;       // Model vertex id (the caller's numbering).
  int scan_point = 0;   // Row of the nearest scan point.
  double distance = 0;  // Metres.
};

// A k-d tree over the scan points, built once per scan and queried for every pose.
class ScanIndex {
 public:
  // `points`: N x 3 scan points (copied); `normals`: N x 3 or 0 rows. Throws varen::Error when empty.
  ScanIndex(const Eigen::MatrixX3d& points, const Eigen::MatrixX3d& normals);
  ~ScanIndex();
  ScanIndex(const ScanIndex&) = delete;
  ScanIndex& operator=(const ScanIndex&) = delete;

  // Nearest scan point of each query point (rows of `queries`), with its distance (metres).
  void nearest(const Eigen::MatrixX3d& queries, std::vector<int>& rows, std::vector<double>& distances) const;

  // Matches for vertices `vertex_ids` at `positions` (row r is vertex_ids[r]) with unit
  // `normals` (same rows, or 0 rows to skip the normal check), filtered by `options`.
  std::vector<VertexMatch> match_vertices(const std::vector<int>& vertex_ids, const Eigen::MatrixX3d& positions,
                                          const Eigen::MatrixX3d& normals, const NearestScanOptions& options) const;

  const Eigen::MatrixX3d& points() const { return points_; }
  const Eigen::MatrixX3d& normals() const { return normals_; }
  bool has_normals() const { return normals_.rows() == points_.rows(); }

 private:
  struct Tree;
  Eigen::MatrixX3d points_;
  Eigen::MatrixX3d normals_;
  std::unique_ptr<Tree> tree_;
};

}  // namespace varen::registration
