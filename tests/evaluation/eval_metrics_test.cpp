// The evaluation's numbers on output trees whose answers are known: registrations that are the
// ground truth moved along its normals by a chosen distance, scans made of the truth's vertices.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <set>

#include "support/batch_out_tree.h"
#include "support/capsule_horse_model.h"
#include "varen/cleaning/point_cloud_io.h"
#include "varen/model/error.h"
#include "varen/model/evaluate.h"
#include "varen/model/io/atomic_file.h"
#include "varen/model/io/mesh_io.h"
#include "varen/model/io/params_io.h"
#include "varen/tools/batch/run_outputs.h"
#include "varen/tools/evaluation/accuracy.h"
#include "varen/tools/evaluation/evaluation_subset.h"

namespace {

using varen::testing::BatchOutTree;
using varen::testing::offset_along_normals;
namespace tools = varen::tools;
namespace model = varen::model;

// PLY stores float coordinates: about 0.1 um at horse scale, 1e-4 mm.
constexpr double kFloatMm = 1e-3;

const model::BodyModel& horse() {
  static const model::BodyModel model = varen::testing::make_capsule_horse_model(8);
  return model;
}

model::TriangleMesh posed_horse(double lift) {
  model::Params params = model::Params::zero(horse());
  params.body_pose(horse().joint_index("LFLeg1") - 1, 2) = lift;
  params.body_pose(horse().joint_index("Neck") - 1, 2) = -0.5 * lift;
  model::TriangleMesh mesh;
  mesh.vertices = model::evaluate(horse(), params).vertices;
  mesh.faces = horse().faces;
  return mesh;
}

tools::EvaluationConfig config_excluding(const std::vector<std::string>& parts) {
  tools::EvaluationConfig config;
  config.exclude_parts = parts;
  config.source = "test-evaluation.json";
  return config;
}

// A ground-truth tree as the simulator writes it: GT/<horse>/sequences/<seq>/<frame>.mesh.ply.
void write_truth(const BatchOutTree& tree, const std::string& sequence, const std::string& frame,
                 const model::TriangleMesh& truth) {
  const std::filesystem::path dir = tree.root() / "gt" / "horse_a" / "sequences" / sequence;
  std::filesystem::create_directories(dir);
  model::write_mesh_ply((dir / (frame + ".mesh.ply")).string(), truth);
}

TEST(EvaluationSubset, ExcludesExactlyTheNamedParts) {
  const std::vector<int> subset = tools::evaluation_vertices(horse(), config_excluding({"Head", "Tail1", "LFToe"}));
  std::set<int> expected;
  for (int v = 0; v < horse().num_vertices(); ++v) expected.insert(v);
  for (const char* part : {"Head", "Tail1", "LFToe"}) {
    for (int v : horse().parts.at(part)) expected.erase(v);
  }
  EXPECT_EQ(std::set<int>(subset.begin(), subset.end()), expected);
  EXPECT_TRUE(std::is_sorted(subset.begin(), subset.end()));
  // Children of a named part are not named, so they stay: the ears hang off the head.
  for (int v : horse().parts.at("LEar")) EXPECT_TRUE(std::binary_search(subset.begin(), subset.end(), v));
}

TEST(EvaluationSubset, ShippedConfigLeavesOutHeadTailEarsAnklesAndHooves) {
  const tools::EvaluationConfig config = tools::read_evaluation_config(tools::default_evaluation_config_path());
  const std::vector<int> subset = tools::evaluation_vertices(horse(), config);
  for (const char* part : {"Head", "Mouth", "LEar", "REar", "Tail3", "LFLeg4", "RBToe"}) {
    for (int v : horse().parts.at(part)) EXPECT_FALSE(std::binary_search(subset.begin(), subset.end(), v)) << part;
  }
  for (const char* part : {"Spine1", "LFLeg1", "RBLeg2", "Neck1"}) {
    for (int v : horse().parts.at(part)) EXPECT_TRUE(std::binary_search(subset.begin(), subset.end(), v)) << part;
  }
}

TEST(EvaluationSubset, UnknownPartNameIsOneErrorNamingTheConfigAndTheKey) {
  try {
    tools::evaluation_vertices(horse(), config_excluding({"Head", "Hoof"}));
    FAIL() << "no error";
  } catch (const varen::Error& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("test-evaluation.json"), std::string::npos) << message;
    EXPECT_NE(message.find("exclude_parts[1]"), std::string::npos) << message;
    EXPECT_NE(message.find("'Hoof'"), std::string::npos) << message;
    EXPECT_NE(message.find("LFToe"), std::string::npos) << message;  // the known parts are listed
  }
}

TEST(Evaluation, RegistrationTwoMillimetresOutsideTheTruthMeasuresTwoMillimetres) {
  BatchOutTree tree;
  const model::TriangleMesh truth = posed_horse(0.4);
  tree.write_frame("horse_a", "walk", "frame_000000", offset_along_normals(truth, 0.002), truth.vertices);
  write_truth(tree, "walk", "frame_000000", truth);
  tools::EvaluationOptions options;
  options.ground_truth_dir = tree.path("gt");
  const tools::EvaluationResult result = tools::evaluate_batch_outputs(tools::read_batch_outputs(tree.root().string()),
                                                                       horse(), config_excluding({"Head"}), options);
  ASSERT_EQ(result.sequences.size(), 1u);
  const tools::FrameEvaluation& frame = result.sequences[0].frames.at(0);
  ASSERT_TRUE(frame.ok) << frame.reason;
  EXPECT_EQ(frame.mesh_source, "model");
  // Every vertex moved by exactly 2 mm.
  ASSERT_TRUE(frame.vertex_error.has_value());
  EXPECT_NEAR(frame.vertex_error->mean, 2.0, kFloatMm);
  EXPECT_NEAR(frame.vertex_error->max, 2.0, kFloatMm);
  // The scan is the truth's vertices: each moved vertex has its own original 2 mm away, and
  // nothing nearer where the surface is smooth (vertex spacing is centimetres).
  EXPECT_NEAR(frame.surface.mesh_to_scan.median, 2.0, kFloatMm);
  EXPECT_LE(frame.surface.mesh_to_scan.max, 2.0 + kFloatMm);
  // Each scan point has the moved copy of itself at 2 mm; the moved surface is nowhere much nearer.
  EXPECT_LE(frame.surface.scan_to_mesh.max, 2.0 + kFloatMm);
  EXPECT_GT(frame.surface.scan_to_mesh.median, 1.8);
  EXPECT_DOUBLE_EQ(frame.surface.chamfer_mm, 0.5 * (frame.surface.mesh_to_scan.mean + frame.surface.scan_to_mesh.mean));
  EXPECT_EQ(frame.surface.mesh_to_scan.count, result.subset_vertices);
  EXPECT_EQ(result.subset_vertices, horse().num_vertices() - static_cast<int>(horse().parts.at("Head").size()));
}

TEST(Evaluation, ScanToMeshSkipsScanPointsOfExcludedParts) {
  BatchOutTree tree;
  const model::TriangleMesh truth = posed_horse(0.0);
  // A scan of the head alone: the centroids of the triangles whose corners are all head vertices.
  const std::vector<int>& head = horse().parts.at("Head");
  std::vector<Eigen::RowVector3d> centroids;
  for (int f = 0; f < truth.num_faces(); ++f) {
    bool in_head = true;
    for (int c = 0; c < 3; ++c)
      in_head = in_head && std::find(head.begin(), head.end(), truth.faces(f, c)) != head.end();
    if (in_head) {
      centroids.push_back((truth.vertices.row(truth.faces(f, 0)) + truth.vertices.row(truth.faces(f, 1)) +
                           truth.vertices.row(truth.faces(f, 2))) /
                          3.0);
    }
  }
  ASSERT_GT(centroids.size(), 10u);
  Eigen::MatrixX3d scan(static_cast<Eigen::Index>(centroids.size()), 3);
  for (size_t i = 0; i < centroids.size(); ++i) scan.row(static_cast<Eigen::Index>(i)) = centroids[i];
  tree.write_frame("horse_a", "walk", "frame_000000", truth, scan);
  const tools::EvaluationResult with_head =
      tools::evaluate_batch_outputs(tools::read_batch_outputs(tree.root().string()), horse(), config_excluding({}));
  const tools::EvaluationResult without_head = tools::evaluate_batch_outputs(
      tools::read_batch_outputs(tree.root().string()), horse(), config_excluding({"Head"}));
  EXPECT_EQ(with_head.sequences[0].frames[0].surface.scan_to_mesh.count, scan.rows());
  EXPECT_EQ(without_head.sequences[0].frames[0].surface.scan_to_mesh.count, 0);
}

TEST(Evaluation, RefinedMeshIsMeasuredWhenPresentAndNamed) {
  BatchOutTree tree;
  const model::TriangleMesh truth = posed_horse(0.2);
  const std::string dir =
      tree.write_frame("horse_a", "walk", "frame_000000", offset_along_normals(truth, 0.003), truth.vertices);
  model::write_mesh_ply(dir + "/refined.ply", truth);
  write_truth(tree, "walk", "frame_000000", truth);
  tools::EvaluationOptions options;
  options.ground_truth_dir = tree.path("gt");
  const tools::EvaluationResult result = tools::evaluate_batch_outputs(tools::read_batch_outputs(tree.root().string()),
                                                                       horse(), config_excluding({}), options);
  const tools::FrameEvaluation& frame = result.sequences[0].frames[0];
  EXPECT_EQ(frame.mesh_source, "refined");
  EXPECT_NEAR(frame.vertex_error->max, 0.0, kFloatMm);
  EXPECT_NEAR(frame.surface.mesh_to_scan.max, 0.0, kFloatMm);
}

// The model fit and the refined mesh side by side, over the subset and where the scan has data.
// The scan is the truth's vertices outside the Pelvis: within a 1.5 mm coverage radius each
// refined vertex (1 mm off its truth) has data exactly when it is not a Pelvis vertex (vertex
// spacing is centimetres). The model fit is 2 mm off outside the Pelvis and 6 mm inside it.
TEST(Evaluation, ModelFitAndRefinedErrorsSideBySideWhereTheScanHasData) {
  BatchOutTree tree;
  const model::TriangleMesh truth = posed_horse(0.1);
  const std::vector<int>& pelvis = horse().parts.at("Pelvis");
  const std::set<int> in_pelvis(pelvis.begin(), pelvis.end());
  model::TriangleMesh model_fit = offset_along_normals(truth, 0.002);
  const model::TriangleMesh far = offset_along_normals(truth, 0.006);
  for (int v : pelvis) model_fit.vertices.row(v) = far.vertices.row(v);
  Eigen::MatrixX3d scan(truth.num_vertices() - static_cast<Eigen::Index>(pelvis.size()), 3);
  for (Eigen::Index v = 0, row = 0; v < truth.num_vertices(); ++v)
    if (!in_pelvis.count(static_cast<int>(v))) scan.row(row++) = truth.vertices.row(v);
  const std::string dir = tree.write_frame("horse_a", "walk", "frame_000000", model_fit, scan);
  model::write_mesh_ply(dir + "/refined.ply", offset_along_normals(truth, 0.001));
  write_truth(tree, "walk", "frame_000000", truth);
  tools::EvaluationOptions options;
  options.ground_truth_dir = tree.path("gt");
  options.coverage_radius = 0.0015;
  const tools::EvaluationResult result = tools::evaluate_batch_outputs(tools::read_batch_outputs(tree.root().string()),
                                                                       horse(), config_excluding({"Head"}), options);
  const tools::FrameEvaluation& frame = result.sequences.at(0).frames.at(0);
  ASSERT_TRUE(frame.truth_errors.has_value()) << frame.reason;
  const tools::TruthErrors& t = *frame.truth_errors;
  const double subset = result.subset_vertices, with_pelvis = static_cast<double>(pelvis.size());
  EXPECT_NEAR(t.model_fit.mean, (2.0 * (subset - with_pelvis) + 6.0 * with_pelvis) / subset, kFloatMm);
  ASSERT_TRUE(t.refined.has_value());
  EXPECT_NEAR(t.refined->mean, 1.0, kFloatMm);
  EXPECT_EQ(t.with_data_vertices, result.subset_vertices - static_cast<int>(pelvis.size()));
  EXPECT_NEAR(t.model_fit_with_data.mean, 2.0, kFloatMm);
  EXPECT_NEAR(t.model_fit_with_data.max, 2.0, kFloatMm);
  ASSERT_TRUE(t.refined_with_data.has_value());
  EXPECT_NEAR(t.refined_with_data->mean, 1.0, kFloatMm);
  // The measured mesh's vertex error is the refined one's; the summary carries both.
  EXPECT_NEAR(frame.vertex_error->mean, 1.0, kFloatMm);
  const tools::GroupSummary& s = result.sequences[0].summary;
  EXPECT_EQ(s.refined_frames, 1);
  EXPECT_EQ(s.with_data_frames, 1);
  EXPECT_NEAR(s.model_with_data_mean_mm, 2.0, kFloatMm);
  EXPECT_NEAR(s.refined_with_data_mean_mm, 1.0, kFloatMm);
  EXPECT_NEAR(s.model_vertex_error_mean_mm, t.model_fit.mean, 1e-12);
  EXPECT_NEAR(result.coverage_radius_mm, 1.5, 1e-12);
}

TEST(Evaluation, ARefinedFrameWithoutItsModelFitIsFailedWithTheReason) {
  BatchOutTree tree;
  const model::TriangleMesh truth = posed_horse(0.0);
  tree.write_frame("horse_a", "walk", "frame_000000", truth, truth.vertices, "ok", "", {}, "refined.ply");
  write_truth(tree, "walk", "frame_000000", truth);
  tools::EvaluationOptions options;
  options.ground_truth_dir = tree.path("gt");
  const tools::EvaluationResult result = tools::evaluate_batch_outputs(tools::read_batch_outputs(tree.root().string()),
                                                                       horse(), config_excluding({}), options);
  const tools::FrameEvaluation& frame = result.sequences.at(0).frames.at(0);
  EXPECT_FALSE(frame.ok);
  EXPECT_NE(frame.reason.find("model.ply missing"), std::string::npos) << frame.reason;
}

TEST(Evaluation, PrototypeGroundTruthFromParamsIsEvaluatedWithTheModel) {
  BatchOutTree tree;
  model::Params params = model::Params::zero(horse());
  params.betas = Eigen::VectorXd::Constant(horse().num_betas(), 0.5);
  params.transl = Eigen::Vector3d(0.3, 0.0, -0.2);
  model::TriangleMesh truth;
  truth.vertices = model::evaluate(horse(), params).vertices;
  truth.faces = horse().faces;
  tree.write_frame("horse_a", "", "prototype", offset_along_normals(truth, -0.001), truth.vertices);
  std::filesystem::create_directories(tree.root() / "gt" / "horse_a" / "prototype");
  model::write_params(tree.path("gt/horse_a/prototype/scan.params.json"), params, horse());
  tools::EvaluationOptions options;
  options.ground_truth_dir = tree.path("gt");
  const tools::EvaluationResult result = tools::evaluate_batch_outputs(tools::read_batch_outputs(tree.root().string()),
                                                                       horse(), config_excluding({}), options);
  ASSERT_EQ(result.prototypes.size(), 1u);
  ASSERT_TRUE(result.prototypes[0].vertex_error.has_value());
  EXPECT_NEAR(result.prototypes[0].vertex_error->mean, 1.0, kFloatMm);
  EXPECT_EQ(result.prototype_summary.ok_frames, 1);
  EXPECT_EQ(result.run.frames, 0);  // Prototypes are summarised apart from sequence frames.
}

TEST(Evaluation, SequenceSummaryAveragesFramesAndNamesWorstAndMedian) {
  BatchOutTree tree;
  const model::TriangleMesh truth = posed_horse(0.3);
  const double shifts_mm[] = {1.0, 3.0, 2.0};
  for (int f = 0; f < 3; ++f) {
    const std::string frame = "frame_00000" + std::to_string(f);
    tree.write_frame("horse_a", "walk", frame, offset_along_normals(truth, 1e-3 * shifts_mm[f]), truth.vertices);
    write_truth(tree, "walk", frame, truth);
  }
  tools::EvaluationOptions options;
  options.ground_truth_dir = tree.path("gt");
  options.threads = 2;
  const tools::EvaluationResult result = tools::evaluate_batch_outputs(tools::read_batch_outputs(tree.root().string()),
                                                                       horse(), config_excluding({"Head"}), options);
  const tools::GroupSummary& s = result.sequences.at(0).summary;
  EXPECT_EQ(s.ok_frames, 3);
  EXPECT_NEAR(s.vertex_error_mean_mm, 2.0, kFloatMm);
  EXPECT_NEAR(s.vertex_error_max_mm, 3.0, kFloatMm);
  EXPECT_EQ(s.worst_frame, "frame_000001");
  EXPECT_EQ(s.median_frame, "frame_000002");
  EXPECT_NEAR(result.run.vertex_error_mean_mm, 2.0, kFloatMm);
}

TEST(Evaluation, BrokenFramesAreFailedWithTheirReasonAndTheRestIsMeasured) {
  BatchOutTree tree;
  const model::TriangleMesh truth = posed_horse(0.0);
  tree.write_frame("horse_a", "walk", "frame_000000", truth, truth.vertices);
  tree.write_frame("horse_a", "walk", "frame_000001", truth, truth.vertices, "failed", "empty after cleaning");
  const std::string no_scan = tree.write_frame("horse_a", "walk", "frame_000002", truth, truth.vertices);
  std::filesystem::remove(no_scan + "/scan.ply");
  const std::string no_metrics = tree.write_frame("horse_a", "walk", "frame_000003", truth, truth.vertices);
  std::filesystem::remove(no_metrics + "/metrics.json");
  const std::string corrupt = tree.write_frame("horse_a", "walk", "frame_000004", truth, truth.vertices);
  varen::write_file_atomically(corrupt + "/model.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 9\n");
  const std::string flagged =
      tree.write_frame("horse_a", "walk", "frame_000005", truth, truth.vertices, "ok", "", {"few_points"});

  const tools::EvaluationResult result =
      tools::evaluate_batch_outputs(tools::read_batch_outputs(tree.root().string()), horse(), config_excluding({}));
  const std::vector<tools::FrameEvaluation>& frames = result.sequences.at(0).frames;
  ASSERT_EQ(frames.size(), 6u);
  EXPECT_TRUE(frames[0].ok);
  EXPECT_FALSE(frames[1].ok);
  EXPECT_EQ(frames[1].reason, "empty after cleaning");
  EXPECT_FALSE(frames[2].ok);
  EXPECT_EQ(frames[2].reason, "scan.ply missing");
  EXPECT_FALSE(frames[3].ok);
  EXPECT_EQ(frames[3].reason, "metrics.json missing");
  EXPECT_FALSE(frames[4].ok);
  EXPECT_NE(frames[4].reason.find("model.ply"), std::string::npos) << frames[4].reason;
  EXPECT_TRUE(frames[5].ok);
  EXPECT_EQ(frames[5].flags, std::vector<std::string>{"few_points"});
  EXPECT_EQ(result.run.frames, 6);
  EXPECT_EQ(result.run.ok_frames, 2);
  EXPECT_EQ(result.run.failed_frames, 4);
}

TEST(BatchOutputs, MissingFolderIsOneErrorNamingIt) {
  try {
    tools::read_batch_outputs("/nonexistent/varen-out");
    FAIL() << "no error";
  } catch (const varen::Error& error) {
    EXPECT_NE(std::string(error.what()).find("/nonexistent/varen-out"), std::string::npos) << error.what();
  }
  BatchOutTree empty;
  EXPECT_THROW(tools::read_batch_outputs(empty.root().string()), varen::Error);
}

}  // namespace

namespace {

// The scan a frame is measured against is cleaned.ply, the scan the fit used, not the
// post-cleaned scan.ply: a registration 2 cm off everywhere, whose post-cleaned scan was cut to
// the points on it, is 20 mm off on the cleaned scan; without cleaned.ply eval measures scan.ply
// and says so in a note.
TEST(Evaluation, MeasuresTheCleanedScanAndFallsBackToScanPlyWithANote) {
  BatchOutTree tree;
  const model::TriangleMesh truth = posed_horse(0.0);
  const model::TriangleMesh registration = offset_along_normals(truth, 0.02);
  const std::string dir = tree.write_frame("horse_a", "walk", "frame_000000", registration, registration.vertices);
  varen::cleaning::write_point_cloud_ply(dir + "/cleaned.ply", model::PointCloud{truth.vertices, {}, {}});

  const tools::EvaluationResult cleaned =
      tools::evaluate_batch_outputs(tools::read_batch_outputs(tree.root().string()), horse(), config_excluding({}));
  const tools::FrameEvaluation& frame = cleaned.sequences.at(0).frames.at(0);
  ASSERT_TRUE(frame.ok) << frame.reason;
  EXPECT_EQ(frame.scan_source, "cleaned");
  // Vertices 2 cm inside the registration's surface: at most 20 mm, less where the offset surfaces
  // of neighbouring capsules cross (the median is about 18 mm on this horse).
  EXPECT_GT(frame.surface.scan_to_mesh.median, 15.0);
  EXPECT_LT(frame.surface.scan_to_mesh.max, 20.0 + kFloatMm);
  EXPECT_TRUE(cleaned.notes.empty());

  std::filesystem::remove(dir + "/cleaned.ply");
  const tools::EvaluationResult fallback =
      tools::evaluate_batch_outputs(tools::read_batch_outputs(tree.root().string()), horse(), config_excluding({}));
  const tools::FrameEvaluation& post = fallback.sequences.at(0).frames.at(0);
  ASSERT_TRUE(post.ok) << post.reason;
  EXPECT_EQ(post.scan_source, "post-cleaned");
  EXPECT_LT(post.surface.scan_to_mesh.max, kFloatMm);
  ASSERT_EQ(fallback.notes.size(), 1u);
  EXPECT_NE(fallback.notes[0].find("1 frames have no cleaned.ply"), std::string::npos) << fallback.notes[0];
}

}  // namespace
