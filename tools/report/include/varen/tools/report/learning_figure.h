#pragma once
// The VAREN paper's Fig. 9 for the deformers of `varen learn evaluate`: one held-out frame, its
// scan, and each row (the baseline and the learned deformers) posed there, with its mesh-to-scan
// distance as a heat map from two views; and the last row with a muscle deformer coloured by body part
// and by the part that drives each muscle at that pose (learning/muscle_drivers.h). Drawn with the
// toolkit's renderer (render/software_renderer.h); every panel of one view shares one camera.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "varen/learning/deformer_evaluation.h"
#include "varen/learning/training_set.h"
#include "varen/tools/batch/run_outputs.h"
#include "varen/tools/render/png.h"
#include "varen/tools/render/software_renderer.h"

namespace varen::tools {

struct LearningFigureOptions {
  int panel_width = 320;  // Pixels of each panel.
  int panel_height = 240;
  // Distances at and above this are the heat map's top colour (millimetres): 40 mm as in the
  // paper's figure.
  double clip_mm = 40.0;
  ViewName first_view = ViewName::side;  // The rows' meshes and the first heat map.
  ViewName second_view = ViewName::three_quarter;
  // Scan points as octahedra of radius splat_scale * sqrt(area / N), N points over the first row's
  // surface area (report/frame_figure.h).
  double splat_scale = 0.6;
  Eigen::Vector3d scan_color{0.55, 0.60, 0.66};  // RGB in [0, 1].
};

struct LearningFigure {
  // Three panels a line. First line: the scan, then, when a row has a muscle deformer, the last
  // such row coloured by body part (learning::vertex_part_joints) and by the part driving each
  // muscle (learning::muscle_driver_labels, the same colour per joint; grey where no muscle moves).
  // Then a line per row: its mesh in its own colour (render's category_color of the row index)
  // from first_view, and its mesh-to-scan distance per vertex (to the nearest scan point, the
  // whole mesh) from first_view and second_view.
  RgbImage image;
  std::string coloured_row;  // The row of the first line's part panels; empty when no row has muscles.
};

// The figure of `posed` (learning::pose_rows of `rows` at one frame). Throws varen::Error when
// `posed` holds no mesh per row or the scan is empty.
LearningFigure learning_figure(const learning::PosedRows& posed, const std::vector<learning::DeformerRow>& rows,
                               const LearningFigureOptions& options = {});

// One held-out frame per test set for the figure, the in-shape set's first: the frame of the set
// named in `requested` ("HORSE/SEQUENCE/FRAME"), else the set's frame whose body pose is farthest
// from the rest pose (the largest sum of squared joint rotation angles; the first in frame order
// on a tie), where pose-dependent deformations differ most. A set without held-out frames has
// none. Throws varen::Error naming `outputs.root` and the key when a requested frame is not one of
// the held-out frames, and naming a frame's params.json when it cannot be read.
std::vector<learning::TrackedFrame> learning_figure_frames(const BatchOutputs& outputs,
                                                           const learning::HoldoutOptions& holdout,
                                                           const model::BodyModel& run_model,
                                                           const std::vector<std::string>& requested = {});

}  // namespace varen::tools
