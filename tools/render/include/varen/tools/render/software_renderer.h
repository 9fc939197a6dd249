#pragma once
// A small software rasteriser for looking at horses without a window system: z-buffered
// triangles, Lambert shading with a little ambient light, flat or per-vertex colours, several
// meshes per image, orthographic named views or a perspective camera from an eye and a target.
//
// Frames: world coordinates in metres, in the model frame (the default horse: y up, x forward,
// so the named views assume y is up and the subject faces +x). Screen: pixel (x, y) with y down,
// pixel centres at (x + 0.5, y + 0.5). Images are 8-bit RGB (png.h).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "varen/tools/render/png.h"

namespace varen::tools {

// One mesh of a scene.
struct RenderMesh {
  Eigen::MatrixX3d vertices;  // V x 3 positions (metres, world frame).
  Eigen::MatrixX3i faces;     // F x 3 vertex indices; winding does not matter (two-sided lighting).
  // V x 3 per-vertex RGB in [0, 1], interpolated over each triangle; 0 rows: use `color`.
  Eigen::MatrixX3d vertex_colors;
  // Flat RGB colour in [0, 1] when there are no vertex colours. The default is a light bay.
  Eigen::Vector3d color{0.74, 0.60, 0.46};
};

// The named views. side: from the subject's right (+z), head to the right of the image;
// front: from ahead (+x); top: from above (+y), head to the right; three_quarter: from front-right
// and a little above.
enum class ViewName { side, front, top, three_quarter };

// Parses "side", "front", "top", "three-quarter" (or "three_quarter"); throws varen::Error
// listing the known names otherwise.
ViewName parse_view_name(const std::string& name);

struct Camera {
  Eigen::Vector3d eye{0.0, 0.0, 5.0};     // Camera position (metres).
  Eigen::Vector3d target{0.0, 0.0, 0.0};  // Point at the image centre (metres).
  Eigen::Vector3d up{0.0, 1.0, 0.0};      // World direction that appears upwards; must not be parallel to eye - target.
  // true: pinhole projection with vertical field of view `fov_y_degrees`; false: orthographic
  // projection showing `ortho_height` metres from the bottom to the top of the image.
  bool perspective = false;
  double fov_y_degrees = 30.0;
  double ortho_height = 2.0;
};

// An orthographic camera looking at `bounds` from `view`, framing the box with `margin` (a
// fraction of the image size) on each side for an image of width / height `aspect`.
Camera camera_for_view(ViewName view, const Eigen::AlignedBox3d& bounds, double aspect, double margin = 0.05);

// An orthographic camera looking from `view` that frames `points` (N x 3, metres) themselves, with
// `margin` on each side: tighter than their bounding box from an oblique view. Throws varen::Error
// for no points, non-finite points or a non-positive aspect.
Camera camera_for_points(ViewName view, const Eigen::MatrixX3d& points, double aspect, double margin = 0.05);

struct RenderOptions {
  int width = 800;   // Output image width in pixels.
  int height = 600;  // Output image height in pixels.
  // The view used when `camera` is empty: the camera is fitted to the bounds of all meshes.
  ViewName view = ViewName::side;
  // An explicit camera; overrides `view` and `margin`.
  std::optional<Camera> camera;
  double margin = 0.05;                       // Framing margin of named views, as a fraction of the image size.
  Eigen::Vector3d background{1.0, 1.0, 1.0};  // RGB in [0, 1].
  // Fraction of light that reaches every surface regardless of its orientation. 1 gives flat,
  // unshaded colours (useful in tests); 0 leaves surfaces turned away from the light black.
  double ambient = 0.25;
  // Direction towards the light in camera coordinates (x right, y up, z towards the viewer);
  // the default lights from the upper left, in front.
  Eigen::Vector3d light_direction{-0.4, 0.6, 1.0};
  // Samples per pixel along each axis (anti-aliasing by a box filter); 1 disables it.
  int supersampling = 2;
};

// Renders `meshes` into one image. Throws varen::Error for an empty scene, a face index outside
// its mesh, vertex colours whose row count differs from the vertex count, non-finite coordinates,
// a non-positive image size or supersampling, or a degenerate camera.
RgbImage render_meshes(const std::vector<RenderMesh>& meshes, const RenderOptions& options);

// Lays `images` out in a grid of `columns` columns, row by row, each cell the size of the largest
// image (smaller ones centred), separated by `spacing` pixels of `background` (RGB in [0, 1]).
// Throws varen::Error when `images` is empty or `columns` < 1.
RgbImage tile_images(const std::vector<RgbImage>& images, int columns, int spacing = 4,
                     const Eigen::Vector3d& background = Eigen::Vector3d::Ones());

// A distinct, saturated colour for category `index` (parts, muscles), RGB in [0, 1]; negative
// indices (no category) give a neutral grey. Consecutive indices get well-separated hues.
Eigen::Vector3d category_color(int index);

// Per-vertex colours for integer labels, one category_color per label.
Eigen::MatrixX3d category_colors(const Eigen::VectorXi& labels);

}  // namespace varen::tools
