#include "varen/model/body_model.h"

#include <gtest/gtest.h>

#include "support/test_models.h"
#include "varen/model/error.h"

namespace varen::model {
namespace {

TEST(BodyModelValidate, RandomModelsAreValid) {
  EXPECT_NO_THROW(testing::make_random_model(testing::RandomModelSpec::small()).validate("small"));
}

TEST(BodyModelValidate, MusclesSharingAVertexAreRejectedNamingTheList) {
  BodyModel model = testing::make_random_model(testing::RandomModelSpec::small());
  MuscleDeformer& muscles = *model.muscles;
  const int shared = muscles.vertex_lists[1].front();
  muscles.vertex_lists[2].push_back(shared);
  muscles.decoders[2].conservativeResize(muscles.decoders[2].rows() + 3, Eigen::NoChange);
  muscles.decoders[2].bottomRows<3>().setZero();
  try {
    model.validate("horse.npz");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("horse.npz"), std::string::npos) << message;
    EXPECT_NE(message.find("muscle_vertex_lists.2"), std::string::npos) << message;
    EXPECT_NE(message.find("vertex " + std::to_string(shared)), std::string::npos) << message;
  }
}

}  // namespace
}  // namespace varen::model
