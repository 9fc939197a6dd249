cmake_minimum_required(VERSION 3.20)
# C is enabled because PCL's VTK targets link MPI::MPI_C (TOOLCHAIN.md).
project(varen VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(VAREN_BUILD_TESTS "Build the GoogleTest suite" ON)
option(VAREN_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)

add_compile_options(-Wall -Wextra)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(ZLIB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(Threads REQUIRED)
find_package(Ceres REQUIRED)
# OpenMesh before CGAL's module path can shadow it; CONFIG avoids CGAL's FindOpenMesh (TOOLCHAIN.md).
find_package(OpenMesh CONFIG REQUIRED)
find_package(CGAL REQUIRED)
find_package(MPI COMPONENTS C)
find_package(PCL 1.10 REQUIRED COMPONENTS common io kdtree search filters segmentation sample_consensus features)
# Debian's cpp-httplib (libcpp-httplib-dev) ships a pkg-config file, no CMake package.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CPP_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(VarenModule)
include(VarenEmbed)

add_subdirectory(model)
add_subdirectory(cleaning)
add_subdirectory(registration)
add_subdirectory(tools)
add_subdirectory(learning)

if(VAREN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
