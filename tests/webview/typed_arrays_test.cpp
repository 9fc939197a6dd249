// The bytes the toolkit's pages read into JavaScript typed arrays, and the viewer script they embed.

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>

#include "varen/model/error.h"
#include "varen/tools/webview/scene_viewer_script.h"
#include "varen/tools/webview/typed_arrays.h"

namespace {

using varen::tools::float32_bytes;
using varen::tools::index_bytes;
using varen::tools::rgb8_bytes;

TEST(TypedArrays, Float32IsLittleEndianRowAfterRowAndScaled) {
  Eigen::MatrixX3d points(2, 3);
  points << 1.0, 2.0, 3.0, -0.5, 0.25, 1e-3;
  const std::string bytes = float32_bytes(points, 1000.0);
  ASSERT_EQ(bytes.size(), 24u);
  const unsigned char one_thousand[4] = {0x00, 0x00, 0x7a, 0x44};  // 1000.0f
  EXPECT_EQ(std::memcmp(bytes.data(), one_thousand, 4), 0);
  float last = 0.0f;
  std::memcpy(&last, bytes.data() + 20, 4);
  EXPECT_FLOAT_EQ(last, 1.0f);
}

TEST(TypedArrays, IndicesAreUint16UntilAnIndexNeedsMore) {
  Eigen::MatrixX3i faces(1, 3);
  faces << 0, 1, 65535;
  bool wide = true;
  std::string bytes = index_bytes(faces, &wide);
  EXPECT_FALSE(wide);
  ASSERT_EQ(bytes.size(), 6u);
  EXPECT_EQ(static_cast<unsigned char>(bytes[4]), 0xff);
  EXPECT_EQ(static_cast<unsigned char>(bytes[5]), 0xff);
  faces(0, 2) = 65536;
  bytes = index_bytes(faces, &wide);
  EXPECT_TRUE(wide);
  ASSERT_EQ(bytes.size(), 12u);
  std::uint32_t last = 0;
  std::memcpy(&last, bytes.data() + 8, 4);
  EXPECT_EQ(last, 65536u);
  faces(0, 0) = -1;
  EXPECT_THROW(index_bytes(faces, &wide), varen::Error);
}

TEST(TypedArrays, ColoursAreRoundedAndClampedBytes) {
  Eigen::MatrixX3d colors(1, 3);
  colors << 0.5, 1.5, -0.2;
  const std::string bytes = rgb8_bytes(colors);
  ASSERT_EQ(bytes.size(), 3u);
  EXPECT_EQ(static_cast<unsigned char>(bytes[0]), 128);
  EXPECT_EQ(static_cast<unsigned char>(bytes[1]), 255);
  EXPECT_EQ(static_cast<unsigned char>(bytes[2]), 0);
}

TEST(SceneViewerScript, IsTheViewerClassAndLoadsNothing) {
  const std::string& script = varen::tools::scene_viewer_script();
  EXPECT_NE(script.find("class VarenSceneViewer"), std::string::npos);
  for (const char* loading : {"fetch(", "XMLHttpRequest", "import(", "http://", "https://"})
    EXPECT_EQ(script.find(loading), std::string::npos) << loading;
}

}  // namespace
