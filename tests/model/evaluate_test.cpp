#include "varen/model/evaluate.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "support/test_models.h"
#include "varen/model/error.h"

namespace varen::model {
namespace {

using testing::make_random_model;
using testing::make_random_params;
using testing::RandomModelSpec;

Eigen::Matrix3d reference_rotation(const Eigen::Vector3d& theta) {
  if (theta.norm() == 0.0) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(theta.norm(), theta.normalized()).toRotationMatrix();
}

Eigen::Vector3d axis_angle_of(const Params& params, int joint) {
  return joint == 0 ? params.global_orient : Eigen::Vector3d(params.body_pose.row(joint - 1).transpose());
}

// Plain SMPL-style LBS written from the equations, dense and slow: world transforms G_j by
// recursion, skinning transforms G_j [I, -J_j], v = sum_j w_j A_j [u; 1] + transl.
Eigen::MatrixX3d reference_lbs(const BodyModel& model, const Params& params, const Eigen::MatrixXd& rest_vertices) {
  const int V = model.num_vertices(), J = model.num_joints();
  Eigen::VectorXd betas = Eigen::VectorXd::Zero(model.num_betas());
  betas.head(params.betas.size()) = params.betas;
  Eigen::MatrixXd shaped(V, 3);
  for (int v = 0; v < V; ++v)
    for (int c = 0; c < 3; ++c) shaped(v, c) = model.v_template(v, c) + model.shapedirs.row(3 * v + c).dot(betas);
  const Eigen::MatrixXd joints = Eigen::MatrixXd(model.J_regressor) * shaped;
  std::vector<Eigen::Matrix4d> G(J);
  for (int j = 0; j < J; ++j) {
    Eigen::Matrix4d local = Eigen::Matrix4d::Identity();
    local.topLeftCorner<3, 3>() = reference_rotation(axis_angle_of(params, j));
    const int p = model.parents[j];
    local.topRightCorner<3, 1>() = joints.row(j).transpose();
    if (p >= 0) local.topRightCorner<3, 1>() -= joints.row(p).transpose();
    G[j] = p < 0 ? local : Eigen::Matrix4d(G[p] * local);
  }
  const Eigen::MatrixXd weights(model.lbs_weights);
  Eigen::MatrixX3d out(V, 3);
  for (int v = 0; v < V; ++v) {
    Eigen::Matrix4d blended = Eigen::Matrix4d::Zero();
    for (int j = 0; j < J; ++j) {
      Eigen::Matrix4d to_joint = Eigen::Matrix4d::Identity();
      to_joint.topRightCorner<3, 1>() = -joints.row(j).transpose();
      blended += weights(v, j) * G[j] * to_joint;
    }
    const Eigen::Vector4d x =
        blended * Eigen::Vector4d(rest_vertices(v, 0), rest_vertices(v, 1), rest_vertices(v, 2), 1.0);
    out.row(v) = (x.head<3>() + params.transl).transpose();
  }
  return out;
}

Eigen::MatrixXd reference_shaped(const BodyModel& model, const Params& params) {
  Eigen::MatrixXd shaped = model.v_template;
  for (int v = 0; v < model.num_vertices(); ++v)
    for (int c = 0; c < 3; ++c)
      shaped(v, c) += model.shapedirs.row(3 * v + c).head(params.betas.size()).dot(params.betas);
  return shaped;
}

// FORMATS.md section 2, step by step: quaternion features, M = A o W_m, beta_m,i = M_i o b,
// dv[I_i] = reshape(D_i beta_m,i, n_i x 3).
Eigen::MatrixXd reference_muscle_offsets(const BodyModel& model, const Params& params) {
  const MuscleDeformer& m = *model.muscles;
  const int J = model.num_joints();
  Eigen::VectorXd b(4 * (J - 1) + 2);
  for (int k = 1; k < J; ++k) {
    const Eigen::Vector3d theta = params.body_pose.row(k - 1).transpose();
    Eigen::Quaterniond q = theta.norm() == 0.0
                               ? Eigen::Quaterniond::Identity()
                               : Eigen::Quaterniond(Eigen::AngleAxisd(theta.norm(), theta.normalized()));
    b.segment<4>(4 * (k - 1)) << q.w(), q.x(), q.y(), q.z();
  }
  b[4 * (J - 1)] = params.betas[0];
  b[4 * (J - 1) + 1] = params.betas[1];
  const Eigen::MatrixXd M = m.A.cwiseProduct(m.W_m);
  Eigen::MatrixXd dv = Eigen::MatrixXd::Zero(model.num_vertices(), 3);
  for (int i = 0; i < m.num_muscles(); ++i) {
    const Eigen::VectorXd beta_m = M.row(i).transpose().cwiseProduct(b);
    const Eigen::VectorXd out = m.decoders[i] * beta_m;
    for (size_t r = 0; r < m.vertex_lists[i].size(); ++r)
      for (int c = 0; c < 3; ++c) dv(m.vertex_lists[i][r], c) += out[3 * r + c];
  }
  return dv;
}

Eigen::MatrixXd reference_pose_blend_offsets(const BodyModel& model, const Params& params) {
  const int J = model.num_joints();
  Eigen::VectorXd feature(9 * (J - 1));
  for (int k = 1; k < J; ++k) {
    const Eigen::Matrix3d d = reference_rotation(params.body_pose.row(k - 1).transpose()) - Eigen::Matrix3d::Identity();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) feature[9 * (k - 1) + 3 * r + c] = d(r, c);
  }
  const Eigen::VectorXd flat = model.posedirs * feature;
  Eigen::MatrixXd dv(model.num_vertices(), 3);
  for (int v = 0; v < model.num_vertices(); ++v) dv.row(v) = flat.segment<3>(3 * v).transpose();
  return dv;
}

EvaluateOptions with(PoseCorrectives correctives, Resolution resolution = Resolution::Full) {
  EvaluateOptions options;
  options.correctives = correctives;
  options.resolution = resolution;
  return options;
}

TEST(Evaluate, ZeroPoseAndBetasGiveTheTemplate) {
  const BodyModel model = make_random_model(RandomModelSpec::small());
  for (PoseCorrectives correctives : {PoseCorrectives::None, PoseCorrectives::PoseBlendShapes}) {
    const ModelOutput out = evaluate(model, Params::zero(model), with(correctives));
    EXPECT_LT((out.vertices - model.v_template).cwiseAbs().maxCoeff(), 1e-14);
    const Eigen::MatrixXd joints = model.J_regressor * Eigen::MatrixXd(model.v_template);
    EXPECT_LT((out.joints - joints).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_LT((out.rest_joints - joints).cwiseAbs().maxCoeff(), 1e-14);
    for (const Eigen::Matrix4d& T : out.joint_transforms)
      EXPECT_LT((T.topLeftCorner<3, 3>() - Eigen::Matrix3d::Identity()).norm(), 1e-15);
  }
}

TEST(Evaluate, AutoPicksMusclesThenPoseBlendShapesThenNone) {
  RandomModelSpec spec = RandomModelSpec::small();
  BodyModel model = make_random_model(spec);
  EXPECT_EQ(evaluate(model, Params::zero(model)).correctives, PoseCorrectives::Muscles);
  model.muscles.reset();
  EXPECT_EQ(evaluate(model, Params::zero(model)).correctives, PoseCorrectives::PoseBlendShapes);
  model.posedirs.resize(0, 0);
  EXPECT_EQ(evaluate(model, Params::zero(model)).correctives, PoseCorrectives::None);
  EXPECT_THROW(evaluate(model, Params::zero(model), with(PoseCorrectives::Muscles)), Error);
  EXPECT_THROW(evaluate(model, Params::zero(model), with(PoseCorrectives::PoseBlendShapes)), Error);
}

TEST(Evaluate, RotatingOneJointMovesItsPartRigidlyAboutTheJoint) {
  BodyModel model = make_random_model(RandomModelSpec::small());
  // One-hot weights: every vertex follows the joint with its largest weight.
  std::vector<Eigen::Triplet<double>> one_hot;
  std::vector<int> owner(model.num_vertices());
  for (int v = 0; v < model.num_vertices(); ++v) {
    double best = -1.0;
    for (SparseRowMatrix::InnerIterator it(model.lbs_weights, v); it; ++it)
      if (it.value() > best) best = it.value(), owner[v] = static_cast<int>(it.col());
    one_hot.emplace_back(v, owner[v], 1.0);
  }
  model.lbs_weights.setFromTriplets(one_hot.begin(), one_hot.end());

  const int joint = model.joint_index("Spine");
  Params params = Params::zero(model);
  params.body_pose.row(joint - 1) << 0.3, -0.5, 0.2;
  const ModelOutput out = evaluate(model, params, with(PoseCorrectives::None));
  const Eigen::Matrix3d R = reference_rotation(params.body_pose.row(joint - 1).transpose());
  const Eigen::Vector3d pivot = out.rest_joints.row(joint).transpose();
  auto descends = [&](int j) {
    for (; j >= 0; j = model.parents[j])
      if (j == joint) return true;
    return false;
  };
  int moved = 0;
  for (int v = 0; v < model.num_vertices(); ++v) {
    const Eigen::Vector3d rest = model.v_template.row(v).transpose();
    const Eigen::Vector3d want = descends(owner[v]) ? Eigen::Vector3d(R * (rest - pivot) + pivot) : rest;
    moved += descends(owner[v]);
    EXPECT_LT((out.vertices.row(v).transpose() - want).norm(), 1e-14) << "vertex " << v;
  }
  EXPECT_GT(moved, 10);
  EXPECT_LT((out.joints.row(joint) - out.rest_joints.row(joint)).norm(), 1e-15);
}

TEST(Evaluate, SkinningMatchesAPlainReferenceImplementation) {
  const BodyModel model = make_random_model(RandomModelSpec::small());
  const Params params = make_random_params(model, 11);
  const ModelOutput out = evaluate(model, params, with(PoseCorrectives::None));
  const Eigen::MatrixX3d want = reference_lbs(model, params, reference_shaped(model, params));
  EXPECT_LT((out.vertices - want).cwiseAbs().maxCoeff(), 1e-13);
}

TEST(Evaluate, ShortBetasCountAsZero) {
  const BodyModel model = make_random_model(RandomModelSpec::small());
  Params params = make_random_params(model, 12);
  Params padded = params;
  params.betas.conservativeResize(3);
  padded.betas.tail(model.num_betas() - 3).setZero();
  EXPECT_LT((evaluate(model, params).vertices - evaluate(model, padded).vertices).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(Evaluate, PoseBlendShapesMatchAPlainReferenceImplementation) {
  const BodyModel model = make_random_model(RandomModelSpec::small());
  const Params params = make_random_params(model, 13);
  const ModelOutput out = evaluate(model, params, with(PoseCorrectives::PoseBlendShapes));
  const Eigen::MatrixXd rest = reference_shaped(model, params) + reference_pose_blend_offsets(model, params);
  EXPECT_LT((out.vertices - reference_lbs(model, params, rest)).cwiseAbs().maxCoeff(), 1e-13);
}

TEST(Evaluate, MuscleDeformerMatchesADirectImplementationOfTheFormat) {
  const BodyModel model = make_random_model(RandomModelSpec::small());
  const Params params = make_random_params(model, 14);
  const ModelOutput out = evaluate(model, params, with(PoseCorrectives::Muscles));
  const Eigen::MatrixXd dv = reference_muscle_offsets(model, params);
  EXPECT_GT(dv.cwiseAbs().maxCoeff(), 1e-3);  // The deformer really moves vertices here.
  const Eigen::MatrixXd rest = reference_shaped(model, params) + dv;
  EXPECT_LT((out.vertices - reference_lbs(model, params, rest)).cwiseAbs().maxCoeff(), 1e-13);
  // Joints come from the shaped template without the muscle offsets.
  const Eigen::MatrixXd joints = model.J_regressor * reference_shaped(model, params);
  EXPECT_LT((out.rest_joints - joints).cwiseAbs().maxCoeff(), 1e-14);
}

TEST(Evaluate, MuscleDeformerMatchesAtVarenSize) {
  const BodyModel model = make_random_model(RandomModelSpec::varen_sized());
  const Params params = make_random_params(model, 15);
  const ModelOutput out = evaluate(model, params);
  const Eigen::MatrixXd rest = reference_shaped(model, params) + reference_muscle_offsets(model, params);
  const Eigen::MatrixX3d want = reference_lbs(model, params, rest);
  EXPECT_LT((out.vertices - want).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Evaluate, LowResolutionIsThePrefixOfTheFullMesh) {
  const BodyModel model = make_random_model(RandomModelSpec::small());
  const Params params = make_random_params(model, 16);
  for (PoseCorrectives correctives :
       {PoseCorrectives::None, PoseCorrectives::PoseBlendShapes, PoseCorrectives::Muscles}) {
    const ModelOutput full = evaluate(model, params, with(correctives));
    const ModelOutput low = evaluate(model, params, with(correctives, Resolution::Low));
    ASSERT_EQ(low.vertices.rows(), model.low_res_vertex_count);
    EXPECT_LT((low.vertices - full.vertices.topRows(model.low_res_vertex_count)).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_LT((low.joints - full.joints).cwiseAbs().maxCoeff(), 1e-15);
  }
  EXPECT_EQ(faces_of(model, Resolution::Low).rows(), model.faces_low.rows());
  EXPECT_EQ(vertex_count(model, Resolution::Low), model.low_res_vertex_count);
}

TEST(Evaluate, VertexSubsetGivesTheSameRowsInTheGivenOrder) {
  const BodyModel model = make_random_model(RandomModelSpec::small());
  const Params params = make_random_params(model, 17);
  const std::vector<int> subset{150, 3, 77, 3, 199, 0, 120};
  for (PoseCorrectives correctives :
       {PoseCorrectives::None, PoseCorrectives::PoseBlendShapes, PoseCorrectives::Muscles}) {
    const ModelOutput full = evaluate(model, params, with(correctives));
    EvaluateOptions options = with(correctives);
    options.vertex_subset = subset;
    const ModelOutput part = evaluate(model, params, options);
    ASSERT_EQ(part.vertices.rows(), static_cast<Eigen::Index>(subset.size()));
    for (size_t r = 0; r < subset.size(); ++r)
      EXPECT_LT((part.vertices.row(r) - full.vertices.row(subset[r])).norm(), 1e-15) << "row " << r;
  }
}

TEST(Evaluate, BadInputThrowsOneClearError) {
  const BodyModel model = make_random_model(RandomModelSpec::small());
  Params params = Params::zero(model);
  params.body_pose.resize(2, 3);
  EXPECT_THROW(evaluate(model, params), Error);
  params = Params::zero(model);
  params.betas = Eigen::VectorXd::Zero(model.num_betas() + 1);
  EXPECT_THROW(evaluate(model, params), Error);
  params = Params::zero(model);
  params.transl[1] = std::nan("");
  EXPECT_THROW(evaluate(model, params), Error);
  EvaluateOptions options;
  options.resolution = Resolution::Low;
  options.vertex_subset = {model.low_res_vertex_count};
  try {
    evaluate(model, Params::zero(model), options);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("vertex_subset"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace varen::model
