#include "varen/model/io/official_model.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <iostream>
#include <limits>
#include <mutex>
#include <set>

#include "varen/model/error.h"
#include "varen/model/io/cpython_set_order.h"
#include "varen/model/io/pickle_reader.h"
#include "varen/model/io/torch_checkpoint.h"

namespace varen::model {
namespace {

namespace fs = std::filesystem;

// Keys a file holds that the toolkit does not read: one stderr line per file, each key named
// at most once per process so batch runs do not repeat it.
void warn_unused_keys(const std::string& file, const std::vector<std::string>& keys) {
  static std::mutex mutex;
  static std::set<std::string> warned;
  std::lock_guard<std::mutex> lock(mutex);
  std::string list;
  for (const auto& key : keys)
    if (warned.insert(key).second) list += (list.empty() ? "" : ", ") + key;
  if (!list.empty()) std::cerr << "warning: " << file << ": keys not used by the toolkit (ignored): " << list << "\n";
}

// Tracks which keys of a dict a loader read, for the unused-key warning.
class KeyReader {
 public:
  KeyReader(const PickleValue& dict, std::string file, std::string prefix = "")
      : dict_(dict), file_(std::move(file)), prefix_(std::move(prefix)) {
    if (dict.kind != PickleKind::Dict)
      throw file_error(file_, (prefix_.empty() ? std::string("the pickle") : "key '" + prefix_ + "'") + " holds a " +
                                  dict.type_name() + ", expected a dict");
  }

  const PickleValue* optional(const std::string& key) {
    used_.insert(key);
    return dict_.find(key);
  }

  const PickleValue& required(const std::string& key) {
    const PickleValue* value = optional(key);
    if (value == nullptr) throw key_error(file_, name(key), "missing (keys present: " + present() + ")");
    return *value;
  }

  // Marks a key the toolkit knowingly does not read, so it is not reported.
  void skip(const std::string& key) { used_.insert(key); }

  std::string name(const std::string& key) const { return prefix_.empty() ? key : prefix_ + "." + key; }
  const std::string& file() const { return file_; }

  void warn_unused() const {
    std::vector<std::string> unused;
    for (const auto& entry : dict_.entries) {
      const std::string key = entry.first->is_string() ? entry.first->text : "<" + entry.first->type_name() + " key>";
      if (!used_.count(key)) unused.push_back(name(key));
    }
    warn_unused_keys(file_, unused);
  }

 private:
  std::string present() const {
    std::string list;
    for (const auto& key : dict_.string_keys()) list += (list.empty() ? "" : ", ") + key;
    return list;
  }

  const PickleValue& dict_;
  std::string file_;
  std::string prefix_;
  std::set<std::string> used_;
};

const NdArray& array_of(const PickleValue& value, const std::string& file, const std::string& key) {
  if (value.kind != PickleKind::Array) throw key_error(file, key, "expected a numpy array, got " + value.type_name());
  return *value.array;
}

std::vector<std::int64_t> ints_of(const PickleValue& value, const std::string& file, const std::string& key) {
  if (value.kind == PickleKind::List || value.kind == PickleKind::Tuple) {
    std::vector<std::int64_t> out;
    for (const auto& item : value.items) {
      try {
        out.push_back(item->as_int(key));
      } catch (const Error& error) {
        throw file_error(file, error.what());
      }
    }
    return out;
  }
  return array_of(value, file, key).to_ints(file, key);
}

int checked_int(std::int64_t value, const std::string& file, const std::string& key) {
  if (value < std::numeric_limits<int>::min() || value > std::numeric_limits<int>::max())
    throw key_error(file, key, "value " + std::to_string(value) + " is out of range");
  return static_cast<int>(value);
}

std::vector<int> int_list(const PickleValue& value, const std::string& file, const std::string& key) {
  std::vector<int> out;
  for (const std::int64_t v : ints_of(value, file, key)) out.push_back(checked_int(v, file, key));
  return out;
}

// A (V, 3, K) or (3V, K) array as the (3V) x K matrix of body_model.h (row 3v + c).
Eigen::MatrixXd stacked_basis(const PickleValue& value, int num_vertices, const std::string& file,
                              const std::string& key) {
  const NdArray& array = array_of(value, file, key);
  const auto& shape = array.shape;
  const bool three_d = shape.size() == 3 && shape[0] == num_vertices && shape[1] == 3;
  const bool two_d = shape.size() == 2 && shape[0] == 3 * static_cast<std::int64_t>(num_vertices);
  if (!three_d && !two_d)
    throw key_error(file, key,
                    "expected shape (" + std::to_string(num_vertices) + ", 3, K), got " + array.shape_text());
  const std::int64_t cols = shape.back();
  const std::vector<double> values = array.to_doubles(file, key);
  Eigen::MatrixXd matrix(3 * num_vertices, cols);
  for (Eigen::Index r = 0; r < matrix.rows(); ++r)
    for (Eigen::Index c = 0; c < cols; ++c) matrix(r, c) = values[static_cast<std::size_t>(r * cols + c)];
  if (!matrix.allFinite()) throw key_error(file, key, "contains NaN or infinite values");
  return matrix;
}

Eigen::MatrixXd dense_matrix(const PickleValue& value, Eigen::Index rows, Eigen::Index cols, const std::string& file,
                             const std::string& key) {
  const NdArray& array = array_of(value, file, key);
  if (array.shape.size() != 2 || array.shape[0] != rows || array.shape[1] != cols)
    throw key_error(
        file, key,
        "expected shape (" + std::to_string(rows) + ", " + std::to_string(cols) + "), got " + array.shape_text());
  return array.to_matrix(file, key);
}

// A scipy csc/csr matrix or a dense array as a row-major sparse matrix, checked throughout.
SparseRowMatrix sparse_matrix(const PickleValue& value, Eigen::Index rows, Eigen::Index cols, const std::string& file,
                              const std::string& key) {
  std::vector<Eigen::Triplet<double>> triplets;
  if (value.kind == PickleKind::Sparse) {
    const SparseMatrixData& sparse = *value.sparse;
    if (sparse.rows != rows || sparse.cols != cols)
      throw key_error(file, key,
                      "expected shape (" + std::to_string(rows) + ", " + std::to_string(cols) + "), got (" +
                          std::to_string(sparse.rows) + ", " + std::to_string(sparse.cols) + ")");
    const auto indptr = sparse.indptr.to_ints(file, key + ".indptr");
    const auto indices = sparse.indices.to_ints(file, key + ".indices");
    const auto data = sparse.data.to_doubles(file, key + ".data");
    const std::int64_t major = sparse.column_major ? cols : rows;
    const std::int64_t minor = sparse.column_major ? rows : cols;
    if (static_cast<std::int64_t>(indptr.size()) != major + 1 || indptr.front() != 0 ||
        indptr.back() != static_cast<std::int64_t>(indices.size()) || indices.size() != data.size())
      throw key_error(file, key, "inconsistent sparse matrix: indptr, indices and data do not match its shape");
    for (std::int64_t outer = 0; outer < major; ++outer) {
      if (indptr[outer + 1] < indptr[outer]) throw key_error(file, key, "sparse indptr is not ascending");
      for (std::int64_t k = indptr[outer]; k < indptr[outer + 1]; ++k) {
        const std::int64_t inner = indices[static_cast<std::size_t>(k)];
        if (inner < 0 || inner >= minor)
          throw key_error(file, key, "sparse index " + std::to_string(inner) + " out of range");
        const auto r = static_cast<int>(sparse.column_major ? inner : outer);
        const auto c = static_cast<int>(sparse.column_major ? outer : inner);
        triplets.emplace_back(r, c, data[static_cast<std::size_t>(k)]);
      }
    }
  } else {
    const Eigen::MatrixXd dense = dense_matrix(value, rows, cols, file, key);
    for (Eigen::Index r = 0; r < rows; ++r)
      for (Eigen::Index c = 0; c < cols; ++c)
        if (dense(r, c) != 0.0) triplets.emplace_back(static_cast<int>(r), static_cast<int>(c), dense(r, c));
  }
  SparseRowMatrix matrix(rows, cols);
  matrix.setFromTriplets(triplets.begin(), triplets.end());
  return matrix;
}

std::vector<std::string> joint_names_from_parts(const PickleValue* parts, int num_joints, const std::string& file) {
  std::vector<std::string> names(static_cast<std::size_t>(num_joints));
  bool complete = parts != nullptr && parts->kind == PickleKind::Dict;
  if (complete) {
    for (const auto& [key, index] : parts->entries) {
      if (!key->is_string() || !index->is_number()) {
        complete = false;
        break;
      }
      const std::int64_t j = index->as_int("parts." + key->text);
      if (j < 0 || j >= num_joints || !names[static_cast<std::size_t>(j)].empty())
        throw key_error(file, "parts." + key->text,
                        "joint index " + std::to_string(j) + " is out of range or repeated");
      names[static_cast<std::size_t>(j)] = key->text;
    }
  }
  for (int j = 0; j < num_joints; ++j)
    if (!complete || names[static_cast<std::size_t>(j)].empty())
      names[static_cast<std::size_t>(j)] = "joint_" + std::to_string(j);
  return names;
}

std::map<std::string, std::vector<int>> part_vertices(const PickleValue& value,
                                                      const std::vector<std::string>& joint_names,
                                                      const std::string& file, const std::string& key) {
  std::map<std::string, std::vector<int>> parts;
  if (value.kind == PickleKind::Dict) {
    for (const auto& [name, ids] : value.entries) {
      if (!name->is_string()) throw key_error(file, key, "part names must be strings, got " + name->type_name());
      parts[name->text] = int_list(*ids, file, key + "." + name->text);
    }
  } else if (value.kind == PickleKind::List || value.kind == PickleKind::Tuple) {
    if (value.items.size() > joint_names.size())
      throw key_error(file, key,
                      "lists " + std::to_string(value.items.size()) + " parts for " +
                          std::to_string(joint_names.size()) + " joints");
    for (std::size_t k = 0; k < value.items.size(); ++k)
      parts[joint_names[k]] = int_list(*value.items[k], file, key + "[" + std::to_string(k) + "]");
  } else {
    throw key_error(file, key, "expected a dict of part name -> vertex ids, got " + value.type_name());
  }
  return parts;
}

std::string lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

std::string find_member_file(const std::string& directory, const std::string& wanted) {
  std::error_code error;
  for (const auto& entry : fs::directory_iterator(directory, error))
    if (entry.is_regular_file() && lower(entry.path().filename().string()) == wanted) return entry.path().string();
  return "";
}

BodyModel read_smpl_pickle(const std::string& path, bool with_posedirs) {
  const PickleValuePtr root = read_pickle_file(path);
  KeyReader keys(*root, path);
  BodyModel model;
  model.name = fs::path(path).stem().string();
  model.v_template = array_of(keys.required("v_template"), path, "v_template").to_matrix(path, "v_template");
  if (model.v_template.cols() != 3)
    throw key_error(
        path, "v_template",
        "expected shape (V, 3), got " + array_of(keys.required("v_template"), path, "v_template").shape_text());
  const int V = model.num_vertices();

  const NdArray& faces = array_of(keys.required("f"), path, "f");
  if (faces.shape.size() != 2 || faces.shape[1] != 3)
    throw key_error(path, "f", "expected shape (F, 3), got " + faces.shape_text());
  const auto face_ids = faces.to_ints(path, "f");
  model.faces.resize(faces.shape[0], 3);
  for (Eigen::Index i = 0; i < model.faces.size(); ++i)
    model.faces(i / 3, i % 3) = checked_int(face_ids[static_cast<std::size_t>(i)], path, "f");

  model.shapedirs = stacked_basis(keys.required("shapedirs"), V, path, "shapedirs");

  const NdArray& kintree = array_of(keys.required("kintree_table"), path, "kintree_table");
  if (kintree.shape.size() != 2 || kintree.shape[0] != 2)
    throw key_error(path, "kintree_table", "expected shape (2, J), got " + kintree.shape_text());
  const auto table = kintree.to_ints(path, "kintree_table");
  const int J = checked_int(kintree.shape[1], path, "kintree_table");
  model.parents.resize(static_cast<std::size_t>(J));
  for (int j = 0; j < J; ++j)
    model.parents[static_cast<std::size_t>(j)] =
        j == 0 ? -1 : checked_int(table[static_cast<std::size_t>(j)], path, "kintree_table");

  model.J_regressor = sparse_matrix(keys.required("J_regressor"), J, V, path, "J_regressor");
  model.lbs_weights = sparse_matrix(keys.required("weights"), V, J, path, "weights");
  model.joint_names = joint_names_from_parts(keys.optional("parts"), J, path);

  const PickleValue* posedirs = keys.optional("posedirs");
  if (posedirs != nullptr && with_posedirs) model.posedirs = stacked_basis(*posedirs, V, path, "posedirs");

  std::string parts_key = "part2vertices";
  const PickleValue* parts = keys.optional(parts_key);
  if (parts == nullptr) {
    parts_key = "part2bodyPoints";
    parts = keys.optional(parts_key);
  }
  if (parts != nullptr) model.parts = part_vertices(*parts, model.joint_names, path, parts_key);

  if (const PickleValue* labels = keys.optional("muscle_labels")) {
    const auto values = ints_of(*labels, path, "muscle_labels");
    model.muscle_labels.resize(static_cast<Eigen::Index>(values.size()));
    for (std::size_t v = 0; v < values.size(); ++v)
      model.muscle_labels(static_cast<Eigen::Index>(v)) = checked_int(values[v], path, "muscle_labels");
  }
  keys.skip("J");  // Template joints: recomputed from the regressor, as the reference does.
  keys.warn_unused();
  model.low_res_vertex_count = V;
  return model;
}

Eigen::MatrixXd tensor_matrix(KeyReader& keys, const std::string& key, Eigen::Index cols) {
  const PickleValue& value = keys.required(key);
  const NdArray& array = array_of(value, keys.file(), keys.name(key));
  if (array.shape.size() != 2 || (cols >= 0 && array.shape[1] != cols))
    throw key_error(keys.file(), keys.name(key),
                    "expected a 2-D tensor" +
                        (cols >= 0 ? " with " + std::to_string(cols) + " columns" : std::string()) + ", got " +
                        array.shape_text());
  return array.to_matrix(keys.file(), keys.name(key));
}

}  // namespace

const std::vector<std::string>& varen_muscle_parts() {
  static const std::vector<std::string> parts = {
      "LScapula", "RScapula", "Spine1", "Spine2", "LBLeg1", "LBLeg2", "LBLeg3", "Neck1",  "Neck2",  "Neck",   "Spine",
      "LFLeg1",   "LFLeg2",   "LFLeg3", "RFLeg2", "RFLeg3", "RFLeg1", "Pelvis", "RBLeg2", "RBLeg3", "RBLeg1", "Head"};
  return parts;
}

std::vector<std::vector<int>> varen_muscle_vertex_lists(const std::map<std::string, std::vector<int>>& parts,
                                                        const Eigen::VectorXi& muscle_labels,
                                                        const std::string& source) {
  if (muscle_labels.size() == 0) throw key_error(source, "muscle_labels", "missing: the muscle deformer needs them");
  std::vector<std::int64_t> all_muscle_vertices;
  for (const auto& part : varen_muscle_parts()) {
    const auto found = parts.find(part);
    if (found == parts.end())
      throw key_error(source, "part2vertices." + part, "missing: the muscle deformer needs this part");
    all_muscle_vertices.insert(all_muscle_vertices.end(), found->second.begin(), found->second.end());
  }
  for (const std::int64_t v : all_muscle_vertices)
    if (v < 0 || v >= muscle_labels.size())
      throw key_error(source, "part2vertices",
                      "vertex id " + std::to_string(v) + " outside [0, " + std::to_string(muscle_labels.size()) + ")");
  const int num_muscles = muscle_labels.maxCoeff() + 1;
  std::vector<std::vector<std::int64_t>> labelled(static_cast<std::size_t>(std::max(num_muscles, 0)));
  for (Eigen::Index v = 0; v < muscle_labels.size(); ++v)
    if (muscle_labels(v) >= 0) labelled[static_cast<std::size_t>(muscle_labels(v))].push_back(v);
  std::vector<std::vector<int>> lists;
  for (const auto& vertices : labelled) {
    const auto ordered = cpython_set_intersection_order(all_muscle_vertices, vertices);
    lists.emplace_back(ordered.begin(), ordered.end());
  }
  return lists;
}

MuscleDeformer read_varen_muscle_deformer(const std::string& pth_path, const BodyModel& model) {
  const PickleValuePtr root = read_torch_checkpoint(pth_path);
  KeyReader top(*root, pth_path);
  KeyReader predictor(top.required("betas_muscle_predictor"), pth_path, "betas_muscle_predictor");
  KeyReader bm(top.required("Bm"), pth_path, "Bm");
  const Eigen::Index P = 4 * (model.num_joints() - 1) + 2;

  MuscleDeformer muscles;
  muscles.W_m = tensor_matrix(predictor, "muscledef.weight", P);
  muscles.A = tensor_matrix(predictor, "A", P);
  if (muscles.A.rows() != muscles.W_m.rows())
    throw key_error(pth_path, "betas_muscle_predictor.A",
                    "has " + std::to_string(muscles.A.rows()) + " rows, muscledef.weight has " +
                        std::to_string(muscles.W_m.rows()));
  muscles.vertex_lists = varen_muscle_vertex_lists(model.parts, model.muscle_labels, pth_path);
  if (static_cast<Eigen::Index>(muscles.vertex_lists.size()) != muscles.W_m.rows())
    throw key_error(pth_path, "betas_muscle_predictor.muscledef.weight",
                    "has " + std::to_string(muscles.W_m.rows()) + " muscles, the model's muscle_labels have " +
                        std::to_string(muscles.vertex_lists.size()));
  for (std::size_t i = 0; i < muscles.vertex_lists.size(); ++i) {
    const auto rows = static_cast<Eigen::Index>(3 * muscles.vertex_lists[i].size());
    const std::string key = std::to_string(i) + ".0.weight";
    if (rows == 0) {
      muscles.decoders.emplace_back(0, P);
      continue;
    }
    Eigen::MatrixXd decoder = tensor_matrix(bm, key, P);
    if (decoder.rows() != rows)
      throw key_error(pth_path, bm.name(key),
                      "expected " + std::to_string(rows) + " rows (3 x " + std::to_string(rows / 3) +
                          " muscle vertices), got " + std::to_string(decoder.rows()));
    muscles.decoders.push_back(std::move(decoder));
  }
  top.warn_unused();
  predictor.warn_unused();
  bm.warn_unused();
  return muscles;
}

BodyModel load_smpl_pickle(const std::string& path) {
  BodyModel model = read_smpl_pickle(path, true);
  model.validate(path);
  return model;
}

BodyModel load_varen_download(const std::string& directory) {
  const std::string pkl = find_member_file(directory, "varen.pkl");
  if (pkl.empty())
    throw file_error(directory, "no VAREN.pkl in this folder (expected the official download: VAREN.pkl + varen.pth)");
  const std::string pth = find_member_file(directory, "varen.pth");
  if (pth.empty())
    throw file_error(directory, "no varen.pth in this folder (expected the official download: VAREN.pkl + varen.pth)");
  BodyModel model = read_smpl_pickle(pkl, false);
  model.name = "VAREN";
  model.muscles = read_varen_muscle_deformer(pth, model);
  model.validate(directory);
  return model;
}

}  // namespace varen::model
