#pragma once
// The files the toolkit writes hold coordinates as 32-bit floats; a double beyond the float range
// would be written as infinity, which every reader (the toolkit's own included) refuses.

#include <Eigen/Core>
#include <string>

namespace varen::model {

// The first row of `values` with an entry that is NaN, infinite or beyond the float range
// (|x| > 3.4e38), or -1 when there is none.
Eigen::Index first_row_outside_float(const Eigen::MatrixX3d& values);

// Throws varen::Error naming `path` ("<path>: <what> 12 has a coordinate that is not a finite
// 32-bit float (1e+200)") when first_row_outside_float finds a row.
void check_float_coordinates(const Eigen::MatrixX3d& values, const std::string& path, const std::string& what);

}  // namespace varen::model
