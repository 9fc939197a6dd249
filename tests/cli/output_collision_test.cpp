// Every command that writes files named from its inputs refuses, before any work, an output that
// would overwrite an input or another output, and an output extension it cannot write. The inputs
// here are not even valid files: the refusal comes before anything is read.

#include "cli_fixture.h"
#include "varen/model/io/atomic_file.h"

namespace varen::testing {
namespace {

namespace fs = std::filesystem;

using OutputCollisions = CliTest;

TEST_F(OutputCollisions, CleanNeverOverwritesItsInput) {
  const std::string scan = file("scan.ply", "raw bytes");
  std::string error;
  EXPECT_EQ(run("clean " + scan + " --out " + scan, &error), 1);
  EXPECT_EQ(error, "error: " + scan + ": would overwrite the input " + scan + "\n");
  // Spelt differently, still the same file.
  const std::string other = path("sub/../scan.ply");
  file("sub/keep");
  EXPECT_EQ(run("clean " + scan + " --out " + other, &error), 1);
  EXPECT_EQ(error, "error: " + other + ": would overwrite the input " + scan + "\n");
  EXPECT_EQ(read_file(scan), "raw bytes");
}

TEST_F(OutputCollisions, CleanRefusesTwoInputsOfOneStemBeforeWritingEither) {
  const std::string a = file("a/s.ply"), b = file("b/s.ply"), out = path("out");
  std::string error;
  EXPECT_EQ(run("clean " + a + " " + b + " --out " + out, &error), 1);
  EXPECT_EQ(error, "error: " + out + "/s.ply: would be written twice, for " + a + " and " + b + "\n");
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(run("clean " + a + " --out " + path("clean.ply") + " --report " + path("clean.ply"), &error), 1);
  EXPECT_EQ(error, "error: " + path("clean.ply") + ": would be written twice\n");
}

TEST_F(OutputCollisions, CleanRefusesAnExtensionItCannotWriteBeforeReading) {
  std::string error;
  EXPECT_EQ(run("clean " + file("scan.ply") + " --out " + path("clean.obj"), &error), 1);
  EXPECT_EQ(error, "error: " + path("clean.obj") +
                       ": unsupported point cloud output extension '.obj' (expected .ply or .pcd)\n");
}

TEST_F(OutputCollisions, PostcleanNeverOverwritesAnInputOrItsReport) {
  const std::string scan = file("scan.ply"), registration = file("fit.ply");
  std::string error;
  EXPECT_EQ(run("postclean " + scan + " --registration " + registration + " --out " + registration, &error), 1);
  EXPECT_EQ(error, "error: " + registration + ": would overwrite the input " + registration + "\n");
  EXPECT_EQ(run("postclean " + scan + " --registration " + registration + " --out " + path("o.ply") + " --report " +
                    path("o.ply"),
                &error),
            1);
  EXPECT_EQ(error, "error: " + path("o.ply") + ": would be written twice\n");
  EXPECT_EQ(run("postclean " + scan + " --registration " + registration + " --out " + path("o.off"), &error), 1);
  EXPECT_EQ(error,
            "error: " + path("o.off") + ": unsupported point cloud output extension '.off' (expected .ply or .pcd)\n");
}

TEST_F(OutputCollisions, FitAndRefineNeverOverwriteTheirScan) {
  const std::string scan = file("out/scan.ply"), params = file("p.json");
  std::string error;
  EXPECT_EQ(run("fit " + scan + " --out " + path("out"), &error), 1);
  EXPECT_EQ(error, "error: " + path("out") + "/scan.ply: would overwrite the input " + scan + "\n");
  EXPECT_EQ(run("refine " + scan + " --params " + params + " --out " + path("out"), &error), 1);
  EXPECT_EQ(error, "error: " + path("out") + "/scan.ply: would overwrite the input " + scan + "\n");
  EXPECT_EQ(read_file(scan), "x");
}

TEST_F(OutputCollisions, TrackNeverOverwritesItsFramesNorWritesAStemTwice) {
  const std::string frame = file("seq/f1.ply"), prototype = file("p.json");
  std::string error;
  EXPECT_EQ(run("track " + path("seq") + " --prototype " + prototype + " --out " + path("seq"), &error), 1);
  EXPECT_EQ(error, "error: " + path("seq") + "/f1.ply: would overwrite the input " + frame + "\n");
  const std::string twin = file("seq/f1.pcd");
  EXPECT_EQ(run("track " + path("seq") + " --prototype " + prototype + " --out " + path("out"), &error), 1);
  EXPECT_EQ(error,
            "error: " + path("out") + "/f1.params.json: would be written twice, for " + twin + " and " + frame + "\n");
  EXPECT_FALSE(fs::exists(path("out")));
}

TEST_F(OutputCollisions, ModelEvalChecksItsOutputBeforeLoadingTheModel) {
  const std::string params = file("params.ply");
  std::string error;
  EXPECT_EQ(run("model eval --params " + params + " --out " + params, &error), 1);
  EXPECT_EQ(error, "error: " + params + ": would overwrite the input " + params + "\n");
  EXPECT_EQ(run("model eval --params " + params + " --out " + path("mesh.stl"), &error), 1);
  EXPECT_EQ(error, "error: " + path("mesh.stl") +
                       ": unsupported mesh output extension '.stl' (expected .ply, .obj or .off)\n");
}

TEST_F(OutputCollisions, RenderWritesOnlyPngAndNeverOverAnInput) {
  const std::string params = file("p.png");
  std::string error;
  EXPECT_EQ(run("render --params " + params + " --out " + params, &error), 1);
  EXPECT_EQ(error, "error: " + params + ": would overwrite the input " + params + "\n");
  EXPECT_EQ(run("render --out " + path("picture.jpg"), &error), 1);
  EXPECT_EQ(error, "error: " + path("picture.jpg") + ": unsupported image output extension '.jpg' (expected .png)\n");
}

TEST_F(OutputCollisions, SynthCaptureNeverOverwritesItsMeshes) {
  const std::string mesh = file("horse.ply");
  std::string error;
  EXPECT_EQ(run("synth capture --mesh " + mesh + " --out " + dir.string(), &error), 1);
  EXPECT_EQ(error, "error: " + dir.string() + "/horse.ply: would overwrite the input " + mesh + "\n");
  EXPECT_EQ(read_file(mesh), "x");
}

TEST_F(OutputCollisions, RegisterNeverWritesIntoItsDataset) {
  const std::string dataset = path("horses");
  file("horses/horse_000/prototype/scan.ply", "raw bytes");
  std::string error;
  EXPECT_EQ(run("register " + dataset + " --out " + dataset, &error), 1);
  EXPECT_EQ(error, "error: " + dataset + ": the output folder is the input folder " + dataset + "\n");
  const std::string inside = path("horses/run");
  EXPECT_EQ(run("register " + dataset + " --out " + inside, &error), 1);
  EXPECT_EQ(error, "error: " + inside + ": the output folder would be inside the input folder " + dataset + "\n");
  EXPECT_EQ(run("register " + dataset + " --out " + path("horses/horse_000/../"), &error), 1);
  EXPECT_NE(error.find("the output folder is the input folder"), std::string::npos) << error;
  EXPECT_EQ(read_file(path("horses/horse_000/prototype/scan.ply")), "raw bytes");
  EXPECT_FALSE(fs::exists(inside));
}

TEST_F(OutputCollisions, ModelBuildNeverOverwritesItsRecipe) {
  const std::string recipe = file("recipe.json", "{}");
  std::string error;
  EXPECT_EQ(run("model build --recipe " + recipe + " --out " + recipe, &error), 1);
  EXPECT_EQ(error, "error: " + recipe + ": would overwrite the input " + recipe + "\n");
  EXPECT_EQ(read_file(recipe), "{}");
}

}  // namespace
}  // namespace varen::testing
