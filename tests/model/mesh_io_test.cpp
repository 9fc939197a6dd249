#include "varen/model/io/mesh_io.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "varen/model/error.h"
#include "varen/model/io/atomic_file.h"

namespace varen::model {
namespace {

namespace fs = std::filesystem;

class MeshIoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    directory_ = fs::temp_directory_path() /
                 ("varen_mesh_io_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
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

// A tetrahedron with values that are exact in float, so every round trip is exact.
TriangleMesh tetrahedron() {
  TriangleMesh mesh;
  mesh.vertices.resize(4, 3);
  mesh.vertices << 0, 0, 0, 1.5, 0, 0, 0, 0.25, 0, 0, 0, -2.125;
  mesh.faces.resize(4, 3);
  mesh.faces << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
  return mesh;
}

TriangleMesh decorated_tetrahedron() {
  TriangleMesh mesh = tetrahedron();
  mesh.normals.resize(4, 3);
  mesh.normals << 0, 0, 1, 1, 0, 0, 0, 1, 0, -0.5, 0.5, 0.5;
  mesh.colors.resize(4, 3);
  mesh.colors << 255, 0, 0, 0, 255, 0, 0, 0, 255, 10, 20, 30;
  mesh.vertex_properties["displacement"] = Eigen::Vector4d(0.5, -0.25, 0.0, 1e-3 * 0.5);
  mesh.vertex_properties["confidence"] = Eigen::Vector4d(1, 0.75, 0.5, 0.125);
  return mesh;
}

void expect_same(const TriangleMesh& actual, const TriangleMesh& expected, double tolerance = 0.0) {
  ASSERT_EQ(actual.num_vertices(), expected.num_vertices());
  EXPECT_LE((actual.vertices - expected.vertices).cwiseAbs().maxCoeff(), tolerance);
  EXPECT_EQ(actual.faces, expected.faces);
  ASSERT_EQ(actual.has_normals(), expected.has_normals());
  if (expected.has_normals()) {
    EXPECT_LE((actual.normals - expected.normals).cwiseAbs().maxCoeff(), tolerance);
  }
  ASSERT_EQ(actual.has_colors(), expected.has_colors());
  if (expected.has_colors()) {
    EXPECT_EQ(actual.colors, expected.colors);
  }
  ASSERT_EQ(actual.vertex_properties.size(), expected.vertex_properties.size());
  for (const auto& [name, values] : expected.vertex_properties) {
    ASSERT_TRUE(actual.vertex_properties.count(name)) << name;
    // Properties are stored as float: exact for these values, 6e-8 relative in general.
    EXPECT_LE((actual.vertex_properties.at(name) - values).cwiseAbs().maxCoeff(), 1e-7 * values.cwiseAbs().maxCoeff())
        << name;
  }
}

TEST_F(MeshIoTest, BinaryPlyRoundTripsEveryAttribute) {
  const TriangleMesh mesh = decorated_tetrahedron();
  write_mesh_ply(path("m.ply"), mesh, true);
  expect_same(read_mesh(path("m.ply")), mesh);
}

TEST_F(MeshIoTest, AsciiPlyRoundTripsEveryAttribute) {
  const TriangleMesh mesh = decorated_tetrahedron();
  write_mesh_ply(path("m.ply"), mesh, false);
  EXPECT_NE(read_file(path("m.ply")).find("format ascii 1.0"), std::string::npos);
  expect_same(read_mesh(path("m.ply")), mesh);
}

TEST_F(MeshIoTest, PlainMeshRoundTripsWithoutOptionalAttributes) {
  const TriangleMesh mesh = tetrahedron();
  for (bool binary : {true, false}) {
    write_mesh_ply(path("m.ply"), mesh, binary);
    const TriangleMesh read = read_mesh(path("m.ply"));
    expect_same(read, mesh);
    EXPECT_FALSE(read.has_normals());
    EXPECT_FALSE(read.has_colors());
  }
}

TEST_F(MeshIoTest, PointSetWithoutFacesRoundTrips) {
  TriangleMesh points = decorated_tetrahedron();
  points.faces.resize(0, 3);
  write_mesh_ply(path("p.ply"), points);
  expect_same(read_mesh(path("p.ply")), points);
}

TEST_F(MeshIoTest, ArbitraryCoordinatesRoundTripAtFloatPrecision) {
  TriangleMesh mesh = tetrahedron();
  mesh.vertices = Eigen::MatrixX3d::Random(4, 3) * 1.7;
  for (bool binary : {true, false}) {
    write_mesh_ply(path("m.ply"), mesh, binary);
    // Float32 storage: half a unit in the last place of numbers below 2 is below 1.2e-7.
    expect_same(read_mesh(path("m.ply")), mesh, 1.2e-7);
  }
}

TEST_F(MeshIoTest, BinaryOutputIsDeterministic) {
  write_mesh_ply(path("a.ply"), decorated_tetrahedron());
  write_mesh_ply(path("b.ply"), decorated_tetrahedron());
  EXPECT_EQ(read_file(path("a.ply")), read_file(path("b.ply")));
}

TEST_F(MeshIoTest, PlyQuadsBecomeTriangleFansAndOtherElementsAreSkipped) {
  const std::string file =
      write("quad.ply",
            "ply\nformat ascii 1.0\ncomment by hand\nelement vertex 4\nproperty double x\nproperty double y\n"
            "property double z\nproperty float red\nproperty float green\nproperty float blue\n"
            "element face 1\nproperty uchar intensity\nproperty list uchar int vertex_index\n"
            "element edge 1\nproperty int vertex1\nproperty int vertex2\nend_header\n"
            "0 0 0 1 0 0\n1 0 0 0 1 0\n1 1 0 0 0 1\n0 1 0 0.5 0.5 0.5\n7 4 0 1 2 3\n0 1\n");
  const TriangleMesh mesh = read_mesh(file);
  ASSERT_EQ(mesh.num_faces(), 2);
  EXPECT_EQ(mesh.faces.row(0), Eigen::RowVector3i(0, 1, 2));
  EXPECT_EQ(mesh.faces.row(1), Eigen::RowVector3i(0, 2, 3));
  ASSERT_TRUE(mesh.has_colors());
  EXPECT_EQ(mesh.colors.row(0).cast<int>(), Eigen::RowVector3i(255, 0, 0));
  EXPECT_EQ(mesh.colors.row(3).cast<int>(), Eigen::RowVector3i(128, 128, 128));
  EXPECT_TRUE(mesh.vertex_properties.empty());
}

TEST_F(MeshIoTest, BigEndianPlyReads) {
  std::string bytes =
      "ply\nformat binary_big_endian 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float "
      "z\nend_header\n";
  for (float value : {1.0f, -2.0f, 0.5f}) {
    unsigned char raw[4];
    std::memcpy(raw, &value, 4);
    for (int i = 3; i >= 0; --i) bytes += static_cast<char>(raw[i]);
  }
  const TriangleMesh mesh = read_mesh(write("be.ply", bytes));
  EXPECT_EQ(mesh.vertices.row(0), Eigen::RowVector3d(1.0, -2.0, 0.5));
}

TEST_F(MeshIoTest, ObjWrittenByHandReads) {
  const std::string file = write("hand.obj",
                                 "# a unit square as one quad and a triangle, with normals\n"
                                 "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 0.5 1\n"
                                 "vn 0 0 1\n"
                                 "f 1//1 2//1 3//1 4//1\nf 1//1 2//1 5//1\n");
  const TriangleMesh mesh = read_mesh(file);
  ASSERT_EQ(mesh.num_vertices(), 5);
  EXPECT_EQ(mesh.vertices.row(4), Eigen::RowVector3d(0.5, 0.5, 1.0));
  ASSERT_EQ(mesh.num_faces(), 3);
  EXPECT_EQ(mesh.faces.row(0), Eigen::RowVector3i(0, 1, 2));
  EXPECT_EQ(mesh.faces.row(1), Eigen::RowVector3i(0, 2, 3));
  EXPECT_EQ(mesh.faces.row(2), Eigen::RowVector3i(0, 1, 4));
  ASSERT_TRUE(mesh.has_normals());
  for (int v = 0; v < 5; ++v) EXPECT_EQ(mesh.normals.row(v), Eigen::RowVector3d(0, 0, 1)) << v;
}

TEST_F(MeshIoTest, ObjKeepsNonManifoldFaces) {
  // Three triangles on one edge: a half-edge mesh would drop the third; scans have such faces.
  const std::string file =
      write("fin.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n");
  EXPECT_EQ(read_mesh(file).num_faces(), 3);
}

TEST_F(MeshIoTest, OffWrittenByHandReadsWithColours) {
  const std::string file =
      write("hand.off",
            "COFF\n4 2 0\n0 0 0 255 0 0 255\n2 0 0 0 255 0 255\n2 2 0 0 0 255 255\n0 2 0 9 9 9 255\n"
            "3 0 1 2\n3 0 2 3\n");
  const TriangleMesh mesh = read_mesh(file);
  ASSERT_EQ(mesh.num_vertices(), 4);
  EXPECT_EQ(mesh.vertices.row(2), Eigen::RowVector3d(2, 2, 0));
  ASSERT_EQ(mesh.num_faces(), 2);
  EXPECT_EQ(mesh.faces.row(1), Eigen::RowVector3i(0, 2, 3));
  ASSERT_TRUE(mesh.has_colors());
  EXPECT_EQ(mesh.colors.row(1).cast<int>(), Eigen::RowVector3i(0, 255, 0));
}

TEST_F(MeshIoTest, MillimetreFilesConvertToMetres) {
  TriangleMesh mesh = tetrahedron();
  mesh.vertices *= 1000.0;  // Diagonal about 2700 "units": auto reads it as millimetres.
  write_mesh_ply(path("mm.ply"), mesh);
  EXPECT_NEAR(read_mesh(path("mm.ply"), Units::Millimetres).vertices(1, 0), 1.5, 1e-12);
  EXPECT_NEAR(read_mesh(path("mm.ply"), Units::Auto).vertices(1, 0), 1.5, 1e-12);
  EXPECT_NEAR(read_mesh(path("mm.ply"), Units::Metres).vertices(1, 0), 1500.0, 1e-9);
  write_mesh_ply(path("m.ply"), tetrahedron());
  EXPECT_NEAR(read_mesh(path("m.ply"), Units::Auto).vertices(1, 0), 1.5, 1e-12);
}

// Expects read_mesh(file) to throw a varen::Error whose message starts with the file name and
// contains `expected`.
void expect_read_error(const std::string& file, const std::string& expected) {
  try {
    read_mesh(file);
    ADD_FAILURE() << "no error for " << file;
  } catch (const Error& error) {
    const std::string message = error.what();
    EXPECT_EQ(message.rfind(file + ": ", 0), 0u) << message;
    EXPECT_NE(message.find(expected), std::string::npos) << message;
  }
}

TEST_F(MeshIoTest, BadInputFailsWithOneErrorNamingTheFile) {
  expect_read_error(path("missing.ply"), "no such file");
  expect_read_error(path("missing.obj"), "no such file");
  fs::create_directories(path("folder.ply"));
  expect_read_error(path("folder.ply"), "is not a regular file");
  expect_read_error(write("mesh.stl", "solid x\n"), "unsupported mesh extension '.stl'");
  expect_read_error(write("text.ply", "hello\n"), "not a PLY file");
  expect_read_error(write("noend.ply", "ply\nformat ascii 1.0\nelement vertex 1\n"), "end_header");
  expect_read_error(write("nox.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float u\nend_header\n1\n"),
                    "no x, y, z");
  expect_read_error(write("badtype.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty real x\nend_header\n"),
                    "property");
  expect_read_error(write("short.ply",
                          "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
                          "property float z\nend_header\n1 2 3\n4 5\n"),
                    "truncated");
  expect_read_error(write("word.ply",
                          "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                          "property float z\nend_header\n1 two 3\n"),
                    "'two' is not a number");
  expect_read_error(write("overflow.ply",
                          "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                          "property float z\nend_header\n1 1e400 3\n"),
                    "'1e400' is out of the range of double");
  expect_read_error(write("list.ply",
                          "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                          "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
                          "0 0 0\n1e30 0 0 0\n"),
                    "list length");
  expect_read_error(write("nan.ply",
                          "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                          "property float z\nend_header\n1 nan 3\n"),
                    "vertex 0 has a NaN");
  expect_read_error(write("index.ply",
                          "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                          "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
                          "0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n"),
                    "face 0 has vertex index 7");
  expect_read_error(write("negative.ply",
                          "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                          "property float z\nelement face 1\nproperty list uchar float vertex_indices\nend_header\n"
                          "0 0 0\n1 0 0\n0 1 0\n3 0 1 -1e30\n"),
                    "PLY face 0 has vertex index");
  expect_read_error(write("huge.ply",
                          "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\n"
                          "property float y\nproperty float z\nend_header\n"),
                    "truncated");
  expect_read_error(write("broken.off", "OFF\n3 1 0\n0 0 0\n"), "truncated OFF");
  expect_read_error(write("notoff.off", "hello\n"), "could not parse");
}

TEST_F(MeshIoTest, TruncatedBinaryBodyIsAnError) {
  write_mesh_ply(path("full.ply"), decorated_tetrahedron());
  const std::string bytes = read_file(path("full.ply"));
  expect_read_error(write("cut.ply", bytes.substr(0, bytes.size() - 5)),
                    "truncated PLY body: element 'face' ends after 3 of 4");
  // 35 bytes per vertex: the cut falls inside the second one.
  expect_read_error(write("cut2.ply", bytes.substr(0, bytes.find("end_header") + 11 + 60)),
                    "element 'vertex' ends after 1 of 4");
  expect_read_error(write("cut3.ply", bytes.substr(0, bytes.find("end_header") + 11 + 20)),
                    "header declares 4 'vertex' items");
}

TEST_F(MeshIoTest, InvalidMeshIsNotWritten) {
  TriangleMesh mesh = tetrahedron();
  mesh.faces(0, 0) = 9;
  EXPECT_THROW(write_mesh_ply(path("bad.ply"), mesh), Error);
  mesh = tetrahedron();
  mesh.vertex_properties["two words"] = Eigen::VectorXd::Zero(4);
  EXPECT_THROW(write_mesh_ply(path("bad.ply"), mesh), Error);
  mesh = tetrahedron();
  mesh.vertex_properties["short"] = Eigen::VectorXd::Zero(3);
  EXPECT_THROW(write_mesh_ply(path("bad.ply"), mesh), Error);
  EXPECT_FALSE(fs::exists(path("bad.ply")));
  EXPECT_TRUE(fs::is_empty(directory_));
}

TEST_F(MeshIoTest, WriteMeshFollowsTheExtension) {
  const TriangleMesh mesh = tetrahedron();
  for (const char* name : {"mesh.ply", "mesh.obj", "mesh.off", "MESH.OBJ"}) {
    SCOPED_TRACE(name);
    write_mesh(path(name), mesh);
    expect_same(read_mesh(path(name)), mesh);
  }
  EXPECT_EQ(read_file(path("mesh.ply")).rfind("ply\n", 0), 0u);
  EXPECT_EQ(read_file(path("mesh.obj")).rfind("# varen (units: metres)\nv ", 0), 0u);
  EXPECT_EQ(read_file(path("mesh.off")).rfind("OFF\n4 4 0\n", 0), 0u);
}

TEST_F(MeshIoTest, WriteMeshRefusesAnExtensionItCannotWrite) {
  for (const char* name : {"mesh.stl", "mesh", "mesh.pcd"}) {
    SCOPED_TRACE(name);
    try {
      write_mesh(path(name), tetrahedron());
      FAIL() << "expected an error";
    } catch (const Error& error) {
      EXPECT_EQ(std::string(error.what()).rfind(path(name) + ": unsupported mesh output extension", 0), 0u)
          << error.what();
    }
    EXPECT_THROW(check_mesh_extension(path(name)), Error);
  }
  EXPECT_NO_THROW(check_mesh_extension(path("mesh.Off")));
  EXPECT_TRUE(fs::is_empty(directory_));
}

// A double beyond the float range would be written as infinity, which read_mesh refuses.
TEST_F(MeshIoTest, WritersRefuseCoordinatesThatAreNotFiniteFloatsAndWriteNothing) {
  TriangleMesh mesh = tetrahedron();
  mesh.vertices(2, 1) = 1e200;
  for (const char* name : {"big.ply", "big.obj", "big.off"}) {
    SCOPED_TRACE(name);
    try {
      write_mesh(path(name), mesh);
      FAIL() << "expected an error";
    } catch (const Error& error) {
      EXPECT_EQ(std::string(error.what()),
                path(name) + ": vertex 2 has a coordinate that is not a finite 32-bit float (1e+200)");
    }
  }
  EXPECT_THROW(write_mesh_ply(path("big.ply"), mesh, false), Error);
  EXPECT_TRUE(fs::is_empty(directory_));
}

TEST_F(MeshIoTest, PlyHeaderNamesTheUnitsItIsWrittenIn) {
  const TriangleMesh mesh = tetrahedron();
  write_mesh_ply(path("m.ply"), mesh);
  write_mesh_ply(path("mm.ply"), mesh, true, Units::Millimetres);
  EXPECT_NE(read_file(path("m.ply")).find("comment varen (units: metres)\n"), std::string::npos);
  EXPECT_NE(read_file(path("mm.ply")).find("comment varen (units: millimetres)\n"), std::string::npos);
  EXPECT_LE((read_mesh(path("mm.ply"), Units::Metres).vertices - 1000.0 * mesh.vertices).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_THROW(write_mesh_ply(path("auto.ply"), mesh, true, Units::Auto), Error);
  EXPECT_FALSE(fs::exists(path("auto.ply")));
}

}  // namespace
}  // namespace varen::model
