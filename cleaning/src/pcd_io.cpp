#include "pcd_io.h"

#include <pcl/PCLPointCloud2.h>
#include <pcl/common/io.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>
#include <unistd.h>

#include <pcl/console/print.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <mutex>
#include <set>
#include <sstream>

#include "varen/model/error.h"
#include "varen/model/io/atomic_file.h"

namespace varen::cleaning::detail {
namespace {

bool has_field(const pcl::PCLPointCloud2& blob, const std::string& name) { return pcl::getFieldIndex(blob, name) >= 0; }

// PCL prints its diagnostics to stderr; we report one error per file ourselves. The level is
// process-wide, so PCD reads and writes are serialised while it is lowered.
class QuietPcl {
 public:
  QuietPcl() : lock_(mutex()), previous_(pcl::console::getVerbosityLevel()) {
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  }
  ~QuietPcl() { pcl::console::setVerbosityLevel(previous_); }

 private:
  static std::mutex& mutex() {
    static std::mutex instance;
    return instance;
  }
  std::lock_guard<std::mutex> lock_;
  pcl::console::VERBOSITY_LEVEL previous_;
};

template <typename Point>
void write_with_pcl(const std::string& path, const pcl::PointCloud<Point>& points, bool binary) {
  if (points.empty()) {
    // PCL refuses to write a cloud without points; an empty scan is still a valid file (a
    // capture that saw nothing), so its header is PCL's and the body is empty.
    write_file_atomically(path, pcl::PCDWriter::generateHeader(points, 0) + "DATA ascii\n");
    return;
  }
  // PCL writes to a path, not a stream: give it a temporary name and rename, so a crash never
  // leaves a partial file at `path` (the contract of atomic_file.h).
  const std::string temporary = path + ".tmp-" + std::to_string(::getpid());
  int status = -1;
  try {
    QuietPcl quiet;
    pcl::PCDWriter writer;
    // Nine significant digits read back to the same float (PCD stores float).
    status = binary ? writer.writeBinary(temporary, points) : writer.writeASCII(temporary, points, 9);
  } catch (const std::exception& error) {
    std::remove(temporary.c_str());
    throw file_error(path, std::string("PCL could not write the PCD file: ") + error.what());
  }
  if (status != 0) {
    std::remove(temporary.c_str());
    throw file_error(path, "PCL could not write the PCD file");
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    std::remove(temporary.c_str());
    throw file_error(path, "cannot rename the temporary file into place");
  }
}

// What the header lines before DATA say. PCL 1.13's reader crashes (SIGSEGV) on a file without
// FIELDS or DATA lines (an empty file, a text file renamed .pcd), and rejects a file that
// declares no points, which is still a valid empty scan. So the header is looked at first.
struct PcdHeaderSummary {
  bool has_fields = false, has_data = false, has_xyz = false;
  long long points = -1;
};

PcdHeaderSummary summarise_pcd_header(const std::string& path) {
  PcdHeaderSummary summary;
  std::ifstream in(path, std::ios::binary);
  std::string line;
  // A PCD header has about a dozen lines; comments may come first.
  for (int i = 0; i < 64 && std::getline(in, line); ++i) {
    std::istringstream words(line);
    std::string keyword;
    words >> keyword;
    if (keyword == "FIELDS") {
      const std::set<std::string> fields{std::istream_iterator<std::string>(words),
                                         std::istream_iterator<std::string>()};
      summary.has_fields = true;
      summary.has_xyz = fields.count("x") && fields.count("y") && fields.count("z");
    } else if (keyword == "POINTS") {
      words >> summary.points;
    } else if (keyword == "DATA") {
      summary.has_data = true;
      break;
    }
  }
  return summary;
}

}  // namespace

model::PointCloud read_pcd(const std::string& path) {
  const PcdHeaderSummary header = summarise_pcd_header(path);
  if (!header.has_fields || !header.has_data)
    throw file_error(path, "not a PCD file (no FIELDS and DATA header lines)");
  if (!header.has_xyz) throw file_error(path, "PCD file has no x, y, z fields: not a point set");
  if (header.points == 0) {
    model::PointCloud empty;
    empty.points.resize(0, 3);
    return empty;
  }
  pcl::PCLPointCloud2 blob;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0;
  pcl::PCDReader reader;
  int status = -1;
  try {
    QuietPcl quiet;
    status = reader.read(path, blob, origin, orientation, version);
  } catch (const std::exception& error) {
    throw file_error(path, std::string("PCL could not read the PCD file: ") + error.what());
  }
  if (status != 0) throw file_error(path, "PCL could not read the PCD file (corrupt or truncated)");
  if (!has_field(blob, "x") || !has_field(blob, "y") || !has_field(blob, "z"))
    throw file_error(path, "PCD file has no x, y, z fields: not a point set");

  model::PointCloud cloud;
  pcl::PointCloud<pcl::PointXYZ> positions;
  pcl::fromPCLPointCloud2(blob, positions);
  const auto n = static_cast<Eigen::Index>(positions.size());
  cloud.points.resize(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) cloud.points.row(i) = positions[i].getVector3fMap().cast<double>().transpose();

  if (has_field(blob, "normal_x") && has_field(blob, "normal_y") && has_field(blob, "normal_z")) {
    pcl::PointCloud<pcl::Normal> normals;
    pcl::fromPCLPointCloud2(blob, normals);
    cloud.normals.resize(n, 3);
    for (Eigen::Index i = 0; i < n; ++i)
      cloud.normals.row(i) = normals[i].getNormalVector3fMap().cast<double>().transpose();
  }
  if (has_field(blob, "rgb") || has_field(blob, "rgba")) {
    pcl::PointCloud<pcl::PointXYZRGB> colored;
    pcl::fromPCLPointCloud2(blob, colored);
    cloud.colors.resize(n, 3);
    for (Eigen::Index i = 0; i < n; ++i) cloud.colors.row(i) << colored[i].r, colored[i].g, colored[i].b;
  }
  return cloud;
}

void write_pcd(const std::string& path, const model::PointCloud& cloud, bool binary) {
  const auto n = cloud.size();
  if (cloud.has_normals() && cloud.has_colors()) {
    pcl::PointCloud<pcl::PointXYZRGBNormal> points;
    points.resize(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      points[i].getVector3fMap() = cloud.points.row(i).transpose().cast<float>();
      points[i].getNormalVector3fMap() = cloud.normals.row(i).transpose().cast<float>();
      points[i].r = cloud.colors(i, 0), points[i].g = cloud.colors(i, 1), points[i].b = cloud.colors(i, 2),
      points[i].a = 255;
    }
    return write_with_pcl(path, points, binary);
  }
  if (cloud.has_normals()) {
    pcl::PointCloud<pcl::PointNormal> points;
    points.resize(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      points[i].getVector3fMap() = cloud.points.row(i).transpose().cast<float>();
      points[i].getNormalVector3fMap() = cloud.normals.row(i).transpose().cast<float>();
    }
    return write_with_pcl(path, points, binary);
  }
  if (cloud.has_colors()) {
    pcl::PointCloud<pcl::PointXYZRGB> points;
    points.resize(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      points[i].getVector3fMap() = cloud.points.row(i).transpose().cast<float>();
      points[i].r = cloud.colors(i, 0), points[i].g = cloud.colors(i, 1), points[i].b = cloud.colors(i, 2),
      points[i].a = 255;
    }
    return write_with_pcl(path, points, binary);
  }
  pcl::PointCloud<pcl::PointXYZ> points;
  points.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) points[i].getVector3fMap() = cloud.points.row(i).transpose().cast<float>();
  write_with_pcl(path, points, binary);
}

}  // namespace varen::cleaning::detail
