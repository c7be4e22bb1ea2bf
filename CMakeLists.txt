cmake_minimum_required(VERSION 3.22)
project(auvlab VERSION 0.1.0 LANGUAGES CXX)

# Collision-aware planning and learning for autonomous underwater vehicles.
# Layout: core/ (the layers of the library auvlab::core, one folder each, and core/app: the application
# layer and the `auvlab` command line), planners/ and learners/ (the OMPL and LibTorch plugins), plugins/
# (the other backends loaded by name: collision_bullet/), tests/, bench/, tools/.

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
option(AUVLAB_BUILD_PYTHON "Build the Python module (pybind11)" ON)

# No path of the source or build folder in the binaries (__FILE__ in LibTorch's checks, for one): an
# installed tree must not point back at where it was built.
add_compile_options("-ffile-prefix-map=${CMAKE_SOURCE_DIR}/=" "-ffile-prefix-map=${CMAKE_BINARY_DIR}/=")

# ccache shares its cache between checkouts (a fresh clone in CI hits what the last build compiled):
# paths under the source folder are hashed relative to it, the working folder is not hashed, and the
# prefix maps above are left out of the hash: they map each checkout's own root to "" and so compile
# every checkout to the same object.
find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${CMAKE_SOURCE_DIR} CCACHE_NOHASHDIR=true
      "CCACHE_IGNOREOPTIONS=-ffile-prefix-map=*" ${CCACHE_PROGRAM})
endif()

# AUVLAB_SANITIZE=address,undefined: every target of this tree built with those sanitizers
# (scripts/sanitize.sh; docs/testing.md). Any finding aborts the test that ran into it.
set(AUVLAB_SANITIZE "" CACHE STRING "Sanitizers for every target, e.g. address,undefined")
if(AUVLAB_SANITIZE)
  add_compile_options(-fsanitize=${AUVLAB_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${AUVLAB_SANITIZE})
endif()
option(AUVLAB_BUILD_FUZZERS "Build the libFuzzer harnesses (needs clang; scripts/fuzz.sh)" OFF)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(AuvlabDependencies)
include(AuvlabWarnings)
include(AuvlabRegression)

set(AUVLAB_PLUGIN_OUTPUT_DIR "${CMAKE_BINARY_DIR}/plugins")
set(AUVLAB_PLUGIN_INSTALL_DIR "${CMAKE_INSTALL_LIBDIR}/auvlab/plugins")
set(AUVLAB_DATA_INSTALL_DIR "${CMAKE_INSTALL_DATADIR}/auvlab")

add_subdirectory(core)
add_subdirectory(tools)
add_subdirectory(plugins)
add_subdirectory(planners)
add_subdirectory(learners)
if(AUVLAB_BUILD_PYTHON)
  add_subdirectory(python)
endif()

# Installed tree (cmake --install build --prefix P): bin/auvlab, lib/libauvlab_core.so,
# lib/auvlab/plugins/, include/auvlab/ (the public headers), share/auvlab/{scenes,meshes,experiments,
# report,view,tune}, lib/cmake/auvlab/ (auvlabConfig.cmake exporting auvlab::core). Paths are found at run time
# relative to the core library (core/common/include/auvlab/common/install_layout.h).
foreach(plugin auvlab_plugin_collision_bullet auvlab_plugin_ompl auvlab_plugin_dhea_mecd auvlab_plugin_baselines)
  if(TARGET ${plugin})
    set_target_properties(${plugin} PROPERTIES INSTALL_RPATH "$ORIGIN/../..")
    install(TARGETS ${plugin} LIBRARY DESTINATION ${AUVLAB_PLUGIN_INSTALL_DIR})
  endif()
endforeach()
install(DIRECTORY scenes meshes experiments DESTINATION ${AUVLAB_DATA_INSTALL_DIR})
install(FILES tools/report/auvlab_report.py tools/report/experiment_files.py tools/report/paired.py
        tools/report/seed_stats.py tools/report/seed_tables.py
        tools/report/paper_claims.py
        DESTINATION ${AUVLAB_DATA_INSTALL_DIR}/report)
install(FILES tools/view/episode_view.html tools/view/episode_view.js DESTINATION ${AUVLAB_DATA_INSTALL_DIR}/view)
install(FILES tools/tune/auvlab_tune.py DESTINATION ${AUVLAB_DATA_INSTALL_DIR}/tune)
set(AUVLAB_CMAKE_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/auvlab)
install(EXPORT auvlabTargets NAMESPACE auvlab:: DESTINATION ${AUVLAB_CMAKE_INSTALL_DIR})
configure_package_config_file(cmake/auvlabConfig.cmake.in ${CMAKE_BINARY_DIR}/auvlabConfig.cmake
  INSTALL_DESTINATION ${AUVLAB_CMAKE_INSTALL_DIR}
  PATH_VARS AUVLAB_PLUGIN_INSTALL_DIR AUVLAB_DATA_INSTALL_DIR CMAKE_INSTALL_BINDIR)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/auvlabConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/auvlabConfig.cmake ${CMAKE_BINARY_DIR}/auvlabConfigVersion.cmake
  cmake/AuvlabRegression.cmake DESTINATION ${AUVLAB_CMAKE_INSTALL_DIR})

if(AUVLAB_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(AUVLAB_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(AUVLAB_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()
