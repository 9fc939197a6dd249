#include "varen/tools/render/software_renderer.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "varen/model/error.h"

namespace varen::tools {

ViewName parse_view_name(const std::string& name) {
  if (name == "side") return ViewName::side;
  if (name == "front") return ViewName::front;
  if (name == "top") return ViewName::top;
  if (name == "three-quarter" || name == "three_quarter") return ViewName::three_quarter;
  throw Error("unknown view '" + name + "' (known: side, front, top, three-quarter)");
}

namespace {

// Direction from the target towards the eye, and the world direction shown upwards.
struct ViewAxes {
  Eigen::Vector3d towards_eye;
  Eigen::Vector3d up;
};

ViewAxes view_axes(ViewName view) {
  switch (view) {
    case ViewName::front:
      return {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0)};
    case ViewName::top:
      return {Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(0, 0, -1)};
    case ViewName::three_quarter:
      return {Eigen::Vector3d(1.0, 0.45, 1.2).normalized(), Eigen::Vector3d(0, 1, 0)};
    case ViewName::side:
      break;
  }
  return {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0, 1, 0)};
}

// Orthonormal camera basis: right, up, forward (from the eye towards the target).
struct CameraFrame {
  Eigen::Vector3d right, up, forward;
};

CameraFrame camera_frame(const Camera& camera) {
  CameraFrame frame;
  const Eigen::Vector3d forward = camera.target - camera.eye;
  if (!(forward.norm() > 0.0) || !forward.allFinite()) throw Error("camera eye and target must differ");
  frame.forward = forward.normalized();
  const Eigen::Vector3d right = frame.forward.cross(camera.up);
  if (!(right.norm() > 1e-9 * camera.up.norm()) || !right.allFinite()) {
    throw Error("camera up direction must not be parallel to the viewing direction");
  }
  frame.right = right.normalized();
  frame.up = frame.right.cross(frame.forward);
  return frame;
}

}  // namespace

Camera camera_for_points(ViewName view, const Eigen::MatrixX3d& points, double aspect, double margin) {
  if (points.rows() == 0) throw Error("cannot frame an empty set of points");
  if (!points.allFinite()) throw Error("cannot frame non-finite points");
  if (!(aspect > 0.0)) throw Error("image aspect ratio must be positive");
  const ViewAxes axes = view_axes(view);
  const Eigen::Vector3d low = points.colwise().minCoeff().transpose(), high = points.colwise().maxCoeff().transpose();
  const Eigen::Vector3d center = 0.5 * (low + high);
  const double radius = std::max((high - low).norm(), 1e-6);
  Camera camera;
  camera.perspective = false;
  camera.target = center;
  camera.eye = center + 2.0 * radius * axes.towards_eye;
  camera.up = axes.up;
  const CameraFrame frame = camera_frame(camera);
  const Eigen::VectorXd across = (points.rowwise() - center.transpose()) * frame.right;
  const Eigen::VectorXd upwards = (points.rowwise() - center.transpose()) * frame.up;
  // Centred on the points' extent on the screen, not on their box: an oblique view of a box is
  // wider than what is in it.
  const Eigen::Vector3d shift = 0.5 * (across.maxCoeff() + across.minCoeff()) * frame.right +
                                0.5 * (upwards.maxCoeff() + upwards.minCoeff()) * frame.up;
  camera.target += shift;
  camera.eye += shift;
  const double width = across.maxCoeff() - across.minCoeff(), height = upwards.maxCoeff() - upwards.minCoeff();
  const double fill = std::max(1.0 - 2.0 * margin, 0.05);
  camera.ortho_height = std::max({height, width / aspect, 1e-6}) / fill;
  return camera;
}

Camera camera_for_view(ViewName view, const Eigen::AlignedBox3d& bounds, double aspect, double margin) {
  if (bounds.isEmpty()) throw Error("cannot frame an empty bounding box");
  Eigen::MatrixX3d corners(8, 3);
  for (int corner = 0; corner < 8; ++corner)
    corners.row(corner) = bounds.corner(static_cast<Eigen::AlignedBox3d::CornerType>(corner)).transpose();
  return camera_for_points(view, corners, aspect, margin);
}

namespace {

struct Projected {
  double x, y, depth;  // Screen position (pixels) and distance along the viewing direction.
};

class Rasteriser {
 public:
  Rasteriser(int width, int height, const Camera& camera, const RenderOptions& options)
      : width_(width),
        height_(height),
        camera_(camera),
        frame_(camera_frame(camera)),
        color_(3 * static_cast<size_t>(width) * height),
        depth_(static_cast<size_t>(width) * height, std::numeric_limits<double>::infinity()) {
    for (size_t i = 0; i < depth_.size(); ++i) {
      for (int c = 0; c < 3; ++c) color_[3 * i + c] = static_cast<float>(options.background(c));
    }
    const Eigen::Vector3d& l = options.light_direction;
    light_ = (l.x() * frame_.right + l.y() * frame_.up - l.z() * frame_.forward);
    if (!(light_.norm() > 0.0)) throw Error("light direction must be non-zero");
    light_.normalize();
    ambient_ = std::clamp(options.ambient, 0.0, 1.0);
    if (camera.perspective) {
      if (!(camera.fov_y_degrees > 0.0 && camera.fov_y_degrees < 180.0)) {
        throw Error("camera field of view must be in (0, 180) degrees");
      }
      focal_ = 0.5 * height / std::tan(0.5 * camera.fov_y_degrees * M_PI / 180.0);
    } else {
      if (!(camera.ortho_height > 0.0)) throw Error("orthographic camera height must be positive");
      focal_ = height / camera.ortho_height;
    }
  }

  void draw(const RenderMesh& mesh) {
    const int V = static_cast<int>(mesh.vertices.rows());
    std::vector<Projected> projected(V);
    for (int v = 0; v < V; ++v) projected[v] = project(mesh.vertices.row(v).transpose());
    const Eigen::MatrixX3d normals = vertex_normals(mesh);
    const bool per_vertex = mesh.vertex_colors.rows() > 0;
    for (int f = 0; f < mesh.faces.rows(); ++f) {
      const int a = mesh.faces(f, 0), b = mesh.faces(f, 1), c = mesh.faces(f, 2);
      const Projected& pa = projected[a];
      const Projected& pb = projected[b];
      const Projected& pc = projected[c];
      // Triangles reaching behind a perspective eye are dropped rather than clipped: scenes
      // here are framed from outside the subject.
      if (camera_.perspective && (pa.depth <= kNear || pb.depth <= kNear || pc.depth <= kNear)) continue;
      const double area = edge(pa, pb, pc.x, pc.y);
      if (area == 0.0) continue;
      const int x0 = std::max(0, static_cast<int>(std::floor(std::min({pa.x, pb.x, pc.x}))));
      const int x1 = std::min(width_ - 1, static_cast<int>(std::ceil(std::max({pa.x, pb.x, pc.x}))));
      const int y0 = std::max(0, static_cast<int>(std::floor(std::min({pa.y, pb.y, pc.y}))));
      const int y1 = std::min(height_ - 1, static_cast<int>(std::ceil(std::max({pa.y, pb.y, pc.y}))));
      const Eigen::Vector3d ca = per_vertex ? Eigen::Vector3d(mesh.vertex_colors.row(a)) : mesh.color;
      const Eigen::Vector3d cb = per_vertex ? Eigen::Vector3d(mesh.vertex_colors.row(b)) : mesh.color;
      const Eigen::Vector3d cc = per_vertex ? Eigen::Vector3d(mesh.vertex_colors.row(c)) : mesh.color;
      Eigen::Vector3d face_normal =
          (mesh.vertices.row(b) - mesh.vertices.row(a)).cross(mesh.vertices.row(c) - mesh.vertices.row(a)).transpose();
      for (int y = y0; y <= y1; ++y) {
        for (int x = x0; x <= x1; ++x) {
          const double px = x + 0.5, py = y + 0.5;
          double wa = edge(pb, pc, px, py) / area;
          double wb = edge(pc, pa, px, py) / area;
          double wc = edge(pa, pb, px, py) / area;
          if (!covers(wa, pb, pc, area) || !covers(wb, pc, pa, area) || !covers(wc, pa, pb, area)) continue;
          if (camera_.perspective) {
            // Perspective-correct weights: attributes are linear in 1 / depth on the screen.
            wa /= pa.depth;
            wb /= pb.depth;
            wc /= pc.depth;
            const double sum = wa + wb + wc;
            wa /= sum;
            wb /= sum;
            wc /= sum;
          }
          const double depth = wa * pa.depth + wb * pb.depth + wc * pc.depth;
          const size_t index = static_cast<size_t>(y) * width_ + x;
          if (!(depth < depth_[index])) continue;
          depth_[index] = depth;
          Eigen::Vector3d normal = wa * normals.row(a) + wb * normals.row(b) + wc * normals.row(c);
          if (!(normal.norm() > 1e-12)) normal = face_normal;
          normal.normalize();
          const Eigen::Vector3d position =
              wa * mesh.vertices.row(a) + wb * mesh.vertices.row(b) + wc * mesh.vertices.row(c);
          const Eigen::Vector3d to_viewer =
              camera_.perspective ? Eigen::Vector3d(camera_.eye - position) : Eigen::Vector3d(-frame_.forward);
          if (normal.dot(to_viewer) < 0.0) normal = -normal;
          const double intensity = ambient_ + (1.0 - ambient_) * std::max(0.0, normal.dot(light_));
          const Eigen::Vector3d rgb = intensity * (wa * ca + wb * cb + wc * cc);
          for (int k = 0; k < 3; ++k) color_[3 * index + k] = static_cast<float>(rgb(k));
        }
      }
    }
  }

  // Box-filters blocks of `factor` x `factor` samples into one pixel.
  RgbImage resolve(int factor) const {
    RgbImage image(width_ / factor, height_ / factor);
    const double scale = 255.0 / (factor * factor);
    for (int y = 0; y < image.height; ++y) {
      for (int x = 0; x < image.width; ++x) {
        double sum[3] = {0.0, 0.0, 0.0};
        for (int sy = 0; sy < factor; ++sy) {
          for (int sx = 0; sx < factor; ++sx) {
            const size_t index = static_cast<size_t>(y * factor + sy) * width_ + (x * factor + sx);
            for (int c = 0; c < 3; ++c) sum[c] += std::clamp(static_cast<double>(color_[3 * index + c]), 0.0, 1.0);
          }
        }
        for (int c = 0; c < 3; ++c) image.pixel(x, y)[c] = static_cast<std::uint8_t>(std::lround(sum[c] * scale));
      }
    }
    return image;
  }

 private:
  static constexpr double kNear = 1e-6;

  Projected project(const Eigen::Vector3d& point) const {
    const Eigen::Vector3d relative = point - (camera_.perspective ? camera_.eye : camera_.target);
    const double xc = relative.dot(frame_.right), yc = relative.dot(frame_.up);
    const double depth = (point - camera_.eye).dot(frame_.forward);
    const double scale = camera_.perspective ? focal_ / std::max(depth, kNear) : focal_;
    return {0.5 * width_ + scale * xc, 0.5 * height_ - scale * yc, depth};
  }

  // Twice the signed area of (a, b, p) on the screen.
  static double edge(const Projected& a, const Projected& b, double px, double py) {
    return (b.x - a.x) * (py - a.y) - (b.y - a.y) * (px - a.x);
  }

  // Inside test with a top-left rule, so a pixel centre on an edge shared by two triangles is
  // drawn exactly once.
  static bool covers(double weight, const Projected& a, const Projected& b, double area) {
    if (weight > 0.0) return true;
    if (weight < 0.0) return false;
    const double dx = (b.x - a.x) * (area > 0 ? 1 : -1), dy = (b.y - a.y) * (area > 0 ? 1 : -1);
    return dy < 0.0 || (dy == 0.0 && dx > 0.0);
  }

  static Eigen::MatrixX3d vertex_normals(const RenderMesh& mesh) {
    Eigen::MatrixX3d normals = Eigen::MatrixX3d::Zero(mesh.vertices.rows(), 3);
    for (int f = 0; f < mesh.faces.rows(); ++f) {
      const Eigen::RowVector3d n =
          (mesh.vertices.row(mesh.faces(f, 1)) - mesh.vertices.row(mesh.faces(f, 0)))
              .cross(mesh.vertices.row(mesh.faces(f, 2)) - mesh.vertices.row(mesh.faces(f, 0)));
      for (int k = 0; k < 3; ++k) normals.row(mesh.faces(f, k)) += n;
    }
    return normals;
  }

  int width_, height_;
  Camera camera_;
  CameraFrame frame_;
  std::vector<float> color_;
  std::vector<double> depth_;
  Eigen::Vector3d light_;
  double ambient_ = 0.25;
  double focal_ = 1.0;
};

void check_mesh(const RenderMesh& mesh, size_t index) {
  const std::string name = "render mesh " + std::to_string(index);
  if (!mesh.vertices.allFinite()) throw Error(name + ": vertices must be finite");
  if (mesh.vertex_colors.rows() != 0 && mesh.vertex_colors.rows() != mesh.vertices.rows()) {
    throw Error(name + ": vertex_colors has " + std::to_string(mesh.vertex_colors.rows()) + " rows, expected " +
                std::to_string(mesh.vertices.rows()) + " (one per vertex) or 0");
  }
  if (mesh.faces.size() > 0 && (mesh.faces.minCoeff() < 0 || mesh.faces.maxCoeff() >= mesh.vertices.rows())) {
    throw Error(name + ": face index outside [0, " + std::to_string(mesh.vertices.rows()) + ")");
  }
}

}  // namespace

RgbImage render_meshes(const std::vector<RenderMesh>& meshes, const RenderOptions& options) {
  if (options.width <= 0 || options.height <= 0) throw Error("image width and height must be positive");
  if (options.supersampling < 1) throw Error("supersampling must be at least 1");
  Eigen::AlignedBox3d bounds;
  for (size_t i = 0; i < meshes.size(); ++i) {
    check_mesh(meshes[i], i);
    for (int v = 0; v < meshes[i].vertices.rows(); ++v) bounds.extend(Eigen::Vector3d(meshes[i].vertices.row(v)));
  }
  if (bounds.isEmpty()) throw Error("nothing to render: the scene has no vertices");
  const Camera camera =
      options.camera
          ? *options.camera
          : camera_for_view(options.view, bounds, static_cast<double>(options.width) / options.height, options.margin);
  const int factor = options.supersampling;
  Rasteriser rasteriser(options.width * factor, options.height * factor, camera, options);
  for (const RenderMesh& mesh : meshes) rasteriser.draw(mesh);
  return rasteriser.resolve(factor);
}

RgbImage tile_images(const std::vector<RgbImage>& images, int columns, int spacing, const Eigen::Vector3d& background) {
  if (images.empty()) throw Error("no images to tile");
  if (columns < 1) throw Error("grid needs at least one column");
  spacing = std::max(spacing, 0);
  int cell_width = 0, cell_height = 0;
  for (const RgbImage& image : images) {
    cell_width = std::max(cell_width, image.width);
    cell_height = std::max(cell_height, image.height);
  }
  const int count = static_cast<int>(images.size());
  columns = std::min(columns, count);
  const int rows = (count + columns - 1) / columns;
  auto to_byte = [](double value) {
    return static_cast<std::uint8_t>(std::lround(255.0 * std::clamp(value, 0.0, 1.0)));
  };
  RgbImage grid(columns * cell_width + (columns - 1) * spacing, rows * cell_height + (rows - 1) * spacing,
                to_byte(background(0)), to_byte(background(1)), to_byte(background(2)));
  for (int i = 0; i < count; ++i) {
    const RgbImage& image = images[i];
    const int left = (i % columns) * (cell_width + spacing) + (cell_width - image.width) / 2;
    const int top = (i / columns) * (cell_height + spacing) + (cell_height - image.height) / 2;
    for (int y = 0; y < image.height; ++y) {
      std::copy(image.pixel(0, y), image.pixel(0, y) + 3 * image.width, grid.pixel(left, top + y));
    }
  }
  return grid;
}

Eigen::Vector3d category_color(int index) {
  if (index < 0) return Eigen::Vector3d(0.6, 0.6, 0.6);
  // Hues stepped by the golden angle stay apart for any number of categories; alternating
  // lightness separates neighbours further.
  const double hue = std::fmod(index * 0.618033988749895, 1.0) * 6.0;
  const double value = (index % 3 == 0) ? 0.95 : (index % 3 == 1 ? 0.8 : 0.65);
  const double saturation = (index % 2 == 0) ? 0.75 : 0.55;
  const int sector = static_cast<int>(hue) % 6;
  const double fraction = hue - std::floor(hue);
  const double p = value * (1 - saturation), q = value * (1 - saturation * fraction),
               t = value * (1 - saturation * (1 - fraction));
  switch (sector) {
    case 0:
      return {value, t, p};
    case 1:
      return {q, value, p};
    case 2:
      return {p, value, t};
    case 3:
      return {p, q, value};
    case 4:
      return {t, p, value};
    default:
      return {value, p, q};
  }
}

Eigen::MatrixX3d category_colors(const Eigen::VectorXi& labels) {
  Eigen::MatrixX3d colors(labels.size(), 3);
  for (int v = 0; v < labels.size(); ++v) colors.row(v) = category_color(labels(v)).transpose();
  return colors;
}

}  // namespace varen::tools
