// Robust losses of the data terms as IRLS weights (schedule.h): the weight is rho'(u^2) of the
// Ceres loss of the same name, so a fixed-weight solve has the loss's stationary points.

#include <gtest/gtest.h>

#include <ceres/loss_function.h>

#include <memory>
#include <nlohmann/json.hpp>

#include "support/test_models.h"
#include "varen/model/error.h"
#include "varen/registration/schedule.h"

namespace varen::registration {
namespace {

TEST(RobustLoss, WeightsAreTheDerivativesOfCeresLosses) {
  const double scale = 0.02;
  const std::pair<RobustLoss, std::shared_ptr<ceres::LossFunction>> losses[] = {
      {RobustLoss::Huber, std::make_shared<ceres::HuberLoss>(1.0)},
      {RobustLoss::Cauchy, std::make_shared<ceres::CauchyLoss>(1.0)},
      {RobustLoss::SoftL1, std::make_shared<ceres::SoftLOneLoss>(1.0)},
  };
  for (double d : {0.0, 0.005, 0.02, 0.05, 0.3}) {
    EXPECT_EQ(robust_weight(RobustLoss::None, d, scale), 1.0);
    for (const auto& [loss, ceres_loss] : losses) {
      const double u = d / scale;
      double rho[3];
      ceres_loss->Evaluate(u * u, rho);
      EXPECT_NEAR(robust_weight(loss, d, scale), rho[1], 1e-12) << static_cast<int>(loss) << " at " << d;
    }
  }
}

TEST(RobustLoss, ScheduleNamesTheLossAndStagesMayOverrideTheScale) {
  testing::RandomModelSpec spec = testing::RandomModelSpec::small();
  spec.joint_names = testing::varen_joint_names();
  spec.parents = testing::varen_parents();
  spec.with_muscles = false;
  const model::BodyModel model = testing::make_random_model(spec);
  nlohmann::json doc = nlohmann::json::parse(R"({"robust_loss": "soft_l1", "robust_scale_mm": 20,
    "stages": [{"free": ["transl"], "weights": {"scan_to_mesh": 1}, "robust_scale_mm": 80, "mesh_samples": 500},
               {"free": ["transl"], "weights": {"scan_to_mesh": 1}}]})");
  const Schedule s = parse_schedule(doc, "s.json", model);
  EXPECT_EQ(s.robust_loss, RobustLoss::SoftL1);
  EXPECT_DOUBLE_EQ(s.robust_scale, 0.02);
  EXPECT_DOUBLE_EQ(s.stages[0].robust_scale, 0.08);
  EXPECT_EQ(s.stages[0].mesh_samples, 500);
  EXPECT_EQ(s.stages[1].robust_scale, 0.0);
  doc["robust_loss"] = "tukey";
  try {
    parse_schedule(doc, "s.json", model);
    ADD_FAILURE() << "no error for an unknown loss";
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("robust_loss"), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find("tukey"), std::string::npos) << error.what();
  }
  doc["robust_loss"] = "huber";
  doc["stages"][0]["robust_scale_mm"] = 0;
  EXPECT_THROW(parse_schedule(doc, "s.json", model), Error);
}

}  // namespace
}  // namespace varen::registration
