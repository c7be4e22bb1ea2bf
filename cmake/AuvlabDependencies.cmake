# Finds every dependency from Debian 12 packages (scripts/install-deps.sh installs them) and wraps the
# ones without proper imported targets. See docs/dependencies.md for the traps behind each choice.

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(ccd REQUIRED)
find_package(fcl 0.7 REQUIRED)
find_package(assimp REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)

# Bullet: CONFIG mode, double precision. CMake's own FindBullet would give the float build, and world
# coordinates of hundreds of metres want doubles. Debian's config gives paths relative to
# BULLET_ROOT_DIR and bare library names, so we wrap them in one INTERFACE target at once.
find_package(Bullet CONFIG REQUIRED CONFIGS BulletConfig-float64.cmake)
if(NOT TARGET auvlab_bullet)
  add_library(auvlab_bullet INTERFACE)
  add_library(auvlab::bullet ALIAS auvlab_bullet)
  target_include_directories(auvlab_bullet SYSTEM INTERFACE "${BULLET_ROOT_DIR}/${BULLET_INCLUDE_DIR}")
  target_compile_definitions(auvlab_bullet INTERFACE BT_USE_DOUBLE_PRECISION)
  foreach(lib BulletDynamics BulletCollision LinearMath)
    find_library(AUVLAB_${lib}_LIB NAMES ${lib}-float64
                 PATHS "${BULLET_ROOT_DIR}/${BULLET_LIBRARY_DIRS}" NO_DEFAULT_PATH REQUIRED)
    target_link_libraries(auvlab_bullet INTERFACE "${AUVLAB_${lib}_LIB}")
  endforeach()
endif()

# OMPL 1.5.2 has no imported target, and its OMPL_LIBRARIES names boost libraries; the boost -dev
# packages that provide them are installed by scripts/install-deps.sh.
find_package(ompl QUIET)
if(ompl_FOUND AND NOT TARGET auvlab_ompl)
  add_library(auvlab_ompl INTERFACE)
  add_library(auvlab::ompl ALIAS auvlab_ompl)
  target_include_directories(auvlab_ompl SYSTEM INTERFACE ${OMPL_INCLUDE_DIRS})
  target_link_libraries(auvlab_ompl INTERFACE ${OMPL_LIBRARIES})
endif()

# LibTorch: only learner plugins (learners/) and their tests link it. Found here so its imported
# targets are visible to tests/ too.
find_package(Torch QUIET)
# oneDNN (libdnnl-dev): the learners' GEMMs (learners/common/dnnl_gemm.h). Debian's LibTorch already
# loads the same libdnnl.so.2; the -dev package adds its header and CMake config.
if(Torch_FOUND)
  find_package(dnnl CONFIG QUIET)
  if(NOT dnnl_FOUND)
    message(FATAL_ERROR "oneDNN not found: install libdnnl-dev (scripts/install-deps.sh does)")
  endif()
endif()

if(AUVLAB_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(AUVLAB_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()
