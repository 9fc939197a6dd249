# varen_precompile_headers(<target> <header>...)
# Compiles <header>s once for <target> instead of once per file of it. Worth it only for headers
# most of the target's files include anyway: every file of the target gets the whole precompiled
# header, and loading one costs CPU time too, so a target lists what its files share (measured:
# docs/BENCHMARKS.md, "Building"), and a target of a few files lists nothing.
#
# VAREN_PRECOMPILE_HEADERS turns it off. It is off by default when the compiler launcher is
# ccache: ccache caches a file compiled with a precompiled header only with
# `sloppiness=pch_defines,time_macros`, so with a plain ccache setup every file would miss the
# cache, and a hit is worth more than a precompiled header. Every file still includes what it
# uses, so the build is the same with the option off (and a build with it off catches a missing
# include that the precompiled header would hide).
if(CMAKE_CXX_COMPILER_LAUNCHER MATCHES "ccache")
  set(varen_precompile_default OFF)
else()
  set(varen_precompile_default ON)
endif()
option(VAREN_PRECOMPILE_HEADERS "Precompile the headers the files of a target share"
  ${varen_precompile_default})

# What varen/model/body_model.h includes, so nearly every file of the toolkit.
set(VAREN_MODEL_HEADERS <Eigen/Core> <Eigen/SparseCore> <map> <optional> <string> <vector>)
set(VAREN_JSON_HEADERS <nlohmann/json.hpp>)

function(varen_precompile_headers target)
  if(VAREN_PRECOMPILE_HEADERS)
    target_precompile_headers(${target} PRIVATE ${ARGN})
  endif()
endfunction()
