varen_module(varen_tools
  PUBLIC_DEPS varen_registration varen_cleaning varen_model
  PRIVATE_DEPS Ceres::ceres CGAL::CGAL OpenMeshCore OpenMeshTools Threads::Threads ZLIB::ZLIB)

file(GLOB VAREN_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(varen ${VAREN_CLI_SOURCES})
target_link_libraries(varen PRIVATE varen_tools CLI11::CLI11)
# The CLI sits at the top of the build tree so README commands read `build/varen ...`.
set_target_properties(varen PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
