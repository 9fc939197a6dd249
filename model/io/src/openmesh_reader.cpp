// OBJ and OFF through OpenMesh's readers. They parse the formats' many variants (OBJ v/vt/vn
// corners and negative indices, OFF/COFF/NOFF headers, binary OFF); we give them an importer
// that records plain arrays instead of a half-edge mesh, so every face of the file is kept,
// non-manifold ones included, and vertex order stays the file's.

#include <OpenMesh/Core/IO/IOManager.hh>
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/IO/importer/BaseImporter.hh>
#include <OpenMesh/Core/System/omstream.hh>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <mutex>
#include <vector>

#include "mesh_readers.h"
#include "varen/model/error.h"

namespace varen::model::detail {
namespace {

using OpenMesh::EdgeHandle;
using OpenMesh::FaceHandle;
using OpenMesh::HalfedgeHandle;
using OpenMesh::VertexHandle;
using OpenMesh::Attributes::StatusInfo;

class ArrayImporter : public OpenMesh::IO::BaseImporter {
 public:
  VertexHandle add_vertex(const OpenMesh::Vec3f& point) override { return add_vertex(OpenMesh::Vec3d(point)); }
  VertexHandle add_vertex(const OpenMesh::Vec3d& point) override {
    points.emplace_back(point[0], point[1], point[2]);
    normals.emplace_back(Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN()));
    colors.emplace_back(Eigen::Matrix<unsigned char, 3, 1>::Zero());
    return VertexHandle(static_cast<int>(points.size()) - 1);
  }
  VertexHandle add_vertex() override { return add_vertex(OpenMesh::Vec3d(0, 0, 0)); }
  FaceHandle add_face(const VHandles& corners) override {
    if (corners.size() < 3) return FaceHandle();
    for (size_t c = 2; c < corners.size(); ++c)
      triangles.emplace_back(corners[0].idx(), corners[c - 1].idx(), corners[c].idx());
    return FaceHandle(faces_added++);
  }
  void set_point(VertexHandle v, const OpenMesh::Vec3f& point) override {
    if (valid(v)) points[v.idx()] = Eigen::Vector3d(point[0], point[1], point[2]);
  }
  void set_normal(VertexHandle v, const OpenMesh::Vec3f& normal) override { set_normal(v, OpenMesh::Vec3d(normal)); }
  void set_normal(VertexHandle v, const OpenMesh::Vec3d& normal) override {
    if (!valid(v)) return;
    normals[v.idx()] = Eigen::Vector3d(normal[0], normal[1], normal[2]);
    any_normal = true;
  }
  void set_color(VertexHandle v, const OpenMesh::Vec3uc& color) override {
    if (!valid(v)) return;
    colors[v.idx()] << color[0], color[1], color[2];
    any_color = true;
  }
  void set_color(VertexHandle v, const OpenMesh::Vec4uc& color) override {
    set_color(v, OpenMesh::Vec3uc(color[0], color[1], color[2]));
  }
  void set_color(VertexHandle v, const OpenMesh::Vec3f& color) override {
    set_color(v, OpenMesh::Vec3uc(to_byte(color[0]), to_byte(color[1]), to_byte(color[2])));
  }
  void set_color(VertexHandle v, const OpenMesh::Vec4f& color) override {
    set_color(v, OpenMesh::Vec3f(color[0], color[1], color[2]));
  }

  // Edges, half-edges, face attributes, texture coordinates and status flags are not part of a
  // TriangleMesh: accept and drop them.
  HalfedgeHandle add_edge(VertexHandle, VertexHandle) override { return HalfedgeHandle(); }
  FaceHandle add_face(HalfedgeHandle) override { return FaceHandle(); }
  void add_face_texcoords(FaceHandle, VertexHandle, const std::vector<OpenMesh::Vec2f>&) override {}
  void add_face_texcoords(FaceHandle, VertexHandle, const std::vector<OpenMesh::Vec3f>&) override {}
  void set_face_texindex(FaceHandle, int) override {}
  void set_halfedge(VertexHandle, HalfedgeHandle) override {}
  void set_texcoord(VertexHandle, const OpenMesh::Vec2f&) override {}
  void set_status(VertexHandle, const StatusInfo&) override {}
  void set_next(HalfedgeHandle, HalfedgeHandle) override {}
  void set_face(HalfedgeHandle, FaceHandle) override {}
  void request_face_texcoords2D() override {}
  void set_texcoord(HalfedgeHandle, const OpenMesh::Vec2f&) override {}
  void set_texcoord(VertexHandle, const OpenMesh::Vec3f&) override {}
  void set_texcoord(HalfedgeHandle, const OpenMesh::Vec3f&) override {}
  void set_status(HalfedgeHandle, const StatusInfo&) override {}
  void set_color(EdgeHandle, const OpenMesh::Vec3uc&) override {}
  void set_color(EdgeHandle, const OpenMesh::Vec4uc&) override {}
  void set_color(EdgeHandle, const OpenMesh::Vec3f&) override {}
  void set_color(EdgeHandle, const OpenMesh::Vec4f&) override {}
  void set_status(EdgeHandle, const StatusInfo&) override {}
  void set_normal(FaceHandle, const OpenMesh::Vec3f&) override {}
  void set_normal(FaceHandle, const OpenMesh::Vec3d&) override {}
  void set_color(FaceHandle, const OpenMesh::Vec3uc&) override {}
  void set_color(FaceHandle, const OpenMesh::Vec4uc&) override {}
  void set_color(FaceHandle, const OpenMesh::Vec3f&) override {}
  void set_color(FaceHandle, const OpenMesh::Vec4f&) override {}
  void set_status(FaceHandle, const StatusInfo&) override {}
  void add_texture_information(int, std::string) override {}
  bool is_triangle_mesh() const override { return false; }
  size_t n_vertices() const override { return points.size(); }
  size_t n_faces() const override { return static_cast<size_t>(faces_added); }
  size_t n_edges() const override { return 0; }

  std::vector<Eigen::Vector3d> points, normals;
  std::vector<Eigen::Matrix<unsigned char, 3, 1>> colors;
  std::vector<Eigen::Vector3i> triangles;
  bool any_normal = false, any_color = false;

 private:
  bool valid(VertexHandle v) const { return v.idx() >= 0 && static_cast<size_t>(v.idx()) < points.size(); }
  static unsigned char to_byte(float value) {
    return static_cast<unsigned char>(std::lround(std::clamp(value, 0.0f, 1.0f) * 255.0f));
  }
  int faces_added = 0;
};

// The vertex and face counts an ascii OFF header declares, or false when the header is not one
// we can read (binary OFF, nOFF): OpenMesh's OFF reader does not notice a file that ends early,
// so the counts it delivered are compared with these.
bool declared_off_counts(const std::string& path, long long& vertices, long long& faces) {
  std::ifstream in(path);
  std::string token;
  std::vector<std::string> tokens;
  while (tokens.size() < 4 && in >> token) {
    if (token[0] == '#') {
      std::getline(in, token);
      continue;
    }
    tokens.push_back(token);
  }
  if (tokens.size() < 4 || tokens[0].size() < 3 || tokens[0].compare(tokens[0].size() - 3, 3, "OFF") != 0 ||
      tokens[0].find('n') != std::string::npos || tokens[1] == "BINARY")
    return false;
  try {
    vertices = std::stoll(tokens[1]);
    faces = std::stoll(tokens[2]);
  } catch (const std::exception&) {
    return false;
  }
  return true;
}

}  // namespace

TriangleMesh read_mesh_openmesh(const std::string& path) {
  ArrayImporter importer;
  OpenMesh::IO::Options options = OpenMesh::IO::Options::VertexNormal | OpenMesh::IO::Options::VertexColor;
  {
    // OpenMesh's readers are process-wide singletons that keep per-file state, and they write
    // diagnostics to their own log streams; we report failures ourselves, one line per file.
    static std::mutex openmesh_readers;
    std::lock_guard<std::mutex> lock(openmesh_readers);
    struct SilencedLogs {
      SilencedLogs() { omerr().disable(), omlog().disable(); }
      ~SilencedLogs() { omerr().enable(), omlog().enable(); }
    } silenced;
    const bool ok = OpenMesh::IO::IOManager().read(path, importer, options);
    if (!ok) throw file_error(path, "OpenMesh could not parse the file as " + path.substr(path.find_last_of('.') + 1));
  }
  long long declared_vertices = 0, declared_faces = 0;
  const bool is_off = path.size() >= 4 &&
                      (path.compare(path.size() - 4, 4, ".off") == 0 || path.compare(path.size() - 4, 4, ".OFF") == 0);
  if (is_off && declared_off_counts(path, declared_vertices, declared_faces) &&
      (declared_vertices != static_cast<long long>(importer.n_vertices()) ||
       declared_faces != static_cast<long long>(importer.n_faces())))
    throw file_error(path, "truncated OFF: the header declares " + std::to_string(declared_vertices) +
                               " vertices and " + std::to_string(declared_faces) + " faces, the file holds " +
                               std::to_string(importer.n_vertices()) + " and " + std::to_string(importer.n_faces()));
  TriangleMesh mesh;
  const auto V = static_cast<Eigen::Index>(importer.points.size());
  mesh.vertices.resize(V, 3);
  for (Eigen::Index v = 0; v < V; ++v) mesh.vertices.row(v) = importer.points[v].transpose();
  if (importer.any_normal) {
    mesh.normals.resize(V, 3);
    for (Eigen::Index v = 0; v < V; ++v) mesh.normals.row(v) = importer.normals[v].transpose();
    if (!mesh.normals.allFinite()) throw file_error(path, "normals are given for some vertices only");
  }
  if (importer.any_color) {
    mesh.colors.resize(V, 3);
    for (Eigen::Index v = 0; v < V; ++v) mesh.colors.row(v) = importer.colors[v].transpose();
  }
  mesh.faces.resize(static_cast<Eigen::Index>(importer.triangles.size()), 3);
  for (size_t t = 0; t < importer.triangles.size(); ++t)
    mesh.faces.row(static_cast<Eigen::Index>(t)) = importer.triangles[t].transpose();
  return mesh;
}

}  // namespace varen::model::detail
