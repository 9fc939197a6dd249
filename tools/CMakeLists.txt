# The subsystems of the toolkit above the pipeline's libraries, each a library of its own, and
# the one `varen` CLI that puts them together (tools/cli/, one file per command).
add_subdirectory(geometry)
add_subdirectory(builder)
add_subdirectory(simulator)
add_subdirectory(foreign)
add_subdirectory(render)
add_subdirectory(webview)
add_subdirectory(batch)
add_subdirectory(evaluation)
add_subdirectory(report)
add_subdirectory(annotate)

# Everything the CLI, the tests and the benchmarks link.
add_library(varen_tools INTERFACE)
target_link_libraries(varen_tools INTERFACE varen_learning varen_annotate varen_report varen_webview varen_evaluation varen_batch varen_render
  varen_foreign varen_simulator varen_builder varen_geometry varen_registration varen_cleaning varen_model_io varen_model)

file(GLOB VAREN_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(varen ${VAREN_CLI_SOURCES})
target_link_libraries(varen PRIVATE varen_tools CLI11::CLI11 Threads::Threads)
# Every command file includes the header-only CLI11, whose code each compiles again: built as two
# unity files (one per core of a small machine) the CLI compiles in a fraction of the time.
set_target_properties(varen PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 11)
# The CLI sits at the top of the build tree so README commands read `build/varen ...`.
set_target_properties(varen PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
