#include "varen/learning/muscle_learning.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <utility>

#include "varen/model/error.h"

namespace varen::learning {
namespace {

// Rows 3 v + c of `matrix` for the vertices of `vertices`, columns `columns`.
Eigen::MatrixXd gather(const Eigen::MatrixXd& matrix, const std::vector<int>& vertices,
                       const std::vector<int>& columns) {
  Eigen::MatrixXd out(3 * vertices.size(), columns.size());
  for (size_t r = 0; r < vertices.size(); ++r)
    for (int c = 0; c < 3; ++c)
      for (size_t k = 0; k < columns.size(); ++k) out(3 * r + c, k) = matrix(3 * vertices[r] + c, columns[k]);
  return out;
}

Eigen::MatrixXd submatrix(const Eigen::MatrixXd& matrix, const std::vector<int>& rows, const std::vector<int>& cols) {
  Eigen::MatrixXd out(rows.size(), cols.size());
  for (size_t r = 0; r < rows.size(); ++r)
    for (size_t c = 0; c < cols.size(); ++c) out(r, c) = matrix(rows[r], cols[c]);
  return out;
}

int joint_of_part(const model::BodyModel& model, const std::string& part) {
  const auto found = std::find(model.joint_names.begin(), model.joint_names.end(), part);
  return found == model.joint_names.end() ? -1 : static_cast<int>(found - model.joint_names.begin());
}

// Where each vertex's decoder rows are: its muscle and its row in that muscle's list (-1: none).
struct VertexOwner {
  int muscle = -1;
  int row = -1;
};

// The neighbours of each vertex over the edges of the triangles whose corners lie in different
// muscles (a corner outside every muscle counts as its own region, whose dv is zero).
std::vector<std::vector<int>> boundary_neighbours(const model::BodyModel& model,
                                                  const std::vector<VertexOwner>& owners) {
  std::set<std::pair<int, int>> edges;
  for (Eigen::Index f = 0; f < model.faces.rows(); ++f) {
    const int a = model.faces(f, 0), b = model.faces(f, 1), c = model.faces(f, 2);
    const int ma = owners[a].muscle, mb = owners[b].muscle, mc = owners[c].muscle;
    if (ma == mb && mb == mc) continue;
    for (const auto& [u, v] : {std::make_pair(a, b), std::make_pair(b, c), std::make_pair(c, a)})
      edges.insert(std::minmax(u, v));
  }
  std::vector<std::vector<int>> neighbours(owners.size());
  for (const auto& [u, v] : edges) {
    neighbours[u].push_back(v);
    neighbours[v].push_back(u);
  }
  return neighbours;
}

}  // namespace

std::vector<std::vector<int>> muscle_vertex_lists(const model::BodyModel& model) {
  if (model.has_muscles()) return model.muscles->vertex_lists;
  if (model.muscle_labels.size() == 0)
    throw Error("model '" + model.name + "' has no muscle_labels: the muscle regions are unknown");
  const int count = model.muscle_labels.maxCoeff() + 1;
  std::vector<std::vector<int>> lists(std::max(count, 0));
  for (int v = 0; v < model.muscle_labels.size(); ++v)
    if (model.muscle_labels[v] >= 0) lists[model.muscle_labels[v]].push_back(v);
  return lists;
}

Eigen::MatrixXd initial_muscle_selection(const model::BodyModel& model,
                                         const std::vector<std::vector<int>>& vertex_lists) {
  const int J = model.num_joints(), P = 4 * (J - 1) + 2, V = model.num_vertices();
  std::vector<std::vector<int>> vertex_joints(V);
  for (const auto& [name, ids] : model.parts) {
    const int joint = joint_of_part(model, name);
    if (joint < 0) continue;
    for (int v : ids) vertex_joints[v].push_back(joint);
  }
  std::vector<std::vector<int>> children(J);
  for (int j = 1; j < J; ++j) children[model.parents[j]].push_back(j);

  Eigen::MatrixXd selection = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(vertex_lists.size()), P);
  for (size_t i = 0; i < vertex_lists.size(); ++i) {
    std::set<int> joints;
    for (int v : vertex_lists[i]) {
      for (int j : vertex_joints[v]) {
        joints.insert(j);
        if (model.parents[j] >= 0) joints.insert(model.parents[j]);
        joints.insert(children[j].begin(), children[j].end());
      }
    }
    for (int k : joints)
      if (k >= 1) selection.row(i).segment<4>(4 * (k - 1)).setOnes();
    selection(i, P - 2) = selection(i, P - 1) = 1.0;
  }
  return selection;
}

MuscleLearningResult fit_selected_decoders(const model::BodyModel& model, const DeformationStatistics& statistics,
                                           const std::vector<std::vector<int>>& lists, const Eigen::MatrixXd& selection,
                                           const MuscleLearningOptions& options) {
  const int V = model.num_vertices(), J = model.num_joints(), P = 4 * (J - 1) + 2;
  if (statistics.target_size() != 3 * V || statistics.num_features() != P)
    throw Error("muscle learning: statistics of " + std::to_string(statistics.target_size()) + " targets and " +
                std::to_string(statistics.num_features()) + " features, the model '" + model.name + "' needs " +
                std::to_string(3 * V) + " and " + std::to_string(P));
  if (options.ridge < 0.0 || options.boundary_edge_weight < 0.0 || options.penalised_part_weight < 0.0 ||
      options.boundary_iterations < 0)
    throw Error("muscle learning: weights and iterations must be >= 0");

  const int M = static_cast<int>(lists.size());
  if (selection.rows() != M || selection.cols() != P)
    throw Error("muscle learning: a selection of " + std::to_string(selection.rows()) + " x " +
                std::to_string(selection.cols()) + ", expected " + std::to_string(M) + " x " + std::to_string(P));
  Eigen::VectorXd penalty = Eigen::VectorXd::Constant(P, options.ridge);
  for (const std::string& part : options.penalised_parts) {
    const int joint = joint_of_part(model, part);
    if (joint < 0)
      throw Error("muscle learning: penalised part '" + part + "' is not a joint of model '" + model.name + "'");
    if (joint >= 1) penalty.segment<4>(4 * (joint - 1)).array() += options.penalised_part_weight;
  }

  const Eigen::MatrixXd gram = statistics.gram();
  const Eigen::MatrixXd cross = statistics.cross();
  std::vector<std::vector<int>> supports(M);
  std::vector<Eigen::MatrixXd> decoders(M);  // (3 n_i) x s_i over the support's columns.
  std::vector<VertexOwner> owners(V);
  auto system = [&](int i, double data_scale) {
    Eigen::MatrixXd K = data_scale * submatrix(gram, supports[i], supports[i]);
    for (size_t k = 0; k < supports[i].size(); ++k) K(k, k) += penalty[supports[i][k]];
    return Eigen::LLT<Eigen::MatrixXd>(K);
  };
  for (int i = 0; i < M; ++i) {
    for (int f = 0; f < P; ++f)
      if (selection(i, f) != 0.0) supports[i].push_back(f);
    for (size_t r = 0; r < lists[i].size(); ++r) owners[lists[i][r]] = {i, static_cast<int>(r)};
    if (lists[i].empty()) continue;
    decoders[i] = system(i, 1.0).solve(gather(cross, lists[i], supports[i]).transpose()).transpose();
  }

  MuscleLearningResult result;
  if (options.boundary_edge_weight > 0.0 && options.boundary_iterations > 0) {
    const std::vector<std::vector<int>> neighbours = boundary_neighbours(model, owners);
    std::vector<int> boundary;
    for (int v = 0; v < V; ++v)
      if (owners[v].muscle >= 0 && !neighbours[v].empty()) boundary.push_back(v);
    result.boundary_vertices = static_cast<int>(boundary.size());
    std::map<std::pair<int, int>, Eigen::LLT<Eigen::MatrixXd>> factors;
    const double alpha = options.boundary_edge_weight;
    for (int sweep = 0; sweep < options.boundary_iterations; ++sweep) {
      for (int v : boundary) {
        const int i = owners[v].muscle, degree = static_cast<int>(neighbours[v].size());
        auto factor = factors.find({i, degree});
        if (factor == factors.end())
          factor = factors.emplace(std::make_pair(i, degree), system(i, 1.0 + alpha * degree)).first;
        Eigen::MatrixXd rhs = gather(cross, {v}, supports[i]).transpose();  // s x 3
        for (int b : neighbours[v]) {
          const VertexOwner& other = owners[b];
          if (other.muscle < 0) continue;
          rhs.noalias() += alpha * submatrix(gram, supports[i], supports[other.muscle]) *
                           decoders[other.muscle].middleRows(3 * other.row, 3).transpose();
        }
        decoders[i].middleRows(3 * owners[v].row, 3) = factor->second.solve(rhs).transpose();
      }
    }
  }

  double energy = statistics.target_energy();
  model::MuscleDeformer deformer;
  deformer.A = selection;
  deformer.W_m = selection;
  deformer.vertex_lists = lists;
  for (int i = 0; i < M; ++i) {
    Eigen::MatrixXd full = Eigen::MatrixXd::Zero(3 * static_cast<Eigen::Index>(lists[i].size()), P);
    if (!lists[i].empty()) {
      const Eigen::MatrixXd& D = decoders[i];
      energy += -2.0 * (D.array() * gather(cross, lists[i], supports[i]).array()).sum() +
                (D * submatrix(gram, supports[i], supports[i])).cwiseProduct(D).sum();
      for (size_t k = 0; k < supports[i].size(); ++k) full.col(supports[i][k]) = D.col(k);
    }
    deformer.decoders.push_back(std::move(full));
  }
  result.deformer = std::move(deformer);
  result.training_rms_mm = 1e3 * std::sqrt(std::max(energy, 0.0) / V);
  result.training_target_rms_mm = 1e3 * std::sqrt(statistics.target_energy() / V);
  return result;
}

MuscleLearningResult learn_muscle_deformer(const model::BodyModel& model, const DeformationStatistics& statistics,
                                           const MuscleLearningOptions& options) {
  const std::vector<std::vector<int>> lists = muscle_vertex_lists(model);
  return fit_selected_decoders(model, statistics, lists, initial_muscle_selection(model, lists), options);
}

}  // namespace varen::learning
