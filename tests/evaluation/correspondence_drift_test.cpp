// Correspondence drift on motions whose answer is known: a registration that moves rigidly with
// the truth does not drift; one that slides along the true surface drifts by the slide.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "varen/model/error.h"
#include "varen/tools/evaluation/correspondence_drift.h"
#include "varen/tools/geometry/midpoint_subdivision.h"

namespace {

namespace tools = varen::tools;

// A flat square of side `size` metres in z = 0, `n` x `n` cells, two triangles a cell.
void grid(int n, double size, Eigen::MatrixX3d& vertices, Eigen::MatrixX3i& faces) {
  vertices.resize((n + 1) * (n + 1), 3);
  faces.resize(2 * n * n, 3);
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) vertices.row(i * (n + 1) + j) << size * i / n, size * j / n, 0.0;
  int f = 0;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const int a = i * (n + 1) + j, b = a + 1, c = a + n + 1, d = c + 1;
      faces.row(f++) << a, c, b;
      faces.row(f++) << b, c, d;
    }
  }
}

std::vector<int> all_rows(const Eigen::MatrixX3d& m) {
  std::vector<int> ids(static_cast<size_t>(m.rows()));
  for (int v = 0; v < m.rows(); ++v) ids[static_cast<size_t>(v)] = v;
  return ids;
}

Eigen::MatrixX3d moved(const Eigen::MatrixX3d& points, const Eigen::Isometry3d& motion) {
  return (points * motion.linear().transpose()).rowwise() + motion.translation().transpose();
}

TEST(CorrespondenceDrift, RegistrationMovingRigidlyWithTheTruthDoesNotDrift) {
  // A bent true surface (a ridge), and a registration of another topology on it.
  Eigen::MatrixX3d truth;
  Eigen::MatrixX3i faces;
  grid(10, 1.0, truth, faces);
  truth.col(2) = 0.2 * (truth.col(0).array() - 0.5).abs();
  const tools::Subdivision finer = tools::subdivide_midpoints(truth, faces);
  const Eigen::MatrixX3d registered = finer.vertices;
  const tools::SurfaceAnchors anchors = tools::locate_on_surface(registered, all_rows(registered), truth, faces);
  for (double t : {0.0, 0.5, 1.0}) {
    const Eigen::Isometry3d motion = Eigen::Translation3d(0.3 * t, -0.2 * t, 0.1 * t) *
                                     Eigen::AngleAxisd(0.7 * t, Eigen::Vector3d(1, 2, 3).normalized());
    const varen::registration::DistanceStats drift =
        tools::correspondence_drift(anchors, moved(truth, motion), moved(registered, motion));
    EXPECT_LT(drift.max, 1e-9) << "t = " << t;
    EXPECT_EQ(drift.count, registered.rows());
  }
}

TEST(CorrespondenceDrift, RegistrationSlidingAlongTheSurfaceDriftsByTheSlide) {
  Eigen::MatrixX3d truth, registered;
  Eigen::MatrixX3i faces, registered_faces;
  grid(20, 1.0, truth, faces);
  // A coarser registration inside the square, so that a slide keeps it on the true surface.
  grid(6, 0.6, registered, registered_faces);
  registered.col(0).array() += 0.2;
  registered.col(1).array() += 0.2;
  const tools::SurfaceAnchors anchors = tools::locate_on_surface(registered, all_rows(registered), truth, faces);
  // The truth moves rigidly; the registration follows it and slides 7 mm along its x axis.
  const Eigen::Isometry3d motion =
      Eigen::Translation3d(0.05, 0.0, 0.02) * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ());
  Eigen::MatrixX3d slid = registered;
  slid.col(0).array() += 0.007;
  const varen::registration::DistanceStats drift =
      tools::correspondence_drift(anchors, moved(truth, motion), moved(slid, motion));
  EXPECT_NEAR(drift.median, 7.0, 1e-6);
  EXPECT_NEAR(drift.p95, 7.0, 1e-6);
  EXPECT_NEAR(drift.max, 7.0, 1e-6);
}

TEST(CorrespondenceDrift, TrueMeshOfAnotherVertexCountIsAnError) {
  Eigen::MatrixX3d truth;
  Eigen::MatrixX3i faces;
  grid(4, 1.0, truth, faces);
  const tools::SurfaceAnchors anchors = tools::locate_on_surface(truth, all_rows(truth), truth, faces);
  Eigen::MatrixX3d other;
  Eigen::MatrixX3i other_faces;
  grid(5, 1.0, other, other_faces);
  EXPECT_THROW(tools::correspondence_drift(anchors, other, truth), varen::Error);
}

}  // namespace
