// The dataset generator, motions and frame writer on the capsule horse model.

#include <gtest/gtest.h>

#include <unistd.h>
#include <algorithm>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>
#include "support/capsule_horse_model.h"

#include "varen/model/error.h"
#include "varen/model/evaluate.h"
#include "varen/model/io/atomic_file.h"
#include "varen/model/io/mesh_io.h"
#include "varen/model/io/npy.h"
#include "varen/model/io/params_io.h"
#include "varen/registration/landmarks.h"
#include "varen/tools/simulator/capture_writer.h"
#include "varen/tools/simulator/part_vertices.h"
#include "varen/tools/simulator/synth_dataset.h"

namespace varen::tools {
namespace {

namespace fs = std::filesystem;

class TemporaryDirectory {
 public:
  TemporaryDirectory() {
    static int counter = 0;
    path_ = fs::temp_directory_path() / ("varen-synth-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TemporaryDirectory() { fs::remove_all(path_); }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

const model::BodyModel& horse_model() {
  static const model::BodyModel model = testing::make_capsule_horse_model(16);
  return model;
}

const MotionLibrary& motions() {
  static const MotionLibrary library = read_motions(default_motions_path());
  return library;
}

Eigen::Vector3d landmark_at(const Motion& motion, double phase, const std::string& landmark) {
  model::Params params = model::Params::zero(horse_model());
  params.body_pose = motion_body_pose_at(motion, horse_model(), phase);
  return model::evaluate(horse_model(), params).vertices.row(horse_model().landmark_vertex(landmark)).transpose();
}

TEST(SynthMotions, TheLibraryHoldsTheSixMotions) {
  for (const char* name : {"stand", "neck-forward", "neck-side", "lift-front", "lift-hind", "walk-in-place"}) {
    EXPECT_EQ(motions().count(name), 1u) << name;
  }
}

TEST(SynthMotions, LiftFrontRaisesTheFrontLeftHoofAndNothingElse) {
  const Motion& motion = motions().at("lift-front");
  const Eigen::Vector3d rest = landmark_at(motion, 0.0, "lfront_foot_tip");
  EXPECT_GT(landmark_at(motion, 0.5, "lfront_foot_tip").y() - rest.y(), 0.15);
  for (const char* other : {"rfront_foot_tip", "lback_foot_tip", "rback_foot_tip"}) {
    EXPECT_NEAR((landmark_at(motion, 0.5, other) - landmark_at(motion, 0.0, other)).norm(), 0.0, 1e-9) << other;
  }
}

TEST(SynthMotions, LiftHindRaisesTheHindLeftHoof) {
  const Motion& motion = motions().at("lift-hind");
  EXPECT_GT(landmark_at(motion, 0.5, "lback_foot_tip").y() - landmark_at(motion, 0.0, "lback_foot_tip").y(), 0.1);
  EXPECT_NEAR((landmark_at(motion, 0.5, "rback_foot_tip") - landmark_at(motion, 0.0, "rback_foot_tip")).norm(), 0.0,
              1e-9);
}

TEST(SynthMotions, NeckMotionsMoveTheHeadDownAndSideways) {
  const Motion& forward = motions().at("neck-forward");
  EXPECT_LT(landmark_at(forward, 0.5, "lear_tip").y() - landmark_at(forward, 0.0, "lear_tip").y(), -0.1);
  const Motion& side = motions().at("neck-side");
  const double left = landmark_at(side, 0.25, "lear_tip").z(), right = landmark_at(side, 0.75, "lear_tip").z();
  EXPECT_GT(std::abs(left - right), 0.2);
}

TEST(SynthMotions, WalkInPlaceLiftsDiagonalPairsInTurn) {
  const Motion& walk = motions().at("walk-in-place");
  auto lift = [&](double phase, const char* foot) {
    return landmark_at(walk, phase, foot).y() - landmark_at(walk, 0.0, foot).y();
  };
  EXPECT_GT(lift(0.25, "lfront_foot_tip"), 0.05);
  EXPECT_GT(lift(0.25, "rback_foot_tip"), 0.03);
  EXPECT_NEAR(lift(0.25, "rfront_foot_tip"), 0.0, 1e-9);
  EXPECT_GT(lift(0.75, "rfront_foot_tip"), 0.05);
  EXPECT_GT(lift(0.75, "lback_foot_tip"), 0.03);
}

TEST(SynthMotions, PosesChangeSmoothlyBetweenFrames) {
  // 100 frames of a one-cycle motion. The largest swing is 1.5 rad over 0.4 of the phase, and
  // smoothstep's steepest slope is 1.5 times the mean: 1.5 * 1.5 / 40 = 0.056 rad per frame.
  for (const auto& [name, motion] : motions()) {
    Eigen::MatrixX3d previous = motion_body_pose(motion, horse_model(), 0, 100);
    for (int f = 1; f <= 100; ++f) {
      const Eigen::MatrixX3d pose = motion_body_pose(motion, horse_model(), f % 100, 100);
      EXPECT_LT((pose - previous).rowwise().norm().maxCoeff(), 0.06) << name << " frame " << f;
      previous = pose;
    }
  }
}

TEST(SynthMotions, UnknownJointNamesAreOneClearError) {
  Motion motion;
  motion.name = "bad";
  motion.keyframes = {{0.0, {{"LFLeg9", Eigen::Vector3d(0.1, 0, 0)}}}, {1.0, {}}};
  try {
    motion_body_pose_at(motion, horse_model(), 0.5);
    FAIL() << "expected varen::Error";
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("LFLeg9"), std::string::npos) << error.what();
  }
}

TEST(SynthOffsets, TheFieldReachesItsAmplitudeAndIsSmooth) {
  SynthRandom random(3);
  const model::BodyModel& model = horse_model();
  const Eigen::VectorXd field = smooth_offset_field(model.v_template, {}, random);
  EXPECT_NEAR(field.cwiseAbs().maxCoeff(), 0.004, 1e-12);
  // Gaussian bumps of sigma 0.12 m: the slope is at most about amplitude * bumps / sigma; across an
  // edge (a few cm) the field changes by well under a millimetre.
  double largest_step = 0;
  for (Eigen::Index f = 0; f < model.faces.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      largest_step = std::max(largest_step, std::abs(field[model.faces(f, k)] - field[model.faces(f, (k + 1) % 3)]));
    }
  }
  EXPECT_LT(largest_step, 0.001);
}

std::string bytes_of(const fs::path& path) { return read_file(path.string()); }

SynthDatasetOptions small_dataset_options() {
  SynthDatasetOptions options;
  options.horses = 1;
  options.frames = 3;
  options.motions = {"lift-front"};
  options.capture.points_per_frame = 8000;
  options.capture.threads = 2;
  options.seed = 17;
  return options;
}

TEST(SynthDataset, WritesTheBatchLayoutWithGroundTruthApart) {
  TemporaryDirectory dir;
  const SynthDatasetSummary summary =
      generate_synth_dataset(horse_model(), motions(), dir.path().string(), small_dataset_options());
  EXPECT_EQ(summary.horses, 1);
  EXPECT_EQ(summary.sequences, 1);
  EXPECT_EQ(summary.frames, 3);
  EXPECT_GE(summary.landmark_frames, 1);
  const fs::path horse = dir.path() / "horse_000";
  EXPECT_TRUE(fs::exists(horse / "prototype" / "scan.ply"));
  EXPECT_TRUE(fs::exists(horse / "prototype" / "scan.landmarks.json"));
  EXPECT_TRUE(fs::exists(horse / "sequences" / "lift-front" / "landmarks.json"));
  for (const char* frame : {"frame_000000", "frame_000001", "frame_000002"}) {
    EXPECT_TRUE(fs::exists(horse / "sequences" / "lift-front" / (std::string(frame) + ".ply")));
    const fs::path truth = dir.path() / "ground-truth" / "horse_000" / "sequences" / "lift-front";
    for (const char* suffix : {".params.json", ".mesh.ply", ".labels.npy", ".horse_faces.npy", ".capture.json"}) {
      EXPECT_TRUE(fs::exists(truth / (std::string(frame) + suffix))) << frame << suffix;
    }
  }
  // Inputs hold scans and landmarks only.
  for (const auto& entry : fs::recursive_directory_iterator(horse)) {
    if (!entry.is_regular_file()) continue;
    const std::string name = entry.path().filename().string();
    EXPECT_TRUE(entry.path().extension() == ".ply" || name.find("landmarks.json") != std::string::npos) << name;
  }
}

TEST(SynthDataset, SameSeedSameBytes) {
  TemporaryDirectory a, b;
  generate_synth_dataset(horse_model(), motions(), a.path().string(), small_dataset_options());
  SynthDatasetOptions options = small_dataset_options();
  options.capture.threads = 1;
  generate_synth_dataset(horse_model(), motions(), b.path().string(), options);
  int files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(a.path())) {
    if (!entry.is_regular_file()) continue;
    const fs::path other = b.path() / fs::relative(entry.path(), a.path());
    ASSERT_TRUE(fs::exists(other)) << other;
    EXPECT_EQ(bytes_of(entry.path()), bytes_of(other)) << other;
    ++files;
  }
  EXPECT_GT(files, 20);
}

TEST(SynthDataset, GroundTruthParamsExplainTheMeshUpToTheOffsetField) {
  TemporaryDirectory dir;
  generate_synth_dataset(horse_model(), motions(), dir.path().string(), small_dataset_options());
  const fs::path truth = dir.path() / "ground-truth" / "horse_000" / "sequences" / "lift-front";
  const model::Params params = model::read_params((truth / "frame_000001.params.json").string(), horse_model());
  const model::TriangleMesh mesh = model::read_mesh((truth / "frame_000001.mesh.ply").string());
  const Eigen::MatrixX3d fitted = model::evaluate(horse_model(), params).vertices;
  const double largest = (mesh.vertices - fitted).rowwise().norm().maxCoeff();
  // The offset field is at most 4 mm along the normal; float storage adds ~0.2 um.
  EXPECT_LT(largest, 0.004 + 1e-5);
  EXPECT_GT(largest, 0.003);
}

TEST(SynthDataset, LandmarksCarryAnnotationNoiseOfFiveMillimetres) {
  TemporaryDirectory dir;
  SynthDatasetOptions options = small_dataset_options();
  options.horses = 3;
  options.sequences_per_horse = 0;
  generate_synth_dataset(horse_model(), motions(), dir.path().string(), options);
  double squared = 0;
  int count = 0;
  for (int h = 0; h < 3; ++h) {
    const std::string horse = "horse_00" + std::to_string(h);
    const auto noisy = registration::read_landmarks((dir.path() / horse / "prototype" / "scan.landmarks.json").string(),
                                                    &horse_model());
    const auto exact = registration::read_landmarks(
        (dir.path() / "ground-truth" / horse / "prototype" / "scan.landmarks.json").string(), &horse_model());
    ASSERT_EQ(noisy.size(), 7u);
    for (const auto& [name, point] : noisy) {
      const double error = (point - exact.at(name)).norm();
      EXPECT_LT(error, 0.02) << name;
      squared += error * error;
      ++count;
    }
  }
  // RMS of 21 draws of a 5 mm RMS error: within a factor of two.
  const double rms = std::sqrt(squared / count);
  EXPECT_GT(rms, 0.0025);
  EXPECT_LT(rms, 0.01);
}

TEST(SynthWriter, MillimetreScansAreAThousandTimesTheMetreScans) {
  ScanCapture scan;
  scan.points = Eigen::MatrixX3d::Random(500, 3) * 2.0;
  scan.labels = Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 1>::Zero(500);
  scan.horse_faces = Eigen::VectorXi::Constant(500, -1);
  scan.pods = Eigen::VectorXi::Zero(500);
  model::TriangleMesh horse;
  horse.vertices = Eigen::MatrixX3d::Random(3, 3);
  horse.faces = Eigen::MatrixX3i(1, 3);
  horse.faces << 0, 1, 2;
  TemporaryDirectory dir;
  const CaptureLayout layout;
  write_capture_frame(capture_frame_paths((dir.path() / "m").string(), (dir.path() / "m").string(), "f"), scan, horse,
                      layout, model::Units::Metres, nlohmann::json());
  write_capture_frame(capture_frame_paths((dir.path() / "mm").string(), (dir.path() / "mm").string(), "f"), scan, horse,
                      layout, model::Units::Millimetres, nlohmann::json());
  const Eigen::MatrixX3d metres = model::read_mesh((dir.path() / "m" / "f.ply").string()).vertices;
  const Eigen::MatrixX3d millimetres = model::read_mesh((dir.path() / "mm" / "f.ply").string()).vertices;
  ASSERT_EQ(metres.rows(), 500);
  // Both are float: the relative rounding of each is below 6e-8.
  EXPECT_LT((millimetres - 1000.0 * metres).cwiseAbs().maxCoeff(), 2000.0 * 1.2e-7 * 2);
  EXPECT_LT((metres - scan.points).cwiseAbs().maxCoeff(), 2.0 * 1.2e-7);
  // The header says the units the coordinates are in.
  EXPECT_NE(read_file((dir.path() / "m" / "f.ply").string()).find("comment varen (units: metres)\n"),
            std::string::npos);
  EXPECT_NE(read_file((dir.path() / "mm" / "f.ply").string()).find("comment varen (units: millimetres)\n"),
            std::string::npos);
  // The labels file is a uint8 array of one entry per point.
  const NdArray labels = parse_npy(read_file((dir.path() / "m" / "f.labels.npy").string()));
  EXPECT_EQ(labels.dtype, DType::UInt8);
  EXPECT_EQ(labels.shape, std::vector<std::int64_t>{500});
}

}  // namespace
}  // namespace varen::tools

namespace varen::tools {
namespace {

TEST(SynthParts, APartTakesItsDescendants) {
  const model::BodyModel& model = horse_model();
  const std::vector<int> head = part_vertices(model, {"Head"});
  for (const char* part : {"Head", "Mouth", "LEar", "REar"}) {
    for (int v : model.parts.at(part)) EXPECT_TRUE(std::binary_search(head.begin(), head.end(), v)) << part;
  }
  for (int v : model.parts.at("Neck2")) EXPECT_FALSE(std::binary_search(head.begin(), head.end(), v));
  const std::vector<int> limb = part_vertices(model, {"LFLeg1"});
  std::size_t expected = 0;
  for (const char* part : {"LFLeg1", "LFLeg2", "LFLeg3", "LFLeg4", "LFToe"}) expected += model.parts.at(part).size();
  EXPECT_EQ(limb.size(), expected);
}

TEST(SynthParts, AnUnknownPartNamesTheKnownOnes) {
  try {
    part_vertices(horse_model(), {"Hed"});
    FAIL() << "expected varen::Error";
  } catch (const Error& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("'Hed'"), std::string::npos) << message;
    EXPECT_NE(message.find("Head"), std::string::npos) << message;
  }
}

}  // namespace
}  // namespace varen::tools
