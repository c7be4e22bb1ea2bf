# An agent plugin built outside auvlab's tree, against an installed auvlab:
#   cmake -S examples/agent_plugin -B build-example -DCMAKE_PREFIX_PATH=PREFIX && cmake --build build-example
#   AUVLAB_PLUGIN_PATH=$PWD/build-example PREFIX/bin/auvlab run PREFIX/share/auvlab/scenes/default.yaml \
#       --agent potential_field --episodes 10 --out runs/pf
cmake_minimum_required(VERSION 3.22)
project(auvlab_potential_field LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(auvlab 0.1 REQUIRED)

# The registry loads libauvlab_plugin_*.so from the folders on AUVLAB_PLUGIN_PATH.
add_library(auvlab_plugin_potential_field MODULE potential_field_agent.cpp)
target_link_libraries(auvlab_plugin_potential_field PRIVATE auvlab::core)
set_target_properties(auvlab_plugin_potential_field PROPERTIES CXX_VISIBILITY_PRESET hidden)

# Collision-regression tests in this project's own ctest (docs/regression-tests.md): each case of
# regression/suite.yaml rerun with the plugin just built and compared with regression/record/.
enable_testing()
auvlab_add_regression_suite(potential_field SUITE regression/suite.yaml RECORD regression/record
                            PLUGINS auvlab_plugin_potential_field)
