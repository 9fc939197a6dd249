// The default horse's 76 muscles and their deformer, on the built default model: regions only on
// the VAREN muscle parts, long muscles spanning several parts, about a centimetre of bulge at 45
// degrees that fades to zero on every region border, and offsets bounded over a pose sweep.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <map>
#include <random>
#include <set>

#include "support/default_horse.h"
#include "support/muscle_offsets.h"
#include "varen/tools/builder/horse_muscles.h"

namespace {

using varen::model::BodyModel;
using varen::testing::muscle_offsets;

class DefaultHorseMuscles : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { model_ = &varen::testing::built_default_horse(); }
  static const BodyModel& horse() { return *model_; }

 private:
  static const BodyModel* model_;
};

const BodyModel* DefaultHorseMuscles::model_ = nullptr;

const nlohmann::json& muscle_recipe() { return varen::testing::default_horse_recipe()["muscles"]; }

// Muscle index of `name` ("longissimus_left"): the recipe's regions in order, a paired one as
// its left then its right muscle (horse_muscles.h).
int muscle_index(const std::string& name) {
  int index = 0;
  for (const auto& region : muscle_recipe()["regions"]) {
    const std::string base = region["name"].get<std::string>();
    if (region.value("paired", false)) {
      if (name == base + "_left") return index;
      if (name == base + "_right") return index + 1;
      index += 2;
    } else {
      if (name == base) return index;
      index += 1;
    }
  }
  return -1;
}

// Joint (part) of every vertex.
std::vector<int> part_of_vertices(const BodyModel& model) {
  std::vector<int> part(model.num_vertices(), -1);
  for (const auto& [name, ids] : model.parts) {
    for (int v : ids) part[v] = model.joint_index(name);
  }
  return part;
}

Eigen::MatrixX3d one_joint_pose(const BodyModel& model, const std::string& joint, const Eigen::Vector3d& rotation) {
  Eigen::MatrixX3d pose = Eigen::MatrixX3d::Zero(model.num_joints() - 1, 3);
  pose.row(model.joint_index(joint) - 1) = rotation.transpose();
  return pose;
}

TEST_F(DefaultHorseMuscles, SeventySixRegionsCoverTheMusclePartsAndNothingElse) {
  const BodyModel& model = horse();
  ASSERT_TRUE(model.muscles.has_value());
  ASSERT_EQ(model.muscles->num_muscles(), 76);
  ASSERT_EQ(model.muscle_labels.size(), model.num_vertices());
  std::set<int> muscle_parts;
  for (const auto& name : muscle_recipe()["parts"]) muscle_parts.insert(model.joint_index(name.get<std::string>()));
  const std::vector<int> part = part_of_vertices(model);
  for (int v = 0; v < model.num_vertices(); ++v) {
    ASSERT_EQ(model.muscle_labels(v) >= 0, muscle_parts.count(part[v]) > 0) << "vertex " << v;
  }
  for (int i = 0; i < 76; ++i) {
    EXPECT_GE(model.muscles->vertex_lists[i].size(), 20u) << "muscle " << i;
    for (int v : model.muscles->vertex_lists[i]) ASSERT_EQ(model.muscle_labels(v), i);
  }
  // Tail, hooves (Leg4 and Toe), ears and mouth carry no muscle.
  for (const char* name : {"Tail1", "Tail3", "Tail5", "LFLeg4", "RBToe", "LEar", "REar", "Mouth"}) {
    for (int v : model.parts.at(name)) ASSERT_LT(model.muscle_labels(v), 0) << name << " vertex " << v;
  }
  // The paired muscles lie on their side: left at -z.
  for (const std::string name : {"longissimus", "gluteus_medius", "triceps_brachii", "gastrocnemius", "masseter"}) {
    double left = 0.0, right = 0.0;
    for (int v : model.muscles->vertex_lists[muscle_index(name + "_left")]) left += model.v_template(v, 2);
    for (int v : model.muscles->vertex_lists[muscle_index(name + "_right")]) right += model.v_template(v, 2);
    EXPECT_LT(left, 0.0) << name;
    EXPECT_GT(right, 0.0) << name;
  }
}

TEST_F(DefaultHorseMuscles, LongMusclesSpanSeveralParts) {
  const BodyModel& model = horse();
  const std::vector<int> part = part_of_vertices(model);
  auto parts_of = [&](const std::string& muscle) {
    std::map<std::string, int> count;
    for (int v : model.muscles->vertex_lists[muscle_index(muscle)]) ++count[model.joint_names[part[v]]];
    return count;
  };
  const auto back = parts_of("longissimus_left");
  for (const char* name : {"Spine", "Spine1", "Spine2"}) EXPECT_GE(back.count(name) ? back.at(name) : 0, 20) << name;
  const auto neck = parts_of("brachiocephalicus_left");
  for (const char* name : {"Neck", "Neck1", "Neck2"}) EXPECT_GE(neck.count(name) ? neck.at(name) : 0, 5) << name;
}

// 45 degrees of flexion (about the lateral axis) at the elbow, stifle, hock, mid-neck and back:
// the muscles around the joint move along their normals, some out (inside of the bend), some in,
// the largest by up to the recipe's centimetre and not less than half of it.
TEST_F(DefaultHorseMuscles, FlexingAJointBulgesAndFlattensItsMusclesByAboutOneCentimetreAt45Degrees) {
  const BodyModel& model = horse();
  const double amplitude = muscle_recipe()["amplitude_at_45_degrees"].get<double>();
  Eigen::MatrixX3d normals = Eigen::MatrixX3d::Zero(model.num_vertices(), 3);
  for (int f = 0; f < model.faces.rows(); ++f) {
    const Eigen::RowVector3d a = model.v_template.row(model.faces(f, 0)), b = model.v_template.row(model.faces(f, 1)),
                             c = model.v_template.row(model.faces(f, 2));
    for (int k = 0; k < 3; ++k) normals.row(model.faces(f, k)) += (b - a).cross(c - a);
  }
  normals.rowwise().normalize();
  for (const char* joint : {"LFLeg2", "LBLeg2", "LBLeg3", "Neck1", "Spine1"}) {
    const Eigen::MatrixX3d dv = muscle_offsets(model, one_joint_pose(model, joint, Eigen::Vector3d(0, 0, M_PI / 4)));
    double out = 0.0, in = 0.0, largest = 0.0;
    for (int v = 0; v < model.num_vertices(); ++v) {
      const double along = dv.row(v).dot(normals.row(v));
      out = std::max(out, along);
      in = std::min(in, along);
      largest = std::max(largest, dv.row(v).norm());
    }
    EXPECT_LE(largest, amplitude + 1e-9) << joint;
    EXPECT_GE(largest, 0.5 * amplitude) << joint;
    EXPECT_GT(out, 0.1 * amplitude) << joint << " bulges";
    EXPECT_LT(in, -0.1 * amplitude) << joint << " flattens";
  }
}

// Every vertex with a neighbour in another region (or in none) has zero offset in any pose, so
// neighbouring regions meet without a crack; inside, the offset ramps up with a bounded slope.
// With every joint turned by at most 45 degrees a muscle's multiplier is at most
// max_total_influence x amplitude; the falloff rises by at most 1.5 / falloff_width per metre and
// the normal turns by at most 1 / (5 cm) per metre (the tightest curvature under a muscle, at the
// hock), so |dv(v) - dv(w)| / |v - w| <= 1.5 amplitude (1.5 / falloff_width + 1 / 0.05).
TEST_F(DefaultHorseMuscles, OffsetsFadeToZeroOnEveryRegionBorder) {
  const BodyModel& model = horse();
  std::vector<std::set<int>> neighbours(model.num_vertices());
  for (int f = 0; f < model.faces.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      neighbours[model.faces(f, k)].insert(model.faces(f, (k + 1) % 3));
      neighbours[model.faces(f, (k + 1) % 3)].insert(model.faces(f, k));
    }
  }
  const double amplitude = muscle_recipe()["amplitude_at_45_degrees"].get<double>();
  const double max_slope = muscle_recipe()["max_total_influence"].get<double>() * amplitude *
                           (1.5 / muscle_recipe()["falloff_width"].get<double>() + 1.0 / 0.05);
  std::mt19937 random(11);
  std::uniform_real_distribution<double> angle(-M_PI / 4, M_PI / 4);
  for (int trial = 0; trial < 3; ++trial) {
    Eigen::MatrixX3d pose(model.num_joints() - 1, 3);
    for (int r = 0; r < pose.rows(); ++r)
      pose.row(r) = Eigen::RowVector3d(angle(random), angle(random), angle(random)) / std::sqrt(3.0);
    const Eigen::MatrixX3d dv = muscle_offsets(model, pose);
    const double peak = dv.rowwise().norm().maxCoeff();
    ASSERT_GT(peak, 1e-3);
    double slope = 0.0;
    int steepest = 0;
    for (int v = 0; v < model.num_vertices(); ++v) {
      bool border = false;
      for (int w : neighbours[v]) {
        border = border || model.muscle_labels(w) != model.muscle_labels(v);
        const double rise = (dv.row(v) - dv.row(w)).norm() / (model.v_template.row(v) - model.v_template.row(w)).norm();
        if (rise > slope) {
          slope = rise;
          steepest = v;
        }
      }
      if (border) {
        ASSERT_EQ(dv.row(v).norm(), 0.0) << "border vertex " << v;
      }
    }
    EXPECT_LT(slope, max_slope) << "at vertex " << steepest << " (" << model.v_template.row(steepest) << "), muscle "
                                << model.muscle_labels(steepest);
  }
}

// One joint at a time through +-90 degrees about each axis, then random poses with every joint
// turned by up to 60 degrees: offsets stay on the muscle vertices and under 2 cm, the bound
// amplitude x max_total_influence x sin(30 deg) / sin(22.5 deg) = 1.96 cm of horse_muscles.h.
TEST_F(DefaultHorseMuscles, OffsetsAreZeroOffTheMusclesAndWithinTwoCentimetresOverAPoseSweep) {
  const BodyModel& model = horse();
  std::vector<bool> on_muscle(model.num_vertices(), false);
  for (const auto& list : model.muscles->vertex_lists) {
    for (int v : list) on_muscle[v] = true;
  }
  auto check = [&](const Eigen::MatrixX3d& pose, double bound, const std::string& what) {
    const Eigen::MatrixX3d dv = muscle_offsets(model, pose);
    double largest = 0.0;
    for (int v = 0; v < model.num_vertices(); ++v) {
      if (!on_muscle[v]) {
        EXPECT_EQ(dv.row(v).norm(), 0.0) << what << ", vertex " << v;
      }
      largest = std::max(largest, dv.row(v).norm());
    }
    EXPECT_LE(largest, bound) << what;
    return largest;
  };
  double one_joint = 0.0;
  for (int joint = 1; joint < model.num_joints(); ++joint) {
    for (int axis = 0; axis < 3; ++axis) {
      for (double degrees : {-90.0, 90.0}) {
        const Eigen::Vector3d rotation = Eigen::Vector3d::Unit(axis) * degrees * M_PI / 180.0;
        one_joint = std::max(one_joint, check(one_joint_pose(model, model.joint_names[joint], rotation), 0.0185,
                                              model.joint_names[joint] + " at " + std::to_string(degrees)));
      }
    }
  }
  EXPECT_GT(one_joint, 0.01);  // 90 degrees goes beyond the 45-degree centimetre
  std::mt19937 random(5);
  std::normal_distribution<double> normal;
  for (int trial = 0; trial < 10; ++trial) {
    Eigen::MatrixX3d pose(model.num_joints() - 1, 3);
    for (int r = 0; r < pose.rows(); ++r) {
      pose.row(r) = Eigen::RowVector3d(normal(random), normal(random), normal(random)).normalized() * M_PI / 3;
    }
    check(pose, 0.02, "random pose " + std::to_string(trial));
  }
}

}  // namespace
