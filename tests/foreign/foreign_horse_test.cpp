// The foreign horse: its own closed topology, finite poses, determinism, landmarks on the anatomy.

#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>
#include <map>
#include <set>

#include "foreign/foreign_horse_fixture.h"
#include "support/default_horse.h"
#include "varen/model/io/atomic_file.h"
#include "varen/model/io/mesh_io.h"
#include "varen/tools/foreign/gait.h"
#include "varen/tools/foreign/landmarks.h"

namespace varen::tools {
namespace {

using testing::small_foreign_horse;

std::vector<int> vertices_of(const ForeignHorse& horse, const std::string& prefix) {
  std::vector<int> out;
  for (size_t v = 0; v < horse.dominant_bone.size(); ++v) {
    if (horse.skeleton.bones[static_cast<size_t>(horse.dominant_bone[v])].name.rfind(prefix, 0) == 0) {
      out.push_back(static_cast<int>(v));
    }
  }
  return out;
}

TEST(ForeignHorse, IsAClosedGenusZeroManifoldOfItsOwnVertexCount) {
  const ForeignHorse& horse = small_foreign_horse();
  const model::TriangleMesh& mesh = horse.rest;
  std::map<std::pair<int, int>, int> directed;
  for (Eigen::Index f = 0; f < mesh.faces.rows(); ++f) {
    for (int k = 0; k < 3; ++k) directed[{mesh.faces(f, k), mesh.faces(f, (k + 1) % 3)}] += 1;
  }
  // Closed and consistently oriented: every directed edge once, its reverse once.
  for (const auto& [edge, count] : directed) {
    ASSERT_EQ(count, 1) << edge.first << "-" << edge.second;
    ASSERT_EQ(directed.count({edge.second, edge.first}), 1u) << edge.first << "-" << edge.second;
  }
  const long long v = mesh.vertices.rows(), e = static_cast<long long>(directed.size()) / 2, f = mesh.faces.rows();
  EXPECT_EQ(v - e + f, 2);
  EXPECT_NEAR(static_cast<double>(v), 1500.0, 150.0);
  const model::BodyModel& model = testing::built_default_horse();
  EXPECT_NE(v, model.num_vertices());
  EXPECT_EQ(horse.weights.rows(), v);
  EXPECT_EQ(horse.weights.cols(), horse.skeleton.size());
}

TEST(ForeignHorse, StandsOnTheGroundAtItsWithersHeightFacingPlusX) {
  const ForeignHorse& horse = small_foreign_horse();
  const Eigen::MatrixX3d& v = horse.rest.vertices;
  EXPECT_NEAR(v.col(1).minCoeff(), 0.0, 0.003);
  const ForeignTrunk trunk = foreign_trunk(horse.anatomy);
  double withers_top = 0.0;
  for (Eigen::Index i = 0; i < v.rows(); ++i) {
    if (std::abs(v(i, 0) - 0.35 * trunk.half_length) < 0.1 * trunk.half_length)
      withers_top = std::max(withers_top, v(i, 1));
  }
  EXPECT_NEAR(withers_top, horse.anatomy.withers_height, 0.03);
  EXPECT_GE(horse.anatomy.withers_height, 1.3);
  EXPECT_LE(horse.anatomy.withers_height, 1.65);
  const Eigen::Vector3d nose = v.row(horse.landmarks.at("nose"));
  const Eigen::Vector3d tail = v.row(horse.landmarks.at("tail_tip"));
  EXPECT_GT(nose.x(), trunk.half_length);
  EXPECT_LT(tail.x(), -trunk.half_length);
  EXPECT_LT(v.row(horse.landmarks.at("leye")).z(), 0.0);
  EXPECT_GT(v.row(horse.landmarks.at("reye")).z(), 0.0);
  EXPECT_LT(v.row(horse.landmarks.at("lfront_foot_tip")).z(), 0.0);
}

TEST(ForeignHorse, PosedFramesKeepTheTopologyAndStayFinite) {
  const ForeignHorse& horse = small_foreign_horse();
  const ForeignGaitLibrary gaits = read_foreign_gaits(default_foreign_gaits_path());
  for (const auto& [name, gait] : gaits) {
    for (double phase : {0.0, 0.3, 0.7}) {
      const model::TriangleMesh posed = pose_foreign_horse(horse, foreign_gait_pose(gait, horse.skeleton, phase));
      ASSERT_EQ(posed.vertices.rows(), horse.rest.vertices.rows()) << name;
      EXPECT_EQ(posed.faces, horse.rest.faces) << name;
      EXPECT_TRUE(posed.vertices.allFinite()) << name << " at " << phase;
    }
  }
  // A limb swing moves the hoof, and only the limb: the far side of the body stays put.
  Eigen::MatrixX3d swing = Eigen::MatrixX3d::Zero(horse.skeleton.size(), 3);
  swing(horse.skeleton.index("fore_left_arm"), 2) = 0.5;
  const model::TriangleMesh posed = pose_foreign_horse(horse, swing);
  const int toe = horse.landmarks.at("lfront_foot_tip"), tail = horse.landmarks.at("tail_tip");
  EXPECT_GT((posed.vertices.row(toe) - horse.rest.vertices.row(toe)).norm(), 0.2);
  EXPECT_LT((posed.vertices.row(tail) - horse.rest.vertices.row(tail)).norm(), 1e-9);
}

TEST(ForeignHorse, SameSeedSameBytesOtherSeedsOtherAnatomy) {
  const ForeignHorse again =
      build_foreign_horse(testing::foreign_anatomy_of_seed(3), testing::small_foreign_horse_options());
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("varen-foreign-" + std::to_string(::getpid()))).string();
  std::filesystem::create_directories(dir);
  model::write_mesh_ply(dir + "/a.ply", small_foreign_horse().rest);
  model::write_mesh_ply(dir + "/b.ply", again.rest);
  EXPECT_EQ(read_file(dir + "/a.ply"), read_file(dir + "/b.ply"));
  std::filesystem::remove_all(dir);
  EXPECT_EQ(anatomy_to_json(testing::foreign_anatomy_of_seed(3)), anatomy_to_json(small_foreign_horse().anatomy));
  std::set<std::string> anatomies, tails;
  for (std::uint64_t seed = 0; seed < 12; ++seed) {
    const ForeignAnatomy anatomy = testing::foreign_anatomy_of_seed(seed);
    anatomies.insert(anatomy_to_json(anatomy).dump());
    tails.insert(tail_carriage_name(anatomy.tail));
  }
  EXPECT_EQ(anatomies.size(), 12u);
  EXPECT_EQ(tails.size(), 3u);  // Hanging, raised and streaming all occur.
}

TEST(ForeignHorse, LandmarksLandOnTheNamedAnatomy) {
  const ForeignHorse& horse = small_foreign_horse();
  const Eigen::MatrixX3d& v = horse.rest.vertices;
  for (const std::string& name : foreign_landmark_names()) EXPECT_EQ(horse.landmarks.count(name), 1u) << name;
  // Hoof tips: at the lowest points of their legs, at the front of the sole.
  for (const auto& [landmark, leg] : std::map<std::string, std::string>{{"lfront_foot_tip", "fore_left_"},
                                                                        {"rfront_foot_tip", "fore_right_"},
                                                                        {"lback_foot_tip", "hind_left_"},
                                                                        {"rback_foot_tip", "hind_right_"}}) {
    double lowest = 1e9, front = -1e9;
    for (int i : vertices_of(horse, leg)) lowest = std::min(lowest, v(i, 1));
    // The front of the sole: the hoof's vertices on the ground.
    for (int i : vertices_of(horse, leg + "hoof")) {
      if (v(i, 1) < 0.01) front = std::max(front, v(i, 0));
    }
    const Eigen::Vector3d tip = v.row(horse.landmarks.at(landmark));
    EXPECT_LT(tip.y() - lowest, 0.01) << landmark;
    EXPECT_GT(tip.x(), front - 0.02) << landmark;
  }
  // Ear tips: above every point of the head.
  double head_top = -1e9;
  for (int i : vertices_of(horse, "poll")) head_top = std::max(head_top, v(i, 1));
  for (const char* ear : {"lear_tip", "rear_tip"}) {
    EXPECT_GT(v(horse.landmarks.at(ear), 1),
              head_top + 0.5 * horse.anatomy.ear_length * foreign_trunk(horse.anatomy).scale)
        << ear;
  }
  EXPECT_LT(v(horse.landmarks.at("lear_tip"), 2), 0.0);
  EXPECT_GT(v(horse.landmarks.at("rear_tip"), 2), 0.0);
  // The withers landmark is the top of the back, the nose the front of the head.
  EXPECT_NEAR(v(horse.landmarks.at("withers"), 1), horse.anatomy.withers_height, 0.04);
  double head_front = -1e9;
  for (int i : vertices_of(horse, "poll")) head_front = std::max(head_front, v(i, 0));
  EXPECT_GT(v(horse.landmarks.at("nose"), 0), head_front - 0.05);
}

}  // namespace
}  // namespace varen::tools
