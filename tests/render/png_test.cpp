#include "varen/tools/render/png.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "render/png_decoder.h"
#include "varen/model/error.h"

namespace {

using varen::testing::decode_png;
using varen::tools::RgbImage;

TEST(Png, RoundTripsNoiseAndGradientsThroughAnIndependentDecoder) {
  // Noise rows favour the raw filter, gradients the sub / up / Paeth filters: every path is decoded.
  RgbImage image(37, 23);
  std::mt19937 random(7);
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      for (int c = 0; c < 3; ++c) {
        image.pixel(x, y)[c] =
            y < 8 ? static_cast<std::uint8_t>(random() & 0xff) : static_cast<std::uint8_t>(3 * x + 5 * y + 40 * c);
      }
    }
  }
  const RgbImage decoded = decode_png(varen::tools::encode_png(image));
  EXPECT_EQ(decoded.width, image.width);
  EXPECT_EQ(decoded.height, image.height);
  EXPECT_EQ(decoded.rgb, image.rgb);
}

TEST(Png, EncodingIsDeterministic) {
  RgbImage image(16, 9, 10, 200, 30);
  image.pixel(3, 4)[0] = 255;
  EXPECT_EQ(varen::tools::encode_png(image), varen::tools::encode_png(image));
}

TEST(Png, RejectsEmptyAndInconsistentImages) {
  EXPECT_THROW(varen::tools::encode_png(RgbImage()), varen::Error);
  RgbImage broken(4, 4);
  broken.rgb.pop_back();
  EXPECT_THROW(varen::tools::encode_png(broken), varen::Error);
}

}  // namespace
