#pragma once
// The camera pods of the simulated multi-camera scanner: a ring around the capture volume plus
// overhead pods, each a pinhole camera whose pixel centres are the rays it casts.
//
// World frame (the model's): metres, y up, the floor near y = 0. Camera frame (OpenCV): x right,
// y down, z forward along the optical axis.

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

namespace varen::tools {

struct CameraPod {
  std::string name;          // "ring-0" ... "overhead-1".
  Eigen::Vector3d position;  // Optical centre, world frame (metres).
  Eigen::Matrix3d rotation;  // Columns: the camera's x (right), y (down), z (forward) axes in world.
  int width = 640;           // Pixels.
  int height = 480;
  double fx = 0, fy = 0;  // Focal lengths, pixels.
  double cx = 0, cy = 0;  // Principal point, pixels.

  // Unit world direction of the ray through the centre of pixel (column, row).
  Eigen::Vector3d ray_direction(int column, int row) const;
};

// Layout of the rig. Defaults: a 4 m x 3 m volume, 8 ring pods alternating between 1.0 m and
// 2.2 m height, 2 overhead pods, 640 x 480 rays each.
struct ScannerRigOptions {
  // Ring pods, evenly spaced on an ellipse just outside the volume. More pods: fewer holes, more rays.
  int ring_pods = 8;
  // Pods above the volume looking down (the back and the top of the head).
  int overhead_pods = 2;
  // Capture volume footprint: length along the world x axis and width along z (metres).
  double volume_length = 4.0;
  double volume_width = 3.0;
  // Distance the ring stands outside the volume's boundary ellipse (metres).
  double ring_margin = 0.3;
  // Ring pod heights alternate between these (metres above the floor).
  double min_height = 1.0;
  double max_height = 2.2;
  // Height of the overhead pods above the floor, and their spacing along the volume's length (metres).
  double overhead_height = 3.4;
  double overhead_spacing = 1.6;
  // Ray grid per pod.
  int image_width = 640;
  int image_height = 480;
  // Horizontal field of view; the vertical one follows from the aspect ratio (square pixels).
  double horizontal_fov_degrees = 75.0;
};

// Places the pods around `volume_center` (a point on the floor, world frame) and aims each at
// `target` (usually the horse's bounding-box centre). Throws varen::Error on non-positive counts,
// sizes or image dimensions.
std::vector<CameraPod> make_scanner_rig(const ScannerRigOptions& options, const Eigen::Vector3d& volume_center,
                                        const Eigen::Vector3d& target);

// The same pods with every image dimension and focal length scaled by `factor` (> 0), rounded to
// whole pixels: the grid density changes, the field of view does not.
std::vector<CameraPod> scale_ray_grid(const std::vector<CameraPod>& pods, double factor);

// The rig as JSON: a list of {name, position, rotation (rows), width, height, fx, fy, cx, cy}.
nlohmann::json rig_to_json(const std::vector<CameraPod>& pods);

}  // namespace varen::tools
