// The scans of a `varen annotate` session: where their landmarks go, what saving refuses, and
// that what it writes is the landmark format `varen fit` and `varen register` read.

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "support/capsule_horse_model.h"
#include "varen/cleaning/point_cloud_io.h"
#include "varen/model/error.h"
#include "varen/model/io/atomic_file.h"
#include "varen/registration/landmarks.h"
#include "varen/tools/annotate/annotation_session.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using varen::tools::AnnotationItem;
using varen::tools::AnnotationSession;

class AnnotationSessionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() /
            ("varen-annotation-" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override { fs::remove_all(root_); }

  // A 2 m x 1 m x 0.5 m box of points in millimetres (as a scanner exports), at `relative`.
  std::string write_scan(const std::string& relative) const {
    const fs::path path = root_ / relative;
    fs::create_directories(path.parent_path());
    varen::model::PointCloud cloud;
    cloud.points.resize(8, 3);
    for (int i = 0; i < 8; ++i) cloud.points.row(i) << 2000.0 * (i & 1), 1000.0 * ((i >> 1) & 1), 500.0 * (i >> 2);
    varen::cleaning::write_point_cloud_ply(path.string(), cloud);
    return path.string();
  }

  std::string landmark(int index) const {
    auto it = model_.landmarks.begin();
    std::advance(it, index);
    return it->first;
  }

  fs::path root_;
  varen::model::BodyModel model_ = varen::testing::make_capsule_horse_model(6);
};

TEST_F(AnnotationSessionTest, OneScanSavesBesideItInItsUnitsForFitToRead) {
  const std::string scan = write_scan("horse/scan.ply");
  const AnnotationItem item = varen::tools::scan_item(scan);
  EXPECT_EQ(item.landmarks_path, (root_ / "horse/scan.landmarks.json").string());
  EXPECT_TRUE(item.frame_stem.empty());
  AnnotationSession session(model_, {item});
  EXPECT_EQ(session.describe()["items"][0]["units"], "mm");
  EXPECT_EQ(session.describe()["items"][0]["points"], 8);
  const std::string written =
      session.save(0, {{"units", "mm"}, {"landmarks", {{landmark(0), {1000.0, 500.0, 250.0}}}}});
  EXPECT_EQ(written, item.landmarks_path);
  EXPECT_EQ(json::parse(varen::read_file(written))["units"], "mm");
  const varen::registration::Landmarks read = varen::registration::read_landmarks(written, &model_);
  ASSERT_EQ(read.size(), 1u);
  EXPECT_NEAR(read.at(landmark(0)).x(), 1.0, 1e-12);  // metres in memory
  // The page is handed what was saved, in the scan's units.
  EXPECT_DOUBLE_EQ(session.describe()["items"][0]["landmarks"][landmark(0)][1].get<double>(), 500.0);
}

TEST_F(AnnotationSessionTest, BadLandmarksAreRefusedWithNothingWritten) {
  const std::string scan = write_scan("scan.ply");
  AnnotationSession session(model_, {varen::tools::scan_item(scan, (root_ / "out.json").string())});
  const auto refused = [&](const json& request, const std::string& words) {
    try {
      session.save(0, request);
      ADD_FAILURE() << "saved " << request.dump();
    } catch (const varen::Error& error) {
      EXPECT_NE(std::string(error.what()).find(words), std::string::npos) << error.what();
    }
    EXPECT_FALSE(fs::exists(root_ / "out.json"));
  };
  refused({{"units", "mm"}, {"landmarks", {{"hoof_of_doom", {1, 2, 3}}}}}, "key 'landmarks.hoof_of_doom'");
  refused({{"units", "mm"}, {"landmarks", {{landmark(0), {1, 2}}}}}, "expected [x, y, z]");
  refused({{"units", "mm"}, {"landmarks", {{landmark(0), {1, "a", 3}}}}}, "landmarks." + landmark(0));
  refused({{"units", "mm"}, {"landmarks", json::object()}}, "no landmarks to save");
  refused({{"units", "cm"}, {"landmarks", {{landmark(0), {1, 2, 3}}}}}, "key 'units'");
  // A point 10 m off the scan, and millimetre numbers sent as metres (no "units"), are not on it.
  refused({{"units", "mm"}, {"landmarks", {{landmark(0), {1000, 500, 10000}}}}}, "outside the scan's bounding box");
  refused({{"landmarks", {{landmark(0), {1000, 500, 250}}}}}, "outside the scan's bounding box");  // metres
  refused(json::array(), "key 'landmarks': missing");
}

TEST_F(AnnotationSessionTest, SequenceFrameAddsItsEntryAndKeepsTheOtherFrames) {
  const std::string frame = write_scan("horse/sequences/walk/frame_000001.ply");
  const std::string file = (root_ / "horse/sequences/walk/landmarks.json").string();
  varen::registration::write_sequence_landmarks(file, {{"frame_000000", {{landmark(1), {0.5, 0.5, 0.25}}}}});
  const AnnotationItem item = varen::tools::scan_item(frame);
  EXPECT_EQ(item.landmarks_path, file);
  EXPECT_EQ(item.frame_stem, "frame_000001");
  AnnotationSession session(model_, {item});
  EXPECT_TRUE(session.describe()["items"][0]["landmarks"].empty());
  session.save(0, {{"units", "mm"}, {"landmarks", {{landmark(0), {100.0, 200.0, 300.0}}}}});
  const auto frames = varen::registration::read_sequence_landmarks(file, &model_);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_NEAR(frames.at("frame_000000").at(landmark(1)).x(), 0.5, 1e-12);
  EXPECT_NEAR(frames.at("frame_000001").at(landmark(0)).z(), 0.3, 1e-12);
}

TEST_F(AnnotationSessionTest, SavingAFrameLeavesTheOtherFramesNumbersAsTheyWere) {
  const std::string frame = write_scan("horse/sequences/walk/frame_000002.ply");
  const std::string file = (root_ / "horse/sequences/walk/landmarks.json").string();
  // Numbers a metre round trip would change: 0.1 mm steps of a millimetre file.
  std::ofstream(file) << R"({"units": "mm", "frames": {"frame_000000": {")" << landmark(1)
                      << R"(": [1234.5678, 0.1, 987.6543]}}})";
  const auto before = varen::registration::read_sequence_landmarks(file, &model_);
  AnnotationSession session(model_, {varen::tools::scan_item(frame)});
  session.save(0, {{"units", "m"}, {"landmarks", {{landmark(0), {1.0, 0.5, 0.25}}}}});
  const json written = json::parse(varen::read_file(file));
  EXPECT_EQ(written["units"], "mm");
  EXPECT_EQ(written["frames"]["frame_000000"][landmark(1)], json::parse("[1234.5678, 0.1, 987.6543]"));
  EXPECT_EQ(written["frames"]["frame_000002"][landmark(0)], json::parse("[1000.0, 500.0, 250.0]"));
  const auto after = varen::registration::read_sequence_landmarks(file, &model_);
  EXPECT_EQ(after.at("frame_000000").at(landmark(1)), before.at("frame_000000").at(landmark(1)));  // bit for bit
}

TEST_F(AnnotationSessionTest, OnlyTheAnnotatedScansAreFound) {
  const std::string scan = write_scan("a/scan.ply");
  write_scan("b/scan.ply");
  AnnotationSession session(model_, {varen::tools::scan_item(scan)});
  EXPECT_EQ(session.find_item((root_ / "a/../a/./scan.ply").string()), 0u);
  EXPECT_FALSE(session.find_item((root_ / "b/scan.ply").string()));
  EXPECT_FALSE(session.find_item("/etc/passwd"));
  EXPECT_FALSE(session.find_item((root_ / "a").string()));
}

TEST_F(AnnotationSessionTest, MeshBesideTheScanTravelsInTheScansUnits) {
  const std::string scan = write_scan("frame/scan.ply");
  // A triangle with corners 1 m along each axis.
  std::ofstream((root_ / "frame/model.ply").string()) << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                                                         "property float y\nproperty float z\nelement face 1\n"
                                                         "property list uchar int vertex_indices\nend_header\n"
                                                         "1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n";
  AnnotationSession session(model_, {varen::tools::scan_item(scan)});
  const std::string bytes = session.mesh_bytes(0);
  ASSERT_EQ(bytes.size(), 8u + 9 * 4 + 3 * 4);
  float first = 0.0f;
  std::memcpy(&first, bytes.data() + 8, 4);
  EXPECT_FLOAT_EQ(first, 1000.0f);  // 1 m in a millimetre scan
}

TEST_F(AnnotationSessionTest, UnreadableInputsAreOneErrorNamingTheFile) {
  const std::string scan = write_scan("scan.ply");
  EXPECT_THROW(AnnotationSession(model_, {}), varen::Error);
  EXPECT_THROW(AnnotationSession(model_, {varen::tools::scan_item((root_ / "missing.ply").string())}), varen::Error);
  EXPECT_THROW(AnnotationSession(model_, {varen::tools::scan_item(scan), varen::tools::scan_item(scan)}), varen::Error);
  std::ofstream((root_ / "scan.landmarks.json").string()) << R"({"landmarks": {"hoof_of_doom": [0, 0, 0]}})";
  try {
    AnnotationSession session(model_, {varen::tools::scan_item(scan)});
    ADD_FAILURE() << "read a landmark file with an unknown name";
  } catch (const varen::Error& error) {
    EXPECT_NE(std::string(error.what()).find("scan.landmarks.json"), std::string::npos) << error.what();
  }
}

}  // namespace
