#include "varen/model/io/official_model_writer.h"

#include <algorithm>
#include <cctype>
#include <unordered_map>

#include "varen/model/error.h"
#include "varen/model/io/atomic_file.h"
#include "varen/model/io/file_extension.h"
#include "varen/model/io/official_model.h"
#include "varen/model/io/pickle_writer.h"
#include "varen/model/io/torch_checkpoint_writer.h"
#include "varen/model/model_frame.h"

namespace varen::model {
namespace {

// A (3V) x K basis (row 3v + c) as the (V, 3, K) array the official files hold: the same C-order
// elements under another shape.
NdArray stacked_basis_array(const Eigen::MatrixXd& basis) {
  NdArray array = NdArray::from_matrix(basis);
  array.shape = {basis.rows() / 3, 3, basis.cols()};
  return array;
}

NdArray ints_array(const std::vector<int>& values, DType dtype) {
  return NdArray::from_ints(std::vector<std::int64_t>(values.begin(), values.end()),
                            {static_cast<std::int64_t>(values.size())}, dtype);
}

NdArray faces_array(const Eigen::MatrixX3i& faces) {
  std::vector<std::int64_t> ids;
  ids.reserve(static_cast<std::size_t>(faces.size()));
  for (Eigen::Index f = 0; f < faces.rows(); ++f)
    for (int c = 0; c < 3; ++c) ids.push_back(faces(f, c));
  return NdArray::from_ints(ids, {faces.rows(), 3}, DType::Int32);
}

// scipy's csc_matrix: column pointers, row indices (int32, scipy's default index dtype) and values.
SparseMatrixData csc_matrix(const SparseRowMatrix& matrix) {
  Eigen::SparseMatrix<double, Eigen::ColMajor> columns = matrix;
  columns.makeCompressed();
  SparseMatrixData sparse;
  sparse.column_major = true;
  sparse.rows = columns.rows();
  sparse.cols = columns.cols();
  const auto stored = static_cast<std::size_t>(columns.nonZeros());
  sparse.indptr = NdArray::from_ints(
      std::vector<std::int64_t>(columns.outerIndexPtr(), columns.outerIndexPtr() + columns.cols() + 1),
      {columns.cols() + 1}, DType::Int32);
  sparse.indices =
      NdArray::from_ints(std::vector<std::int64_t>(columns.innerIndexPtr(), columns.innerIndexPtr() + stored),
                         {static_cast<std::int64_t>(stored)}, DType::Int32);
  sparse.data = NdArray::from_matrix(Eigen::Map<const Eigen::VectorXd>(columns.valuePtr(), columns.nonZeros()));
  sparse.data.shape = {static_cast<std::int64_t>(stored)};
  return sparse;
}

NdArray kintree_table(const std::vector<int>& parents) {
  const auto J = static_cast<std::int64_t>(parents.size());
  std::vector<std::int64_t> table(static_cast<std::size_t>(2 * J));
  for (std::int64_t j = 0; j < J; ++j) {
    table[static_cast<std::size_t>(j)] = j == 0 ? -1 : parents[static_cast<std::size_t>(j)];
    table[static_cast<std::size_t>(J + j)] = j;
  }
  return NdArray::from_ints(table, {2, J}, DType::Int64);
}

std::string lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

// The first vertex of `a` that `b` lacks, or -1.
int first_missing(const std::vector<int>& a, const std::vector<int>& b) {
  std::vector<int> sorted(b);
  std::sort(sorted.begin(), sorted.end());
  for (const int v : a)
    if (!std::binary_search(sorted.begin(), sorted.end(), v)) return v;
  return -1;
}

}  // namespace

MuscleDeformer varen_reference_order(const BodyModel& model, const std::string& target) {
  if (!model.has_muscles())
    throw file_error(target, "model '" + model.name +
                                 "' has no muscle deformer, which the VAREN layout (varen.pth) holds; write it as "
                                 "one SMPL-family pickle instead");
  const MuscleDeformer& muscles = *model.muscles;
  if (model.muscle_labels.size() != model.num_vertices())
    throw key_error(target, "muscle_labels",
                    "model '" + model.name + "' has none; the VAREN layout derives each muscle's vertices from them");
  for (const std::string& part : varen_muscle_parts())
    if (!model.parts.count(part))
      throw key_error(target, "part2vertices." + part,
                      "model '" + model.name + "' has no part '" + part +
                          "'; the VAREN layout takes the muscle vertices from the parts " +
                          "LScapula, RScapula, Spine, ..., Head (FORMATS.md)");
  const std::vector<std::vector<int>> reference = varen_muscle_vertex_lists(model.parts, model.muscle_labels, target);
  if (static_cast<int>(reference.size()) != muscles.num_muscles())
    throw key_error(target, "muscle_labels",
                    "name " + std::to_string(reference.size()) +
                        " muscles (largest label + 1) but the muscle deformer has " +
                        std::to_string(muscles.num_muscles()));

  MuscleDeformer ordered;
  ordered.A = muscles.A;
  ordered.W_m = muscles.W_m;
  ordered.vertex_lists = reference;
  for (int i = 0; i < muscles.num_muscles(); ++i) {
    const std::vector<int>& own = muscles.vertex_lists[static_cast<std::size_t>(i)];
    const std::vector<int>& wanted = reference[static_cast<std::size_t>(i)];
    const std::string muscle = "muscle " + std::to_string(i) + ": ";
    if (const int extra = first_missing(own, wanted); extra >= 0)
      throw file_error(target, muscle + "vertex " + std::to_string(extra) + " has decoder rows but is not labelled " +
                                   std::to_string(i) +
                                   " on one of VAREN's muscle parts, so the VAREN layout cannot hold this muscle");
    if (const int missing = first_missing(wanted, own); missing >= 0)
      throw file_error(target, muscle + "vertex " + std::to_string(missing) + " is labelled " + std::to_string(i) +
                                   " on one of VAREN's muscle parts but has no decoder rows, so the VAREN layout "
                                   "cannot hold this muscle");
    std::unordered_map<int, Eigen::Index> row_of;
    for (std::size_t r = 0; r < own.size(); ++r) row_of.emplace(own[r], static_cast<Eigen::Index>(r));
    const Eigen::MatrixXd& decoder = muscles.decoders[static_cast<std::size_t>(i)];
    Eigen::MatrixXd permuted(decoder.rows(), decoder.cols());
    for (std::size_t r = 0; r < wanted.size(); ++r)
      permuted.middleRows(3 * static_cast<Eigen::Index>(r), 3) = decoder.middleRows(3 * row_of.at(wanted[r]), 3);
    ordered.decoders.push_back(std::move(permuted));
  }
  return ordered;
}

PickleValuePtr smpl_pickle_dict(const BodyModel& model) {
  std::vector<std::pair<std::string, PickleValuePtr>> entries;
  entries.emplace_back("v_template", make_pickle_array(NdArray::from_matrix(model.v_template)));
  entries.emplace_back("f", make_pickle_array(faces_array(model.faces)));
  entries.emplace_back("J_regressor", make_pickle_sparse(csc_matrix(model.J_regressor)));
  entries.emplace_back("kintree_table", make_pickle_array(kintree_table(model.parents)));
  entries.emplace_back("J",
                       make_pickle_array(NdArray::from_matrix(Eigen::MatrixXd(model.J_regressor * model.v_template))));
  entries.emplace_back("weights", make_pickle_array(NdArray::from_matrix(Eigen::MatrixXd(model.lbs_weights))));
  if (model.has_pose_blend_shapes())
    entries.emplace_back("posedirs", make_pickle_array(stacked_basis_array(model.posedirs)));
  entries.emplace_back("shapedirs", make_pickle_array(stacked_basis_array(model.shapedirs)));

  std::vector<std::pair<std::string, PickleValuePtr>> joints;
  for (int j = 0; j < model.num_joints(); ++j)
    joints.emplace_back(model.joint_names[static_cast<std::size_t>(j)], make_pickle_int(j));
  entries.emplace_back("parts", make_pickle_dict(joints));
  if (!model.parts.empty()) {
    std::vector<std::pair<std::string, PickleValuePtr>> parts;
    for (const auto& [name, vertices] : model.parts)
      parts.emplace_back(name, make_pickle_array(ints_array(vertices, DType::Int64)));
    entries.emplace_back("part2vertices", make_pickle_dict(parts));
  }
  if (model.muscle_labels.size() > 0) {
    const std::vector<int> labels(model.muscle_labels.data(), model.muscle_labels.data() + model.muscle_labels.size());
    entries.emplace_back("muscle_labels", make_pickle_array(ints_array(labels, DType::Int64)));
  }
  return make_pickle_dict(entries);
}

PickleValuePtr varen_checkpoint_dict(const MuscleDeformer& muscles) {
  std::vector<std::pair<std::string, PickleValuePtr>> decoders;
  for (int i = 0; i < muscles.num_muscles(); ++i) {
    const Eigen::MatrixXd& decoder = muscles.decoders[static_cast<std::size_t>(i)];
    if (decoder.rows() > 0)
      decoders.emplace_back(std::to_string(i) + ".0.weight", make_pickle_array(NdArray::from_matrix(decoder)));
  }
  const PickleValuePtr predictor =
      make_pickle_dict({{"muscledef.weight", make_pickle_array(NdArray::from_matrix(muscles.W_m))},
                        {"A", make_pickle_array(NdArray::from_matrix(muscles.A))}});
  return make_pickle_dict({{"Bm", make_pickle_dict(decoders)}, {"betas_muscle_predictor", predictor}});
}

namespace {

// The official files have no key for a frame: they hold the model in its own (BodyModel::own_to_canonical).
BodyModel in_own_frame(const BodyModel& model) {
  if (model.own_to_canonical.isIdentity(0.0)) return model;
  return rotate_model(model, model.own_to_canonical.transpose());
}

}  // namespace

void save_varen_download(const BodyModel& canonical_model, const std::string& directory) {
  const BodyModel model = in_own_frame(canonical_model);
  model.validate(directory);
  const MuscleDeformer muscles = varen_reference_order(model, directory);
  const std::string pickle = serialize_pickle(*smpl_pickle_dict(model));
  std::string checkpoint;
  try {
    checkpoint = serialize_torch_checkpoint(*varen_checkpoint_dict(muscles), "varen");
  } catch (const Error& error) {
    throw file_error(directory, error.what());
  }
  write_directory_atomically(
      directory,
      [&](const std::string& folder) {
        write_file_atomically(folder + "/VAREN.pkl", pickle);
        write_file_atomically(folder + "/varen.pth", checkpoint);
      },
      [](const std::string& name) { return lower(name) == "varen.pkl" || lower(name) == "varen.pth"; });
}

void save_smpl_pickle(const BodyModel& canonical_model, const std::string& path) {
  const BodyModel model = in_own_frame(canonical_model);
  if (lower_extension(path) != ".pkl")
    throw file_error(path, "an SMPL-family pickle needs the extension .pkl (the extension load_model reads it by)");
  if (model.has_muscles())
    throw file_error(path, "model '" + model.name +
                               "' has a muscle deformer, which one SMPL-family pickle cannot hold (the VAREN layout "
                               "keeps it in varen.pth beside VAREN.pkl)");
  model.validate(path);
  write_file_atomically(path, serialize_pickle(*smpl_pickle_dict(model)));
}

}  // namespace varen::model
