# auvlab::core: the world (scene files, meshes, collision, dynamics, current, noise), the tracking
# environment, the built-in agents and the run machinery. No torch here: learners are plugins.

# Shared, so the executable and every plugin use one copy of the core (one registry, one typeinfo).
add_library(auvlab_core SHARED
  src/common/compute.cpp
  src/common/file_io.cpp
  src/common/revision.cpp
  src/common/error.cpp
  src/common/process.cpp
  src/common/rng.cpp
  src/common/stop_signal.cpp
  src/config/config_node.cpp
  src/config/schema.cpp
  src/scene/scene_loader.cpp
  src/world/mesh.cpp
  src/world/fcl_collision_world.cpp
  src/world/ocean_current.cpp
  src/world/noise.cpp
  src/world/vehicle.cpp
  src/world/scene_assets.cpp
  src/world/targets.cpp
  src/env/observation.cpp
  src/env/execution.cpp
  src/env/tracking_env.cpp
  src/agents/builtin_agents.cpp
  src/agents/planner_agent.cpp
  src/agents/supervisor.cpp
  src/planning/planner.cpp
  src/planning/planner_benchmark.cpp
  src/plugin/params.cpp
  src/plugin/registry.cpp
  src/run/checkpoint.cpp
  src/run/episode_runner.cpp
  src/run/experiment.cpp
  src/run/experiment_status.cpp
  src/run/slurm_backend.cpp
  src/run/report.cpp
  src/run/trainer.cpp
  src/run/run_lock.cpp
)
add_library(auvlab::core ALIAS auvlab_core)

# The binary's own revision, fixed when it is built (not read from whatever tree is current when it
# runs): regenerated at every build, rewritten only when it changes (only src/common/revision.cpp reads it).
set(AUVLAB_REVISION_HEADER ${CMAKE_BINARY_DIR}/generated/auvlab_revision.h)
add_custom_target(auvlab_revision
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${AUVLAB_REVISION_HEADER}
          -P ${PROJECT_SOURCE_DIR}/cmake/AuvlabRevision.cmake
  BYPRODUCTS ${AUVLAB_REVISION_HEADER}
  COMMENT "git revision" VERBATIM)
add_dependencies(auvlab_core auvlab_revision)
target_include_directories(auvlab_core PRIVATE ${CMAKE_BINARY_DIR}/generated)
target_include_directories(auvlab_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(auvlab_core
  PUBLIC Eigen3::Eigen yaml-cpp
  PRIVATE fcl ccd assimp::assimp auvlab::bullet spdlog::spdlog nlohmann_json::nlohmann_json Threads::Threads)
target_compile_definitions(auvlab_core PRIVATE
  AUVLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}" AUVLAB_VERSION="${PROJECT_VERSION}"
  AUVLAB_PLUGIN_BUILD_DIR="${AUVLAB_PLUGIN_OUTPUT_DIR}"
  AUVLAB_PLUGIN_INSTALL_DIR="${CMAKE_INSTALL_PREFIX}/lib/auvlab/plugins"
  AUVLAB_REPORT_INSTALL_DIR="${CMAKE_INSTALL_PREFIX}/share/auvlab/report")
target_link_libraries(auvlab_core PRIVATE ${CMAKE_DL_LIBS})
set_target_properties(auvlab_core PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
auvlab_warnings(auvlab_core)

add_executable(auvlab app/main.cpp)
target_link_libraries(auvlab PRIVATE auvlab::core CLI11::CLI11 spdlog::spdlog)
auvlab_warnings(auvlab)
set_target_properties(auvlab PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
