// Our own PLY reader. OpenMesh's falls short for this toolkit: it builds a half-edge mesh, so
// non-manifold faces of scanner exports are dropped; its custom-property support is ascii only,
// so the named per-vertex scalars we write in binary would be lost; and it reports failure as a
// bool with text on std::cerr, where we need one error naming the file and what is wrong (a
// truncated body, a missing x/y/z, a count that does not fit the file).

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <sstream>
#include <vector>

#include "mesh_readers.h"
#include "varen/model/error.h"

namespace varen::model::detail {
namespace {

enum class PlyType { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };
enum class PlyFormat { Ascii, BinaryLittleEndian, BinaryBigEndian };

int type_size(PlyType type) {
  switch (type) {
    case PlyType::Int8:
    case PlyType::UInt8:
      return 1;
    case PlyType::Int16:
    case PlyType::UInt16:
      return 2;
    case PlyType::Int32:
    case PlyType::UInt32:
    case PlyType::Float32:
      return 4;
    case PlyType::Float64:
      break;
  }
  return 8;
}

bool is_integer(PlyType type) { return type != PlyType::Float32 && type != PlyType::Float64; }

bool parse_type(const std::string& name, PlyType& type) {
  static const std::pair<const char*, PlyType> names[] = {
      {"char", PlyType::Int8},      {"int8", PlyType::Int8},       {"uchar", PlyType::UInt8},
      {"uint8", PlyType::UInt8},    {"short", PlyType::Int16},     {"int16", PlyType::Int16},
      {"ushort", PlyType::UInt16},  {"uint16", PlyType::UInt16},   {"int", PlyType::Int32},
      {"int32", PlyType::Int32},    {"uint", PlyType::UInt32},     {"uint32", PlyType::UInt32},
      {"float", PlyType::Float32},  {"float32", PlyType::Float32}, {"double", PlyType::Float64},
      {"float64", PlyType::Float64}};
  for (const auto& [text, value] : names)
    if (name == text) {
      type = value;
      return true;
    }
  return false;
}

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::Float32;  // Item type for a list.
  bool is_list = false;
  PlyType count_type = PlyType::UInt8;
};

struct PlyElement {
  std::string name;
  std::int64_t count = 0;
  std::vector<PlyProperty> properties;
};

struct PlyHeader {
  PlyFormat format = PlyFormat::Ascii;
  std::vector<PlyElement> elements;
  size_t body_offset = 0;
};

PlyHeader parse_header(const std::string& bytes, const std::string& path) {
  if (bytes.compare(0, 3, "ply") != 0 || bytes.size() < 4 || (bytes[3] != '\n' && bytes[3] != '\r'))
    throw file_error(path, "not a PLY file (does not start with 'ply')");
  const size_t end = bytes.find("end_header");
  if (end == std::string::npos) throw file_error(path, "PLY header has no 'end_header' line");
  size_t body = bytes.find('\n', end);
  body = body == std::string::npos ? bytes.size() : body + 1;

  PlyHeader header;
  bool have_format = false;
  std::istringstream lines(bytes.substr(0, end));
  std::string line;
  std::getline(lines, line);  // "ply"
  int line_number = 1;
  while (std::getline(lines, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::string keyword;
    if (!(words >> keyword) || keyword == "comment" || keyword == "obj_info") continue;
    const std::string where = "PLY header line " + std::to_string(line_number) + " '" + line + "'";
    if (keyword == "format") {
      std::string format, version;
      words >> format >> version;
      if (format == "ascii")
        header.format = PlyFormat::Ascii;
      else if (format == "binary_little_endian")
        header.format = PlyFormat::BinaryLittleEndian;
      else if (format == "binary_big_endian")
        header.format = PlyFormat::BinaryBigEndian;
      else
        throw file_error(path, where + ": unknown format (expected ascii, binary_little_endian or binary_big_endian)");
      have_format = true;
    } else if (keyword == "element") {
      PlyElement element;
      if (!(words >> element.name >> element.count) || element.count < 0)
        throw file_error(path, where + ": expected 'element <name> <count>'");
      header.elements.push_back(element);
    } else if (keyword == "property") {
      if (header.elements.empty()) throw file_error(path, where + ": property before any element");
      PlyProperty property;
      std::string type;
      words >> type;
      if (type == "list") {
        std::string count_type, item_type;
        words >> count_type >> item_type >> property.name;
        property.is_list = true;
        if (!parse_type(count_type, property.count_type) || !is_integer(property.count_type) ||
            !parse_type(item_type, property.type) || property.name.empty())
          throw file_error(path, where + ": expected 'property list <integer type> <type> <name>'");
      } else {
        words >> property.name;
        if (!parse_type(type, property.type) || property.name.empty())
          throw file_error(path,
                           where + ": expected 'property <type> <name>' with a PLY type (uchar, int, float, ...)");
      }
      header.elements.back().properties.push_back(property);
    } else {
      throw file_error(path, where + ": unknown keyword '" + keyword + "'");
    }
  }
  if (!have_format) throw file_error(path, "PLY header has no 'format' line");
  header.body_offset = body;
  return header;
}

// Reads the body value by value, in either encoding, with one truncation message.
class BodyReader {
 public:
  BodyReader(const std::string& bytes, size_t offset, PlyFormat format, const std::string& path)
      : bytes_(bytes), position_(offset), format_(format), path_(path) {}

  void start(const PlyElement& element, std::int64_t item) {
    element_ = &element;
    item_ = item;
  }

  double read(PlyType type) { return format_ == PlyFormat::Ascii ? read_ascii() : read_binary(type); }

  // The length of a list: a whole number no larger than the bytes left (every item takes one).
  std::int64_t read_count(PlyType type) {
    const double count = read(type);
    if (!(count >= 0.0 && count <= static_cast<double>(remaining())) || count != std::floor(count))
      throw file_error(path_, "PLY element '" + element_->name + "' item " + std::to_string(item_) + ": list length " +
                                  std::to_string(count) + " is not a count that fits the file");
    return static_cast<std::int64_t>(count);
  }

  size_t remaining() const { return bytes_.size() - std::min(position_, bytes_.size()); }

 private:
  [[noreturn]] void truncated() const {
    throw file_error(path_, "truncated PLY body: element '" + element_->name + "' ends after " + std::to_string(item_) +
                                " of " + std::to_string(element_->count) + " items");
  }

  double read_ascii() {
    const char* end = bytes_.data() + bytes_.size();
    const char* at = bytes_.data() + position_;
    while (at < end && std::isspace(static_cast<unsigned char>(*at))) ++at;
    if (at == end) truncated();
    double value = 0.0;
    auto [next, error] = std::from_chars(at, end, value);
    if (error != std::errc()) {
      const char* word_end = at;
      while (word_end < end && !std::isspace(static_cast<unsigned char>(*word_end))) ++word_end;
      const std::string word(at, std::min<size_t>(word_end - at, 40));
      throw file_error(path_, "PLY element '" + element_->name + "' item " + std::to_string(item_) + ": '" + word +
                                  (error == std::errc::result_out_of_range ? "' is out of the range of double"
                                                                           : "' is not a number"));
    }
    position_ = static_cast<size_t>(next - bytes_.data());
    return value;
  }

  double read_binary(PlyType type) {
    const int size = type_size(type);
    if (remaining() < static_cast<size_t>(size)) truncated();
    unsigned char raw[8];
    std::memcpy(raw, bytes_.data() + position_, size);
    position_ += size;
    const bool host_little = __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__;
    if ((format_ == PlyFormat::BinaryLittleEndian) != host_little) std::reverse(raw, raw + size);
    switch (type) {
      case PlyType::Int8:
        return static_cast<double>(static_cast<std::int8_t>(raw[0]));
      case PlyType::UInt8:
        return static_cast<double>(raw[0]);
      case PlyType::Int16:
        return as<std::int16_t>(raw);
      case PlyType::UInt16:
        return as<std::uint16_t>(raw);
      case PlyType::Int32:
        return as<std::int32_t>(raw);
      case PlyType::UInt32:
        return as<std::uint32_t>(raw);
      case PlyType::Float32:
        return as<float>(raw);
      case PlyType::Float64:
        break;
    }
    return as<double>(raw);
  }

  template <typename T>
  static double as(const unsigned char* raw) {
    T value;
    std::memcpy(&value, raw, sizeof(T));
    return static_cast<double>(value);
  }

  const std::string& bytes_;
  size_t position_;
  PlyFormat format_;
  const std::string& path_;
  const PlyElement* element_ = nullptr;
  std::int64_t item_ = 0;
};

// What each vertex property feeds.
enum class Role { X, Y, Z, NX, NY, NZ, Red, Green, Blue, Property, Skip };

Role vertex_role(const PlyProperty& property) {
  if (property.is_list) return Role::Skip;
  static const std::pair<const char*, Role> roles[] = {{"x", Role::X},
                                                       {"y", Role::Y},
                                                       {"z", Role::Z},
                                                       {"nx", Role::NX},
                                                       {"ny", Role::NY},
                                                       {"nz", Role::NZ},
                                                       {"red", Role::Red},
                                                       {"green", Role::Green},
                                                       {"blue", Role::Blue},
                                                       {"r", Role::Red},
                                                       {"g", Role::Green},
                                                       {"b", Role::Blue},
                                                       {"diffuse_red", Role::Red},
                                                       {"diffuse_green", Role::Green},
                                                       {"diffuse_blue", Role::Blue},
                                                       {"alpha", Role::Skip},
                                                       {"a", Role::Skip}};
  for (const auto& [name, role] : roles)
    if (property.name == name) return role;
  return Role::Property;
}

unsigned char color_value(double value, PlyType type) {
  // Float colours are 0..1 by convention (MeshLab, Open3D), integer colours 0..255.
  const double scaled = is_integer(type) ? value : value * 255.0;
  if (!(scaled >= 0.0)) return 0;  // Negative or NaN.
  return static_cast<unsigned char>(std::lround(std::clamp(scaled, 0.0, 255.0)));
}

void read_vertices(const PlyElement& element, BodyReader& body, TriangleMesh& mesh, const std::string& path) {
  std::vector<Role> roles;
  int positions = 0, normals = 0, colors = 0;
  for (const auto& property : element.properties) {
    roles.push_back(vertex_role(property));
    const Role role = roles.back();
    positions += role == Role::X || role == Role::Y || role == Role::Z;
    normals += role == Role::NX || role == Role::NY || role == Role::NZ;
    colors += role == Role::Red || role == Role::Green || role == Role::Blue;
  }
  if (positions != 3) throw file_error(path, "PLY element 'vertex' has no x, y, z properties: not a point set");
  const Eigen::Index n = element.count;
  mesh.vertices.resize(n, 3);
  if (normals == 3) mesh.normals.resize(n, 3);
  if (colors == 3) mesh.colors.resize(n, 3);
  std::vector<Eigen::VectorXd*> targets(roles.size(), nullptr);
  for (size_t p = 0; p < roles.size(); ++p)
    if (roles[p] == Role::Property) {
      targets[p] = &mesh.vertex_properties[element.properties[p].name];
      targets[p]->resize(n);
    }

  for (Eigen::Index v = 0; v < n; ++v) {
    body.start(element, v);
    for (size_t p = 0; p < roles.size(); ++p) {
      const PlyProperty& property = element.properties[p];
      if (property.is_list) {
        const auto items = body.read_count(property.count_type);
        for (std::int64_t i = 0; i < items; ++i) body.read(property.type);
        continue;
      }
      const double value = body.read(property.type);
      switch (roles[p]) {
        case Role::X:
          mesh.vertices(v, 0) = value;
          break;
        case Role::Y:
          mesh.vertices(v, 1) = value;
          break;
        case Role::Z:
          mesh.vertices(v, 2) = value;
          break;
        case Role::NX:
          if (normals == 3) mesh.normals(v, 0) = value;
          break;
        case Role::NY:
          if (normals == 3) mesh.normals(v, 1) = value;
          break;
        case Role::NZ:
          if (normals == 3) mesh.normals(v, 2) = value;
          break;
        case Role::Red:
          if (colors == 3) mesh.colors(v, 0) = color_value(value, property.type);
          break;
        case Role::Green:
          if (colors == 3) mesh.colors(v, 1) = color_value(value, property.type);
          break;
        case Role::Blue:
          if (colors == 3) mesh.colors(v, 2) = color_value(value, property.type);
          break;
        case Role::Property:
          (*targets[p])[v] = value;
          break;
        case Role::Skip:
          break;
      }
    }
  }
}

void read_faces(const PlyElement& element, BodyReader& body, TriangleMesh& mesh, const std::string& path) {
  int list = -1;
  for (size_t p = 0; p < element.properties.size(); ++p)
    if (element.properties[p].is_list &&
        (element.properties[p].name == "vertex_indices" || element.properties[p].name == "vertex_index"))
      list = static_cast<int>(p);
  if (list < 0) throw file_error(path, "PLY element 'face' has no 'vertex_indices' list property");

  std::vector<Eigen::Vector3i> triangles;
  triangles.reserve(static_cast<size_t>(element.count));
  std::vector<int> corners;
  for (std::int64_t f = 0; f < element.count; ++f) {
    body.start(element, f);
    for (size_t p = 0; p < element.properties.size(); ++p) {
      const PlyProperty& property = element.properties[p];
      if (!property.is_list) {
        body.read(property.type);
        continue;
      }
      const std::int64_t count = body.read_count(property.count_type);
      if (static_cast<int>(p) == list && count < 3)
        throw file_error(
            path, "PLY face " + std::to_string(f) + " has " + std::to_string(count) + " corners (expected at least 3)");
      corners.clear();
      for (std::int64_t i = 0; i < count; ++i) {
        const double index = body.read(property.type);
        // Converting a double outside int's range is undefined behaviour: reject it here (an
        // in-range but wrong index is reported by validate_mesh).
        if (!(index >= 0.0 && index <= std::numeric_limits<int>::max()))
          throw file_error(path, "PLY face " + std::to_string(f) + " has vertex index " + std::to_string(index) +
                                     " (expected 0..V-1)");
        corners.push_back(static_cast<int>(index));
      }
      if (static_cast<int>(p) == list)
        for (size_t c = 2; c < corners.size(); ++c) triangles.emplace_back(corners[0], corners[c - 1], corners[c]);
    }
  }
  mesh.faces.resize(static_cast<Eigen::Index>(triangles.size()), 3);
  for (size_t t = 0; t < triangles.size(); ++t) mesh.faces.row(static_cast<Eigen::Index>(t)) = triangles[t].transpose();
}

}  // namespace

TriangleMesh parse_ply(const std::string& bytes, const std::string& path) {
  const PlyHeader header = parse_header(bytes, path);
  BodyReader body(bytes, header.body_offset, header.format, path);
  TriangleMesh mesh;
  bool have_vertices = false;
  for (const PlyElement& element : header.elements) {
    // Every item takes at least one byte (binary) or two characters (ascii), so a count beyond
    // that is a corrupt header; checking it first avoids allocating for an absurd count.
    const size_t min_item_bytes =
        std::max<size_t>(1, element.properties.size()) * (header.format == PlyFormat::Ascii ? 2 : 1);
    if (element.count > 0 && static_cast<size_t>(element.count) > body.remaining() / min_item_bytes + 1) {
      body.start(element, 0);
      throw file_error(path, "truncated PLY body: header declares " + std::to_string(element.count) + " '" +
                                 element.name + "' items but only " + std::to_string(body.remaining()) +
                                 " bytes follow");
    }
    if (element.name == "vertex") {
      read_vertices(element, body, mesh, path);
      have_vertices = true;
    } else if (element.name == "face") {
      read_faces(element, body, mesh, path);
    } else {
      for (std::int64_t i = 0; i < element.count; ++i) {
        body.start(element, i);
        for (const auto& property : element.properties) {
          const auto items = property.is_list ? body.read_count(property.count_type) : 1;
          for (std::int64_t k = 0; k < items; ++k) body.read(property.type);
        }
      }
    }
  }
  if (!have_vertices) throw file_error(path, "PLY file has no 'vertex' element: not a point set");
  return mesh;
}

}  // namespace varen::model::detail
