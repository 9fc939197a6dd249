#pragma once
// One frame of the simulated scanner: every pod casts its ray grid at a SceneMesh, each first
// hit becomes a point after the sensor's noise model, and the points of all pods are merged.
//
// Noise model (defaults from the specification of the real scanner):
//  - range noise: Gaussian along the ray, sigma 1.5 mm (1 mm on the floor, a matte plane);
//  - dropout: no return where the angle between the ray and the surface normal exceeds 75 degrees;
//  - outliers: 0.3% of returns get their range moved by 5 to 50 cm (either way), labelled outlier;
//  - holes: returns from horse faces within a hole's sphere are dropped (specular or dark patches);
//  - removed faces: horse faces that still block rays but return nothing (a part left out of the scan).
// Random draws are keyed by (seed, pod, pixel), so the output does not depend on the thread count.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "varen/tools/geometry/scene_mesh.h"
#include "varen/tools/simulator/scanner_rig.h"

namespace varen::tools {

struct ScanNoiseOptions {
  // Standard deviation of the range error along the ray (metres), for every surface but the floor.
  double range_sigma = 0.0015;
  // Same on the floor (metres).
  double floor_range_sigma = 0.001;
  // Fraction of returns that become outliers.
  double outlier_fraction = 0.003;
  // An outlier's range moves by a uniform amount in [min, max] metres, towards or away from the pod.
  double outlier_min_offset = 0.05;
  double outlier_max_offset = 0.5;
  // Largest angle between the reversed ray and the surface normal that still returns (degrees).
  double max_incidence_degrees = 75.0;
  // Returns farther than this from the pod are dropped (metres).
  double max_range = 8.0;
};

// A sphere on the horse surface inside which the scanner returns nothing.
struct ScanHole {
  Eigen::Vector3d center;  // World frame, metres.
  double radius = 0.05;    // Metres.
};

struct ScanCaptureOptions {
  ScanNoiseOptions noise;
  std::vector<ScanHole> holes;
  // Faces of the horse mesh (SceneMesh::source_faces values) that return no points.
  std::vector<int> removed_horse_faces;
  // Keys all random draws of this frame; the same seed gives the same points.
  std::uint64_t seed = 0;
  // Worker threads; 0 means all cores.
  int threads = 0;
};

// The merged points of all pods, in pod order, then row-major pixel order.
struct ScanCapture {
  Eigen::MatrixX3d points;                                // N x 3, world frame, metres.
  Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 1> labels;  // N PointLabel values.
  Eigen::VectorXi horse_faces;                            // N: horse face the ray hit, -1 when none.
  Eigen::VectorXi pods;                                   // N: index of the pod that saw the point.
  long long rays = 0;                                     // Rays cast in total.
  long long dropped_grazing = 0;                          // Hits dropped by the incidence limit.
  long long dropped_holes = 0;                            // Hits dropped by holes and removed faces.

  Eigen::Index size() const { return points.rows(); }
};

// Throws varen::Error when the scene has neither faces nor a floor, or a pod has an empty grid.
ScanCapture capture_scan(const SceneMesh& scene, const std::vector<CameraPod>& pods, const ScanCaptureOptions& options);

}  // namespace varen::tools
