#include "varen/model/io/model_npz.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>

#include "varen/model/error.h"
#include "varen/model/io/json_config.h"
#include "varen/model/io/model_files.h"
#include "varen/model/io/npz.h"
#include "varen/model/model_frame.h"

namespace varen::model {
namespace {

using Arrays = std::map<std::string, NdArray>;
using Shape = std::vector<std::int64_t>;
using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
constexpr std::int64_t kAny = -1;  // a dimension any size matches

const char* const kMuscleKeys[] = {
    "muscle_vertex_lists", "muscle_vertex_offsets", "Bm_weights", "Bm_offsets", "A", "W_m"};

// ---- writing ----

NdArray int_array(const std::vector<int>& values, DType dtype = DType::Int32) {
  return NdArray::from_ints(std::vector<std::int64_t>(values.begin(), values.end()),
                            {static_cast<std::int64_t>(values.size())}, dtype);
}

NdArray offsets_array(const std::vector<std::int64_t>& offsets) {
  return NdArray::from_ints(offsets, {static_cast<std::int64_t>(offsets.size())}, DType::Int64);
}

NdArray faces_array(const Eigen::MatrixX3i& faces) {
  std::vector<std::int64_t> values(static_cast<size_t>(faces.size()));
  for (Eigen::Index r = 0; r < faces.rows(); ++r)
    for (int c = 0; c < 3; ++c) values[static_cast<size_t>(3 * r + c)] = faces(r, c);
  return NdArray::from_ints(values, {faces.rows(), 3}, DType::Int32);
}

// A (3V) x K matrix, row 3v + c, as the V x 3 x K array SMPL files use.
NdArray vertex_major_array(const Eigen::MatrixXd& matrix) {
  NdArray array = NdArray::from_matrix(matrix);
  array.shape = {matrix.rows() / 3, 3, matrix.cols()};
  return array;
}

// ---- reading ----

std::string shape_text(const Shape& shape) {
  std::string text = "(";
  for (size_t k = 0; k < shape.size(); ++k)
    text += (k ? ", " : "") + (shape[k] == kAny ? std::string("*") : std::to_string(shape[k]));
  return text + (shape.size() == 1 ? ",)" : ")");
}

class ArchiveReader {
 public:
  ArchiveReader(const Arrays& arrays, const std::string& source) : arrays_(arrays), source_(source) {}

  bool has(const std::string& key) const { return arrays_.count(key) > 0; }

  const NdArray& get(const std::string& key, const Shape& shape) const {
    auto found = arrays_.find(key);
    if (found == arrays_.end()) {
      std::string known;
      for (const auto& entry : arrays_) known += (known.empty() ? "" : ", ") + entry.first;
      throw key_error(source_, key, "missing from the model archive (it has: " + known + ")");
    }
    const NdArray& array = found->second;
    bool matches = array.shape.size() == shape.size();
    for (size_t k = 0; matches && k < shape.size(); ++k) matches = shape[k] == kAny || shape[k] == array.shape[k];
    if (!matches) throw key_error(source_, key, "expected shape " + shape_text(shape) + ", got " + array.shape_text());
    return array;
  }

  // The array as a C-order matrix; every leading dimension folds into the rows, so V x 3 x K
  // becomes (3V) x K, vertex-major. Float64 data is copied once, straight from the archive bytes.
  RowMajorMatrix c_order_matrix(const std::string& key, const Shape& shape) const {
    const NdArray& array = get(key, shape);
    const Eigen::Index cols = array.shape.empty() ? 1 : array.shape.back();
    Eigen::Index rows = 1;
    for (size_t k = 0; k + 1 < array.shape.size(); ++k) rows *= array.shape[k];
    RowMajorMatrix matrix(rows, cols);
    if (array.dtype == DType::Float64 && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__) {
      std::memcpy(matrix.data(), array.data.data(), array.data.size());
    } else {
      const std::vector<double> values = array.to_doubles(source_, key);
      matrix = Eigen::Map<const RowMajorMatrix>(values.data(), rows, cols);
    }
    if (!matrix.allFinite()) {
      const double* begin = matrix.data();
      const double* bad = std::find_if(begin, begin + matrix.size(), [](double v) { return !std::isfinite(v); });
      throw key_error(source_, key, "contains NaN or infinite values (element " + std::to_string(bad - begin) + ")");
    }
    return matrix;
  }

  Eigen::MatrixXd matrix(const std::string& key, const Shape& shape) const { return c_order_matrix(key, shape); }

  std::vector<int> ints(const std::string& key, const Shape& shape) const {
    return checked_ints(key, get(key, shape).to_ints(source_, key));
  }

  std::vector<int> checked_ints(const std::string& key, const std::vector<std::int64_t>& wide) const {
    std::vector<int> values;
    values.reserve(wide.size());
    for (std::int64_t v : wide) {
      if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max())
        throw key_error(source_, key, "value " + std::to_string(v) + " does not fit a 32-bit index");
      values.push_back(static_cast<int>(v));
    }
    return values;
  }

  std::vector<std::string> strings(const std::string& key, const Shape& shape) const {
    return get(key, shape).to_strings(source_, key);
  }

  // Offsets into a flat list of `total` items: count + 1 non-decreasing entries from 0 to total.
  std::vector<int> offsets(const std::string& key, std::int64_t count, std::int64_t total) const {
    const std::vector<int> offsets = ints(key, {count + 1});
    if (offsets.front() != 0 || offsets.back() != total)
      throw key_error(source_, key,
                      "expected offsets from 0 to " + std::to_string(total) + ", got " +
                          std::to_string(offsets.front()) + " to " + std::to_string(offsets.back()));
    for (size_t k = 1; k < offsets.size(); ++k)
      if (offsets[k] < offsets[k - 1]) throw key_error(source_, key, "offsets decrease at entry " + std::to_string(k));
    return offsets;
  }

  Error error(const std::string& key, const std::string& message) const { return key_error(source_, key, message); }
  const std::string& source() const { return source_; }

 private:
  const Arrays& arrays_;
  const std::string& source_;
};

SparseRowMatrix sparse_of(const Eigen::MatrixXd& dense) { return dense.sparseView(0.0, 0.0); }

Eigen::MatrixX3i faces_of(const std::vector<int>& flat) {
  Eigen::MatrixX3i faces(static_cast<Eigen::Index>(flat.size() / 3), 3);
  for (Eigen::Index r = 0; r < faces.rows(); ++r)
    for (int c = 0; c < 3; ++c) faces(r, c) = flat[static_cast<size_t>(3 * r + c)];
  return faces;
}

struct Meta {
  std::string name;
  std::vector<std::string> joint_names;
  int low_res_vertex_count = 0;
  std::string axes;
};

Meta read_meta(const ArchiveReader& archive) {
  const std::vector<std::string> text = archive.strings("meta", {});
  const nlohmann::json meta = parse_json(text.front(), archive.source(), "meta");
  if (!meta.is_object()) throw archive.error("meta", "expected a JSON object");
  auto field = [&](const char* name, nlohmann::json::value_t type, const char* what) -> const nlohmann::json& {
    if (!meta.contains(name) || meta[name].type() != type)
      throw archive.error(std::string("meta.") + name, std::string("expected ") + what);
    return meta[name];
  };
  const auto version =
      field("format_version", nlohmann::json::value_t::number_unsigned, "a format version number").get<int>();
  if (version > kModelArchiveVersion)
    throw archive.error("meta.format_version", "archive format " + std::to_string(version) +
                                                   " is newer than this toolkit reads (" +
                                                   std::to_string(kModelArchiveVersion) + ")");
  const std::string units = field("units", nlohmann::json::value_t::string, "a string").get<std::string>();
  if (units != "m") throw archive.error("meta.units", "expected \"m\" (metres), got \"" + units + "\"");
  Meta result;
  result.name = field("name", nlohmann::json::value_t::string, "a string").get<std::string>();
  result.low_res_vertex_count =
      field("low_res_vertex_count", nlohmann::json::value_t::number_unsigned, "a non-negative integer").get<int>();
  if (meta.contains("axes")) result.axes = field("axes", nlohmann::json::value_t::string, "a string such as \"x-forward,z-up\"").get<std::string>();
  const nlohmann::json& names = field("joint_names", nlohmann::json::value_t::array, "an array of joint names");
  for (const auto& name : names) {
    if (!name.is_string()) throw archive.error("meta.joint_names", "expected strings, got " + name.dump());
    result.joint_names.push_back(name.get<std::string>());
  }
  return result;
}

template <typename Names>
void require_unique(const Names& names, const ArchiveReader& archive, const std::string& key) {
  std::set<std::string> seen;
  for (const std::string& name : names)
    if (!seen.insert(name).second) throw archive.error(key, "name '" + name + "' appears twice");
}

}  // namespace

std::map<std::string, NdArray> model_to_npz_arrays(const BodyModel& canonical_model) {
  // The archive holds the model in its own frame, declared in meta "axes", so that parameters
  // mean the same with the archive as with the file it was converted from.
  const bool rotated = !canonical_model.own_to_canonical.isIdentity(0.0);
  std::optional<BodyModel> own_frame_model;
  if (rotated) own_frame_model = rotate_model(canonical_model, canonical_model.own_to_canonical.transpose());
  const BodyModel& model = rotated ? *own_frame_model : canonical_model;
  Arrays arrays;
  const int J = model.num_joints();
  arrays["v_template"] = NdArray::from_matrix(model.v_template);
  arrays["f"] = faces_array(model.faces);
  if (model.faces_low.rows() > 0) arrays["f_low"] = faces_array(model.faces_low);
  arrays["shapedirs"] = vertex_major_array(model.shapedirs);
  if (model.has_pose_blend_shapes()) arrays["posedirs"] = vertex_major_array(model.posedirs);
  arrays["J_regressor"] = NdArray::from_matrix(Eigen::MatrixXd(model.J_regressor));
  arrays["weights"] = NdArray::from_matrix(Eigen::MatrixXd(model.lbs_weights));

  std::vector<std::int64_t> kintree(2 * static_cast<size_t>(J));
  for (int j = 0; j < J; ++j) kintree[j] = model.parents[j], kintree[J + j] = j;
  arrays["kintree_table"] = NdArray::from_ints(kintree, {2, J}, DType::Int64);

  std::vector<std::string> part_names;
  std::vector<int> part_vertices;
  std::vector<std::int64_t> part_offsets = {0};
  for (const auto& [part, ids] : model.parts) {
    part_names.push_back(part);
    part_vertices.insert(part_vertices.end(), ids.begin(), ids.end());
    part_offsets.push_back(static_cast<std::int64_t>(part_vertices.size()));
  }
  arrays["part_names"] = NdArray::from_strings(part_names);
  arrays["part_vertices"] = int_array(part_vertices);
  arrays["part_offsets"] = offsets_array(part_offsets);

  if (model.muscle_labels.size() > 0)
    arrays["muscle_labels"] = int_array(
        std::vector<int>(model.muscle_labels.data(), model.muscle_labels.data() + model.muscle_labels.size()));

  std::vector<std::string> landmark_names;
  std::vector<int> landmark_vertices;
  for (const auto& [landmark, id] : model.landmarks)
    landmark_names.push_back(landmark), landmark_vertices.push_back(id);
  arrays["landmark_names"] = NdArray::from_strings(landmark_names);
  arrays["landmark_vertices"] = int_array(landmark_vertices);
  arrays["fixed_vertices"] = int_array(model.fixed_vertices);

  if (model.muscles) {
    const MuscleDeformer& muscles = *model.muscles;
    std::vector<int> lists;
    std::vector<std::int64_t> list_offsets = {0}, decoder_offsets = {0};
    Eigen::Index rows = 0;
    for (const auto& decoder : muscles.decoders) rows += decoder.rows();
    Eigen::MatrixXd decoders(rows, muscles.num_features());
    for (int i = 0; i < muscles.num_muscles(); ++i) {
      lists.insert(lists.end(), muscles.vertex_lists[i].begin(), muscles.vertex_lists[i].end());
      list_offsets.push_back(static_cast<std::int64_t>(lists.size()));
      const Eigen::MatrixXd& decoder = muscles.decoders[i];
      decoders.middleRows(decoder_offsets.back(), decoder.rows()) = decoder;
      decoder_offsets.push_back(decoder_offsets.back() + decoder.rows());
    }
    arrays["muscle_vertex_lists"] = int_array(lists);
    arrays["muscle_vertex_offsets"] = offsets_array(list_offsets);
    arrays["Bm_weights"] = NdArray::from_matrix(decoders);
    arrays["Bm_offsets"] = offsets_array(decoder_offsets);
    arrays["A"] = NdArray::from_matrix(muscles.A);
    arrays["W_m"] = NdArray::from_matrix(muscles.W_m);
  }

  nlohmann::json meta = {{"format", "varen-model"},
                         {"format_version", kModelArchiveVersion},
                         {"name", model.name},
                         {"units", "m"},
                         {"joint_names", model.joint_names},
                         {"low_res_vertex_count", model.low_res_vertex_count}};
  if (rotated) meta["axes"] = model_axes_name(axes_of_rotation(canonical_model.own_to_canonical));
  arrays["meta"] = NdArray::from_string(meta.dump());
  return arrays;
}

BodyModel model_from_npz_arrays(const std::map<std::string, NdArray>& arrays, const std::string& source) {
  const ArchiveReader archive(arrays, source);
  const Meta meta = read_meta(archive);
  BodyModel model;
  model.name = meta.name;
  model.joint_names = meta.joint_names;
  model.low_res_vertex_count = meta.low_res_vertex_count;
  model.declared_axes = meta.axes;

  model.v_template = archive.matrix("v_template", {kAny, 3});
  const std::int64_t V = model.v_template.rows();
  std::vector<std::int64_t> kintree = archive.get("kintree_table", {2, kAny}).to_ints(source, "kintree_table");
  kintree.resize(kintree.size() / 2);
  if (!kintree.empty()) kintree[0] = -1;  // SMPL files keep garbage (often 2^32 - 1) in the root's slot
  model.parents = archive.checked_ints("kintree_table", kintree);
  const std::int64_t J = static_cast<std::int64_t>(model.parents.size());

  model.faces = faces_of(archive.ints("f", {kAny, 3}));
  if (archive.has("f_low")) model.faces_low = faces_of(archive.ints("f_low", {kAny, 3}));
  const std::int64_t B = archive.get("shapedirs", {V, 3, kAny}).shape[2];
  model.shapedirs = archive.matrix("shapedirs", {V, 3, B});
  if (archive.has("posedirs")) model.posedirs = archive.matrix("posedirs", {V, 3, 9 * (J - 1)});
  model.J_regressor = sparse_of(archive.matrix("J_regressor", {J, V}));
  model.lbs_weights = sparse_of(archive.matrix("weights", {V, J}));

  const std::vector<std::string> part_names = archive.strings("part_names", {kAny});
  require_unique(part_names, archive, "part_names");
  const std::vector<int> part_vertices = archive.ints("part_vertices", {kAny});
  const std::vector<int> part_offsets = archive.offsets("part_offsets", static_cast<std::int64_t>(part_names.size()),
                                                        static_cast<std::int64_t>(part_vertices.size()));
  for (size_t p = 0; p < part_names.size(); ++p)
    model.parts[part_names[p]] =
        std::vector<int>(part_vertices.begin() + part_offsets[p], part_vertices.begin() + part_offsets[p + 1]);

  if (archive.has("muscle_labels")) {
    const std::vector<int> labels = archive.ints("muscle_labels", {V});
    for (int label : labels)
      if (label < -1) throw archive.error("muscle_labels", "label " + std::to_string(label) + " below -1 (no muscle)");
    model.muscle_labels = Eigen::Map<const Eigen::VectorXi>(labels.data(), static_cast<Eigen::Index>(labels.size()));
  }

  const std::vector<std::string> landmark_names = archive.strings("landmark_names", {kAny});
  require_unique(landmark_names, archive, "landmark_names");
  const std::vector<int> landmark_vertices =
      archive.ints("landmark_vertices", {static_cast<std::int64_t>(landmark_names.size())});
  for (size_t l = 0; l < landmark_names.size(); ++l) model.landmarks[landmark_names[l]] = landmark_vertices[l];
  model.fixed_vertices = archive.ints("fixed_vertices", {kAny});

  bool any_muscle_key = false;
  for (const char* key : kMuscleKeys) any_muscle_key = any_muscle_key || archive.has(key);
  if (any_muscle_key) {
    MuscleDeformer muscles;
    const std::int64_t P = 4 * (J - 1) + 2;
    muscles.A = archive.matrix("A", {kAny, P});
    const std::int64_t M = muscles.A.rows();
    muscles.W_m = archive.matrix("W_m", {M, P});
    const std::vector<int> lists = archive.ints("muscle_vertex_lists", {kAny});
    const std::vector<int> list_offsets =
        archive.offsets("muscle_vertex_offsets", M, static_cast<std::int64_t>(lists.size()));
    const RowMajorMatrix decoders =
        archive.c_order_matrix("Bm_weights", {3 * static_cast<std::int64_t>(lists.size()), P});
    const std::vector<int> decoder_offsets = archive.offsets("Bm_offsets", M, decoders.rows());
    for (std::int64_t i = 0; i < M; ++i) {
      const int n = list_offsets[i + 1] - list_offsets[i];
      if (decoder_offsets[i + 1] - decoder_offsets[i] != 3 * n)
        throw archive.error("Bm_offsets", "muscle " + std::to_string(i) + " has " + std::to_string(n) +
                                              " vertices in muscle_vertex_offsets but " +
                                              std::to_string(decoder_offsets[i + 1] - decoder_offsets[i]) +
                                              " decoder rows (expected 3 per vertex)");
      muscles.vertex_lists.emplace_back(lists.begin() + list_offsets[i], lists.begin() + list_offsets[i + 1]);
      muscles.decoders.push_back(decoders.middleRows(decoder_offsets[i], 3 * n));
    }
    model.muscles = std::move(muscles);
  }

  model.validate(source);
  return model;
}

BodyModel load_model_npz(const std::string& path) { return model_from_npz_arrays(read_npz(path), path); }

void save_model_npz(const BodyModel& model, const std::string& path) {
  model.validate(path);
  // Dense float arrays (decoders, shape space) deflate by ~10% and inflating them would be most
  // of a load; they are stored. Index arrays and the mostly-zero dense regressor and weights
  // shrink many times and are deflated.
  write_npz(path, model_to_npz_arrays(model), true, 0.25);
}

}  // namespace varen::model
