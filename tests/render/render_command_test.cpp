// End-to-end tests of `varen render`: real files in, a PNG out, one clear error for bad input.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "render/png_decoder.h"
#include "support/test_models.h"
#include "varen/model/io/atomic_file.h"
#include "varen/model/io/mesh_io.h"
#include "varen/model/io/model_files.h"

namespace {

namespace fs = std::filesystem;

struct CliRun {
  int status = -1;
  std::string output;
};

CliRun run_cli(const std::string& arguments) {
  CliRun run;
  const std::string command = std::string(VAREN_CLI) + " render " + arguments + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  char buffer[512];
  while (fgets(buffer, sizeof buffer, pipe)) run.output += buffer;
  run.status = WEXITSTATUS(pclose(pipe));
  return run;
}

class RenderCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    directory_ = fs::temp_directory_path() / ("varen-render-test-" + std::to_string(getpid()));
    fs::create_directories(directory_);
  }
  void TearDown() override { fs::remove_all(directory_); }
  std::string path(const std::string& name) const { return (directory_ / name).string(); }

  fs::path directory_;
};

// Width and height from the IHDR chunk of a PNG file (after the 8-byte signature and chunk header).
std::pair<int, int> png_size(const std::string& file) {
  const std::string bytes = varen::read_file(file);
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(bytes.substr(12, 4), "IHDR");
  auto u32 = [&](size_t at) {
    return (std::uint8_t(bytes[at]) << 24) | (std::uint8_t(bytes[at + 1]) << 16) | (std::uint8_t(bytes[at + 2]) << 8) |
           std::uint8_t(bytes[at + 3]);
  };
  return {static_cast<int>(u32(16)), static_cast<int>(u32(20))};
}

TEST_F(RenderCommand, DrawsMeshFilesInATileRowPerView) {
  varen::model::TriangleMesh mesh;
  mesh.vertices.resize(4, 3);
  mesh.vertices << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  mesh.faces.resize(4, 3);
  mesh.faces << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
  varen::model::write_mesh_ply(path("tetra.ply"), mesh);
  const CliRun run =
      run_cli(path("tetra.ply") + " --out " + path("tetra.png") + " --view side,front --width 64 --height 48");
  ASSERT_EQ(run.status, 0) << run.output;
  EXPECT_EQ(png_size(path("tetra.png")), std::make_pair(64 * 2 + 4, 48));
  // Deterministic: the same command writes the same bytes.
  ASSERT_EQ(
      run_cli(path("tetra.ply") + " --out " + path("again.png") + " --view side,front --width 64 --height 48").status,
      0);
  EXPECT_EQ(varen::read_file(path("tetra.png")), varen::read_file(path("again.png")));
}

TEST_F(RenderCommand, DrawsModelInstancesColouredByParts) {
  const varen::model::BodyModel model = varen::testing::make_random_model(varen::testing::RandomModelSpec::small());
  varen::model::save_model_npz(model, path("model.npz"));
  const CliRun run =
      run_cli("--model " + path("model.npz") + " --betas 1,0 --betas=-1,0.5 --pose " + model.joint_names[1] +
              "=0,0,30 --colors parts --out " + path("parts.png") + " --width 40 --height 30");
  ASSERT_EQ(run.status, 0) << run.output;
  EXPECT_EQ(png_size(path("parts.png")), std::make_pair(40, 30 * 2 + 4));  // one row per instance
}

// Pixels that are not the white background in tile `column` of a row of tiles `width` wide, 4
// pixels apart.
int drawn_pixels(const varen::tools::RgbImage& image, int column, int width) {
  int count = 0;
  for (int y = 0; y < image.height; ++y) {
    for (int x = column * (width + 4); x < column * (width + 4) + width; ++x) {
      const std::uint8_t* rgb = image.pixel(x, y);
      if (rgb[0] != 255 || rgb[1] != 255 || rgb[2] != 255) ++count;
    }
  }
  return count;
}

// A model whose first beta scales the whole template about the origin: beta 1 is twice the size.
// Drawn at betas 0 and 1 in one row, each tile framed on its own horse shows two pictures of one
// size; --same-scale shows the second four times the area of the first.
TEST_F(RenderCommand, SameScaleKeepsTheSizesOfTheInstances) {
  varen::model::BodyModel model = varen::testing::make_random_model(varen::testing::RandomModelSpec::small());
  model.shapedirs.setZero();
  for (int v = 0; v < model.num_vertices(); ++v)
    for (int k = 0; k < 3; ++k) model.shapedirs(3 * v + k, 0) = model.v_template(v, k);
  varen::model::save_model_npz(model, path("model.npz"));
  const std::string instances =
      "--model " + path("model.npz") + " --betas 0 --betas 1 --columns 2 --width 120 --height 90";
  ASSERT_EQ(run_cli(instances + " --out " + path("own.png")).status, 0);
  const CliRun run = run_cli(instances + " --same-scale --out " + path("same.png"));
  ASSERT_EQ(run.status, 0) << run.output;
  const varen::tools::RgbImage own = varen::testing::decode_png(varen::read_file(path("own.png")));
  const varen::tools::RgbImage same = varen::testing::decode_png(varen::read_file(path("same.png")));
  ASSERT_EQ(same.width, 2 * 120 + 4);
  EXPECT_NEAR(static_cast<double>(drawn_pixels(own, 1, 120)) / drawn_pixels(own, 0, 120), 1.0, 0.1);
  EXPECT_NEAR(static_cast<double>(drawn_pixels(same, 1, 120)) / drawn_pixels(same, 0, 120), 4.0, 0.6);
}

TEST_F(RenderCommand, BadInputGivesOneErrorLineAndNoImage) {
  const varen::model::BodyModel model = varen::testing::make_random_model(varen::testing::RandomModelSpec::small());
  varen::model::save_model_npz(model, path("model.npz"));
  const CliRun unknown_view = run_cli("--model " + path("model.npz") + " --view back --out " + path("x.png"));
  EXPECT_EQ(unknown_view.status, 2);  // A flag value the command cannot use: a usage error.
  EXPECT_NE(unknown_view.output.find("error: unknown view 'back' (known: side, front, top, three-quarter)"),
            std::string::npos)
      << unknown_view.output;
  const CliRun unknown_joint = run_cli("--model " + path("model.npz") + " --pose Nope=0,0,1 --out " + path("x.png"));
  EXPECT_EQ(unknown_joint.status, 1);
  EXPECT_NE(unknown_joint.output.find("Nope"), std::string::npos) << unknown_joint.output;
  const CliRun missing = run_cli(path("missing.ply") + " --out " + path("x.png"));
  EXPECT_EQ(missing.status, 1);
  EXPECT_NE(missing.output.find("missing.ply"), std::string::npos) << missing.output;
  EXPECT_FALSE(fs::exists(path("x.png")));
}

}  // namespace
