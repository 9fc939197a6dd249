#pragma once
// PCD through PCL (internal to varen_cleaning; PCL stays a private dependency).

#include <string>

#include "varen/model/point_cloud.h"

namespace varen::cleaning::detail {

// Reads x y z and, when present, normal_x normal_y normal_z and rgb / rgba; not yet validated.
model::PointCloud read_pcd(const std::string& path);
// Writes through a temporary file renamed into place.
void write_pcd(const std::string& path, const model::PointCloud& cloud, bool binary);

}  // namespace varen::cleaning::detail
