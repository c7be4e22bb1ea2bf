cmake_minimum_required(VERSION 3.22)
project(auvlab VERSION 0.1.0 LANGUAGES CXX)

# Collision-aware planning and learning for autonomous underwater vehicles.
# Layout: core/ (library auvlab::core and the `auvlab` command line), plugins/ (world-side backends),
# planners/ and learners/ (agent plugins), tests/, bench/, tools/ (generators for shipped assets).

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(AUVLAB_WERROR "Treat warnings in auvlab's own code as errors (CI builds)" OFF)
option(AUVLAB_BUILD_TESTS "Build the GoogleTest suites" ON)
option(AUVLAB_BUILD_BENCH "Build the Google Benchmark programs" ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(AuvlabDependencies)
include(AuvlabWarnings)

set(AUVLAB_PLUGIN_OUTPUT_DIR "${CMAKE_BINARY_DIR}/plugins")

add_subdirectory(core)
add_subdirectory(tools)
add_subdirectory(plugins)
add_subdirectory(planners)
add_subdirectory(learners)

if(AUVLAB_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(AUVLAB_BUILD_BENCH)
  add_subdirectory(bench)
endif()
