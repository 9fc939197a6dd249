// A small foreign horse through `varen register` and `varen eval --ground-truth`: a horse the
// default model cannot reproduce gets a personal shape from its prototype that reaches its true
// surface far closer than the model fit, and its frames are tracked with it.

#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "support/cli_run.h"
#include "support/default_horse.h"
#include "varen/model/io/atomic_file.h"
#include "varen/model/io/mesh_io.h"
#include "varen/model/io/personal_shape_io.h"
#include "varen/registration/landmarks.h"

namespace varen::tools {
namespace {

namespace fs = std::filesystem;

class ForeignRegister : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("varen-foreign-register-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    const std::string model = testing::built_default_horse_path();
    ok_ = testing::run_varen("synth dataset --foreign --model " + model + " --out " + (dir_ / "data").string() +
                                 " --horses 1 --frames 3 --gait stand gallop --sequences-per-horse 2 --seed 21"
                                 " --vertices 3000"
                                 " --points-per-frame 30000 --threads 2",
                             dir_) == 0;
    // The shipped run config at a smaller scan size, so the frames stay fast.
    const std::string configs = std::string(VAREN_SOURCE_DIR) + "/share/configs/";
    nlohmann::json config = nlohmann::json::parse(read_file(configs + "register.json"));
    for (const char* key : {"prototype_schedule", "tracking_schedule", "postclean_config", "refine_config",
                            "quality_config", "personal_shape_config"})
      config[key] = configs + config[key].get<std::string>();
    config["scan_points"] = 8000;
    std::ofstream(dir_ / "register.json") << config.dump(2);
    ok_ = ok_ &&
          testing::run_varen("register " + (dir_ / "data").string() + " --out " + (dir_ / "run").string() +
                                 " --model " + model + " --config " + (dir_ / "register.json").string() +
                                 " --quiet --threads 2",
                             dir_) == 0 &&
          testing::run_varen("eval " + (dir_ / "run").string() + " --ground-truth " +
                                 (dir_ / "data" / "ground-truth").string() + " --model " + model,
                             dir_) == 0;
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  static nlohmann::json eval() { return nlohmann::json::parse(read_file((dir_ / "run" / "eval.json").string())); }

  static inline fs::path dir_;
  static inline bool ok_ = false;
};

double mean_of(const nlohmann::json& surface, const char* mesh, const char* direction) {
  return surface.at(mesh).at(direction).at("mean").get<double>();
}

// The frames of sequence `name` in an eval.json.
nlohmann::json sequence_frames(const nlohmann::json& eval, const std::string& name) {
  for (const nlohmann::json& sequence : eval.at("sequences"))
    if (sequence.at("sequence") == name) return sequence.at("frames");
  ADD_FAILURE() << "no sequence " << name << " in eval.json";
  return nlohmann::json::array();
}

TEST_F(ForeignRegister, ThePersonalShapeReachesTheTrueSurfaceTheModelFitMisses) {
  ASSERT_TRUE(ok_) << read_file((dir_ / "stderr.txt").string());
  const model::BodyModel& model = testing::built_default_horse();
  EXPECT_EQ(model::read_personal_shape((dir_ / "run/horse_000/prototype/personal_shape.npy").string(), model).rows(),
            model.num_vertices());
  const nlohmann::json prototype = eval().at("prototypes").at("frames").at(0);
  ASSERT_EQ(prototype.at("mesh"), "refined");
  const nlohmann::json& surface = prototype.at("surface_truth");
  const double model_fit = mean_of(surface, "model_fit_mm", "to_truth");
  const double personal = mean_of(surface, "refined_mm", "to_truth");
  // Foreign: the shape space leaves the model fit centimetres away in places.
  EXPECT_GT(model_fit, 6.0);
  EXPECT_LT(personal, 0.4 * model_fit) << "model fit " << model_fit << " mm, personal shape " << personal << " mm";
  EXPECT_LT(mean_of(surface, "refined_mm", "from_truth"), 0.4 * mean_of(surface, "model_fit_mm", "from_truth"));
  // Where the scan saw the horse the personal shape follows it closer than over the whole horse,
  // whose unseen parts (filled in from the seen ones) it can only guess. At 8000 scan points about
  // a third of the vertices have one within the 10 mm coverage radius.
  EXPECT_GT(surface.at("refined_mm").at("to_truth_seen").at("count").get<int>(), model.num_vertices() / 4);
  EXPECT_LT(mean_of(surface, "refined_mm", "to_truth_seen"), personal);
  EXPECT_LT(mean_of(surface, "refined_mm", "from_truth_seen"), mean_of(surface, "refined_mm", "from_truth"));
  const nlohmann::json metrics =
      nlohmann::json::parse(read_file((dir_ / "run/horse_000/prototype/metrics.json").string()));
  EXPECT_GT(metrics.at("refine").at("extended_vertices").get<int>(), 0);
}

TEST_F(ForeignRegister, FramesAreTrackedWithThePersonalShape) {
  ASSERT_TRUE(ok_) << read_file((dir_ / "stderr.txt").string());
  const nlohmann::json all = eval();
  const double prototype_model_fit =
      mean_of(all.at("prototypes").at("frames").at(0).at("surface_truth"), "model_fit_mm", "to_truth");
  const nlohmann::json frames = sequence_frames(all, "stand");
  ASSERT_EQ(frames.size(), 3u);  // Standing: small motion between frames.
  for (const nlohmann::json& frame : frames) {
    ASSERT_EQ(frame.at("status"), "ok") << frame.dump();
    // The tracked model mesh is the personal shape posed: well inside what the model fit missed.
    const double tracked = mean_of(frame.at("surface_truth"), "model_fit_mm", "to_truth");
    EXPECT_LT(tracked, 0.6 * prototype_model_fit) << frame.at("frame") << ": " << tracked << " mm";
    if (!frame.at("drift").is_null()) {
      EXPECT_LT(frame.at("drift").at("refined_mm").at("median").get<double>(), 20.0) << frame.at("frame");
    }
  }
}

// A gallop from the standing prototype: the first frames' fits miss the legs and the raised tail
// by centimetres, beyond the fine refinement's reach. The coarse stages of refine.json take the
// refined surface to well under half the fit's distance where the scan saw the horse (without
// them about two thirds of it on these frames).
TEST_F(ForeignRegister, GallopFramesFarFromTheirFitAreRefinedCoarseToFine) {
  ASSERT_TRUE(ok_) << read_file((dir_ / "stderr.txt").string());
  const nlohmann::json frames = sequence_frames(eval(), "gallop");
  ASSERT_EQ(frames.size(), 3u);
  int coarse = 0;
  for (const nlohmann::json& frame : frames) {
    ASSERT_EQ(frame.at("status"), "ok") << frame.dump();
    const nlohmann::json metrics = nlohmann::json::parse(read_file(
        (dir_ / "run/horse_000/sequences/gallop" / frame.at("frame").get<std::string>() / "metrics.json").string()));
    EXPECT_EQ(metrics.at("refine").at("new_self_intersections").get<int>(), 0) << frame.at("frame");
    if (metrics.at("refine").at("coarse_stages").get<int>() == 0) continue;
    ++coarse;
    const nlohmann::json& surface = frame.at("surface_truth");
    EXPECT_LT(mean_of(surface, "refined_mm", "to_truth_seen"), 0.5 * mean_of(surface, "model_fit_mm", "to_truth_seen"))
        << frame.at("frame");
    EXPECT_LT(mean_of(surface, "refined_mm", "to_truth"), mean_of(surface, "model_fit_mm", "to_truth"))
        << frame.at("frame");
  }
  EXPECT_GT(coarse, 0);
}

// Mean distance (mm) of `mesh`'s vertices `vertices` (landmark name -> vertex id) from `annotations`.
double mean_landmark_distance_mm(const Eigen::MatrixX3d& mesh, const std::map<std::string, int>& vertices,
                                 const registration::Landmarks& annotations) {
  double sum = 0.0;
  for (const auto& [name, point] : annotations) sum += 1e3 * (mesh.row(vertices.at(name)).transpose() - point).norm();
  return sum / static_cast<double>(annotations.size());
}

TEST_F(ForeignRegister, FramesPlaceTheLandmarksWhereThePrototypeAnnotatesThemOnThisHorse) {
  ASSERT_TRUE(ok_) << read_file((dir_ / "stderr.txt").string());
  const model::BodyModel& model = testing::built_default_horse();
  const fs::path run = dir_ / "run" / "horse_000";
  const nlohmann::json definitions =
      nlohmann::json::parse(read_file((run / "sequences/stand/landmark_definitions.json").string()));
  std::map<std::string, int> placed;
  for (const auto& [name, rule] : definitions.at("landmarks").items())
    placed[name] = rule.at("vertex").at(model.name).get<int>();
  ASSERT_EQ(placed.size(), model.landmarks.size());
  for (const auto& [name, vertex] : placed) EXPECT_LT(vertex, model.low_res_vertex_count) << name;

  // On the prototype fit the model's own landmark vertices lie centimetres from where this horse
  // was annotated; the placed ones are the nearest vertices there, as near as the low-resolution prefix's spacing (2-4
  // cm at the tips) allows.
  const registration::Landmarks prototype =
      registration::read_landmarks((dir_ / "data/horse_000/prototype/scan.landmarks.json").string(), &model);
  const Eigen::MatrixX3d fitted = model::read_mesh((run / "prototype/refined.ply").string()).vertices;
  const double model_vertices = mean_landmark_distance_mm(fitted, model.landmarks, prototype);
  const double placed_vertices = mean_landmark_distance_mm(fitted, placed, prototype);
  EXPECT_GT(model_vertices, 20.0);
  EXPECT_LT(placed_vertices, 0.6 * model_vertices) << model_vertices << " mm";

  // An annotated frame's fit then agrees with its annotations at the placed vertices.
  const std::map<std::string, registration::Landmarks> frames =
      registration::read_sequence_landmarks((dir_ / "data/horse_000/sequences/stand/landmarks.json").string(), &model);
  ASSERT_FALSE(frames.empty());
  for (const auto& [frame, annotations] : frames) {
    const Eigen::MatrixX3d mesh = model::read_mesh((run / "sequences/stand" / frame / "model.ply").string()).vertices;
    EXPECT_LT(mean_landmark_distance_mm(mesh, placed, annotations),
              0.6 * mean_landmark_distance_mm(mesh, model.landmarks, annotations))
        << frame;
  }
}

}  // namespace
}  // namespace varen::tools
