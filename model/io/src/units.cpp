#include "varen/model/io/units.h"

#include "varen/model/error.h"

namespace varen::model {

Units parse_units(const std::string& text, const std::string& field) {
  if (text == "m") return Units::Metres;
  if (text == "mm") return Units::Millimetres;
  if (text == "auto") return Units::Auto;
  throw Error(field + ": expected m, mm or auto, got '" + text + "'");
}

std::string units_name(Units units) {
  switch (units) {
    case Units::Metres:
      return "m";
    case Units::Millimetres:
      return "mm";
    case Units::Auto:
      break;
  }
  return "auto";
}

double metres_per_unit(Units units, const Eigen::MatrixX3d& points) {
  switch (units) {
    case Units::Metres:
      return 1.0;
    case Units::Millimetres:
      return 1e-3;
    case Units::Auto:
      break;
  }
  if (points.rows() == 0) return 1.0;
  const double diagonal = (points.colwise().maxCoeff() - points.colwise().minCoeff()).norm();
  return diagonal > kAutoMillimetreDiagonal ? 1e-3 : 1.0;
}

}  // namespace varen::model
