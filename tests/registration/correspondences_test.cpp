#include <gtest/gtest.h>

#include "tube_model.h"
#include "varen/registration/correspondences.h"

namespace varen::registration {
namespace {

TEST(ClosestSurfacePoints, PointsAboveATriangleProjectOntoIt) {
  Eigen::MatrixX3d vertices(3, 3);
  vertices << 0, 0, 0, 1, 0, 0, 0, 1, 0;
  Eigen::MatrixX3i faces(1, 3);
  faces << 0, 1, 2;
  Eigen::MatrixX3d scan(2, 3);
  scan << 0.25, 0.25, 0.3,  // Above the interior.
      2.0, 0.0, -0.5;       // Beyond corner 1.
  const std::vector<SurfacePoint> closest = closest_surface_points(vertices, faces, scan);
  ASSERT_EQ(closest.size(), 2u);
  EXPECT_NEAR(closest[0].distance, 0.3, 1e-12);
  EXPECT_LT((closest[0].barycentric - Eigen::Vector3d(0.5, 0.25, 0.25)).norm(), 1e-12);
  EXPECT_NEAR(closest[1].distance, std::sqrt(1.0 + 0.25), 1e-12);
  EXPECT_LT((closest[1].barycentric - Eigen::Vector3d(0, 1, 0)).norm(), 1e-12);
}

TEST(ClosestSurfacePoints, BarycentricBlendReproducesTheClosestPoint) {
  const model::BodyModel tube = testing::make_tube_model();
  Eigen::MatrixX3d scan = tube.v_template * 1.1;  // Points just off the surface.
  const std::vector<SurfacePoint> closest = closest_surface_points(tube.v_template, tube.faces, scan);
  for (const SurfacePoint& p : closest) {
    Eigen::Vector3d blend = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) blend += p.barycentric[k] * tube.v_template.row(p.corners[k]).transpose();
    EXPECT_NEAR((scan.row(p.scan_point).transpose() - blend).norm(), p.distance, 1e-9);
  }
}

TEST(ClosestSurfacePoints, AnswersDoNotDependOnTheThreadCount) {
  const model::BodyModel tube = testing::make_tube_model(60, 40);
  // Enough points for several chunks, listed rows in a scrambled order with a repeat.
  Eigen::MatrixX3d scan(3 * tube.v_template.rows(), 3);
  scan << tube.v_template * 1.1, tube.v_template * 0.9, tube.v_template.array() + 0.003;
  std::vector<int> rows;
  for (Eigen::Index r = scan.rows() - 1; r >= 0; r -= 3) rows.push_back(static_cast<int>(r));
  rows.push_back(rows.front());
  for (const std::vector<int>& listed : {std::vector<int>{}, rows}) {
    const std::vector<SurfacePoint> one = closest_surface_points(tube.v_template, tube.faces, scan, listed, 1);
    for (int threads : {2, 3}) {
      const std::vector<SurfacePoint> many = closest_surface_points(tube.v_template, tube.faces, scan, listed, threads);
      ASSERT_EQ(many.size(), one.size());
      for (size_t i = 0; i < one.size(); ++i) {
        EXPECT_EQ(many[i].scan_point, one[i].scan_point);
        EXPECT_EQ(many[i].corners, one[i].corners);
        EXPECT_EQ(many[i].barycentric, one[i].barycentric);
        EXPECT_EQ(many[i].distance, one[i].distance);
      }
    }
    ASSERT_EQ(one.size(), listed.empty() ? static_cast<size_t>(scan.rows()) : listed.size());
    if (!listed.empty()) {
      EXPECT_EQ(one.back().scan_point, listed.back());
    }
  }
}

TEST(ScanIndex, NearestMatchesBruteForceAndFiltersDistanceAndNormals) {
  const model::BodyModel tube = testing::make_tube_model();
  const Eigen::MatrixX3d normals = vertex_normals(tube.v_template, tube.faces);
  const ScanIndex index(tube.v_template, normals);
  Eigen::MatrixX3d queries = tube.v_template.topRows(40) + 0.004 * normals.topRows(40);
  std::vector<int> rows;
  std::vector<double> distances;
  index.nearest(queries, rows, distances);
  for (Eigen::Index q = 0; q < queries.rows(); ++q) {
    Eigen::Index best;
    const double brute = (tube.v_template.rowwise() - queries.row(q)).rowwise().norm().minCoeff(&best);
    EXPECT_EQ(rows[static_cast<size_t>(q)], best);
    EXPECT_NEAR(distances[static_cast<size_t>(q)], brute, 1e-12);
  }
  std::vector<int> ids(40);
  for (int i = 0; i < 40; ++i) ids[static_cast<size_t>(i)] = i;
  NearestScanOptions options;
  options.max_distance = 0.01;
  EXPECT_EQ(index.match_vertices(ids, queries, normals.topRows(40), options).size(), 40u);
  options.max_distance = 0.003;  // Every query is 4 mm off.
  EXPECT_TRUE(index.match_vertices(ids, queries, normals.topRows(40), options).empty());
  options.max_distance = 0.01;  // Flipped normals: the far side of a thin part.
  EXPECT_TRUE(index.match_vertices(ids, queries, -normals.topRows(40), options).empty());
}

}  // namespace
}  // namespace varen::registration
