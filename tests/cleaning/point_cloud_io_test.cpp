#include "varen/cleaning/point_cloud_io.h"

#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <limits>

#include "varen/cleaning/surface_sampling.h"
#include "varen/model/error.h"
#include "varen/model/io/atomic_file.h"
#include "varen/model/io/mesh_io.h"

namespace varen::cleaning {
namespace {

namespace fs = std::filesystem;
using model::Units;

class PointCloudIoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    directory_ = fs::temp_directory_path() / ("varen_point_cloud_io_" + std::to_string(::getpid()) + "_" +
                                              ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(directory_);
  }
  void TearDown() override { fs::remove_all(directory_); }
  std::string path(const std::string& name) const { return (directory_ / name).string(); }
  std::string write(const std::string& name, const std::string& bytes) const {
    std::ofstream(path(name), std::ios::binary) << bytes;
    return path(name);
  }
  fs::path directory_;
};

// Points of a horse-sized box (metres), with unit normals and colours.
model::PointCloud scan_like_cloud(int n = 50) {
  model::PointCloud cloud;
  cloud.points = (Eigen::MatrixX3d::Random(n, 3).array() + 1.0).matrix() * Eigen::Vector3d(1.2, 0.9, 0.4).asDiagonal();
  cloud.normals = Eigen::MatrixX3d::Random(n, 3).rowwise().normalized();
  cloud.colors.resize(n, 3);
  for (int i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) cloud.colors(i, c) = static_cast<unsigned char>((37 * i + 101 * c) % 256);
  return cloud;
}

// Float32 storage: half an ulp of numbers below 4 is below 2.4e-7.
constexpr double kFloatTolerance = 2.4e-7;

void expect_same(const model::PointCloud& actual, const model::PointCloud& expected, double scale = 1.0) {
  ASSERT_EQ(actual.size(), expected.size());
  EXPECT_LE((actual.points - expected.points * scale).cwiseAbs().maxCoeff(), kFloatTolerance * scale);
  ASSERT_EQ(actual.has_normals(), expected.has_normals());
  if (expected.has_normals()) {
    EXPECT_LE((actual.normals - expected.normals).cwiseAbs().maxCoeff(), kFloatTolerance);
  }
  ASSERT_EQ(actual.has_colors(), expected.has_colors());
  if (expected.has_colors()) {
    EXPECT_EQ(actual.colors, expected.colors);
  }
}

TEST_F(PointCloudIoTest, PlyRoundTripsBinaryAndAscii) {
  const model::PointCloud cloud = scan_like_cloud();
  for (bool binary : {true, false}) {
    write_point_cloud_ply(path("scan.ply"), cloud, binary);
    expect_same(read_point_cloud(path("scan.ply"), Units::Metres), cloud);
  }
}

TEST_F(PointCloudIoTest, PcdRoundTripsEveryCombinationOfAttributes) {
  const model::PointCloud full = scan_like_cloud();
  for (bool normals : {false, true})
    for (bool colors : {false, true})
      for (bool binary : {false, true}) {
        model::PointCloud cloud = full;
        if (!normals) cloud.normals.resize(0, 3);
        if (!colors) cloud.colors.resize(0, 3);
        write_point_cloud_pcd(path("scan.pcd"), cloud, binary);
        SCOPED_TRACE("normals " + std::to_string(normals) + " colours " + std::to_string(colors) + " binary " +
                     std::to_string(binary));
        expect_same(read_point_cloud(path("scan.pcd"), Units::Metres), cloud);
      }
}

TEST_F(PointCloudIoTest, PcdWrittenByHandReads) {
  const std::string file =
      write("hand.pcd",
            "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
            "WIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n0.5 1 -2\n3 0.25 1\n");
  const model::PointCloud cloud = read_point_cloud(file, Units::Metres);
  ASSERT_EQ(cloud.size(), 2);
  EXPECT_EQ(cloud.points.row(1), Eigen::RowVector3d(3, 0.25, 1));
  EXPECT_FALSE(cloud.has_normals());
}

TEST_F(PointCloudIoTest, UnitsConvertOnRead) {
  const model::PointCloud metres = scan_like_cloud();
  model::PointCloud millimetres = metres;
  millimetres.points *= 1000.0;
  write_point_cloud_ply(path("mm.ply"), millimetres);
  write_point_cloud_pcd(path("mm.pcd"), millimetres);
  write_point_cloud_ply(path("m.ply"), metres);
  for (const std::string name : {"mm.ply", "mm.pcd"}) {
    SCOPED_TRACE(name);
    // Millimetre values up to 2400 carry float error up to 1.2e-4 mm = 1.2e-7 m.
    EXPECT_LE((read_point_cloud(path(name), Units::Auto).points - metres.points).cwiseAbs().maxCoeff(), 2e-7);
    EXPECT_LE((read_point_cloud(path(name), Units::Millimetres).points - metres.points).cwiseAbs().maxCoeff(), 2e-7);
    EXPECT_GT(read_point_cloud(path(name), Units::Metres).points.maxCoeff(), 20.0);
  }
  EXPECT_LE((read_point_cloud(path("m.ply"), Units::Auto).points - metres.points).cwiseAbs().maxCoeff(),
            kFloatTolerance);
  EXPECT_LE((read_point_cloud(path("m.ply"), Units::Millimetres).points - metres.points * 1e-3).cwiseAbs().maxCoeff(),
            1e-9);
}

TEST_F(PointCloudIoTest, AutoUnitsUseTheTwentyUnitDiagonal) {
  model::PointCloud cloud;
  cloud.points.resize(2, 3);
  cloud.points << 0, 0, 0, 11, 11, 12;  // Diagonal 19.65: metres.
  write_point_cloud_ply(path("a.ply"), cloud);
  EXPECT_DOUBLE_EQ(read_point_cloud(path("a.ply"), Units::Auto).points(1, 0), 11.0);
  cloud.points(1, 0) = 12;  // Diagonal 20.22: millimetres.
  write_point_cloud_ply(path("b.ply"), cloud);
  EXPECT_DOUBLE_EQ(read_point_cloud(path("b.ply"), Units::Auto).points(1, 0), 0.012);
}

TEST_F(PointCloudIoTest, EmptyScanReadsAsEmptyCloud) {
  const model::PointCloud empty;
  write_point_cloud_ply(path("empty.ply"), empty);
  EXPECT_TRUE(read_point_cloud(path("empty.ply")).empty());
  write_point_cloud_pcd(path("empty.pcd"), empty);
  EXPECT_TRUE(read_point_cloud(path("empty.pcd")).empty());
}

model::TriangleMesh unit_square_mesh() {
  model::TriangleMesh mesh;
  mesh.vertices.resize(4, 3);
  mesh.vertices << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0;
  mesh.faces.resize(2, 3);
  mesh.faces << 0, 1, 2, 0, 2, 3;
  return mesh;
}

TEST_F(PointCloudIoTest, FacesAreIgnoredOrSampledPerOption) {
  model::write_mesh_ply(path("square.ply"), unit_square_mesh());
  PointCloudReadOptions options;
  options.units = Units::Metres;
  EXPECT_EQ(read_point_cloud(path("square.ply"), options).size(), 4);

  options.faces = ScanFaces::Sample;
  options.surface_samples = 4000;
  const model::PointCloud samples = read_point_cloud(path("square.ply"), options);
  ASSERT_EQ(samples.size(), 4000);
  EXPECT_EQ(samples.points.col(2).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_GE(samples.points.minCoeff(), 0.0);
  EXPECT_LE(samples.points.maxCoeff(), 1.0);
  // Uniform over the unit square: mean 0.5, standard error 0.29 / sqrt(4000) = 0.0046 per axis.
  EXPECT_NEAR(samples.points.col(0).mean(), 0.5, 0.025);
  EXPECT_NEAR(samples.points.col(1).mean(), 0.5, 0.025);
  // Both triangles have half the area, so half the points lie above the diagonal y = x.
  const double above_diagonal = (samples.points.col(1).array() > samples.points.col(0).array()).cast<double>().mean();
  EXPECT_NEAR(above_diagonal, 0.5, 0.04);  // 5 standard errors of a proportion over 4000 samples.
  for (Eigen::Index i = 0; i < samples.size(); ++i) EXPECT_NEAR(samples.normals(i, 2), 1.0, 1e-12);
  // The same seed gives the same points.
  EXPECT_EQ(read_point_cloud(path("square.ply"), options).points, samples.points);
}

TEST(SurfaceSampling, InterpolatesVertexColoursAndNormals) {
  model::TriangleMesh mesh = unit_square_mesh();
  mesh.colors.resize(4, 3);
  mesh.colors << 0, 0, 0, 200, 0, 0, 200, 200, 0, 0, 200, 0;  // red = 200 x, green = 200 y.
  mesh.normals = Eigen::MatrixX3d::Zero(4, 3);
  mesh.normals.col(2).setConstant(-1.0);
  const model::PointCloud samples = sample_mesh_surface(mesh, 500, 7);
  for (Eigen::Index i = 0; i < samples.size(); ++i) {
    EXPECT_NEAR(samples.colors(i, 0), 200.0 * samples.points(i, 0), 0.5 + 1e-9);
    EXPECT_NEAR(samples.colors(i, 1), 200.0 * samples.points(i, 1), 0.5 + 1e-9);
    EXPECT_NEAR(samples.normals(i, 2), -1.0, 1e-12);
  }
}

void expect_read_error(const std::string& file, const std::string& expected) {
  try {
    read_point_cloud(file);
    ADD_FAILURE() << "no error for " << file;
  } catch (const Error& error) {
    const std::string message = error.what();
    EXPECT_EQ(message.rfind(file + ": ", 0), 0u) << message;
    EXPECT_NE(message.find(expected), std::string::npos) << message;
  }
}

TEST_F(PointCloudIoTest, BadFilesFailWithAnErrorNamingTheFile) {
  expect_read_error(path("missing.pcd"), "no such file");
  expect_read_error(path("missing.ply"), "no such file");
  expect_read_error(write("scan.xyz", "0 0 0\n"), "unsupported scan extension '.xyz'");
  expect_read_error(write("nan.ply",
                          "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
                          "property float z\nend_header\n0 0 0\n1 inf 0\n"),
                    "vertex 1 has a NaN or infinite coordinate");
  expect_read_error(write("nan.pcd",
                          "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
                          "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n0 0 0\nnan 1 2\n"),
                    "point 1 has a NaN or infinite coordinate");
  expect_read_error(write("noxyz.pcd",
                          "VERSION 0.7\nFIELDS intensity\nSIZE 4\nTYPE F\nCOUNT 1\nWIDTH 1\nHEIGHT 1\n"
                          "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA ascii\n5\n"),
                    "not a point set");
  expect_read_error(
      write("nopoints.ply",
            "ply\nformat ascii 1.0\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n"),
      "not a point set");
  // PCL 1.13 itself crashes on these two.
  expect_read_error(write("garbage.pcd", "this is not a point cloud\n"), "not a PCD file");
  expect_read_error(write("zero.pcd", ""), "not a PCD file");
  expect_read_error(write("short.pcd",
                          "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
                          "POINTS 2\nDATA ascii\n1 2 3\n"),
                    "PCL could not read");
}

TEST_F(PointCloudIoTest, TruncatedBinaryFilesFail) {
  const model::PointCloud cloud = scan_like_cloud(100);
  write_point_cloud_pcd(path("full.pcd"), cloud);
  write_point_cloud_ply(path("full.ply"), cloud);
  const std::string pcd = read_file(path("full.pcd"));
  const std::string ply = read_file(path("full.ply"));
  expect_read_error(write("cut.pcd", pcd.substr(0, pcd.size() - 100)), "PCL could not read");
  expect_read_error(write("cut.ply", ply.substr(0, ply.size() - 100)), "truncated PLY body");
}

TEST_F(PointCloudIoTest, InvalidCloudIsNotWritten) {
  model::PointCloud cloud = scan_like_cloud();
  cloud.points(3, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(write_point_cloud_ply(path("bad.ply"), cloud), Error);
  EXPECT_THROW(write_point_cloud_pcd(path("bad.pcd"), cloud), Error);
  EXPECT_TRUE(fs::is_empty(directory_));
}

TEST_F(PointCloudIoTest, WritersRefuseWhatTheyCannotWriteAndWriteNothing) {
  model::PointCloud cloud = scan_like_cloud();
  try {
    write_point_cloud(path("scan.obj"), cloud);
    FAIL() << "expected an error";
  } catch (const Error& error) {
    EXPECT_EQ(std::string(error.what()),
              path("scan.obj") + ": unsupported point cloud output extension '.obj' (expected .ply or .pcd)");
  }
  EXPECT_THROW(check_point_cloud_extension(path("scan.off")), Error);
  EXPECT_NO_THROW(check_point_cloud_extension(path("scan.PCD")));
  cloud.points(3, 0) = -1e300;
  for (const char* name : {"big.ply", "big.pcd"}) {
    SCOPED_TRACE(name);
    try {
      write_point_cloud(path(name), cloud);
      FAIL() << "expected an error";
    } catch (const Error& error) {
      EXPECT_EQ(std::string(error.what()),
                path(name) + ": point 3 has a coordinate that is not a finite 32-bit float (-1e+300)");
    }
  }
  EXPECT_TRUE(fs::is_empty(directory_));
}

}  // namespace
}  // namespace varen::cleaning
