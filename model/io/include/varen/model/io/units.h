#pragma once
// Length units of input files. Inside the toolkit everything is metres; scanner exports are
// often millimetres, so readers of scans and meshes convert on read.

#include <Eigen/Core>
#include <string>

namespace varen::model {

enum class Units {
  Metres,
  Millimetres,
  // Millimetres when the bounding-box diagonal of the points exceeds kAutoMillimetreDiagonal,
  // metres otherwise: a horse is 1-3 m long, so 20 "units" cannot be metres of one scan.
  Auto,
};

// Bounding-box diagonal (in file units) above which Units::Auto decides the file is millimetres.
constexpr double kAutoMillimetreDiagonal = 20.0;

// Parses "m", "mm" or "auto". Throws varen::Error naming `field`, the flag or key the text came
// from (e.g. "--units"), otherwise.
Units parse_units(const std::string& text, const std::string& field = "units");

// "m", "mm" or "auto".
std::string units_name(Units units);

// The factor that converts `points` (N x 3, file units) to metres under `units`: 1 or 1e-3.
// Auto on an empty set gives 1.
double metres_per_unit(Units units, const Eigen::MatrixX3d& points);

}  // namespace varen::model
