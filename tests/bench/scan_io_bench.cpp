// Reading and writing scans: a 1-million-point cloud with normals and colours (the size of one
// raw frame of a multi-camera capture) as binary PLY, ascii PLY and binary PCD, in /tmp.
// Results: docs/BENCHMARKS.md "Meshes and scans (I/O)".
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include "varen/cleaning/point_cloud_io.h"

namespace {

using varen::model::PointCloud;

const PointCloud& cloud() {
  static const PointCloud points = [] {
    PointCloud c;
    const int n = 1000000;
    c.points = Eigen::MatrixX3d::Random(n, 3);
    c.normals = Eigen::MatrixX3d::Random(n, 3).rowwise().normalized();
    c.colors.resize(n, 3);
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < 3; ++k) c.colors(i, k) = static_cast<unsigned char>((i * 7 + k * 13) % 256);
    return c;
  }();
  return points;
}

std::string scratch(const std::string& extension) {
  return (std::filesystem::temp_directory_path() / ("varen_scan_io_bench_" + std::to_string(::getpid()) + extension))
      .string();
}

enum class Format { BinaryPly, AsciiPly, BinaryPcd };

void write_cloud(const std::string& path, Format format) {
  if (format == Format::BinaryPcd) return varen::cleaning::write_point_cloud_pcd(path, cloud(), true);
  varen::cleaning::write_point_cloud_ply(path, cloud(), format == Format::BinaryPly);
}

std::string extension(Format format) { return format == Format::BinaryPcd ? ".pcd" : ".ply"; }

void write_scan(benchmark::State& state, Format format) {
  const std::string path = scratch(extension(format));
  for (auto _ : state) write_cloud(path, format);
  state.SetItemsProcessed(state.iterations() * cloud().size());
  std::remove(path.c_str());
}

void read_scan(benchmark::State& state, Format format) {
  const std::string path = scratch(extension(format));
  write_cloud(path, format);
  for (auto _ : state) benchmark::DoNotOptimize(varen::cleaning::read_point_cloud(path, varen::model::Units::Metres));
  state.SetItemsProcessed(state.iterations() * cloud().size());
  std::remove(path.c_str());
}

BENCHMARK_CAPTURE(write_scan, ply_binary, Format::BinaryPly)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(read_scan, ply_binary, Format::BinaryPly)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(write_scan, ply_ascii, Format::AsciiPly)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(read_scan, ply_ascii, Format::AsciiPly)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(write_scan, pcd_binary, Format::BinaryPcd)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(read_scan, pcd_binary, Format::BinaryPcd)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
