// The capture simulator against analytic geometry: a horse of capsules, a tilted floor, a
// handler of capsules with a lead rope.

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <deque>

#include "simulator/synth_test_horse.h"
#include "varen/tools/simulator/capture_layout.h"

namespace varen::tools {
namespace {

using testing::CapsuleHorse;
using testing::make_capsule_horse;

constexpr double kRangeSigma = 0.0015;
constexpr double kFloorSigma = 0.001;
// Six sigma: over the ~10^5 points of a frame the chance of one honest point beyond it is ~1e-4.
constexpr double kSixSigma = 6 * kRangeSigma;
// Tessellation: the capsule meshes lie inside the analytic capsules by up to ~1.4 mm.
constexpr double kChord = 0.0015;

CaptureOptions small_rig_options(std::uint64_t seed) {
  CaptureOptions options;
  options.rig.image_width = 240;
  options.rig.image_height = 180;
  options.seed = seed;
  options.threads = 2;
  // A floor tilted by 2 degrees against the rig.
  options.floor.normal =
      (Eigen::AngleAxisd(2.0 * M_PI / 180.0, Eigen::Vector3d(0.6, 0.0, 0.8)) * Eigen::Vector3d::UnitY());
  return options;
}

struct Captured {
  CapsuleHorse horse = make_capsule_horse();
  CaptureLayout layout;
  ScanCapture scan;
};

const Captured& default_capture() {
  static const Captured captured = [] {
    Captured c;
    const HorseAnchors anchors = find_horse_anchors(c.horse.mesh, Eigen::Vector3d::UnitY(), &c.horse.parts);
    c.layout = plan_capture(c.horse.mesh, anchors, small_rig_options(11));
    c.scan = capture_frame(c.horse.mesh, c.layout, 0);
    return c;
  }();
  return captured;
}

Eigen::Vector3d point(const ScanCapture& scan, Eigen::Index i) { return scan.points.row(i).transpose(); }

bool has_label(const ScanCapture& scan, Eigen::Index i, PointLabel label) {
  return scan.labels[i] == static_cast<std::uint8_t>(label);
}

double distance_to_polyline(const std::vector<Eigen::Vector3d>& line, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k + 1 < line.size(); ++k) {
    best = std::min(best, Capsule{line[k], line[k + 1], 0.0}.signed_distance(p));
  }
  return best;
}

TEST(SynthCapture, HorsePointsLieOnTheVisibleSurfaceWithinNoise) {
  const Captured& c = default_capture();
  int horse_points = 0;
  for (Eigen::Index i = 0; i < c.scan.size(); ++i) {
    if (!has_label(c.scan, i, PointLabel::Horse)) continue;
    ++horse_points;
    // Inside the union (a capsule's hidden part) would be strongly negative.
    ASSERT_NEAR(c.horse.signed_distance(point(c.scan, i)), 0.0, kSixSigma + kChord) << "point " << i;
  }
  EXPECT_GT(horse_points, 10000);
}

TEST(SynthCapture, NoPointComesFromASurfaceInsideTheHorse) {
  const Captured& c = default_capture();
  for (Eigen::Index i = 0; i < c.scan.size(); ++i) {
    if (has_label(c.scan, i, PointLabel::Outlier)) continue;
    ASSERT_GT(c.horse.organ.signed_distance(point(c.scan, i)), 0.05) << "point " << i << " sees the hidden organ";
  }
}

TEST(SynthCapture, EveryPointCarriesTheLabelOfTheSurfaceItLiesOn) {
  const Captured& c = default_capture();
  ASSERT_TRUE(c.layout.handler && c.layout.floor);
  const Handler& handler = *c.layout.handler;
  const std::vector<Eigen::Vector3d> rope =
      rope_polyline(handler, c.horse.mesh, vertex_normals(c.horse.mesh), c.layout.up);
  std::array<int, kNumPointLabels> counts{};
  for (Eigen::Index i = 0; i < c.scan.size(); ++i) {
    const Eigen::Vector3d p = point(c.scan, i);
    const auto label = static_cast<PointLabel>(c.scan.labels[i]);
    ++counts[static_cast<int>(label)];
    switch (label) {
      case PointLabel::Horse:
        ASSERT_NEAR(c.horse.signed_distance(p), 0.0, kSixSigma + kChord);
        break;
      case PointLabel::Floor:
        ASSERT_NEAR(c.layout.floor->height(p), 0.0, 6 * kFloorSigma);
        break;
      case PointLabel::Handler: {
        double d = std::numeric_limits<double>::infinity();
        for (const Capsule& capsule : handler.body) d = std::min(d, capsule.signed_distance(p));
        // Handler capsules use 20 segments: chord error up to 1.5% of a 0.14 m radius.
        ASSERT_NEAR(d, 0.0, kSixSigma + 0.0025);
        break;
      }
      case PointLabel::Rope:
        // The tube has 8 sides: its flats lie 0.8 mm inside the 1 cm radius.
        ASSERT_NEAR(distance_to_polyline(rope, p), handler.rope_radius, kSixSigma + 0.001);
        break;
      case PointLabel::Outlier:
        break;
    }
  }
  for (int label = 0; label < kNumPointLabels; ++label)
    EXPECT_GT(counts[label], 0) << point_label_name(PointLabel(label));
  // Outliers: binomial with p = 0.3%, so within 5 standard deviations of the mean.
  const double n = static_cast<double>(c.scan.size()), mean = 0.003 * n, sd = std::sqrt(n * 0.003 * 0.997);
  EXPECT_NEAR(counts[static_cast<int>(PointLabel::Outlier)], mean, 5 * sd);
}

TEST(SynthCapture, FloorPointsFitTheTiltedPlaneTheHorseStandsOn) {
  const Captured& c = default_capture();
  const FloorPatch& floor = *c.layout.floor;
  const double tilt = std::acos(std::clamp(floor.normal.dot(Eigen::Vector3d::UnitY()), -1.0, 1.0)) * 180.0 / M_PI;
  EXPECT_NEAR(tilt, 2.0, 1e-9);
  // The horse rests on the plane: its lowest vertex touches it, none is below.
  EXPECT_NEAR((c.horse.mesh.vertices * floor.normal).minCoeff() - floor.normal.dot(floor.center), 0.0, 1e-9);
  // A least-squares plane through the floor points recovers the normal: the residual of each point
  // is its range noise projected on the normal (sigma 1 mm at most).
  std::vector<Eigen::Vector3d> points;
  for (Eigen::Index i = 0; i < c.scan.size(); ++i) {
    if (has_label(c.scan, i, PointLabel::Floor)) points.push_back(point(c.scan, i));
  }
  ASSERT_GT(points.size(), 1000u);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const auto& p : points) scatter += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(scatter);
  const Eigen::Vector3d fitted = solver.eigenvectors().col(0);
  EXPECT_GT(std::abs(fitted.dot(floor.normal)), std::cos(0.05 * M_PI / 180.0));
  const double rms = std::sqrt(solver.eigenvalues()(0) / static_cast<double>(points.size()));
  EXPECT_LT(rms, kFloorSigma);
  EXPECT_GT(rms, 0.3 * kFloorSigma);
}

TEST(SynthCapture, HandlerStandsBesideTheHorseWithinTheConfiguredDistance) {
  const Captured& c = default_capture();
  const Handler& handler = *c.layout.handler;
  EXPECT_GE(handler.height, 1.6);
  EXPECT_LE(handler.height, 1.9);
  // The handler's axis is 0.5 to 1.0 m (plus any steps back for clearance) out from the part's side.
  const double lateral = std::abs(handler.feet.z());
  EXPECT_GT(lateral, 0.5);
  EXPECT_LT(lateral, 1.0 + 0.32 + 0.5);
  for (const Capsule& capsule : handler.body) {
    for (Eigen::Index v = 0; v < c.horse.mesh.vertices.rows(); ++v) {
      ASSERT_GT(capsule.signed_distance(c.horse.mesh.vertices.row(v).transpose()), 0.04);
    }
  }
}

double handler_clearance(const Handler& handler, const Eigen::MatrixX3d& vertices) {
  double smallest = std::numeric_limits<double>::infinity();
  for (const Capsule& capsule : handler.body) {
    for (Eigen::Index v = 0; v < vertices.rows(); ++v) {
      smallest = std::min(smallest, capsule.signed_distance(vertices.row(v).transpose()));
    }
  }
  return smallest;
}

// The handler stands still through a sequence: a later frame in which the horse has moved
// towards where it would stand for the first frame pushes it further out.
TEST(SynthCapture, HandlerClearsTheHorseInEveryFrameOfTheSequence) {
  const Captured& c = default_capture();
  const HorseAnchors anchors = find_horse_anchors(c.horse.mesh, Eigen::Vector3d::UnitY(), &c.horse.parts);
  model::TriangleMesh moved = c.horse.mesh;
  moved.vertices.col(2).array() += 0.8 * c.layout.handler->feet.z();
  ASSERT_LT(handler_clearance(*c.layout.handler, moved.vertices), 0.0);

  const CaptureLayout layout =
      plan_capture(c.horse.mesh, anchors, small_rig_options(11), {c.horse.mesh, moved, c.horse.mesh});
  const Handler& handler = *layout.handler;
  EXPECT_EQ(handler.side, c.layout.handler->side);
  EXPECT_EQ(handler.stands_at, c.layout.handler->stands_at);
  EXPECT_GT(std::abs(handler.feet.z()), std::abs(c.layout.handler->feet.z()));
  EXPECT_GE(handler_clearance(handler, c.horse.mesh.vertices), 0.05);
  EXPECT_GE(handler_clearance(handler, moved.vertices), 0.05);
}

// Rope points chain from the handler's hand to the horse's head: the cluster bridge cleaning must cut.
TEST(SynthCapture, RopePointsConnectHandlerAndHorse) {
  CapsuleHorse horse = make_capsule_horse();
  CaptureOptions options = small_rig_options(5);
  options.rig.image_width = 480;
  options.rig.image_height = 360;
  options.rig.overhead_pods = 0;
  const HorseAnchors anchors = find_horse_anchors(horse.mesh, Eigen::Vector3d::UnitY(), &horse.parts);
  const CaptureLayout layout = plan_capture(horse.mesh, anchors, options);
  const ScanCapture scan = capture_frame(horse.mesh, layout, 0);
  // Handler points near the hand and horse points near the tied vertex: the rope can only touch those.
  const Eigen::Vector3d hand = layout.handler->hand;
  const Eigen::Vector3d tied = horse.mesh.vertices.row(layout.handler->rope_vertex).transpose();
  std::vector<Eigen::Vector3d> rope, handler, body;
  for (Eigen::Index i = 0; i < scan.size(); ++i) {
    const Eigen::Vector3d p = point(scan, i);
    if (has_label(scan, i, PointLabel::Rope)) rope.push_back(p);
    if (has_label(scan, i, PointLabel::Handler) && (p - hand).norm() < 0.3) handler.push_back(p);
    if (has_label(scan, i, PointLabel::Horse) && (p - tied).norm() < 0.3) body.push_back(p);
  }
  ASSERT_GT(rope.size(), 50u);
  // Single linkage at 2.5 cm (a few point spacings at 2-3 m from the pods).
  constexpr double kLink = 0.025;
  auto near_any = [&](const Eigen::Vector3d& p, const std::vector<Eigen::Vector3d>& set) {
    return std::any_of(set.begin(), set.end(), [&](const Eigen::Vector3d& q) { return (p - q).norm() < kLink; });
  };
  std::vector<bool> reached(rope.size(), false);
  std::deque<std::size_t> queue;
  for (std::size_t i = 0; i < rope.size(); ++i) {
    if (near_any(rope[i], handler)) {
      reached[i] = true;
      queue.push_back(i);
    }
  }
  ASSERT_FALSE(queue.empty()) << "no rope point touches the handler";
  bool touches_horse = false;
  while (!queue.empty() && !touches_horse) {
    const std::size_t i = queue.front();
    queue.pop_front();
    touches_horse = near_any(rope[i], body);
    for (std::size_t j = 0; j < rope.size(); ++j) {
      if (!reached[j] && (rope[i] - rope[j]).norm() < kLink) {
        reached[j] = true;
        queue.push_back(j);
      }
    }
  }
  EXPECT_TRUE(touches_horse) << "the rope's points do not reach the horse from the handler";
}

TEST(SynthCapture, RemovedHeadLeavesNoHeadPoints) {
  CapsuleHorse horse = make_capsule_horse();
  CaptureOptions options = small_rig_options(3);
  options.handler_enabled = false;
  const HorseAnchors anchors = find_horse_anchors(horse.mesh, Eigen::Vector3d::UnitY(), &horse.parts);
  auto head_points = [&](const ScanCapture& scan) {
    int count = 0;
    for (Eigen::Index i = 0; i < scan.size(); ++i) {
      if (!has_label(scan, i, PointLabel::Horse)) continue;
      const Eigen::Vector3d p = point(scan, i);
      double others = std::numeric_limits<double>::infinity();
      for (const auto& [name, capsule] : horse.capsules) {
        if (name != "Head") others = std::min(others, std::abs(capsule.signed_distance(p)));
      }
      // On the head and on no other part within noise.
      if (std::abs(horse.capsules.at("Head").signed_distance(p)) < kSixSigma + kChord && others > 0.02) ++count;
    }
    return count;
  };
  const ScanCapture whole = capture_frame(horse.mesh, plan_capture(horse.mesh, anchors, options), 0);
  EXPECT_GT(head_points(whole), 500);
  options.removed_vertices = horse.parts.at("Head");
  const CaptureLayout layout = plan_capture(horse.mesh, anchors, options);
  const ScanCapture headless = capture_frame(horse.mesh, layout, 0);
  EXPECT_EQ(head_points(headless), 0);
  EXPECT_GT(headless.dropped_holes, 0);
}

TEST(SynthCapture, HolesRemoveThePointsInsideThem) {
  CapsuleHorse horse = make_capsule_horse();
  CaptureOptions options = small_rig_options(9);
  options.holes.count = 4;
  options.holes.min_radius = options.holes.max_radius = 0.08;
  const HorseAnchors anchors = find_horse_anchors(horse.mesh, Eigen::Vector3d::UnitY(), &horse.parts);
  const CaptureLayout layout = plan_capture(horse.mesh, anchors, options);
  ASSERT_EQ(layout.holes.size(), 4u);
  const ScanCapture scan = capture_frame(horse.mesh, layout, 0);
  for (Eigen::Index i = 0; i < scan.size(); ++i) {
    if (!has_label(scan, i, PointLabel::Horse)) continue;
    for (const auto& [vertex, radius] : layout.holes) {
      // Noise can carry a point just across the hole's boundary.
      ASSERT_GT((point(scan, i) - horse.mesh.vertices.row(vertex).transpose()).norm(), radius - kSixSigma);
    }
  }
}

TEST(SynthCapture, SameSeedGivesTheSameScanWhateverTheThreadCount) {
  CapsuleHorse horse = make_capsule_horse();
  const HorseAnchors anchors = find_horse_anchors(horse.mesh, Eigen::Vector3d::UnitY(), &horse.parts);
  CaptureOptions options = small_rig_options(21);
  options.rig.image_width = 160;
  options.rig.image_height = 120;
  options.threads = 1;
  const ScanCapture one = capture_frame(horse.mesh, plan_capture(horse.mesh, anchors, options), 0);
  options.threads = 2;
  const ScanCapture two = capture_frame(horse.mesh, plan_capture(horse.mesh, anchors, options), 0);
  ASSERT_EQ(one.size(), two.size());
  EXPECT_TRUE(one.points == two.points);
  EXPECT_TRUE(one.labels == two.labels);
  options.seed = 22;
  const ScanCapture other = capture_frame(horse.mesh, plan_capture(horse.mesh, anchors, options), 0);
  EXPECT_FALSE(other.size() == one.size() && other.points == one.points);
}

TEST(SynthCapture, RandomFloorTiltStaysWithinItsBound) {
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    const Eigen::Matrix3d tilt = random_floor_tilt(2.0, seed);
    const double angle = Eigen::AngleAxisd(tilt).angle() * 180.0 / M_PI;
    EXPECT_LE(angle, 2.0);
    EXPECT_NEAR((tilt * Eigen::Vector3d::UnitY()).y(), std::cos(angle * M_PI / 180.0), 1e-12);  // Horizontal axis.
  }
}

TEST(SynthCapture, PointsPerFrameScalesTheRayGrid) {
  CapsuleHorse horse = make_capsule_horse();
  const HorseAnchors anchors = find_horse_anchors(horse.mesh, Eigen::Vector3d::UnitY(), &horse.parts);
  CaptureOptions options = small_rig_options(4);
  options.points_per_frame = 30000;
  const CaptureLayout layout = plan_capture(horse.mesh, anchors, options);
  const ScanCapture scan = capture_frame(horse.mesh, layout, 0);
  // The pilot's count predicts the full grid's to within the sampling error of a 4x coarser grid.
  EXPECT_NEAR(static_cast<double>(scan.size()), 30000.0, 0.1 * 30000.0);
  EXPECT_LT(layout.pods[0].width, 640);
}

}  // namespace
}  // namespace varen::tools
