// `varen fit` and `varen track` end to end on the tube model (tube_model.h) saved as a model file:
// noise-free scans of known parameters, short schedules. Asserts accuracy against the known
// parameters, the output files, and one clear error with no output for bad input.

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tube_model.h"
#include "varen/cleaning/point_cloud_io.h"
#include "varen/cleaning/surface_sampling.h"
#include "varen/model/evaluate.h"
#include "varen/model/io/atomic_file.h"
#include "varen/model/io/mesh_io.h"
#include "varen/model/io/ndarray.h"
#include "varen/model/io/npy.h"
#include "varen/model/io/model_files.h"
#include "varen/model/io/params_io.h"
#include "varen/model/io/personal_shape_io.h"
#include "varen/model/personal_shape.h"
#include "varen/registration/correspondences.h"
#include "varen/tools/simulator/offset_field.h"
#include "varen/registration/landmarks.h"

namespace varen::registration {
namespace {

namespace fs = std::filesystem;

constexpr const char* kFitConfig = R"({
  "robust_loss": "cauchy", "robust_scale_mm": 20,
  "stages": [
    {"name": "rigid", "free": ["global_orient", "transl"], "outer_iterations": 3, "max_iterations": 10,
     "max_distance_mm": 100, "weights": {"scan_to_mesh": 1, "mesh_to_scan": 1, "landmarks": 10}},
    {"name": "coarse", "free": ["global_orient", "transl", "body_pose", "betas"], "outer_iterations": 5,
     "max_iterations": 10, "max_distance_mm": 50,
     "weights": {"scan_to_mesh": 1, "mesh_to_scan": 1, "landmarks": 5, "shape_prior": 0.1, "pose_prior": 1}},
    {"name": "fine", "free": ["global_orient", "transl", "body_pose", "betas"], "outer_iterations": 20,
     "max_iterations": 15, "max_distance_mm": 20, "scan_samples": 0,
     "weights": {"scan_to_mesh": 4, "mesh_to_scan": 4, "landmarks": 1, "shape_prior": 1e-5, "pose_prior": 1e-5}}]})";

constexpr const char* kTrackConfig = R"({
  "stages": [{"name": "pose", "free": ["global_orient", "transl", "body_pose"], "outer_iterations": 10,
              "max_iterations": 10, "max_distance_mm": 60, "scan_samples": 0,
              "weights": {"scan_to_mesh": 4, "mesh_to_scan": 4, "landmarks": 1, "pose_prior": 1e-4}}]})";

model::Params tube_truth_params(const model::BodyModel& model) {
  model::Params p = model::Params::zero(model);
  p.global_orient = Eigen::Vector3d(0.05, -0.2, 0.1);
  p.transl = Eigen::Vector3d(0.1, 0.3, -0.2);
  p.body_pose << -0.1, 0.15, 0.05,  // Tail1
      0.05, 0.1, -0.1,              // Spine
      0.0, -0.05, 0.2,              // Neck
      0.1, 0.0, -0.15;              // Head
  p.betas = Eigen::Vector3d(-0.5, 0.7, 0.4);
  return p;
}

struct FitTrackCli : ::testing::Test {
  fs::path dir;
  model::BodyModel tube = testing::make_tube_model();

  void SetUp() override {
    dir = fs::temp_directory_path() / ("varen_fit_track_cli_" + std::to_string(::getpid()) + "_" +
                                       ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir);
    fs::create_directories(dir);
    model::save_model_npz(tube, (dir / "tube.npz").string());
    write_file_atomically((dir / "fit.json").string(), kFitConfig);
    write_file_atomically((dir / "track.json").string(), kTrackConfig);
  }
  void TearDown() override { fs::remove_all(dir); }

  std::string path(const std::string& name) const { return (dir / name).string(); }

  // Runs `varen ARGS --model tube.npz --threads 2`; returns the exit code, stderr in `error`.
  int run(const std::string& args, std::string* error = nullptr) const {
    const std::string command = std::string(VAREN_CLI) + " " + args + " --model " + path("tube.npz") +
                                " --threads 2 > " + path("stdout.txt") + " 2> " + path("stderr.txt");
    const int status = std::system(command.c_str());
    if (error) *error = read_file(path("stderr.txt"));
    return WEXITSTATUS(status);
  }

  Eigen::MatrixX3d posed(const model::Params& params) const { return model::evaluate(tube, params).vertices; }

  void write_scan(const std::string& name, const model::Params& params, int count, unsigned seed) const {
    model::TriangleMesh mesh;
    mesh.vertices = posed(params);
    mesh.faces = tube.faces;
    cleaning::write_point_cloud_ply(path(name), cleaning::sample_mesh_surface(mesh, count, seed));
  }

  Landmarks landmarks_of(const model::Params& params) const {
    const Eigen::MatrixX3d v = posed(params);
    Landmarks marks;
    for (const auto& [name, id] : tube.landmarks) marks[name] = v.row(id).transpose();
    return marks;
  }

  double mean_vertex_error_mm(const std::string& params_file, const model::Params& truth) const {
    return 1e3 * (posed(model::read_params(params_file, tube)) - posed(truth)).rowwise().norm().mean();
  }
};

TEST_F(FitTrackCli, FitRecoversKnownParametersAndWritesTheThreeOutputsIntoANewFolder) {
  const model::Params truth = tube_truth_params(tube);
  write_scan("scan.ply", truth, 4000, 5);
  write_landmarks(path("scan.landmarks.json"), landmarks_of(truth));
  const std::string out = path("out/fit");  // out/ does not exist yet.
  std::string error;
  ASSERT_EQ(run("fit " + path("scan.ply") + " --landmarks " + path("scan.landmarks.json") + " --config " +
                    path("fit.json") + " --out " + out,
                &error),
            0)
      << error;
  EXPECT_LT(mean_vertex_error_mm(out + "/scan.params.json", truth), 1.0);
  const model::TriangleMesh mesh = model::read_mesh(out + "/scan.ply");
  EXPECT_EQ(mesh.vertices.rows(), tube.num_vertices());
  EXPECT_EQ(mesh.faces.rows(), tube.faces.rows());
  EXPECT_LT(1e3 * (mesh.vertices - posed(truth)).rowwise().norm().mean(), 1.0);
  const nlohmann::json metrics = nlohmann::json::parse(read_file(out + "/scan.metrics.json"));
  EXPECT_LT(metrics["scan_to_mesh_mm"]["mean"].get<double>(), 1.0);
  EXPECT_EQ(metrics["scan_to_mesh_mm"]["count"].get<int>(), 4000);
  ASSERT_EQ(metrics["stages"].size(), 3u);
  EXPECT_EQ(metrics["stages"][2]["name"], "fine");
}

TEST_F(FitTrackCli, TrackFollowsASequencePlacedElsewhereThanThePrototype) {
  const model::Params prototype = tube_truth_params(tube);
  model::write_params(path("prototype.params.json"), prototype, tube);
  fs::create_directories(dir / "seq");
  std::vector<model::Params> truths;
  std::map<std::string, Landmarks> sequence_landmarks;
  for (int f = 0; f < 3; ++f) {
    model::Params p = prototype;
    // The sequence turns the tube by 90 degrees and moves it 0.6 m from where the prototype was.
    p.global_orient = Eigen::Vector3d(0.0, M_PI / 2 + 0.03 * f, 0.0);
    p.transl = Eigen::Vector3d(0.6 + 0.02 * f, 0.3, 0.4);
    p.body_pose.row(2) += Eigen::RowVector3d(0.0, 0.0, 0.05 * f);  // The neck nods.
    truths.push_back(p);
    const std::string stem = "frame_00000" + std::to_string(f);
    write_scan("seq/" + stem + ".ply", p, 3000, 20 + f);
    if (f == 0) sequence_landmarks[stem] = landmarks_of(p);
  }
  write_sequence_landmarks(path("seq.landmarks.json"), sequence_landmarks);
  std::string error;
  ASSERT_EQ(run("track " + path("seq") + " --prototype " + path("prototype.params.json") + " --landmarks " +
                    path("seq.landmarks.json") + " --config " + path("track.json") + " --out " + path("out/track"),
                &error),
            0)
      << error;
  for (int f = 0; f < 3; ++f) {
    const std::string base = path("out/track/frame_00000" + std::to_string(f));
    EXPECT_LT(mean_vertex_error_mm(base + ".params.json", truths[static_cast<size_t>(f)]), 2.0) << "frame " << f;
    EXPECT_EQ(model::read_params(base + ".params.json", tube).betas, prototype.betas);
    EXPECT_TRUE(fs::exists(base + ".ply"));
    EXPECT_LT(nlohmann::json::parse(read_file(base + ".metrics.json"))["scan_to_mesh_mm"]["median"].get<double>(), 1.0);
  }
}

TEST_F(FitTrackCli, BadInputFailsWithOneClearErrorAndNoOutput) {
  const model::Params truth = tube_truth_params(tube);
  write_scan("scan.ply", truth, 500, 1);
  write_file_atomically(path("unknown_landmark.json"), R"({"landmarks": {"horn_tip": [0, 0, 0]}})");
  // Landmark files that parse but say something else than they mean.
  write_file_atomically(path("unit_typo.json"), R"({"unit": "mm", "landmarks": {"nose": [0, 0, 0]}})");
  write_file_atomically(path("twice.json"), R"({"landmarks": {"nose": [0, 0, 0], "nose": [1, 0, 0]}})");
  write_file_atomically(path("extra.json"), R"({"landmarks": {"nose": [0, 0, 0]}, "frames": {}})");
  write_file_atomically(path("overflow.json"), R"({"landmarks": {"nose": [1e400, 0, 0]}})");
  write_file_atomically(path("unknown_joint.json"),
                        R"({"stages": [{"free": ["Wing"], "weights": {"scan_to_mesh": 1}}]})");
  write_file_atomically(path("unknown_term.json"),
                        R"({"stages": [{"free": ["transl"], "weights": {"smoothness": 1}}]})");
  cleaning::write_point_cloud_ply(path("empty.ply"), model::PointCloud{});
  write_file_atomically(path("nan.ply"),
                        "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
                        "property float z\nend_header\n0 0 0\nnan 1 2\n");
  const std::string out = path("out");
  struct Case {
    std::string args, needle;
  };
  const std::vector<Case> cases = {
      {"fit " + path("scan.ply") + " --landmarks " + path("unknown_landmark.json"), "horn_tip"},
      {"fit " + path("scan.ply") + " --landmarks " + path("unit_typo.json"),
       path("unit_typo.json") + ": key 'unit': unknown key (known: units, landmarks)"},
      {"fit " + path("scan.ply") + " --landmarks " + path("twice.json"),
       path("twice.json") + ": key 'landmarks.nose': duplicate key"},
      {"fit " + path("scan.ply") + " --landmarks " + path("extra.json"), path("extra.json") + ": key 'frames': unknown key"},
      {"fit " + path("scan.ply") + " --landmarks " + path("overflow.json"),
       path("overflow.json") + ": key 'landmarks.nose[0]': invalid JSON: number overflow"},
      {"fit " + path("scan.ply") + " --config " + path("unknown_joint.json"), "Wing"},
      {"fit " + path("scan.ply") + " --config " + path("unknown_term.json"), "smoothness"},
      {"fit " + path("empty.ply") + " --config " + path("fit.json"), "no points"},
      {"fit " + path("nan.ply") + " --config " + path("fit.json"), "nan.ply"},
      {"track " + dir.string() + " --prototype " + path("missing.params.json") + " --config " + path("track.json"),
       "missing.params.json"},
      {"track " + dir.string() + " --prototype " + path("fit.json") + " --config " + path("track.json"), "fit.json"},
  };
  for (const Case& c : cases) {
    std::string error;
    EXPECT_EQ(run(c.args + " --out " + out, &error), 1) << c.args;
    EXPECT_EQ(error.rfind("error: ", 0), 0u) << error;
    EXPECT_NE(error.find(c.needle), std::string::npos) << c.args << ": " << error;
    EXPECT_EQ(std::count(error.begin(), error.end(), '\n'), 1) << error;
    EXPECT_FALSE(fs::exists(out)) << c.args;
  }
}

TEST_F(FitTrackCli, APersonalShapeFromFitIsTrackedWith) {
  // A tube whose true rest shape is off the shape space by a smooth offset of up to 2.5 cm.
  tools::OffsetFieldOptions field;
  field.amplitude = 0.025;
  field.bumps = 6;
  field.bump_radius = 0.25;
  tools::SynthRandom random(3);
  const Eigen::VectorXd offsets = tools::smooth_offset_field(tube.v_template, field, random);
  const Eigen::MatrixX3d rest_offset =
      vertex_normals(tube.v_template, tube.faces).array().colwise() * offsets.array();
  const model::BodyModel truth_model = model::with_personal_shape(tube, rest_offset);
  const auto write_true_scan = [&](const std::string& name, const model::Params& params, unsigned seed) {
    model::TriangleMesh mesh;
    mesh.vertices = model::evaluate(truth_model, params).vertices;
    mesh.faces = tube.faces;
    cleaning::write_point_cloud_ply(path(name), cleaning::sample_mesh_surface(mesh, 20000, seed));
  };
  const model::Params prototype = tube_truth_params(tube);
  write_true_scan("scan.ply", prototype, 5);
  write_landmarks(path("scan.landmarks.json"), landmarks_of(prototype));
  std::string error;
  ASSERT_EQ(run("fit " + path("scan.ply") + " --landmarks " + path("scan.landmarks.json") + " --config " +
                    path("fit.json") + " --out " + path("fit") + " --personal-shape",
                &error),
            0)
      << error;
  ASSERT_EQ(model::read_personal_shape(path("fit/scan.personal_shape.npy"), tube).rows(), tube.num_vertices());
  EXPECT_TRUE(fs::exists(path("fit/scan.refined.ply")));

  fs::create_directories(dir / "seq");
  std::vector<Eigen::MatrixX3d> truths;
  for (int f = 0; f < 2; ++f) {
    model::Params p = prototype;
    p.body_pose.row(2) += Eigen::RowVector3d(0.0, 0.0, 0.06 * (f + 1));  // The neck nods.
    truths.push_back(model::evaluate(truth_model, p).vertices);
    write_true_scan("seq/frame_00000" + std::to_string(f) + ".ply", p, 20 + f);
  }
  const std::string track = "track " + path("seq") + " --prototype " + path("fit/scan.params.json") + " --config " +
                            path("track.json");
  ASSERT_EQ(run(track + " --out " + path("plain"), &error), 0) << error;
  ASSERT_EQ(run(track + " --out " + path("personal") + " --personal-shape " + path("fit/scan.personal_shape.npy"),
                &error),
            0)
      << error;
  for (int f = 0; f < 2; ++f) {
    const std::string stem = "/frame_00000" + std::to_string(f) + ".ply";
    const auto surface_error_mm = [&](const std::string& mesh_path) {
      const Eigen::MatrixX3d v = model::read_mesh(mesh_path).vertices;
      std::vector<int> rows(static_cast<size_t>(v.rows()));
      for (size_t r = 0; r < rows.size(); ++r) rows[r] = static_cast<int>(r);
      double sum = 0.0;
      for (const SurfacePoint& p : closest_surface_points(truths[static_cast<size_t>(f)], tube.faces, v, rows))
        sum += p.distance;
      return 1e3 * sum / static_cast<double>(rows.size());
    };
    const double plain = surface_error_mm(path("plain") + stem), personal = surface_error_mm(path("personal") + stem);
    EXPECT_GT(plain, 3.0) << "frame " << f;
    EXPECT_LT(personal, 0.3 * plain) << "frame " << f << ": plain " << plain << " mm, personal " << personal << " mm";
  }
  // With --landmarks, fit places each landmark on the personal shape, at the vertex of the refined
  // prototype nearest its annotation, and track takes the placement back.
  const nlohmann::json definitions = nlohmann::json::parse(read_file(path("fit/scan.landmark_definitions.json")));
  const Eigen::MatrixX3d refined = model::read_mesh(path("fit/scan.refined.ply")).vertices;
  for (const auto& [name, point] : landmarks_of(prototype)) {
    Eigen::Index nearest = 0;
    (refined.topRows(tube.low_res_vertex_count).rowwise() - point.transpose())
        .rowwise()
        .squaredNorm()
        .minCoeff(&nearest);
    EXPECT_EQ(definitions.at("landmarks").at(name).at("vertex").at(tube.name).get<int>(), nearest) << name;
  }
  EXPECT_EQ(run(track + " --out " + path("placed") + " --personal-shape " + path("fit/scan.personal_shape.npy") +
                    " --landmark-definitions " + path("fit/scan.landmark_definitions.json"),
                &error),
            0)
      << error;
  // A personal shape of another model is one clear error naming the file.
  write_file_atomically(path("short.npy"), serialize_npy(NdArray::from_matrix(Eigen::MatrixXd::Zero(5, 3))));
  EXPECT_EQ(run(track + " --out " + path("bad") + " --personal-shape " + path("short.npy"), &error), 1);
  EXPECT_NE(error.find("short.npy"), std::string::npos) << error;
  EXPECT_EQ(std::count(error.begin(), error.end(), '\n'), 1) << error;
  EXPECT_FALSE(fs::exists(path("bad")));
}

TEST_F(FitTrackCli, TrackChecksEveryFrameBeforeWritingAny) {
  const model::Params prototype = tube_truth_params(tube);
  model::write_params(path("prototype.params.json"), prototype, tube);
  fs::create_directories(dir / "seq");
  write_scan("seq/frame_000000.ply", prototype, 500, 2);
  cleaning::write_point_cloud_ply(path("seq/frame_000001.ply"), model::PointCloud{});
  std::string error;
  EXPECT_EQ(run("track " + path("seq") + " --prototype " + path("prototype.params.json") + " --config " +
                    path("track.json") + " --out " + path("out"),
                &error),
            1);
  EXPECT_NE(error.find("frame_000001.ply"), std::string::npos) << error;
  EXPECT_FALSE(fs::exists(path("out")));
}

// Points on a sphere of `radius` metres around `centre`: a scan of nothing like the model.
model::PointCloud sphere_points(const Eigen::Vector3d& centre, double radius, int count) {
  model::PointCloud cloud;
  cloud.points.resize(count, 3);
  for (int i = 0; i < count; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / count, phi = 2.39996323 * i, r = std::sqrt(1.0 - z * z);
    cloud.points.row(i) = (centre + radius * Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), z)).transpose();
  }
  return cloud;
}

TEST_F(FitTrackCli, AFitFarFromItsScanOrLandmarksExitsNonZeroWithTheFigureAndWritesNothing) {
  const model::Params truth = tube_truth_params(tube);
  write_scan("scan.ply", truth, 2000, 3);
  const Landmarks good = landmarks_of(truth);
  Landmarks far = good, one_point = good;
  for (auto& [name, point] : far) point += Eigen::Vector3d(5.0, 0.0, 0.0);  // Of another scan, 5 m away.
  for (auto& [name, point] : one_point) point = Eigen::Vector3d(0.1, 0.3, -0.2);
  write_landmarks(path("far.json"), far);
  write_landmarks(path("one_point.json"), one_point);
  write_landmarks(path("good.json"), good);
  cleaning::write_point_cloud_ply(path("sphere.ply"), sphere_points(truth.transl, 1.5, 3000));
  nlohmann::json strict = nlohmann::json::parse(kFitConfig);
  strict["acceptance"] = {{"max_landmark_distance_mm", 0.001}};
  write_file_atomically(path("strict.json"), strict.dump());
  struct Case {
    std::string args, needle;
  };
  const std::vector<Case> cases = {
      {"fit " + path("scan.ply") + " --landmarks " + path("far.json") + " --config " + path("fit.json"),
       "exceeds acceptance.max_scan_to_mesh_mm 150 (" + path("fit.json") + ")"},
      {"fit " + path("scan.ply") + " --landmarks " + path("one_point.json") + " --config " + path("fit.json"),
       "exceeds acceptance.max_scan_to_mesh_mm 150"},
      {"fit " + path("sphere.ply") + " --config " + path("fit.json"), "exceeds acceptance.max_scan_to_mesh_mm 150"},
      {"fit " + path("scan.ply") + " --landmarks " + path("good.json") + " --config " + path("strict.json"),
       "from its annotation, beyond acceptance.max_landmark_distance_mm 0.001 (" + path("strict.json") + ")"},
  };
  for (const Case& c : cases) {
    std::string error;
    EXPECT_EQ(run(c.args + " --out " + path("out"), &error), 1) << c.args;
    EXPECT_EQ(error.rfind("error: ", 0), 0u) << error;
    EXPECT_NE(error.find("the fit is refused, nothing written: "), std::string::npos) << error;
    EXPECT_NE(error.find(c.needle), std::string::npos) << c.args << ": " << error;
    EXPECT_EQ(std::count(error.begin(), error.end(), '\n'), 1) << error;
    EXPECT_FALSE(fs::exists(path("out"))) << c.args;
  }
}

TEST_F(FitTrackCli, TrackWritesTheAcceptedFramesRefusesAWildOneAndExitsNonZero) {
  const model::Params prototype = tube_truth_params(tube);
  model::write_params(path("prototype.params.json"), prototype, tube);
  fs::create_directories(dir / "seq");
  write_scan("seq/frame_000000.ply", prototype, 1500, 2);
  cleaning::write_point_cloud_ply(path("seq/frame_000001.ply"), sphere_points(prototype.transl, 1.5, 1500));
  write_scan("seq/frame_000002.ply", prototype, 1500, 4);
  std::string error;
  EXPECT_EQ(run("track " + path("seq") + " --prototype " + path("prototype.params.json") + " --config " +
                    path("track.json") + " --out " + path("out"),
                &error),
            1);
  EXPECT_NE(error.find("frame_000001.ply: the fit is refused, nothing written: mean scan-to-mesh distance"),
            std::string::npos)
      << error;
  EXPECT_NE(error.find("1 of 3 frames refused (first: frame_000001)"), std::string::npos) << error;
  EXPECT_FALSE(fs::exists(path("out/frame_000001.params.json")));
  // The frame after the refused one starts from the last accepted frame and fits.
  for (const char* stem : {"frame_000000", "frame_000002"}) {
    EXPECT_LT(mean_vertex_error_mm(path("out/") + stem + ".params.json", prototype), 2.0) << stem;
  }
}

}  // namespace
}  // namespace varen::registration
