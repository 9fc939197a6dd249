// The model frame: the default horse turned into the official VAREN's frame (x forward, z up)
// loads back into the canonical frame exactly, its axes are detected from the skeleton, and
// parameters round-trip through the model's own frame.

#include "varen/model/model_frame.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>

#include "scratch_dir.h"
#include "support/default_horse.h"
#include "support/test_models.h"
#include "varen/model/error.h"
#include "varen/model/evaluate.h"
#include "varen/model/io/model_files.h"
#include "varen/model/io/model_npz.h"
#include "varen/model/io/model_preparation.h"
#include "varen/model/io/params_io.h"

namespace varen::model {
namespace {

const char kVarenAxes[] = "x-forward,z-up";

// `model` as a file in the frame `axes` would hold it: the arrays turned by C^T, nothing recorded.
BodyModel as_file_in_frame(const BodyModel& model, const std::string& axes) {
  BodyModel file = rotate_model(model, canonical_rotation(parse_model_axes(axes, "test")).transpose());
  file.own_to_canonical.setIdentity();
  return file;
}

TEST(ModelAxes, ParseAndNameRoundTrip) {
  const ModelAxes varen = parse_model_axes(kVarenAxes, "--model-axes");
  EXPECT_EQ(varen.forward_axis, 0);
  EXPECT_EQ(varen.up_axis, 2);
  EXPECT_EQ(model_axes_name(varen), kVarenAxes);
  EXPECT_EQ(parse_model_axes("y-up,x-forward", "f"), canonical_axes());
  EXPECT_EQ(model_axes_name(parse_model_axes("-z-forward,y-up", "f")), "-z-forward,y-up");
  // C maps forward to +x and up to +y, and is a rotation.
  const Eigen::Matrix3d C = canonical_rotation(varen);
  EXPECT_TRUE((C * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitX()));
  EXPECT_TRUE((C * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d::UnitY()));
  EXPECT_DOUBLE_EQ(C.determinant(), 1.0);
  EXPECT_EQ(axes_of_rotation(C), varen);
  for (const char* bad : {"x-forward", "x-forward,x-up", "x-up,y-up", "w-forward,y-up", "x-forward,y-down"})
    EXPECT_THROW(parse_model_axes(bad, "--model-axes"), Error) << bad;
}

TEST(ModelFrame, DetectsTheAxesOfTheDefaultHorseAndOfItInVarensFrame) {
  const BodyModel& horse = testing::built_default_horse();
  AxisDetectionOptions options;
  options.up_from = {"LFToe", "RFToe", "LBToe", "RBToe"};
  options.up_to = {"LScapula", "RScapula", "Spine2"};
  options.forward_from = {"Tail1", "Tail2"};
  options.forward_to = {"Head"};
  EXPECT_EQ(detect_model_axes(horse, options, "horse"), canonical_axes());
  EXPECT_EQ(detect_model_axes(as_file_in_frame(horse, kVarenAxes), options, "varen"),
            parse_model_axes(kVarenAxes, "test"));
  EXPECT_EQ(detect_model_axes(as_file_in_frame(horse, "-y-forward,-x-up"), options, "odd"),
            parse_model_axes("-y-forward,-x-up", "test"));
  // A skeleton turned 45 degrees about up is between two axes: refused, not rounded.
  BodyModel turned = horse;
  turned.v_template = horse.v_template * Eigen::AngleAxisd(0.25 * M_PI, Eigen::Vector3d::UnitY()).matrix();
  EXPECT_THROW(detect_model_axes(turned, options, "turned"), Error);
  // Names the model lacks: nothing detected.
  options.forward_to = {"Trunk"};
  EXPECT_FALSE(detect_model_axes(horse, options, "horse").has_value());
}

TEST(ModelFrame, TheDefaultHorseInVarensFrameLoadsBackToTheCanonicalFrameExactly) {
  const BodyModel& horse = testing::built_default_horse();
  const BodyModel file = as_file_in_frame(horse, kVarenAxes);
  // The file really is z up: the withers are above the hooves along z.
  EXPECT_GT(file.v_template.col(2).maxCoeff() - file.v_template.col(2).minCoeff(), 1.5);

  const PreparedModel prepared = prepare_model(file, "varen-frame", {});
  EXPECT_EQ(prepared.axes_origin, "detected");
  const BodyModel& back = prepared.model;
  EXPECT_EQ(back.own_to_canonical, canonical_rotation(parse_model_axes(kVarenAxes, "test")));
  EXPECT_EQ(back.v_template, horse.v_template);
  EXPECT_EQ(back.shapedirs, horse.shapedirs);
  ASSERT_TRUE(back.has_muscles());
  EXPECT_EQ(back.muscles->A, horse.muscles->A);
  EXPECT_EQ(back.muscles->W_m, horse.muscles->W_m);
  EXPECT_EQ(back.muscles->decoders, horse.muscles->decoders);
  EXPECT_EQ(back.landmarks, horse.landmarks);

  for (std::uint32_t seed : {1u, 2u}) {
    const Params params = testing::make_random_params(horse, seed, 0.4);
    const ModelOutput a = evaluate(horse, params), b = evaluate(back, params);
    EXPECT_LE((a.vertices - b.vertices).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LE((a.joints - b.joints).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(ModelFrame, RotationCarriesMusclesAndPoseBlendShapesOverExactly) {
  // A random model with both correctives: the file's own frame posed with own-frame parameters
  // gives the same surface as the canonical model posed with canonical parameters.
  const BodyModel file = testing::make_random_model(testing::RandomModelSpec::small());
  const BodyModel canonical = rotate_model(file, canonical_rotation(parse_model_axes("-y-forward,x-up", "test")));
  for (PoseCorrectives correctives : {PoseCorrectives::Muscles, PoseCorrectives::PoseBlendShapes}) {
    EvaluateOptions options;
    options.correctives = correctives;
    const Params params = testing::make_random_params(canonical, 5, 0.5);
    const Params own = params_in_own_frame(canonical, params);
    const Eigen::MatrixX3d in_canonical = evaluate(canonical, params, options).vertices;
    const Eigen::MatrixX3d in_own = evaluate(file, own, options).vertices;
    EXPECT_LE((in_canonical - in_own).cwiseAbs().maxCoeff(), 1e-12);
    // Without the transl correction the root joint would move: this checks it is not a no-op.
    EXPECT_GT((own.transl - params.transl).norm(), 0.0);
  }
}

TEST(ModelFrame, ParamsRoundTripThroughTheOwnFrame) {
  const BodyModel canonical = prepare_model(as_file_in_frame(testing::built_default_horse(), kVarenAxes), "m", {}).model;
  const Params params = testing::make_random_params(canonical, 3, 0.5);
  const Params back = params_from_own_frame(canonical, params_in_own_frame(canonical, params));
  EXPECT_LE((back.global_orient - params.global_orient).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LE((back.transl - params.transl).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(back.body_pose, params.body_pose);
  EXPECT_EQ(back.betas, params.betas);

  // Files hold the own frame: the file's numbers are the own-frame ones, and read back.
  const testing::ScratchDir dir;
  const std::string path = (dir.path() / "params.json").string();
  write_params(path, params, canonical);
  const BodyModel own_frame_view = as_file_in_frame(canonical, kVarenAxes);
  const Params on_disk = read_params(path, own_frame_view);
  EXPECT_LE((on_disk.global_orient - params_in_own_frame(canonical, params).global_orient).norm(), 1e-15);
  const Params read = read_params(path, canonical);
  EXPECT_LE((read.global_orient - params.global_orient).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LE((read.transl - params.transl).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(ModelFrame, CanonicalModelsKeepTheirParamsBitForBit) {
  const BodyModel& horse = testing::built_default_horse();
  const Params params = testing::make_random_params(horse, 4);
  const Params own = params_in_own_frame(horse, params);
  EXPECT_EQ(own.global_orient, params.global_orient);
  EXPECT_EQ(own.transl, params.transl);
  EXPECT_EQ(own.body_pose, params.body_pose);
}

TEST(ModelFrame, TheArchiveStoresTheOwnFrameAndDeclaresIt) {
  const BodyModel canonical = prepare_model(as_file_in_frame(testing::built_default_horse(), kVarenAxes), "m", {}).model;
  const testing::ScratchDir dir;
  const std::string path = (dir.path() / "model.npz").string();
  save_model_npz(canonical, path);
  const BodyModel raw = load_model_npz(path);
  EXPECT_EQ(raw.declared_axes, kVarenAxes);
  EXPECT_EQ(raw.v_template, as_file_in_frame(canonical, kVarenAxes).v_template);
  const BodyModel loaded = load_model(path);
  EXPECT_EQ(loaded.v_template, canonical.v_template);
  EXPECT_EQ(loaded.own_to_canonical, canonical.own_to_canonical);
  EXPECT_TRUE(loaded.declared_axes.empty());
}

TEST(ModelFrame, TheDeclaredFrameWinsOverDetection) {
  const BodyModel& horse = testing::built_default_horse();
  ModelPreparationOptions options;
  options.axes = "-x-forward,y-up";
  const PreparedModel prepared = prepare_model(horse, "horse", options);
  EXPECT_EQ(prepared.axes_origin, "option");
  // Declared backwards: the model is turned 180 degrees about up.
  EXPECT_DOUBLE_EQ(prepared.model.v_template(0, 0), -horse.v_template(0, 0));
  EXPECT_DOUBLE_EQ(prepared.model.v_template(0, 2), -horse.v_template(0, 2));
  options.axes = "x-forward,x-up";
  EXPECT_THROW(prepare_model(horse, "horse", options), Error);
}

}  // namespace
}  // namespace varen::model
