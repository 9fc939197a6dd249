#include "varen/model/body_model.h"

#include <cmath>
#include <sstream>

#include "varen/model/error.h"

namespace varen::model {
namespace {

template <typename Names>
std::string known_list(const Names& names, size_t limit = 12) {
  std::ostringstream out;
  size_t count = 0;
  for (const auto& name : names) {
    if (count == limit) {
      out << ", ...";
      break;
    }
    out << (count++ ? ", " : "") << name;
  }
  return out.str();
}

std::string shape_text(Eigen::Index rows, Eigen::Index cols) {
  return "(" + std::to_string(rows) + ", " + std::to_string(cols) + ")";
}

template <typename Derived>
void require_finite(const Eigen::DenseBase<Derived>& values, const std::string& source, const std::string& key) {
  if (!values.derived().allFinite()) throw key_error(source, key, "contains NaN or infinite values");
}

void require_shape(Eigen::Index rows, Eigen::Index cols, Eigen::Index want_rows, Eigen::Index want_cols,
                   const std::string& source, const std::string& key) {
  if (rows != want_rows || cols != want_cols)
    throw key_error(source, key,
                    "expected shape " + shape_text(want_rows, want_cols) + ", got " + shape_text(rows, cols));
}

void require_vertex_ids(const std::vector<int>& ids, int num_vertices, const std::string& source,
                        const std::string& key) {
  for (int id : ids)
    if (id < 0 || id >= num_vertices)
      throw key_error(source, key,
                      "vertex id " + std::to_string(id) + " outside [0, " + std::to_string(num_vertices) + ")");
}

}  // namespace

int BodyModel::joint_index(const std::string& joint) const {
  for (size_t j = 0; j < joint_names.size(); ++j)
    if (joint_names[j] == joint) return static_cast<int>(j);
  throw Error("joint '" + joint + "' is not a joint of model '" + name + "' (known: " + known_list(joint_names) + ")");
}

int BodyModel::landmark_vertex(const std::string& landmark) const {
  auto found = landmarks.find(landmark);
  if (found != landmarks.end()) return found->second;
  std::vector<std::string> names;
  for (const auto& entry : landmarks) names.push_back(entry.first);
  throw Error("landmark '" + landmark + "' is not a landmark of model '" + name + "' (known: " + known_list(names, 20) +
              ")");
}

void BodyModel::validate(const std::string& source) const {
  const int V = num_vertices();
  const int J = num_joints();
  if (V == 0) throw key_error(source, "v_template", "the model has no vertices");
  if (J == 0) throw key_error(source, "kintree_table", "the model has no joints");
  require_finite(v_template, source, "v_template");
  if (personal_shape.rows() != 0 && personal_shape.rows() != V)
    throw key_error(source, "personal_shape",
                    "expected " + std::to_string(V) + " x 3, got " + std::to_string(personal_shape.rows()) + " x 3");
  require_finite(personal_shape, source, "personal_shape");

  if (faces.rows() == 0) throw key_error(source, "f", "the model has no faces");
  if (faces.minCoeff() < 0 || faces.maxCoeff() >= V)
    throw key_error(source, "f", "face index outside [0, " + std::to_string(V) + ")");
  if (low_res_vertex_count <= 0 || low_res_vertex_count > V)
    throw key_error(source, "meta.low_res_vertex_count",
                    "expected 1.." + std::to_string(V) + ", got " + std::to_string(low_res_vertex_count));
  if (faces_low.rows() > 0 && (faces_low.minCoeff() < 0 || faces_low.maxCoeff() >= low_res_vertex_count))
    throw key_error(source, "f_low",
                    "face index outside the low-resolution prefix [0, " + std::to_string(low_res_vertex_count) + ")");

  if (shapedirs.rows() != 3 * V)
    throw key_error(
        source, "shapedirs",
        "expected " + std::to_string(V) + " x 3 x B, got " + std::to_string(shapedirs.rows()) + " rows of 3V");
  require_finite(shapedirs, source, "shapedirs");
  require_shape(J_regressor.rows(), J_regressor.cols(), J, V, source, "J_regressor");
  require_shape(lbs_weights.rows(), lbs_weights.cols(), V, J, source, "weights");
  for (int k = 0; k < J_regressor.outerSize(); ++k)
    for (SparseRowMatrix::InnerIterator it(J_regressor, k); it; ++it)
      if (!std::isfinite(it.value())) throw key_error(source, "J_regressor", "contains NaN or infinite values");
  for (int k = 0; k < lbs_weights.outerSize(); ++k)
    for (SparseRowMatrix::InnerIterator it(lbs_weights, k); it; ++it)
      if (!std::isfinite(it.value())) throw key_error(source, "weights", "contains NaN or infinite values");

  if (static_cast<int>(joint_names.size()) != J)
    throw key_error(source, "meta.joint_names",
                    "expected " + std::to_string(J) + " names, got " + std::to_string(joint_names.size()));
  if (parents[0] != -1) throw key_error(source, "kintree_table", "joint 0 must be the root (parent -1)");
  for (int j = 1; j < J; ++j)
    if (parents[j] < 0 || parents[j] >= j)
      throw key_error(source, "kintree_table",
                      "parent of joint " + std::to_string(j) + " is " + std::to_string(parents[j]) +
                          "; joints must be listed parents first");

  for (const auto& [part, ids] : parts) require_vertex_ids(ids, V, source, "parts." + part);
  for (const auto& [landmark, id] : landmarks) require_vertex_ids({id}, V, source, "landmarks." + landmark);
  require_vertex_ids(fixed_vertices, V, source, "fixed_vertices");
  if (muscle_labels.size() != 0 && muscle_labels.size() != V)
    throw key_error(source, "muscle_labels",
                    "expected " + std::to_string(V) + " labels, got " + std::to_string(muscle_labels.size()));

  if (posedirs.cols() > 0) {
    require_shape(posedirs.rows(), posedirs.cols(), 3 * V, 9 * (J - 1), source, "posedirs");
    require_finite(posedirs, source, "posedirs");
  }

  if (muscles) {
    const int P = 4 * (J - 1) + 2;
    const int M = muscles->num_muscles();
    require_shape(muscles->A.rows(), muscles->A.cols(), M, P, source, "A");
    require_shape(muscles->W_m.rows(), muscles->W_m.cols(), M, P, source, "W_m");
    require_finite(muscles->A, source, "A");
    require_finite(muscles->W_m, source, "W_m");
    if (static_cast<int>(muscles->decoders.size()) != M)
      throw key_error(source, "Bm",
                      "expected " + std::to_string(M) + " decoders, got " + std::to_string(muscles->decoders.size()));
    if (num_betas() < 2) throw key_error(source, "shapedirs", "the muscle deformer needs at least 2 betas");
    std::vector<int> muscle_of(V, -1);  // Each vertex has one muscle label, so the lists are disjoint.
    for (int i = 0; i < M; ++i) {
      const std::string key = "Bm." + std::to_string(i);
      require_vertex_ids(muscles->vertex_lists[i], V, source, "muscle_vertex_lists." + std::to_string(i));
      for (int v : muscles->vertex_lists[i]) {
        if (muscle_of[v] >= 0)
          throw key_error(source, "muscle_vertex_lists." + std::to_string(i),
                          "vertex " + std::to_string(v) + " is already in muscle " + std::to_string(muscle_of[v]) +
                              "; muscles must not share vertices");
        muscle_of[v] = i;
      }
      require_shape(muscles->decoders[i].rows(), muscles->decoders[i].cols(),
                    3 * static_cast<Eigen::Index>(muscles->vertex_lists[i].size()), P, source, key);
      require_finite(muscles->decoders[i], source, key);
    }
  }
}

Params Params::zero(const BodyModel& model) {
  Params params;
  params.body_pose = Eigen::MatrixX3d::Zero(std::max(0, model.num_joints() - 1), 3);
  params.betas = Eigen::VectorXd::Zero(model.num_betas());
  return params;
}

}  // namespace varen::model
