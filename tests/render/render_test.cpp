#include "varen/tools/render/software_renderer.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "varen/model/error.h"

namespace {

using varen::tools::Camera;
using varen::tools::RenderMesh;
using varen::tools::RenderOptions;
using varen::tools::RgbImage;

// A 20 x 20 orthographic view of the plane z = 0 at 10 pixels per metre: world (x, y) lands
// on the screen at (10 + 10 x, 10 - 10 y).
RenderOptions flat_front_options() {
  RenderOptions options;
  options.width = 20;
  options.height = 20;
  options.supersampling = 1;
  options.ambient = 1.0;  // Unshaded: a surface shows exactly its colour.
  options.background = Eigen::Vector3d::Zero();
  Camera camera;
  camera.eye = Eigen::Vector3d(0, 0, 5);
  camera.target = Eigen::Vector3d::Zero();
  camera.ortho_height = 2.0;
  options.camera = camera;
  return options;
}

RenderMesh triangle(double z, const Eigen::Vector3d& color) {
  RenderMesh mesh;
  mesh.vertices.resize(3, 3);
  mesh.vertices << -0.5, -0.5, z, 0.5, -0.5, z, -0.5, 0.5, z;
  mesh.faces.resize(1, 3);
  mesh.faces << 0, 1, 2;
  mesh.color = color;
  return mesh;
}

RenderMesh square(double half, double z, const Eigen::Vector3d& color) {
  RenderMesh mesh;
  mesh.vertices.resize(4, 3);
  mesh.vertices << -half, -half, z, half, -half, z, half, half, z, -half, half, z;
  mesh.faces.resize(2, 3);
  mesh.faces << 0, 1, 2, 0, 2, 3;
  mesh.color = color;
  return mesh;
}

TEST(Render, DrawsAKnownTriangleAtTheExpectedPixels) {
  const RgbImage image = varen::tools::render_meshes({triangle(0.0, Eigen::Vector3d(1, 0, 0))}, flat_front_options());
  // Screen corners (5, 15), (15, 15), (5, 5): inside when px >= 5, py <= 15 and
  // (px - 5) + (15 - py) <= 10, with the pixel centre (px, py) = (x + 0.5, y + 0.5).
  int drawn = 0;
  for (int y = 0; y < 20; ++y) {
    for (int x = 0; x < 20; ++x) {
      const double px = x + 0.5, py = y + 0.5;
      const double slack = std::min({px - 5.0, 15.0 - py, 10.0 - (px - 5.0) - (15.0 - py)});
      const std::uint8_t* rgb = image.pixel(x, y);
      if (slack > 1e-9) {
        EXPECT_EQ(rgb[0], 255) << x << "," << y;
        EXPECT_EQ(rgb[1], 0);
        EXPECT_EQ(rgb[2], 0);
      } else if (slack < -1e-9) {
        EXPECT_EQ(rgb[0], 0) << x << "," << y;
      }
      drawn += rgb[0] == 255;
    }
  }
  // 55 pixel centres lie in the closed triangle; the 10 on the hypotenuse lie on a right-hand
  // edge, which the top-left rule leaves to the neighbouring triangle.
  EXPECT_EQ(drawn, 45);
}

TEST(Render, TwoTrianglesSharingAnEdgeLeaveNoGap) {
  const RgbImage image =
      varen::tools::render_meshes({square(0.5, 0.0, Eigen::Vector3d(0, 1, 0))}, flat_front_options());
  int drawn = 0;
  for (int y = 0; y < 20; ++y) {
    for (int x = 0; x < 20; ++x) drawn += image.pixel(x, y)[1] == 255;
  }
  EXPECT_EQ(drawn, 100);  // Exactly the 10 x 10 pixel centres inside, the diagonal counted once.
}

TEST(Render, NearerSurfaceWinsWhateverTheDrawingOrder) {
  const RenderMesh near_square = square(0.3, 1.0, Eigen::Vector3d(0, 0, 1));
  const RenderMesh far_square = square(0.6, -1.0, Eigen::Vector3d(1, 0, 0));
  for (const auto& scene :
       {std::vector<RenderMesh>{near_square, far_square}, std::vector<RenderMesh>{far_square, near_square}}) {
    const RgbImage image = varen::tools::render_meshes(scene, flat_front_options());
    EXPECT_EQ(image.pixel(10, 10)[2], 255);  // centre: the near blue square
    EXPECT_EQ(image.pixel(10, 10)[0], 0);
    EXPECT_EQ(image.pixel(5, 10)[0], 255);  // x = -0.45: only the far red square
  }
}

TEST(Render, LambertShadingDarkensSurfacesTurnedFromTheLight) {
  RenderOptions options = flat_front_options();
  options.ambient = 0.2;
  options.light_direction = Eigen::Vector3d(0, 0, 1);  // Straight from the viewer.
  RenderMesh facing = square(0.5, 0.0, Eigen::Vector3d(1, 1, 1));
  const RgbImage lit = varen::tools::render_meshes({facing}, options);
  EXPECT_EQ(lit.pixel(10, 10)[0], 255);
  // The same square tilted by 60 degrees about y: n . l = cos 60 = 0.5 -> 0.2 + 0.8 * 0.5 = 0.6.
  RenderMesh tilted = facing;
  const Eigen::Matrix3d rotation = Eigen::AngleAxisd(M_PI / 3, Eigen::Vector3d::UnitY()).toRotationMatrix();
  tilted.vertices = (tilted.vertices * rotation.transpose()).eval();
  const RgbImage dim = varen::tools::render_meshes({tilted}, options);
  EXPECT_NEAR(dim.pixel(10, 10)[0], 0.6 * 255, 1.0);
}

TEST(Render, VertexColoursAreInterpolated) {
  RenderMesh mesh = square(0.5, 0.0, Eigen::Vector3d::Zero());
  mesh.vertex_colors.resize(4, 3);
  mesh.vertex_colors << 0, 0, 0, 1, 0, 0, 1, 0, 0, 0, 0, 0;  // red rises from x = -0.5 to 0.5
  const RgbImage image = varen::tools::render_meshes({mesh}, flat_front_options());
  // Pixel column 12 has its centre at x = 0.25 -> red 0.75.
  EXPECT_NEAR(image.pixel(12, 10)[0], 0.75 * 255, 1.0);
  EXPECT_NEAR(image.pixel(7, 10)[0], 0.25 * 255, 1.0);
}

TEST(Render, PerspectiveCameraPutsTheTargetAtTheCentreAndShrinksDistantObjects) {
  RenderOptions options = flat_front_options();
  Camera camera;
  camera.perspective = true;
  camera.fov_y_degrees = 90.0;  // focal length = half the image height = 10 pixels
  camera.eye = Eigen::Vector3d(0, 0, 2);
  camera.target = Eigen::Vector3d::Zero();
  options.camera = camera;
  // A square of half-size 0.5 at distance 2 spans 10 * 0.5 / 2 = 2.5 pixels each side of the centre.
  const RgbImage image = varen::tools::render_meshes({square(0.5, 0.0, Eigen::Vector3d(1, 1, 1))}, options);
  EXPECT_EQ(image.pixel(10, 10)[0], 255);
  EXPECT_EQ(image.pixel(8, 11)[0], 255);  // centre (8.5, 11.5): 1.5 px off, inside
  EXPECT_EQ(image.pixel(6, 10)[0], 0);    // centre 6.5: 3.5 px off, outside
}

TEST(Render, NamedViewsFrameTheWholeScene) {
  RenderOptions options;
  options.width = 64;
  options.height = 48;
  options.ambient = 1.0;
  options.background = Eigen::Vector3d::Zero();
  options.margin = 0.1;
  for (const char* name : {"side", "front", "top", "three-quarter"}) {
    options.view = varen::tools::parse_view_name(name);
    RenderMesh box;  // a tetrahedron, visible from every named view
    box.vertices.resize(4, 3);
    box.vertices << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
    box.faces.resize(4, 3);
    box.faces << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
    const RgbImage image = varen::tools::render_meshes({box}, options);
    int drawn = 0;
    bool touches_border = false;
    for (int y = 0; y < image.height; ++y) {
      for (int x = 0; x < image.width; ++x) {
        if (image.pixel(x, y)[0] == 0) continue;
        ++drawn;
        touches_border = touches_border || x == 0 || y == 0 || x == image.width - 1 || y == image.height - 1;
      }
    }
    EXPECT_GT(drawn, 0) << name;
    EXPECT_FALSE(touches_border) << name;
  }
  EXPECT_THROW(varen::tools::parse_view_name("back"), varen::Error);
}

TEST(Render, CameraForPointsFramesThePointsNotTheirBox) {
  // A thin rod along the diagonal of x and z, seen from three-quarter nearly end on: its box is far
  // wider on the screen than the rod, whose drawing then spans more of the image.
  RenderMesh rod;
  rod.vertices.resize(4, 3);
  rod.vertices << 0, 0, 0, 0.03, 0, 0, 1.03, 0.03, 1, 1, 0.03, 1;
  rod.faces.resize(2, 3);
  rod.faces << 0, 1, 2, 0, 2, 3;
  RenderOptions options;
  options.width = 64;
  options.height = 48;
  options.ambient = 1.0;
  options.background = Eigen::Vector3d::Zero();
  const auto spanned = [&](const Camera& camera) {
    options.camera = camera;
    const RgbImage image = varen::tools::render_meshes({rod}, options);
    int low = image.height, high = -1;
    for (int y = 0; y < image.height; ++y)
      for (int x = 0; x < image.width; ++x)
        if (image.pixel(x, y)[0] != 0) low = std::min(low, y), high = std::max(high, y);
    return high - low + 1;
  };
  Eigen::AlignedBox3d box;
  for (int v = 0; v < 4; ++v) box.extend(rod.vertices.row(v).transpose());
  const double aspect = 64.0 / 48.0;
  const Camera tight = varen::tools::camera_for_points(varen::tools::ViewName::three_quarter, rod.vertices, aspect);
  const Camera loose = varen::tools::camera_for_view(varen::tools::ViewName::three_quarter, box, aspect);
  EXPECT_LT(tight.ortho_height, 0.8 * loose.ortho_height);
  EXPECT_GT(spanned(tight), spanned(loose));
  EXPECT_THROW(varen::tools::camera_for_points(varen::tools::ViewName::side, Eigen::MatrixX3d(0, 3), aspect),
               varen::Error);
}

TEST(Render, RenderingIsDeterministic) {
  RenderOptions options;
  options.width = 200;
  options.height = 150;
  options.view = varen::tools::ViewName::three_quarter;
  const std::vector<RenderMesh> scene{square(0.5, 0.0, Eigen::Vector3d(0.2, 0.5, 0.9)),
                                      triangle(0.2, Eigen::Vector3d(1, 0, 0))};
  EXPECT_EQ(varen::tools::encode_png(varen::tools::render_meshes(scene, options)),
            varen::tools::encode_png(varen::tools::render_meshes(scene, options)));
}

TEST(Render, RejectsBadInputWithOneError) {
  RenderMesh mesh = triangle(0.0, Eigen::Vector3d::Ones());
  mesh.faces(0, 2) = 3;
  EXPECT_THROW(varen::tools::render_meshes({mesh}, flat_front_options()), varen::Error);
  mesh = triangle(0.0, Eigen::Vector3d::Ones());
  mesh.vertex_colors = Eigen::MatrixX3d::Zero(2, 3);
  EXPECT_THROW(varen::tools::render_meshes({mesh}, flat_front_options()), varen::Error);
  EXPECT_THROW(varen::tools::render_meshes({}, flat_front_options()), varen::Error);
  RenderOptions options = flat_front_options();
  options.camera->up = Eigen::Vector3d(0, 0, 1);  // parallel to the viewing direction
  EXPECT_THROW(varen::tools::render_meshes({triangle(0.0, Eigen::Vector3d::Ones())}, options), varen::Error);
}

TEST(Render, TilesImagesInAGrid) {
  const RgbImage a(10, 6, 255, 0, 0), b(8, 4, 0, 255, 0), c(10, 6, 0, 0, 255);
  const RgbImage grid = varen::tools::tile_images({a, b, c}, 2, 2, Eigen::Vector3d::Zero());
  EXPECT_EQ(grid.width, 22);
  EXPECT_EQ(grid.height, 14);
  EXPECT_EQ(grid.pixel(0, 0)[0], 255);
  EXPECT_EQ(grid.pixel(10, 0)[0], 0);        // spacing
  EXPECT_EQ(grid.pixel(12 + 1, 1)[1], 255);  // b is centred in its cell
  EXPECT_EQ(grid.pixel(12, 0)[1], 0);
  EXPECT_EQ(grid.pixel(0, 8)[2], 255);
  EXPECT_THROW(varen::tools::tile_images({}, 2), varen::Error);
}

TEST(Render, CategoryColoursDifferBetweenNeighbours) {
  for (int i = 0; i < 80; ++i) {
    EXPECT_GT((varen::tools::category_color(i) - varen::tools::category_color(i + 1)).norm(), 0.15) << i;
  }
}

}  // namespace
