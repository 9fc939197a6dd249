// The default horse's shape space, checked on the built default model (the file
// tools/scripts/build-default-model.sh writes into the build tree, loaded once per test suite).
#include "varen/tools/builder/horse_shape.h"

#include <gtest/gtest.h>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Surface_mesh.h>

#include "support/default_horse.h"
#include "varen/tools/builder/horse_prototypes.h"
#include "varen/tools/geometry/mesh_topology.h"

namespace {

using varen::model::BodyModel;
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using SurfaceMesh = CGAL::Surface_mesh<Kernel::Point_3>;

class HorseShape : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { model_ = &varen::testing::built_default_horse(); }
  static const BodyModel& default_model() { return *model_; }
  static const nlohmann::json& recipe() { return varen::testing::default_horse_recipe(); }

 private:
  static const BodyModel* model_;
};

const BodyModel* HorseShape::model_ = nullptr;

Eigen::MatrixX3d shaped(const BodyModel& model, int beta, double value) {
  Eigen::VectorXd betas = Eigen::VectorXd::Zero(model.num_betas());
  betas(beta) = value;
  const Eigen::VectorXd offsets = model.shapedirs * betas;
  return model.v_template + Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(
                                offsets.data(), model.num_vertices(), 3);
}

SurfaceMesh surface_mesh(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces) {
  SurfaceMesh mesh;
  std::vector<SurfaceMesh::Vertex_index> ids;
  for (int v = 0; v < vertices.rows(); ++v)
    ids.push_back(mesh.add_vertex({vertices(v, 0), vertices(v, 1), vertices(v, 2)}));
  for (int f = 0; f < faces.rows(); ++f) mesh.add_face(ids[faces(f, 0)], ids[faces(f, 1)], ids[faces(f, 2)]);
  return mesh;
}

TEST_F(HorseShape, HasTheFirstPcaBetasThenTheSixLimbScalings) {
  const BodyModel& model = default_model();
  EXPECT_GE(model.num_betas(), 16);
  EXPECT_EQ(model.num_betas(), recipe()["shape_variation"]["pca_components"].get<int>() + 6);
}

TEST_F(HorseShape, BetaZeroIsSizeAndBetaOneIsBuild) {
  const BodyModel& model = default_model();
  const int withers = model.landmark_vertex("withers");
  const double floor = model.v_template.col(1).minCoeff();
  const double rest_height = model.v_template(withers, 1) - floor;
  EXPECT_NEAR(rest_height, 1.60, 0.06);  // the mean horse is an adult warmblood
  const Eigen::MatrixX3d tall = shaped(model, 0, 2.0), small = shaped(model, 0, -2.0);
  EXPECT_GT(tall(withers, 1) - tall.col(1).minCoeff(), rest_height + 0.15);
  EXPECT_LT(small(withers, 1) - small.col(1).minCoeff(), rest_height - 0.15);
  // Build: the barrel (Spine1 part) widens relative to the height.
  auto barrel_width = [&](const Eigen::MatrixX3d& vertices) {
    double low = 0.0, high = 0.0;
    for (int v : model.parts.at("Spine1")) {
      low = std::min(low, vertices(v, 2));
      high = std::max(high, vertices(v, 2));
    }
    return (high - low) / (vertices(withers, 1) - vertices.col(1).minCoeff());
  };
  EXPECT_GT(barrel_width(shaped(model, 1, 2.0)), 1.05 * barrel_width(model.v_template));
  EXPECT_LT(barrel_width(shaped(model, 1, -2.0)), 0.95 * barrel_width(model.v_template));
}

TEST_F(HorseShape, PrototypesRangeFromPonyToDraftAndPcaFindsSizeAndBuild) {
  const BodyModel& model = default_model();
  const varen::tools::HorsePrototypes prototypes =
      varen::tools::generate_horse_prototypes(model, recipe()["shape_variation"], "recipe.json");
  EXPECT_GE(prototypes.vertices.size(), 20u);
  EXPECT_NEAR(prototypes.withers_heights.minCoeff(), 1.1, 0.06);
  EXPECT_NEAR(prototypes.withers_heights.maxCoeff(), 1.8, 0.08);
  // Same seed, same horses.
  const varen::tools::HorsePrototypes again =
      varen::tools::generate_horse_prototypes(model, recipe()["shape_variation"], "recipe.json");
  for (size_t n = 0; n < prototypes.vertices.size(); ++n) EXPECT_EQ(prototypes.vertices[n], again.vertices[n]);
  // The regressor follows the shapes: joints regressed from a prototype sit near its moved
  // skeleton. Not exactly: the regressor is linear in the vertices and fitted on the template,
  // and a ring around a joint where two parts scale differently (the shoulder between the
  // scapula and the arm, the base of the neck) is an average of both; measured up to 3.4 cm.
  for (size_t n = 0; n < prototypes.vertices.size(); ++n) {
    const Eigen::MatrixX3d regressed = model.J_regressor * prototypes.vertices[n];
    Eigen::Index worst = 0;
    const double error = (regressed - prototypes.joints[n]).rowwise().norm().maxCoeff(&worst);
    EXPECT_LT(error, 0.04) << prototypes.breeds[n] << ", joint " << model.joint_names[worst];
  }
}

TEST_F(HorseShape, ShapesAtTwoSigmaOnTheFirstFiveBetasDoNotSelfIntersect) {
  const BodyModel& model = default_model();
  for (int beta = 0; beta < 5; ++beta) {
    for (double value : {-2.0, 2.0}) {
      // The faces are the template's, so the shape is as closed and manifold as the template
      // (DefaultHorse checks it); what moving the vertices can break is the embedding.
      const Eigen::MatrixX3d vertices = shaped(model, beta, value);
      EXPECT_FALSE(varen::tools::mesh_self_intersects(vertices, model.faces)) << "beta " << beta << " = " << value;
    }
  }
}

TEST_F(HorseShape, JointsRegressedFromShapedMeshesStayAnatomicallyPlaced) {
  const BodyModel& model = default_model();
  const std::vector<std::vector<std::string>> legs = {{"LFLeg1", "LFLeg2", "LFLeg3", "LFLeg4", "LFToe"},
                                                      {"RFLeg1", "RFLeg2", "RFLeg3", "RFLeg4", "RFToe"},
                                                      {"LBLeg1", "LBLeg2", "LBLeg3", "LBLeg4", "LBToe"},
                                                      {"RBLeg1", "RBLeg2", "RBLeg3", "RBLeg4", "RBToe"}};
  for (int beta = 0; beta < 5; ++beta) {
    for (double value : {-2.0, 2.0}) {
      const Eigen::MatrixX3d vertices = shaped(model, beta, value);
      const Eigen::MatrixX3d joints = model.J_regressor * vertices;
      const SurfaceMesh mesh = surface_mesh(vertices, model.faces);
      const CGAL::Side_of_triangle_mesh<SurfaceMesh, Kernel> side(mesh);
      // Every joint but the ear bases (which sit in the skin where the ear leaves the head) is inside.
      for (int j = 0; j < model.num_joints(); ++j) {
        if (model.joint_names[j] == "LEar" || model.joint_names[j] == "REar") continue;
        EXPECT_EQ(side(Kernel::Point_3(joints(j, 0), joints(j, 1), joints(j, 2))), CGAL::ON_BOUNDED_SIDE)
            << model.joint_names[j] << " at beta " << beta << " = " << value;
      }
      // Down each leg, every joint is below the previous one and above the floor.
      for (const auto& leg : legs) {
        for (size_t k = 1; k < leg.size(); ++k) {
          EXPECT_LT(joints(model.joint_index(leg[k]), 1), joints(model.joint_index(leg[k - 1]), 1)) << leg[k];
        }
        EXPECT_GT(joints(model.joint_index(leg.back()), 1), vertices.col(1).minCoeff()) << leg.back();
      }
    }
  }
}

TEST_F(HorseShape, LimbScalingMovesOnlyItsLegAndShiftsTheJointsBelowItsTop) {
  const BodyModel& model = default_model();
  const int pca = recipe()["shape_variation"]["pca_components"].get<int>();
  const std::vector<std::string> leg = {"LFLeg1", "LFLeg2", "LFLeg3", "LFLeg4", "LFToe"};
  const int beta = pca + 1;  // left_front_leg
  const Eigen::MatrixX3d moved = shaped(model, beta, 1.0);
  std::vector<int> chain;
  for (const std::string& name : leg) chain.push_back(model.joint_index(name));
  for (int v = 0; v < model.num_vertices(); ++v) {
    double weight = 0.0;
    for (varen::model::SparseRowMatrix::InnerIterator it(model.lbs_weights, v); it; ++it) {
      if (std::find(chain.begin(), chain.end(), it.col()) != chain.end()) weight += it.value();
    }
    if (weight == 0.0) {
      EXPECT_EQ((moved.row(v) - model.v_template.row(v)).norm(), 0.0) << v;
    }
    EXPECT_EQ(moved(v, 0), model.v_template(v, 0));  // vertical only
    EXPECT_EQ(moved(v, 2), model.v_template(v, 2));
  }
  // Joint shifts: at most 0.1 x the joint's depth below the leg's top joint (the propagation
  // keeps the chain attached). A regressed joint is a weighted mean of a ring of skin where two
  // bones meet, and the upper bone (for the elbow and stifle also the unscaled chest and flank)
  // moves less, so the regressed shift is a fraction of the ideal: between 3/4 of it and all of it.
  // The top joint's ring straddles the unscaled shoulder and stays within 5 mm.
  const Eigen::MatrixX3d rest = model.J_regressor * model.v_template;
  const Eigen::MatrixX3d joints = model.J_regressor * moved;
  const double top = rest(chain[0], 1);
  EXPECT_NEAR(joints(chain[0], 1) - rest(chain[0], 1), 0.0, 0.005);
  for (size_t k = 1; k < chain.size(); ++k) {
    const double ratio = (joints(chain[k], 1) - rest(chain[k], 1)) / (0.1 * (rest(chain[k], 1) - top));
    EXPECT_GE(ratio, 0.75) << leg[k];
    EXPECT_LE(ratio, 1.02) << leg[k];
  }
}

}  // namespace
