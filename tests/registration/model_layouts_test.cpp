// The shipped configs on the default model written in other layouts: the official VAREN download
// (as it is and rotated into VAREN's frame, x forward and z up) and an hSMAL pickle (36 joints, no
// scapulae, no muscles). Every config must resolve to what it resolves to on the default model's
// own archive, name for name; on hSMAL the scapulae are skipped, reported once per config file.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "model/scratch_dir.h"
#include "support/cli_run.h"
#include "support/default_horse.h"
#include "support/hsmal_layout.h"
#include "varen/model/io/atomic_file.h"
#include "varen/cleaning/box_postclean.h"
#include "varen/model/error.h"
#include "varen/model/io/config_names.h"
#include "varen/model/io/model_files.h"
#include "varen/model/io/official_model_writer.h"
#include "varen/model/model_frame.h"
#include "varen/registration/frame_quality.h"
#include "varen/registration/schedule.h"
#include "varen/registration/vertex_error.h"
#include "varen/tools/evaluation/evaluation_subset.h"

namespace varen {
namespace {

namespace fs = std::filesystem;

// The default model's low-resolution prefix, which the official layouts do not record.
int default_low_res() { return testing::built_default_horse().low_res_vertex_count; }

model::BodyModel load_with_prefix(const std::string& path) {
  model::ModelPreparationOptions options;
  options.low_res_vertices = default_low_res();
  return model::load_prepared_model(path, options).model;
}

std::map<std::string, Eigen::Vector3d> prior_weights_by_name(const registration::Schedule& schedule,
                                                             const model::BodyModel& model) {
  std::map<std::string, Eigen::Vector3d> weights;
  for (int j = 1; j < model.num_joints(); ++j)
    weights[model.joint_names[static_cast<size_t>(j)]] = schedule.joint_prior_weights[static_cast<size_t>(j)];
  return weights;
}

std::vector<std::string> group_parts(const registration::QualityConfig& config) {
  std::vector<std::string> parts;
  for (const registration::PartGroup& group : config.groups) {
    parts.push_back(group.name + ":");
    parts.insert(parts.end(), group.parts.begin(), group.parts.end());
  }
  return parts;
}

std::vector<cleaning::OrientedBox> rest_boxes(const model::BodyModel& model) {
  model::TriangleMesh rest;
  rest.vertices = model.v_template;
  rest.faces = model.faces;
  return cleaning::part_boxes(rest, model, cleaning::read_postclean_config(cleaning::default_postclean_config_path()));
}

// Every shipped config on `other` against the default model; `skipped` are the joints `other`
// lacks, whose prior weights and landmarks defined by them have nothing to compare.
void expect_configs_resolve_as_on_the_default(const model::BodyModel& other, const std::vector<std::string>& skipped,
                                              const std::vector<std::string>& missing_landmarks) {
  const model::BodyModel& reference = testing::built_default_horse();
  SCOPED_TRACE(other.name);
  ASSERT_EQ(other.num_vertices(), reference.num_vertices());
  EXPECT_EQ(other.low_res_vertex_count, reference.low_res_vertex_count);
  ASSERT_TRUE(other.v_template.isApprox(reference.v_template, 1e-12)) << "not in the canonical frame";

  // The paper's 7 landmarks and the default model's other 6, from the rules alone.
  std::map<std::string, int> landmarks = reference.landmarks;
  for (const std::string& name : missing_landmarks) landmarks.erase(name);
  EXPECT_TRUE(other.landmarks == landmarks);

  for (const char* name : {"prototype", "tracking"}) {
    const std::string path = registration::shipped_schedule_path(name);
    const auto expected = prior_weights_by_name(registration::read_schedule(path, reference), reference);
    const auto weights = prior_weights_by_name(registration::read_schedule(path, other), other);
    for (const auto& [joint, weight] : expected)
      if (std::find(skipped.begin(), skipped.end(), joint) == skipped.end()) {
        EXPECT_EQ(weights.at(joint), weight) << joint;
      }
    EXPECT_EQ(weights.size() + skipped.size(), expected.size());
  }
  const std::string quality = registration::shipped_quality_config_path();
  EXPECT_EQ(group_parts(registration::read_quality_config(quality, other)),
            group_parts(registration::read_quality_config(quality, reference)));
  const std::string vertex_error = registration::shipped_vertex_error_config_path();
  EXPECT_EQ(registration::read_vertex_error_config(vertex_error, other).excluded_parts,
            registration::read_vertex_error_config(vertex_error, reference).excluded_parts);
  const tools::EvaluationConfig evaluation = tools::read_evaluation_config(tools::default_evaluation_config_path());
  EXPECT_EQ(tools::evaluation_vertices(other, evaluation), tools::evaluation_vertices(reference, evaluation));

  // hSMAL's Spine2 holds what were the scapulae's vertices, so the body box is the same box.
  const std::vector<cleaning::OrientedBox> boxes = rest_boxes(other), expected = rest_boxes(reference);
  ASSERT_EQ(boxes.size(), expected.size());
  for (size_t b = 0; b < boxes.size(); ++b) {
    EXPECT_EQ(boxes[b].name, expected[b].name);
    EXPECT_TRUE(boxes[b].center.isApprox(expected[b].center, 1e-9)) << boxes[b].name;
    EXPECT_TRUE(boxes[b].half_extents.isApprox(expected[b].half_extents, 1e-9)) << boxes[b].name;
  }
}

TEST(ModelLayouts, ShippedConfigsResolveOnTheDefaultModelInVarensLayoutInBothFrames) {
  testing::ScratchDir scratch;
  model::BodyModel model = testing::built_default_horse();
  model::save_varen_download(model, scratch.file("y-up"));
  model.own_to_canonical = model::canonical_rotation(model::parse_model_axes("x-forward,z-up", "test"));
  model::save_varen_download(model, scratch.file("z-up"));
  for (const char* folder : {"y-up", "z-up"}) {
    const model::PreparedModel prepared = [&] {
      model::ModelPreparationOptions options;
      options.low_res_vertices = default_low_res();
      return model::load_prepared_model(scratch.file(folder), options);
    }();
    EXPECT_EQ(prepared.axes_origin, "detected") << folder;
    expect_configs_resolve_as_on_the_default(prepared.model, {}, {});
  }
}

TEST(ModelLayouts, ShippedConfigsSkipTheScapulaeOfAnHsmalPickleOnceEach) {
  testing::ScratchDir scratch;
  const std::string path = scratch.file("HSMAL.pkl");
  model::save_smpl_pickle(testing::hsmal_layout(testing::built_default_horse()), path);
  ::testing::internal::CaptureStderr();
  const model::BodyModel hsmal = load_with_prefix(path);
  EXPECT_EQ(hsmal.num_joints(), 36);
  EXPECT_FALSE(hsmal.has_muscles());
  const std::vector<std::string> scapulae = {"LScapula", "RScapula"};
  EXPECT_EQ(model::missing_varen_joints(hsmal), scapulae);
  EXPECT_EQ(model::missing_varen_parts(hsmal), scapulae);
  EXPECT_TRUE(model::missing_varen_joints(testing::built_default_horse()).empty());
  EXPECT_TRUE(model::missing_varen_parts(testing::built_default_horse()).empty());
  expect_configs_resolve_as_on_the_default(hsmal, {"LScapula", "RScapula"}, {"withers"});
  // Read again, as a run does for every frame: nothing more is reported.
  expect_configs_resolve_as_on_the_default(hsmal, {"LScapula", "RScapula"}, {"withers"});
  const std::string warnings = ::testing::internal::GetCapturedStderr();
  // `varen model info` lists what the configs will skip.
  ASSERT_EQ(
      testing::run_varen("model info --model " + path + " --low-res-vertices " + std::to_string(default_low_res()),
                         scratch.path()),
      0);
  const nlohmann::json info = nlohmann::json::parse(read_file(scratch.file("stdout.txt")));
  EXPECT_EQ(info["varen_names_missing"]["joints"], nlohmann::json(scapulae));
  EXPECT_EQ(info["varen_names_missing"]["parts"], nlohmann::json(scapulae));
  for (const std::string config : {"tracking.json", "prototype.json", "postclean.json"}) {
    const std::string kind = config == "postclean.json" ? "part" : "joint";
    for (const std::string joint : {"LScapula", "RScapula"}) {
      size_t count = 0;
      std::istringstream lines(warnings);
      for (std::string line; std::getline(lines, line);)
        count += line.find(config + ": key '") != std::string::npos &&
                 line.find("has no " + kind + " '" + joint + "'; skipped") != std::string::npos;
      EXPECT_EQ(count, 1u) << config << " " << joint << "\n" << warnings;
    }
  }
}

TEST(ModelLayouts, ANameThatIsNeitherTheModelsNorVarensIsAnError) {
  const model::BodyModel hsmal = testing::hsmal_layout(testing::built_default_horse());
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(model::config_joint(hsmal, "LScapula", "c.json", "weights.LScapula"), -1);
  EXPECT_EQ(model::config_part(hsmal, "RScapula", "c.json", "parts[0]"), nullptr);
  EXPECT_EQ(model::config_joint(hsmal, "Head", "c.json", "weights.Head"), hsmal.joint_index("Head"));
  EXPECT_EQ(::testing::internal::GetCapturedStderr(),
            "warning: c.json: key 'weights.LScapula': model 'horse-default' has no joint 'LScapula'; skipped\n"
            "warning: c.json: key 'parts[0]': model 'horse-default' has no part 'RScapula'; skipped\n");
  try {
    model::config_part(hsmal, "Withers", "c.json", "parts[1]");
    FAIL() << "no error";
  } catch (const Error& error) {
    EXPECT_EQ(std::string(error.what()).rfind("c.json: key 'parts[1]': unknown part 'Withers' of model 'horse-default' "
                                              "(known: Head, LBLeg1,",
                                              0),
              0u)
        << error.what();
  }
}

}  // namespace
}  // namespace varen
