#include "varen/model/io/personal_shape_io.h"

#include "varen/model/error.h"
#include "varen/model/io/atomic_file.h"
#include "varen/model/io/ndarray.h"
#include "varen/model/io/npy.h"

namespace varen::model {

void write_personal_shape(const std::string& path, const Eigen::MatrixX3d& displacements) {
  write_file_atomically(path, serialize_npy(NdArray::from_matrix(displacements, DType::Float64)));
}

Eigen::MatrixX3d read_personal_shape(const std::string& path, const BodyModel& model) {
  const NdArray array = parse_npy(read_file(path), path);
  if (array.shape.size() != 2 || array.shape[0] != model.num_vertices() || array.shape[1] != 3)
    throw file_error(path, "expected a personal shape of shape (" + std::to_string(model.num_vertices()) +
                               ", 3) (the model's vertices), got " + array.shape_text());
  return array.to_matrix(path);
}

}  // namespace varen::model
