// Box post-cleaning on geometry with known answers: two rotated cuboids as a two-part "model".

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>

#include "varen/cleaning/box_postclean.h"
#include "varen/model/error.h"

namespace varen::cleaning {
namespace {

// A closed cuboid centred at `center` with half sizes `half` along the columns of `rotation`.
void add_cuboid(model::TriangleMesh& mesh, const Eigen::Vector3d& center, const Eigen::Vector3d& half,
                const Eigen::Matrix3d& rotation) {
  const int base = mesh.num_vertices();
  mesh.vertices.conservativeResize(base + 8, 3);
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d sign((c & 1) ? 1 : -1, (c & 2) ? 1 : -1, (c & 4) ? 1 : -1);
    mesh.vertices.row(base + c) = (center + rotation * sign.cwiseProduct(half)).transpose();
  }
  // Two triangles per face; orientation does not matter for distances.
  const int quads[6][4] = {{0, 1, 3, 2}, {4, 6, 7, 5}, {0, 4, 5, 1}, {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 5, 7, 3}};
  const int f0 = mesh.num_faces();
  mesh.faces.conservativeResize(f0 + 12, 3);
  for (int q = 0; q < 6; ++q) {
    mesh.faces.row(f0 + 2 * q) << base + quads[q][0], base + quads[q][1], base + quads[q][2];
    mesh.faces.row(f0 + 2 * q + 1) << base + quads[q][0], base + quads[q][2], base + quads[q][3];
  }
}

const Eigen::Matrix3d kTilt = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();

struct Scene {
  model::BodyModel model;
  model::TriangleMesh mesh;
};

// Part "Trunk" (vertices 0-7, the low-resolution prefix) and part "Leg" (8-15).
Scene two_part_scene() {
  Scene scene;
  scene.mesh.vertices.resize(0, 3);
  scene.mesh.faces.resize(0, 3);
  add_cuboid(scene.mesh, Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(0.6, 0.3, 0.2), kTilt);
  add_cuboid(scene.mesh, Eigen::Vector3d(2, 0, 0), Eigen::Vector3d(0.05, 0.4, 0.05), Eigen::Matrix3d::Identity());
  scene.model.name = "cuboids";
  scene.model.v_template = scene.mesh.vertices;
  scene.model.faces = scene.mesh.faces;
  scene.model.low_res_vertex_count = 8;
  scene.model.parts["Trunk"] = {0, 1, 2, 3, 4, 5, 6, 7};
  scene.model.parts["Leg"] = {8, 9, 10, 11, 12, 13, 14, 15};
  scene.model.parts["Empty"] = {};
  return scene;
}

PostcleanOptions two_group_options() {
  PostcleanOptions options;
  options.groups = {{"trunk", {"Trunk"}}, {"leg", {"Leg"}}};
  options.margin = 0.03;
  options.max_distance_threshold = 0.05;
  // Boxes alone here; the distance cut has its own test.
  options.max_point_distance = 1e9;
  options.registration_source = "fit.ply";
  options.source = "scan.ply";
  return options;
}

std::string message_of(const std::function<void()>& call) {
  try {
    call();
  } catch (const Error& error) {
    return error.what();
  }
  return "";
}

TEST(PartBoxes, RecoverARotatedCuboidGrownByTheMargin) {
  const Scene scene = two_part_scene();
  const std::vector<OrientedBox> boxes = part_boxes(scene.mesh, scene.model, two_group_options());
  ASSERT_EQ(boxes.size(), 2u);
  EXPECT_EQ(boxes[0].name, "trunk");
  EXPECT_TRUE(boxes[0].center.isApprox(Eigen::Vector3d(0, 1, 0), 1e-9));
  EXPECT_TRUE(boxes[0].half_extents.isApprox(Eigen::Vector3d(0.63, 0.33, 0.23), 1e-9));
  // The longest axis is the cuboid's first one (up to sign).
  EXPECT_NEAR(std::abs(boxes[0].axes.col(0).dot(kTilt.col(0))), 1.0, 1e-9);
  EXPECT_NEAR(boxes[0].axes.determinant(), 1.0, 1e-9);
  const Eigen::Vector3d corner = Eigen::Vector3d(0, 1, 0) + kTilt * Eigen::Vector3d(0.62, 0.32, 0.22);
  const Eigen::Vector3d beyond = Eigen::Vector3d(0, 1, 0) + kTilt * Eigen::Vector3d(0.0, 0.34, 0.0);
  EXPECT_TRUE(boxes[0].contains(corner));
  EXPECT_FALSE(boxes[0].contains(beyond));
}

TEST(PostcleanScan, KeepsPointsInAnyBoxAndMeasuresTheirDistance) {
  const Scene scene = two_part_scene();
  model::PointCloud scan;
  scan.points.resize(5, 3);
  scan.points.row(0) = (Eigen::Vector3d(0, 1, 0) + kTilt * Eigen::Vector3d(0.6, 0.0, 0.0)).transpose();  // on the trunk
  scan.points.row(1) = (Eigen::Vector3d(0, 1, 0) + kTilt * Eigen::Vector3d(0.62, 0.0, 0.0)).transpose();  // 2 cm out
  scan.points.row(2) = Eigen::RowVector3d(1.0, 1.0, 0.0);   // between the boxes: dropped
  scan.points.row(3) = Eigen::RowVector3d(2.0, 0.42, 0.0);  // above the leg, 2 cm out
  scan.points.row(4) = Eigen::RowVector3d(2.0, 0.0, 0.5);   // beside the leg, far: dropped
  const PostcleanResult result = postclean_scan(scan, scene.mesh, scene.model, two_group_options());
  EXPECT_EQ(result.kept, (std::vector<int>{0, 1, 3}));
  EXPECT_EQ(result.kept_mask, (std::vector<unsigned char>{1, 1, 0, 1, 0}));
  EXPECT_EQ(result.box_points, (std::vector<int>{2, 1}));
  ASSERT_EQ(result.distances.size(), 3u);
  EXPECT_NEAR(result.distances[0], 0.0, 1e-9);
  EXPECT_NEAR(result.distances[1], 0.02, 1e-9);
  EXPECT_NEAR(result.distances[2], 0.02, 1e-9);
  EXPECT_NEAR(result.max_distance, 0.02, 1e-9);
  EXPECT_FALSE(result.flagged);

  PostcleanOptions strict = two_group_options();
  strict.max_distance_threshold = 0.01;
  const PostcleanResult flagged = postclean_scan(scan, scene.mesh, scene.model, strict);
  EXPECT_TRUE(flagged.flagged);
  EXPECT_TRUE(flagged.farthest_point == 1 || flagged.farthest_point == 3);
  EXPECT_NE(flagged.flag_reason.find("0.01 m threshold"), std::string::npos) << flagged.flag_reason;
}

TEST(PostcleanScan, ByDefaultKeepsThePointsOfAPartTheRegistrationMissed) {
  // The scan's leg stands 2.5 cm beside the registered one (a leg the fit left behind): every
  // point of it lies 2.5 cm from the registration, inside the leg box's 3 cm margin.
  const Scene scene = two_part_scene();
  model::PointCloud scan;
  const int n = 50;
  scan.points.resize(n, 3);
  for (int i = 0; i < n; ++i)
    scan.points.row(i) = Eigen::RowVector3d(2.05 + 0.025, -0.35 + 0.7 * i / (n - 1), 0.0);  // the leg's +x face, moved
  PostcleanOptions options = two_group_options();
  options.max_point_distance = PostcleanOptions{}.max_point_distance;  // the default: no cut
  const PostcleanResult kept = postclean_scan(scan, scene.mesh, scene.model, options);
  EXPECT_EQ(static_cast<int>(kept.kept.size()), n);
  EXPECT_EQ(kept.removed_by_distance, 0);
  EXPECT_NEAR(kept.max_distance, 0.025, 1e-9);
  EXPECT_FALSE(kept.flagged);  // 2.5 cm is under this scene's 5 cm flag threshold
  // A 1 cm cut would take the whole leg out of the scan that judges the fit.
  options.max_point_distance = 0.01;
  EXPECT_TRUE(postclean_scan(scan, scene.mesh, scene.model, options).kept.empty());
  // The shipped config has no cut either (null).
  EXPECT_FALSE(std::isfinite(read_postclean_config(default_postclean_config_path()).max_point_distance));
}

TEST(PostcleanScan, DropsPointsInsideABoxButFarFromTheSurface) {
  const Scene scene = two_part_scene();
  model::PointCloud scan;
  scan.points.resize(4, 3);
  scan.points.row(0) = (Eigen::Vector3d(0, 1, 0) + kTilt * Eigen::Vector3d(0.6, 0.0, 0.0)).transpose();  // on the trunk
  scan.points.row(1) = (Eigen::Vector3d(0, 1, 0) + kTilt * Eigen::Vector3d(0.605, 0.0, 0.0)).transpose();  // 5 mm out
  scan.points.row(2) = (Eigen::Vector3d(0, 1, 0) + kTilt * Eigen::Vector3d(0.62, 0.0, 0.0)).transpose();   // 2 cm out
  scan.points.row(3) = Eigen::RowVector3d(2.0, 0.42, 0.0);  // 2 cm above the leg
  PostcleanOptions options = two_group_options();
  options.max_point_distance = 0.01;
  const PostcleanResult result = postclean_scan(scan, scene.mesh, scene.model, options);
  EXPECT_EQ(result.inside_boxes, 4);
  EXPECT_EQ(result.removed_by_distance, 2);
  EXPECT_EQ(result.kept, (std::vector<int>{0, 1}));
  EXPECT_EQ(result.kept_mask, (std::vector<unsigned char>{1, 1, 0, 0}));
  ASSERT_EQ(result.distances.size(), 2u);
  EXPECT_NEAR(result.distances[1], 0.005, 1e-9);
  // The flag is judged on every point inside the boxes: the cut must not hide a bad registration.
  EXPECT_NEAR(result.max_distance, 0.02, 1e-9);
  options.max_distance_threshold = 0.015;
  EXPECT_TRUE(postclean_scan(scan, scene.mesh, scene.model, options).flagged);
}

TEST(PostcleanScan, FlagsAScanWithNoPointInAnyBox) {
  const Scene scene = two_part_scene();
  model::PointCloud scan;
  scan.points = Eigen::MatrixX3d::Constant(3, 3, 5.0);  // 5 m away: another frame or other units.
  const PostcleanResult result = postclean_scan(scan, scene.mesh, scene.model, two_group_options());
  EXPECT_TRUE(result.kept.empty());
  EXPECT_TRUE(result.flagged);
  EXPECT_NE(result.flag_reason.find("no scan point lies inside a box"), std::string::npos);
}

TEST(PartBoxes, UseTheLowResolutionPrefix) {
  Scene scene = two_part_scene();
  model::TriangleMesh low;
  low.vertices = scene.mesh.vertices.topRows(8);
  low.faces = scene.mesh.faces.topRows(12);
  PostcleanOptions options = two_group_options();
  options.groups = {{"trunk", {"Trunk"}}, {"rest", {"Leg", "Empty"}}};
  // The leg has no vertex in the prefix.
  EXPECT_NE(message_of([&] { part_boxes(low, scene.model, options); }).find("key 'groups.rest': no vertex"),
            std::string::npos);
  options.groups = {{"all", {"Trunk", "Leg"}}};
  const std::vector<OrientedBox> boxes = part_boxes(low, scene.model, options);
  EXPECT_TRUE(boxes[0].half_extents.isApprox(Eigen::Vector3d(0.63, 0.33, 0.23), 1e-9));
}

TEST(PartBoxes, RejectMeshesAndGroupsThatDoNotFitTheModel) {
  const Scene scene = two_part_scene();
  PostcleanOptions options = two_group_options();
  model::TriangleMesh other = scene.mesh;
  other.vertices.conservativeResize(10, 3);
  EXPECT_EQ(message_of([&] { part_boxes(other, scene.model, options); }),
            "fit.ply: the registration has 10 vertices; model 'cuboids' has 16 (full resolution) and 8 (low "
            "resolution): is it a registration with this model?");
  options.groups = {{"trunk", {"Trunk"}}, {"leg", {"Lge"}}};
  options.groups_source = "postclean.json";
  EXPECT_EQ(message_of([&] { part_boxes(scene.mesh, scene.model, options); }),
            "postclean.json: key 'groups.leg': unknown part 'Lge' of model 'cuboids' (known: Empty, Leg, Trunk)");
}

TEST(PartBoxes, AModelWithoutPartsGetsOneBoxAroundTheWholeMesh) {
  Scene scene = two_part_scene();
  scene.model.parts.clear();
  PostcleanOptions options = two_group_options();
  options.groups = {{"trunk", {"Pelvis", "Spine"}}};
  ::testing::internal::CaptureStderr();
  const std::vector<OrientedBox> boxes = part_boxes(scene.mesh, scene.model, options);
  ::testing::internal::GetCapturedStderr();
  ASSERT_EQ(boxes.size(), 1u);
  EXPECT_EQ(boxes[0].name, "whole");
  for (Eigen::Index v = 0; v < scene.mesh.vertices.rows(); ++v)
    EXPECT_TRUE(boxes[0].contains(scene.mesh.vertices.row(v).transpose())) << v;
}

TEST(PartBoxes, SkipVarenPartsTheModelLacksAndBoxUngroupedParts) {
  const Scene scene = two_part_scene();
  PostcleanOptions options = two_group_options();
  const std::vector<OrientedBox> grouped = part_boxes(scene.mesh, scene.model, options);
  // A VAREN part the model lacks leaves its group; the group left empty is dropped.
  options.groups = {{"trunk", {"Trunk", "LScapula"}}, {"head", {"Head"}}};
  const std::vector<OrientedBox> boxes = part_boxes(scene.mesh, scene.model, options);
  ASSERT_EQ(boxes.size(), 2u);
  EXPECT_EQ(boxes[0].name, "trunk");
  // The ungrouped part gets a box of its own, the box its one-part group had.
  EXPECT_EQ(boxes[1].name, "Leg");
  for (const OrientedBox& box : grouped) {
    const OrientedBox& same = box.name == "trunk" ? boxes[0] : boxes[1];
    EXPECT_TRUE(same.center.isApprox(box.center, 1e-12)) << box.name;
    EXPECT_TRUE(same.half_extents.isApprox(box.half_extents, 1e-12)) << box.name;
  }
}

TEST(PostcleanScan, RejectsEmptyAndNonFiniteScansAndFacelessRegistrations) {
  const Scene scene = two_part_scene();
  model::PointCloud scan;
  scan.points = Eigen::MatrixX3d::Zero(2, 3);
  scan.points(1, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(message_of([&] { postclean_scan(scan, scene.mesh, scene.model, two_group_options()); }).find("scan.ply"),
            std::string::npos);
  EXPECT_EQ(message_of([&] { postclean_scan(model::PointCloud{}, scene.mesh, scene.model, two_group_options()); }),
            "scan.ply: the scan has no points");
  model::TriangleMesh points_only = scene.mesh;
  points_only.faces.resize(0, 3);
  scan.points(1, 2) = 0.0;
  EXPECT_EQ(message_of([&] { postclean_scan(scan, points_only, scene.model, two_group_options()); }),
            "fit.ply: the registration has no faces: scan-to-mesh distances need a surface");
}

TEST(PostcleanConfig, ReadsTheShippedFileAndNamesBadKeys) {
  const PostcleanOptions shipped = read_postclean_config(default_postclean_config_path());
  EXPECT_EQ(shipped.groups.size(), 13u);
  EXPECT_EQ(shipped.groups[2].name, "head");
  EXPECT_DOUBLE_EQ(shipped.margin, 0.03);

  const std::string path = (std::filesystem::temp_directory_path() / "varen_postclean_config_test.json").string();
  const auto message_for = [&](const std::string& text) {
    std::ofstream(path) << text;
    return message_of([&] { read_postclean_config(path); });
  };
  EXPECT_EQ(message_for(R"({"margin": -1, "groups": [{"name": "a", "parts": ["X"]}]})"),
            path + ": key 'margin': expected a distance in metres >= 0, got -1");
  EXPECT_EQ(message_for(R"({"margin": 0.02})"),
            path + ": key 'groups': expected a non-empty list of {\"name\", \"parts\"} objects");
  EXPECT_EQ(message_for(R"({"groups": [{"name": "a", "parts": []}]})"),
            path + ": key 'groups[0].parts': expected a non-empty list of part names");
  EXPECT_NE(message_for("{").find(path + ": invalid JSON"), std::string::npos);
  const PostcleanOptions read = [&] {
    std::ofstream(path) << R"({"max_distance_threshold": 0.02, "groups": [{"name": "a", "parts": ["X", "Y"]}]})";
    return read_postclean_config(path);
  }();
  EXPECT_DOUBLE_EQ(read.margin, PostcleanOptions{}.margin);
  EXPECT_DOUBLE_EQ(read.max_distance_threshold, 0.02);
  EXPECT_EQ(read.groups[0].parts, (std::vector<std::string>{"X", "Y"}));
  std::filesystem::remove(path);
}

TEST(PostcleanConfig, UnknownAndDuplicateKeysNameTheFileAndKey) {
  const std::string path = (std::filesystem::temp_directory_path() / "varen_postclean_keys_test.json").string();
  const auto message_for = [&](const std::string& text) {
    std::ofstream(path) << text;
    return message_of([&] { read_postclean_config(path); });
  };
  EXPECT_EQ(message_for(R"({"margins": 0.02, "groups": [{"name": "a", "parts": ["X"]}]})"),
            path +
                ": key 'margins': unknown key (known: description, margin, max_distance_threshold, "
                "max_point_distance, groups)");
  EXPECT_EQ(message_for(R"({"groups": [{"name": "a", "part": ["X"]}]})"),
            path + ": key 'groups[0].part': unknown key (known: name, parts)");
  EXPECT_EQ(message_for(R"({"margin": 0.02, "margin": 0.03, "groups": []})"), path + ": key 'margin': duplicate key");
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace varen::cleaning
