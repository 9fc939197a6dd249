# varen_module(<target> PUBLIC_DEPS <...> PRIVATE_DEPS <...>)
# A module library from <folder>/src/*.cpp with public headers in <folder>/include. New source
# files join without edits here. A module with no sources yet is an INTERFACE library, so the
# dependency graph (tools -> registration -> cleaning -> model) holds from the first commit.
function(varen_module target)
  cmake_parse_arguments(ARG "" "" "PUBLIC_DEPS;PRIVATE_DEPS;PRIVATE_SYSTEM_INCLUDES" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
  if(sources)
    add_library(${target} ${sources})
    target_include_directories(${target} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
    target_include_directories(${target} SYSTEM PRIVATE ${ARG_PRIVATE_SYSTEM_INCLUDES})
    target_link_libraries(${target} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
    target_compile_definitions(${target} PRIVATE VAREN_VERSION="${PROJECT_VERSION}"
      VAREN_SOURCE_DIR="${PROJECT_SOURCE_DIR}" VAREN_BINARY_DIR="${PROJECT_BINARY_DIR}")
  else()
    add_library(${target} INTERFACE)
    target_include_directories(${target} INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
    target_link_libraries(${target} INTERFACE ${ARG_PUBLIC_DEPS})
  endif()
endfunction()
