#include "varen/tools/builder/horse_muscles.h"

#include <gtest/gtest.h>

#include <set>

#include "builder/tube_rig.h"
#include "support/muscle_offsets.h"
#include "varen/model/error.h"

namespace {

using varen::model::BodyModel;

// Tube along x (Root at 0, A at 1, B at 2, end at 3, radius 0.2); muscles on A and B only.
nlohmann::json tube_recipe() {
  return nlohmann::json::parse(R"({"muscles": {
    "parts": ["A", "B"],
    "amplitude_at_45_degrees": 0.01,
    "falloff_width": 0.12,
    "influence_radius": 0.6,
    "max_total_influence": 1.5,
    "falloff_smoothing_iterations": 10,
    "regions": [
      {"name": "dorsal", "seeds": [["A", 0.5, [0, 1, 0]]]},
      {"name": "ventral", "seeds": [["A", 0.5, [0, -1, 0]]]},
      {"name": "flank", "paired": true, "seeds": [["A", 0.5, [0, 0, 1]]]},
      {"name": "long_top", "seeds": [["B", 0.3, [0, 1, 0]], ["B", 0.8, [0, 1, 0]]], "parts": ["A"]},
      {"name": "under_b", "seeds": [["B", 0.5, [0, -1, 0]]]},
      {"name": "sides_b", "paired": true, "seeds": [["B", 0.5, [0, 0, 1]]]}
    ]}})");
}

using varen::testing::muscle_offsets;

BodyModel tube_with_muscles(varen::tools::HorseMusclesReport* report = nullptr) {
  varen::testing::TubeRigSpec spec;
  spec.rings_per_segment = 40;
  spec.ring_vertices = 48;
  BodyModel rig = varen::testing::make_tube_rig(spec);
  varen::tools::add_horse_muscles(rig, tube_recipe(), report, "tube.json");
  return rig;
}

Eigen::MatrixX3d pose_of(const BodyModel& model, int joint, const Eigen::Vector3d& axis_angle) {
  Eigen::MatrixX3d pose = Eigen::MatrixX3d::Zero(model.num_joints() - 1, 3);
  pose.row(joint - 1) = axis_angle.transpose();
  return pose;
}

TEST(HorseMuscles, LabelsCoverTheMusclePartsAndNothingElse) {
  varen::tools::HorseMusclesReport report;
  const BodyModel model = tube_with_muscles(&report);
  ASSERT_EQ(model.muscles->num_muscles(), 8);
  EXPECT_EQ(report.muscle_names[2], "flank_left");
  EXPECT_EQ(report.muscle_names[3], "flank_right");
  std::set<int> muscle_part_vertices(model.parts.at("A").begin(), model.parts.at("A").end());
  muscle_part_vertices.insert(model.parts.at("B").begin(), model.parts.at("B").end());
  for (int v = 0; v < model.num_vertices(); ++v) {
    EXPECT_EQ(model.muscle_labels(v) >= 0, muscle_part_vertices.count(v) > 0) << v;
  }
  EXPECT_EQ(report.muscle_vertices, static_cast<int>(muscle_part_vertices.size()));
  for (int i = 0; i < model.muscles->num_muscles(); ++i) {
    EXPECT_FALSE(model.muscles->vertex_lists[i].empty()) << i;
    for (int v : model.muscles->vertex_lists[i]) EXPECT_EQ(model.muscle_labels(v), i);
  }
  // The flanks face opposite sides; "long_top" may claim A as well as B, where it is seeded.
  const auto mean_z = [&](int i) {
    double sum = 0.0;
    for (int v : model.muscles->vertex_lists[i]) sum += model.v_template(v, 2);
    return sum / model.muscles->vertex_lists[i].size();
  };
  EXPECT_GT(mean_z(2), 0.1);
  EXPECT_LT(mean_z(3), -0.1);
}

TEST(HorseMuscles, RestPoseAndNonMuscleVerticesHaveNoOffset) {
  const BodyModel model = tube_with_muscles();
  EXPECT_EQ(muscle_offsets(model, Eigen::MatrixX3d::Zero(2, 3)).cwiseAbs().maxCoeff(), 0.0);
  const Eigen::MatrixX3d dv = muscle_offsets(model, pose_of(model, 2, Eigen::Vector3d(0.3, -0.5, 0.7)));
  for (int v = 0; v < model.num_vertices(); ++v) {
    if (model.muscle_labels(v) < 0) {
      EXPECT_EQ(dv.row(v).norm(), 0.0) << v;
    }
  }
  EXPECT_GT(dv.cwiseAbs().maxCoeff(), 1e-3);
}

TEST(HorseMuscles, FlexingBulgesTheInsideAndFlattensTheOutsideByAboutOneCentimetre) {
  const BodyModel model = tube_with_muscles();
  // 45 degrees about z at B swings the bone of B (+x) towards +y: the dorsal side is inside the bend.
  const Eigen::MatrixX3d dv = muscle_offsets(model, pose_of(model, 2, Eigen::Vector3d(0, 0, M_PI / 4)));
  double dorsal = 0.0, ventral = 0.0;
  for (int v : model.muscles->vertex_lists[0]) dorsal = std::max(dorsal, dv(v, 1));    // outwards: +y
  for (int v : model.muscles->vertex_lists[1]) ventral = std::max(ventral, dv(v, 1));  // inwards: +y
  // Peak = 1 cm x B's influence on the muscle x the alignment of the muscle's mean normal with
  // the bend (a quarter of the tube: about 0.9).
  const double influence = model.muscles->W_m(0, 4 * 1 + 3);
  EXPECT_GT(influence, 0.5);
  EXPECT_GT(dorsal, 0.8 * 0.01 * influence);
  EXPECT_LE(dorsal, 0.01 * influence + 1e-9);
  const double ventral_influence = model.muscles->W_m(1, 4 * 1 + 3);
  EXPECT_GT(ventral, 0.8 * 0.01 * ventral_influence);  // the outside of the bend flattens
  EXPECT_LE(ventral, 0.01 * ventral_influence + 1e-9);
  // A muscle dominated by one joint reaches the full centimetre: under_b sits on B, far from A.
  double under_b = 0.0;
  for (int v : model.muscles->vertex_lists[5]) under_b = std::max(under_b, dv.row(v).norm());
  EXPECT_NEAR(model.muscles->W_m(5, 4 * 1 + 3), 1.0, 1e-12);
  EXPECT_GT(under_b, 0.008);
  EXPECT_LE(under_b, 0.01 + 1e-9);
}

TEST(HorseMuscles, OffsetsFadeToZeroOnEveryRegionBorder) {
  const BodyModel model = tube_with_muscles();
  std::vector<std::set<int>> neighbours(model.num_vertices());
  for (int f = 0; f < model.faces.rows(); ++f) {
    for (int k = 0; k < 3; ++k) neighbours[model.faces(f, k)].insert(model.faces(f, (k + 1) % 3));
  }
  for (const Eigen::Vector3d& rotation :
       {Eigen::Vector3d(0, 0, 0.8), Eigen::Vector3d(0.5, 0.6, 0), Eigen::Vector3d(0, -0.9, 0.2)}) {
    for (int joint : {1, 2}) {
      const Eigen::MatrixX3d dv = muscle_offsets(model, pose_of(model, joint, rotation));
      for (int v = 0; v < model.num_vertices(); ++v) {
        if (model.muscle_labels(v) < 0) continue;
        bool border = false;
        for (int w : neighbours[v]) border = border || model.muscle_labels(w) != model.muscle_labels(v);
        if (border) {
          EXPECT_EQ(dv.row(v).norm(), 0.0) << v;
        }
      }
      // Smooth inside: no jump to the peak across one edge (the falloff spans several edges). The
      // rim of the end cap is a 90-degree crease where the normals, not the falloff, turn: skipped.
      double step = 0.0;
      for (int v = 0; v < model.num_vertices(); ++v) {
        if (model.v_template(v, 0) > 2.95) continue;
        for (int w : neighbours[v]) {
          if (model.v_template(w, 0) <= 2.95) step = std::max(step, (dv.row(v) - dv.row(w)).norm());
        }
      }
      EXPECT_LT(step, 0.6 * dv.rowwise().norm().maxCoeff() + 1e-12);
    }
  }
}

TEST(HorseMuscles, OffsetsStayWithinTwoCentimetresOverAPoseSweep) {
  const BodyModel model = tube_with_muscles();
  double largest = 0.0;
  for (int joint : {1, 2}) {
    for (int axis = 0; axis < 3; ++axis) {
      for (double degrees = -90.0; degrees <= 90.0; degrees += 15.0) {
        const Eigen::Vector3d rotation = Eigen::Vector3d::Unit(axis) * degrees * M_PI / 180.0;
        largest = std::max(largest, muscle_offsets(model, pose_of(model, joint, rotation)).rowwise().norm().maxCoeff());
      }
    }
  }
  EXPECT_LE(largest, 0.0185);  // 1 cm x sin(45) / sin(22.5) for one joint at 90 degrees
  EXPECT_GT(largest, 0.01);    // 90 degrees goes beyond the 45-degree centimetre
  // Both joints at 60 degrees, bending the same way: the cap on the total influence holds it.
  Eigen::MatrixX3d both = Eigen::MatrixX3d::Zero(2, 3);
  for (double sign : {-1.0, 1.0}) {
    for (int axis = 0; axis < 3; ++axis) {
      both.row(0) = both.row(1) = sign * Eigen::RowVector3d::Unit(axis) * M_PI / 3;
      EXPECT_LE(muscle_offsets(model, both).rowwise().norm().maxCoeff(), 0.02);
    }
  }
}

TEST(HorseMuscles, DeformerFollowsTheVarenLayout) {
  const BodyModel model = tube_with_muscles();
  const auto& muscles = *model.muscles;
  ASSERT_EQ(muscles.A.rows(), 8);
  ASSERT_EQ(muscles.A.cols(), 4 * 2 + 2);
  for (int i = 0; i < 8; ++i) {
    EXPECT_EQ(muscles.decoders[i].rows(), 3 * static_cast<int>(muscles.vertex_lists[i].size()));
    EXPECT_EQ(muscles.decoders[i].cols(), 10);
    // w columns and the beta columns carry nothing: the rest pose (w = 1) stays the template.
    for (int k = 0; k < 2; ++k) EXPECT_EQ(muscles.W_m(i, 4 * k), 0.0);
    EXPECT_EQ(muscles.A(i, 8), 0.0);
    EXPECT_EQ(muscles.A(i, 9), 0.0);
    // A selects whole joints (all four quaternion columns), W_m weighs them in (0, 1] with a
    // total of at most max_total_influence.
    double total = 0.0;
    for (int k = 0; k < 2; ++k) {
      EXPECT_EQ(muscles.A.block(i, 4 * k, 1, 4).minCoeff(), muscles.A.block(i, 4 * k, 1, 4).maxCoeff());
      total += muscles.W_m(i, 4 * k + 1);
    }
    EXPECT_LE(muscles.W_m.row(i).maxCoeff(), 1.0 + 1e-12);
    EXPECT_LE(total, 1.5 + 1e-12);
  }
}

TEST(HorseMuscles, BuildIsDeterministic) {
  const BodyModel a = tube_with_muscles(), b = tube_with_muscles();
  EXPECT_EQ(a.muscle_labels, b.muscle_labels);
  for (int i = 0; i < a.muscles->num_muscles(); ++i) {
    EXPECT_EQ(a.muscles->vertex_lists[i], b.muscles->vertex_lists[i]);
    EXPECT_EQ((a.muscles->decoders[i] - b.muscles->decoders[i]).cwiseAbs().maxCoeff(), 0.0);
  }
}

TEST(HorseMuscles, RecipeErrorsNameTheKey) {
  BodyModel rig = varen::testing::make_tube_rig();
  nlohmann::json recipe = tube_recipe();
  recipe["muscles"]["regions"][1]["seeds"][0][0] = "Tail";
  try {
    varen::tools::add_horse_muscles(rig, recipe, nullptr, "tube.json");
    FAIL() << "expected varen::Error";
  } catch (const varen::Error& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("tube.json"), std::string::npos) << message;
    EXPECT_NE(message.find("muscles.regions[1].seeds[0][0]"), std::string::npos) << message;
    EXPECT_NE(message.find("Tail"), std::string::npos) << message;
  }
  recipe = tube_recipe();
  recipe["muscles"].erase("falloff_width");
  EXPECT_THROW(varen::tools::add_horse_muscles(rig, recipe, nullptr, "tube.json"), varen::Error);
}

}  // namespace
