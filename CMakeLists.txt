cmake_minimum_required(VERSION 3.25)
project(soadyn VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Serial-chain rigid multibody dynamics from the spatial operator algebra")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")

option(SOADYN_WERROR "Treat warnings as errors (CI)" OFF)
# ccache, when installed, serves every build tree of the same flags from one
# cache: `pip install .` (setup.py's CMake build, ctest pip_install) then reuses
# the objects of the build it runs beside instead of compiling them again.
find_program(SOADYN_CCACHE_PROGRAM ccache)
option(SOADYN_CCACHE "Compile through ccache when it is installed" ON)
if(SOADYN_CCACHE AND SOADYN_CCACHE_PROGRAM AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${SOADYN_CCACHE_PROGRAM})
endif()
option(SOADYN_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SOADYN_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(SOADYN_BUILD_PYTHON "Build the Python bindings" ON)
option(SOADYN_BUILD_FUZZ "Build the libFuzzer targets (clang)" OFF)
# MPI scale-out of `soadyn rollout` (the soadyn executable only; the libraries stay MPI-free).
find_package(MPI COMPONENTS CXX QUIET)
option(SOADYN_MPI "Distribute soadyn rollout over MPI ranks (docs/scale-out.md)" ${MPI_CXX_FOUND})

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(tinyxml2 REQUIRED)

# Warnings for soadyn's own targets (never -ffast-math, never -march=native).
# The libraries link it as $<BUILD_INTERFACE:soadyn_warnings>, so it is not part
# of the installed package.
add_library(soadyn_warnings INTERFACE)
# GCC 12 reports false positives that are off for GCC: -Warray-bounds inside
# Eigen's SSE loads of float 3-vectors, and -Wrestrict inside std::string
# concatenation (GCC bug 105329).
target_compile_options(soadyn_warnings INTERFACE $<BUILD_INTERFACE:-Wall -Wextra -Wpedantic -Wshadow
                       $<$<CXX_COMPILER_ID:GNU>:-Wno-array-bounds -Wno-restrict>
                       $<$<BOOL:${SOADYN_WERROR}>:-Werror>>)

add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(parallel)
add_subdirectory(simd)
# soadyn::soadyn: the four libraries, what find_package(soadyn) users link.
add_library(soadyn_all INTERFACE)
add_library(soadyn::soadyn ALIAS soadyn_all)
target_link_libraries(soadyn_all INTERFACE soadyn::core soadyn::io soadyn::simd soadyn::parallel)
add_subdirectory(apps)
if(SOADYN_BUILD_PYTHON)
  add_subdirectory(python)
endif()
include(cmake/install.cmake)

if(SOADYN_BUILD_TESTS)
  enable_testing()
endif()
add_subdirectory(examples)
if(SOADYN_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(SOADYN_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(SOADYN_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
