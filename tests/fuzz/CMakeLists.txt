# libFuzzer target for the pickle, zip and torch checkpoint readers. It needs clang++ (libFuzzer
# ships with clang), so it is built with a custom command and skipped when clang++ is absent;
# the rest of the build never depends on it. ctest runs it for 60 s with the label `fuzz`
# (tools/test.sh and CI exclude that label; run it with `ctest -L fuzz`).
option(VAREN_BUILD_FUZZERS "Build the libFuzzer targets when clang++ is available" ON)
find_program(VAREN_CLANGXX NAMES clang++ clang++-16 clang++-15 clang++-14)
if(NOT VAREN_BUILD_FUZZERS OR NOT VAREN_CLANGXX)
  message(STATUS "varen: libFuzzer targets skipped (no clang++ or VAREN_BUILD_FUZZERS=OFF)")
  return()
endif()

set(fuzz_sources pickle_value pickle_reader pickle_globals torch_checkpoint ndarray zip_archive atomic_file)
list(TRANSFORM fuzz_sources PREPEND ${PROJECT_SOURCE_DIR}/model/io/src/)
list(TRANSFORM fuzz_sources APPEND .cpp)
list(APPEND fuzz_sources ${CMAKE_CURRENT_SOURCE_DIR}/reader_fuzzer.cpp)
get_target_property(eigen_includes Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
get_target_property(json_includes nlohmann_json::nlohmann_json INTERFACE_INCLUDE_DIRECTORIES)
set(fuzz_includes ${eigen_includes} ${json_includes})
list(REMOVE_ITEM fuzz_includes /usr/include)  # Already searched; -isystem on it breaks #include_next.
list(TRANSFORM fuzz_includes PREPEND -isystem)
list(PREPEND fuzz_includes -I${PROJECT_SOURCE_DIR}/model/include -I${PROJECT_SOURCE_DIR}/model/io/include)

set(fuzzer ${CMAKE_CURRENT_BINARY_DIR}/varen_reader_fuzzer)
add_custom_command(
  OUTPUT ${fuzzer}
  COMMAND ${VAREN_CLANGXX} -std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer
          ${fuzz_includes} ${fuzz_sources} ${ZLIB_LIBRARIES} -o ${fuzzer}
  DEPENDS ${fuzz_sources}
  COMMENT "Building libFuzzer target varen_reader_fuzzer with ${VAREN_CLANGXX}"
  VERBATIM)
add_custom_target(varen_reader_fuzzer ALL DEPENDS ${fuzzer})

# New inputs go to the build tree's corpus; the committed seeds are read only.
set(work_corpus ${CMAKE_CURRENT_BINARY_DIR}/corpus)
file(MAKE_DIRECTORY ${work_corpus})
add_test(NAME FuzzReaders60s
         COMMAND ${fuzzer} -max_total_time=60 -timeout=10 -rss_limit_mb=2048 -max_len=65536
                 ${work_corpus} ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
set_tests_properties(FuzzReaders60s PROPERTIES LABELS fuzz TIMEOUT 180)
