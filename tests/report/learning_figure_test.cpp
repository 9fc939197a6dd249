// The learned deformers' figure: its layout, heat maps whose colours follow each row's distance to
// the scan, the part and muscle-driver panels, and the choice of frames on a run tree.

#include <gtest/gtest.h>

#include <cmath>

#include "support/batch_out_tree.h"
#include "support/capsule_horse_model.h"
#include "varen/learning/deformation_features.h"
#include "varen/model/error.h"
#include "varen/model/evaluate.h"
#include "varen/model/io/params_io.h"
#include "varen/tools/batch/run_outputs.h"
#include "varen/tools/report/learning_figure.h"

namespace varen::tools {
namespace {

constexpr int kWidth = 120, kHeight = 90, kSpacing = 4;

// The capsule horse with one muscle per non-root part, each moved by its own joint's x feature.
model::BodyModel horse_with_muscles() {
  model::BodyModel model = testing::make_capsule_horse_model(6);
  const int P = 4 * (model.num_joints() - 1) + 2;
  model::MuscleDeformer deformer;
  std::vector<int> joints;
  for (const auto& [name, ids] : model.parts) {
    const int joint = model.joint_index(name);
    if (joint == 0 || ids.empty()) continue;
    deformer.vertex_lists.push_back(ids);
    Eigen::MatrixXd decoder = Eigen::MatrixXd::Zero(3 * ids.size(), P);
    decoder.col(4 * (joint - 1) + 1).setConstant(0.01);
    deformer.decoders.push_back(decoder);
    joints.push_back(joint);
  }
  deformer.A = Eigen::MatrixXd::Ones(joints.size(), P);
  deformer.W_m = Eigen::MatrixXd::Ones(joints.size(), P);
  model.muscles = deformer;
  return model;
}

model::TriangleMesh posed_mesh(const model::BodyModel& model, const model::Params& params) {
  model::TriangleMesh mesh;
  mesh.vertices = model::evaluate(model, params).vertices;
  mesh.faces = model.faces;
  return mesh;
}

// Pixels of panel (column, line) for which `test(r, g, b)` holds.
template <typename Test>
int count_pixels(const RgbImage& image, int column, int line, Test test) {
  int n = 0;
  for (int y = line * (kHeight + kSpacing); y < line * (kHeight + kSpacing) + kHeight; ++y)
    for (int x = column * (kWidth + kSpacing); x < column * (kWidth + kSpacing) + kWidth; ++x) {
      const std::uint8_t* p = image.pixel(x, y);
      n += test(p[0], p[1], p[2]) ? 1 : 0;
    }
  return n;
}

bool reddish(int r, int g, int b) { return r > 120 && r > 2 * g && r > 2 * b; }
bool bluish(int r, int, int b) { return b > 60 && b > r + 30; }
bool saturated(int r, int g, int b) { return std::max({r, g, b}) - std::min({r, g, b}) > 40; }
bool non_white(int r, int g, int b) { return r < 250 || g < 250 || b < 250; }

LearningFigureOptions small_panels() {
  LearningFigureOptions options;
  options.panel_width = kWidth;
  options.panel_height = kHeight;
  return options;
}

TEST(LearningFigure, EachRowsHeatMapFollowsItsDistanceToTheScan) {
  const model::BodyModel model = horse_with_muscles();
  model::Params params = model::Params::zero(model);
  params.body_pose.col(0).setConstant(0.3);
  learning::PosedRows posed;
  posed.params = params;
  posed.meshes = {posed_mesh(model, params), posed_mesh(model, params)};
  posed.scan.points = posed.meshes[0].vertices;
  // The second row far from every scan point: beyond the clip everywhere.
  const Eigen::RowVector3d extent =
      posed.meshes[0].vertices.colwise().maxCoeff() - posed.meshes[0].vertices.colwise().minCoeff();
  ASSERT_GT(extent.norm(), 0.04);
  posed.meshes[1].vertices.rowwise() += Eigen::RowVector3d(0, 0, 2.0 * extent.norm());
  const std::vector<learning::DeformerRow> rows = {{"baseline", "a", model, model::PoseCorrectives::None},
                                                   {"muscles", "b", model, model::PoseCorrectives::Auto}};
  const LearningFigure figure = learning_figure(posed, rows, small_panels());
  EXPECT_EQ(figure.image.width, 3 * kWidth + 2 * kSpacing);
  EXPECT_EQ(figure.image.height, 3 * kHeight + 2 * kSpacing);
  EXPECT_EQ(figure.coloured_row, "muscles");
  for (int column : {1, 2}) {
    EXPECT_EQ(count_pixels(figure.image, column, 1, reddish), 0) << "on the scan, column " << column;
    EXPECT_GT(count_pixels(figure.image, column, 1, bluish), 100) << "on the scan, column " << column;
    EXPECT_GT(count_pixels(figure.image, column, 2, reddish), 100) << "far from the scan, column " << column;
    EXPECT_EQ(count_pixels(figure.image, column, 2, bluish), 0) << "far from the scan, column " << column;
  }
  EXPECT_GT(count_pixels(figure.image, 0, 0, non_white), 100) << "the scan";
  EXPECT_GT(count_pixels(figure.image, 1, 0, saturated), 100) << "the parts";
  EXPECT_GT(count_pixels(figure.image, 2, 0, saturated), 100) << "the muscles' drivers";

  // At the rest pose no muscle moves: the drivers' panel is grey.
  posed.params = model::Params::zero(model);
  posed.meshes = {posed_mesh(model, posed.params), posed_mesh(model, posed.params)};
  posed.scan.points = posed.meshes[0].vertices;
  const LearningFigure rest = learning_figure(posed, rows, small_panels());
  EXPECT_GT(count_pixels(rest.image, 1, 0, saturated), 100);
  EXPECT_EQ(count_pixels(rest.image, 2, 0, saturated), 0);
  EXPECT_GT(count_pixels(rest.image, 2, 0, non_white), 100);
}

TEST(LearningFigure, WithoutAMuscleRowThePartPanelsStayEmpty) {
  const model::BodyModel model = horse_with_muscles();
  learning::PosedRows posed;
  posed.params = model::Params::zero(model);
  posed.meshes = {posed_mesh(model, posed.params)};
  posed.scan.points = posed.meshes[0].vertices;
  const std::vector<learning::DeformerRow> baseline = {{"baseline", "a", model, model::PoseCorrectives::None}};
  const LearningFigure figure = learning_figure(posed, baseline, small_panels());
  EXPECT_TRUE(figure.coloured_row.empty());
  EXPECT_EQ(figure.image.height, 2 * kHeight + kSpacing);
  EXPECT_EQ(count_pixels(figure.image, 1, 0, non_white), 0);
  EXPECT_EQ(count_pixels(figure.image, 2, 0, non_white), 0);
  posed.meshes.clear();
  EXPECT_THROW(learning_figure(posed, baseline, small_panels()), Error);
}

TEST(LearningFigure, EachTestSetShowsItsFrameFarthestFromTheRestPoseOrTheOneAskedFor) {
  const model::BodyModel model = testing::make_capsule_horse_model(6);
  testing::BatchOutTree tree;
  // Pose sizes per frame: horse_0 (in-shape, frames 1 and 3 held out) and horse_1 (out-shape).
  const double sizes[2][4] = {{0.9, 0.5, 0.1, 0.3}, {0.2, 0.1, 0.6, 0.4}};
  for (int h = 0; h < 2; ++h) {
    for (int t = 0; t < 4; ++t) {
      model::Params params = model::Params::zero(model);
      params.body_pose.col(2).setConstant(sizes[h][t]);
      const std::string dir = tree.write_frame("horse_" + std::to_string(h), "walk", "frame_00000" + std::to_string(t),
                                               posed_mesh(model, params), posed_mesh(model, params).vertices);
      model::write_params(dir + "/params.json", params, model);
    }
  }
  const BatchOutputs outputs = read_batch_outputs(tree.root().string());
  learning::HoldoutOptions holdout;
  holdout.every_kth_frame = 2;
  holdout.horses = {"horse_1"};
  const std::vector<learning::TrackedFrame> chosen = learning_figure_frames(outputs, holdout, model);
  ASSERT_EQ(chosen.size(), 2u);
  EXPECT_EQ(chosen[0].horse + "/" + chosen[0].frame, "horse_0/frame_000001");
  EXPECT_EQ(chosen[1].horse + "/" + chosen[1].frame, "horse_1/frame_000002");
  const std::vector<learning::TrackedFrame> asked =
      learning_figure_frames(outputs, holdout, model, {"horse_0/walk/frame_000003"});
  ASSERT_EQ(asked.size(), 2u);
  EXPECT_EQ(asked[0].frame, "frame_000003");
  EXPECT_EQ(asked[1].frame, "frame_000002");
  try {
    learning_figure_frames(outputs, holdout, model, {"horse_0/walk/frame_000000"});
    ADD_FAILURE() << "a training frame was accepted";
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find(tree.root().string()), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find("horse_0/walk/frame_000000"), std::string::npos) << error.what();
  }
}

}  // namespace
}  // namespace varen::tools
