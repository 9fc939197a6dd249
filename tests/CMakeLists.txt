find_package(GTest REQUIRED)
include(GoogleTest)

# One GoogleTest binary per module folder; a new *_test.cpp file joins its binary without edits here.
function(varen_module_tests folder)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*_test.cpp)
  if(NOT sources)
    return()
  endif()
  set(target varen_${folder}_tests)
  add_executable(${target} ${sources})
  target_link_libraries(${target} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main)
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${target} PRIVATE
    VAREN_SOURCE_DIR="${PROJECT_SOURCE_DIR}" VAREN_BINARY_DIR="${PROJECT_BINARY_DIR}"
    VAREN_CLI="$<TARGET_FILE:varen>")
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${folder})
endfunction()

varen_module_tests(model varen_model)
varen_module_tests(cleaning varen_cleaning)
varen_module_tests(registration varen_registration)
varen_module_tests(tools varen_tools)

if(VAREN_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
