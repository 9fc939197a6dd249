#pragma once
// Colours for per-vertex errors: a sequential blue - green - yellow - red map, piecewise linear
// between five control colours, that stays readable under the renderer's shading.

#include <Eigen/Core>
#include <vector>

namespace varen::tools {

// The map at `t` in [0, 1] (values outside are clamped; NaN gives 0), RGB in [0, 1].
Eigen::Vector3d heat_map_color(double t);

// One heat_map_color per value: value / clip, so `clip` and above are the top colour (red).
// `values` and `clip` share their unit. Throws varen::Error when clip is not positive.
Eigen::MatrixX3d heat_map_colors(const Eigen::VectorXd& values, double clip);

// The control points of the map as (t, colour) pairs, t ascending from 0 to 1, for colour bars.
std::vector<std::pair<double, Eigen::Vector3d>> heat_map_stops();

}  // namespace varen::tools
