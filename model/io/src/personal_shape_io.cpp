#include "varen/model/io/personal_shape_io.h"

#include "varen/model/error.h"
#include "varen/model/io/atomic_file.h"
#include "varen/model/io/ndarray.h"
#include "varen/model/io/npy.h"

namespace varen::model {

void write_personal_shape(const std::string& path, const Eigen::MatrixX3d& displacements, const BodyModel& model) {
  // Own frame, like params (model_frame.h): d_own = C^T d, row by row d^T C.
  const Eigen::Matrix3d& C = model.own_to_canonical;
  const Eigen::MatrixX3d own = C.isIdentity(0.0) ? displacements : Eigen::MatrixX3d(displacements * C);
  write_file_atomically(path, serialize_npy(NdArray::from_matrix(own, DType::Float64)));
}

Eigen::MatrixX3d read_personal_shape(const std::string& path, const BodyModel& model) {
  const NdArray array = parse_npy(read_file(path), path);
  if (array.shape.size() != 2 || array.shape[0] != model.num_vertices() || array.shape[1] != 3)
    throw file_error(path, "expected a personal shape of shape (" + std::to_string(model.num_vertices()) +
                               ", 3) (the model's vertices), got " + array.shape_text());
  const Eigen::Matrix3d& C = model.own_to_canonical;
  if (C.isIdentity(0.0)) return array.to_matrix(path);
  return Eigen::MatrixX3d(array.to_matrix(path) * C.transpose());
}

}  // namespace varen::model
