// The report's 3D view of one frame: what it embeds and what it refuses.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "varen/model/error.h"
#include "varen/tools/report/frame_view.h"

namespace {

using varen::tools::frame_view_html;

varen::model::TriangleMesh triangle() {
  varen::model::TriangleMesh mesh;
  mesh.vertices = Eigen::MatrixX3d::Identity(3, 3);
  mesh.faces.resize(1, 3);
  mesh.faces << 0, 1, 2;
  return mesh;
}

nlohmann::json view_data(const std::string& html) {
  const std::string open = "<script type=\"application/json\" class=\"view-data\">";
  const size_t begin = html.find(open) + open.size();
  return nlohmann::json::parse(html.substr(begin, html.find("</script>", begin) - begin));
}

// The byte count of base64 text with '=' padding.
size_t decoded_size(const std::string& base64) {
  return base64.size() / 4 * 3 - (base64.size() >= 1 && base64.back() == '=') -
         (base64.size() >= 2 && base64[base64.size() - 2] == '=');
}

TEST(FrameView, EmbedsAStrideOfTheScanAndTheWholeColouredMesh) {
  varen::model::PointCloud scan;
  scan.points = Eigen::MatrixX3d::Random(25, 3);
  varen::tools::FrameViewOptions options;
  options.max_points = 10;
  const std::string html = frame_view_html(triangle(), scan, Eigen::Vector3d(0.0, 20.0, 80.0), "<b>x</b>", options);
  const nlohmann::json data = view_data(html);
  EXPECT_EQ(decoded_size(data["points"]), 9u * 12);  // every third of 25 points
  EXPECT_EQ(decoded_size(data["vertices"]), 3u * 12);
  EXPECT_EQ(decoded_size(data["faces"]), 3u * 2);
  EXPECT_FALSE(data["wide_indices"]);
  EXPECT_EQ(decoded_size(data["colors"]), 3u * 3);
  EXPECT_NE(html.find("<b>x</b>"), std::string::npos);
  EXPECT_NE(html.find("class=\"show-points\" checked"), std::string::npos);
  EXPECT_NE(html.find("class=\"show-mesh\" checked"), std::string::npos);
}

TEST(FrameView, RefusesAnEmptyScanAMeshWithoutFacesAndMismatchedDistances) {
  varen::model::PointCloud scan;
  scan.points = Eigen::MatrixX3d::Random(4, 3);
  EXPECT_THROW(frame_view_html(triangle(), varen::model::PointCloud{}, Eigen::Vector3d::Zero(), ""), varen::Error);
  varen::model::TriangleMesh no_faces = triangle();
  no_faces.faces.resize(0, 3);
  EXPECT_THROW(frame_view_html(no_faces, scan, Eigen::Vector3d::Zero(), ""), varen::Error);
  EXPECT_THROW(frame_view_html(triangle(), scan, Eigen::Vector2d::Zero(), ""), varen::Error);
}

TEST(FrameView, ScriptsAreOneInlineElementAndPrintingHidesTheViews) {
  const std::string scripts = varen::tools::frame_view_scripts();
  EXPECT_EQ(scripts.rfind("<script>\n", 0), 0u);
  EXPECT_EQ(scripts.find("</script"), scripts.size() - std::string("</script>\n").size());
  EXPECT_NE(varen::tools::frame_view_style().find("@media print { .view3d { display: none; } }"), std::string::npos);
}

}  // namespace
