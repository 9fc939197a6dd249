#pragma once
// A smooth random per-vertex offset along the surface normal: the individual detail a real horse
// has and the model's shape space cannot express, so that no model fit of a simulated scan is
// perfect.

#include <Eigen/Core>

#include "varen/tools/simulator/synth_random.h"

namespace varen::tools {

struct OffsetFieldOptions {
  // Largest |offset| over all vertices (metres); the field is scaled to reach it exactly.
  double amplitude = 0.004;
  // Gaussian bumps of random sign and weight, centred on random vertices.
  int bumps = 24;
  // Their standard deviation (metres): larger is smoother.
  double bump_radius = 0.12;
};

// One offset per row of `rest` (V x 3 rest vertices, metres), smooth in space. Zero when V is 0
// or bumps is 0.
Eigen::VectorXd smooth_offset_field(const Eigen::MatrixX3d& rest, const OffsetFieldOptions& options,
                                    SynthRandom& random);

}  // namespace varen::tools
