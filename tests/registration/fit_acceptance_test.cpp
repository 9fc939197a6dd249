// When a finished fit is refused (fit_acceptance.h), and the schedule's "acceptance" bounds.

#include <gtest/gtest.h>

#include <limits>
#include <nlohmann/json.hpp>

#include "support/test_models.h"
#include "varen/model/error.h"
#include "varen/model/io/json_config.h"
#include "varen/registration/fit_acceptance.h"
#include "varen/registration/schedule.h"

namespace varen::registration {
namespace {

FitResult fit_at(double scan_to_mesh_mm, const model::BodyModel& model) {
  FitResult result;
  result.params = model::Params::zero(model);
  result.metrics.scan_to_mesh.mean = scan_to_mesh_mm;
  result.metrics.mesh_to_scan.mean = scan_to_mesh_mm;
  return result;
}

TEST(FitAcceptance, AcceptsACloseFitAndNamesTheFigureBoundAndFileOfAFarOne) {
  const model::BodyModel model = testing::make_random_model(testing::RandomModelSpec::small());
  const FitAcceptance acceptance;
  EXPECT_EQ(fit_rejection(fit_at(12.0, model), acceptance, "p.json"), "");
  EXPECT_EQ(fit_rejection(fit_at(457012.34, model), acceptance, "p.json"),
            "mean scan-to-mesh distance 457012.3 mm exceeds acceptance.max_scan_to_mesh_mm 150 (p.json)");
  FitResult far_landmark = fit_at(3.0, model);
  far_landmark.metrics.landmark_distance_mm = {{"nose", 4.0}, {"tail_tip", 312.44}, {"withers", 99.0}};
  EXPECT_EQ(fit_rejection(far_landmark, acceptance, "p.json"),
            "landmark 'tail_tip' ends 312.4 mm from its annotation, beyond acceptance.max_landmark_distance_mm 100 "
            "(p.json)");
  far_landmark.metrics.landmark_distance_mm["tail_tip"] = 99.9;
  EXPECT_EQ(fit_rejection(far_landmark, acceptance, "p.json"), "");
}

TEST(FitAcceptance, RefusesNonFiniteParametersAndDistances) {
  const model::BodyModel model = testing::make_random_model(testing::RandomModelSpec::small());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  FitResult result = fit_at(1.0, model);
  result.params.body_pose(0, 1) = nan;
  EXPECT_EQ(fit_rejection(result, {}, "t.json"), "the fit produced non-finite parameters or distances");
  EXPECT_EQ(fit_rejection(fit_at(nan, model), {}, "t.json"), "the fit produced non-finite parameters or distances");
  result = fit_at(1.0, model);
  result.metrics.mesh_to_scan.mean = std::numeric_limits<double>::infinity();
  EXPECT_NE(fit_rejection(result, {}, "t.json"), "");
}

TEST(FitAcceptance, SchedulesReadTheirBoundsAndRefuseBadOnes) {
  const model::BodyModel model = testing::make_random_model(testing::RandomModelSpec::small());
  nlohmann::json document = nlohmann::json::parse(R"({
    "stages": [{"name": "rigid", "free": ["global_orient", "transl"], "weights": {"scan_to_mesh": 1}}],
    "acceptance": {"max_scan_to_mesh_mm": 40, "max_landmark_distance_mm": 25}})");
  const Schedule schedule = parse_schedule(document, "s.json", model);
  EXPECT_DOUBLE_EQ(schedule.acceptance.max_scan_to_mesh_mm, 40.0);
  EXPECT_DOUBLE_EQ(schedule.acceptance.max_landmark_distance_mm, 25.0);
  document.erase("acceptance");
  EXPECT_DOUBLE_EQ(parse_schedule(document, "s.json", model).acceptance.max_scan_to_mesh_mm, 150.0);

  const auto error_of = [&](const nlohmann::json& acceptance) {
    nlohmann::json bad = document;
    bad["acceptance"] = acceptance;
    try {
      parse_schedule(bad, "s.json", model);
    } catch (const Error& error) {
      return std::string(error.what());
    }
    return std::string();
  };
  EXPECT_EQ(error_of({{"max_scan_to_mesh", 40}}),
            "s.json: key 'acceptance.max_scan_to_mesh': unknown key (known: max_scan_to_mesh_mm, "
            "max_landmark_distance_mm)");
  EXPECT_EQ(error_of({{"max_landmark_distance_mm", 0}}),
            "s.json: key 'acceptance.max_landmark_distance_mm': expected a positive distance in millimetres");
  EXPECT_EQ(error_of({{"max_scan_to_mesh_mm", "far"}}),
            "s.json: key 'acceptance.max_scan_to_mesh_mm': expected a number, got \"far\"");
}

TEST(FitAcceptance, TheShippedSchedulesStateTheirBounds) {
  testing::RandomModelSpec spec = testing::RandomModelSpec::small();
  spec.joint_names = testing::varen_joint_names();
  spec.parents = testing::varen_parents();
  spec.with_muscles = false;
  const model::BodyModel model = testing::make_random_model(spec);
  for (const char* name : {"prototype", "tracking"}) {
    const std::string path = shipped_schedule_path(name);
    EXPECT_TRUE(model::read_json_file(path).contains("acceptance")) << path;
    const FitAcceptance acceptance = read_schedule(path, model).acceptance;
    EXPECT_GT(acceptance.max_scan_to_mesh_mm, 40.0) << path;  // Above the foreign horses' worst tracked frames.
    EXPECT_GE(acceptance.max_landmark_distance_mm, 50.0) << path;
  }
}

}  // namespace
}  // namespace varen::registration
