# auvlab::core: the world (scene files, meshes, collision, dynamics, current, noise), the tracking
# environment, the built-in agents and the run machinery. No torch here: learners are plugins.

# Shared, so the executable and every plugin use one copy of the core (one registry, one typeinfo).
add_library(auvlab_core SHARED
  src/common/file_io.cpp
  src/common/install_layout.cpp
  src/common/loaded_library.cpp
  src/common/revision.cpp
  src/common/error.cpp
  src/common/process.cpp
  src/common/rng.cpp
  src/common/stop_signal.cpp
  src/config/config_node.cpp
  src/config/params.cpp
  src/config/schema.cpp
  src/scene/scene_loader.cpp
  src/world/mesh.cpp
  src/world/height_field.cpp
  src/world/fcl_collision_world.cpp
  src/world/ocean_current.cpp
  src/world/noise.cpp
  src/world/vehicle.cpp
  src/world/scene_assets.cpp
  src/world/targets.cpp
  src/env/observation.cpp
  src/execution/execution_layer.cpp
  src/env/tracking_env.cpp
  src/agents/builtin_agents.cpp
  src/plugin_api/planner.cpp
  src/plugin_api/planner_agent.cpp
  src/plugin_api/registry.cpp
  src/supervisor/supervisor.cpp
  src/run/compute_kernels.cpp
  src/run/checkpoint.cpp
  src/run/episode_runner.cpp
  src/run/experiment.cpp
  src/run/experiment_cost.cpp
  src/run/experiment_status.cpp
  src/run/slurm_backend.cpp
  src/run/report.cpp
  src/run/episode_view.cpp
  src/run/trainer.cpp
  src/run/job_agent.cpp
  src/run/run_directory.cpp
  src/run/run_lock.cpp
  src/run/planner_benchmark.cpp
  src/run/regress.cpp
  src/run/regress_compare.cpp
  src/run/child_commands.cpp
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
# src/ holds the private headers too: the YAML schema (config/, scene/scene_config.h), so yaml-cpp stays
# out of every public header and is a private dependency.
target_include_directories(auvlab_core PRIVATE ${CMAKE_BINARY_DIR}/generated ${CMAKE_CURRENT_SOURCE_DIR}/src)

# The public headers: the plugin API, what a plugin built outside the tree includes (the agent, learner,
# planner and collision interfaces and what they include; not TrackingEnv: agents see it through
# env/agent_view.h, learners see only the observation). They are installed and their hash is the ABI
# tag; the other headers stay private (tests/integration/test_plugin_abi.cpp checks the list is closed
# under #include and that a change to a private header keeps the tag).
set(AUVLAB_PUBLIC_HEADERS
  auvlab/agents/agent.h auvlab/common/enum_names.h auvlab/common/error.h auvlab/common/math.h
  auvlab/common/rng.h auvlab/config/params.h auvlab/env/agent_view.h auvlab/env/episode_record.h auvlab/env/observation.h
  auvlab/execution/hybrid_action.h auvlab/plugin_api/learner.h auvlab/plugin_api/params.h
  auvlab/plugin_api/planner.h auvlab/plugin_api/registry.h auvlab/plugin_api/typed_params.h
  auvlab/scene/scene_types.h auvlab/world/collision_world.h auvlab/world/height_field.h
  auvlab/world/mesh.h
  auvlab/world/scene_assets.h auvlab/world/vehicle.h)
set_property(GLOBAL PROPERTY AUVLAB_PUBLIC_HEADERS ${AUVLAB_PUBLIC_HEADERS})
# Their ABI tag (auvlab/plugin_api/abi_tag.h): regenerated when a public header changes.
set(AUVLAB_GENERATED_INCLUDE ${CMAKE_BINARY_DIR}/generated/include)
set(AUVLAB_ABI_HEADER ${AUVLAB_GENERATED_INCLUDE}/auvlab/plugin_api/abi_tag.h)
list(TRANSFORM AUVLAB_PUBLIC_HEADERS PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/include/ OUTPUT_VARIABLE public_header_files)
string(REPLACE ";" "\\;" public_header_arg "${AUVLAB_PUBLIC_HEADERS}")
add_custom_command(OUTPUT ${AUVLAB_ABI_HEADER}
  COMMAND ${CMAKE_COMMAND} -DINCLUDE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/include "-DHEADERS=${public_header_arg}"
          -DVERSION=${PROJECT_VERSION} -DOUT=${AUVLAB_ABI_HEADER} -P ${PROJECT_SOURCE_DIR}/cmake/AuvlabAbiTag.cmake
  DEPENDS ${public_header_files} ${PROJECT_SOURCE_DIR}/cmake/AuvlabAbiTag.cmake
  COMMENT "plugin ABI tag" VERBATIM)
add_custom_target(auvlab_abi_tag DEPENDS ${AUVLAB_ABI_HEADER})
add_dependencies(auvlab_core auvlab_abi_tag)
target_include_directories(auvlab_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<BUILD_INTERFACE:${AUVLAB_GENERATED_INCLUDE}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(auvlab_core
  PUBLIC Eigen3::Eigen
  PRIVATE yaml-cpp fcl ccd assimp::assimp auvlab::bullet spdlog::spdlog nlohmann_json::nlohmann_json Threads::Threads)
file(RELATIVE_PATH lib_to_data ${CMAKE_INSTALL_FULL_LIBDIR} ${CMAKE_INSTALL_FULL_DATADIR}/auvlab)
target_compile_definitions(auvlab_core PRIVATE AUVLAB_VERSION="${PROJECT_VERSION}" AUVLAB_LIB_TO_DATA="${lib_to_data}")
target_link_libraries(auvlab_core PRIVATE ${CMAKE_DL_LIBS})
set_target_properties(auvlab_core PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib EXPORT_NAME core)
auvlab_warnings(auvlab_core)

add_executable(auvlab app/main.cpp)
target_link_libraries(auvlab PRIVATE auvlab::core CLI11::CLI11 spdlog::spdlog)
auvlab_warnings(auvlab)
set_target_properties(auvlab PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin
  INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

# The report script and the viewer's page where the core looks for them (common/install_layout.h):
# BUILD/share/auvlab/{report,view}.
foreach(file auvlab_report.py experiment_files.py paired.py seed_stats.py seed_tables.py)
  configure_file(${PROJECT_SOURCE_DIR}/tools/report/${file} ${CMAKE_BINARY_DIR}/share/auvlab/report/${file} COPYONLY)
endforeach()
foreach(file episode_view.html episode_view.js)
  configure_file(${PROJECT_SOURCE_DIR}/tools/view/${file} ${CMAKE_BINARY_DIR}/share/auvlab/view/${file} COPYONLY)
endforeach()
# `auvlab tune`'s driver (Optuna), found as the report script is: BUILD/share/auvlab/tune.
configure_file(${PROJECT_SOURCE_DIR}/tools/tune/auvlab_tune.py ${CMAKE_BINARY_DIR}/share/auvlab/tune/auvlab_tune.py COPYONLY)

install(TARGETS auvlab_core EXPORT auvlabTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS auvlab RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
foreach(h IN LISTS AUVLAB_PUBLIC_HEADERS)
  get_filename_component(dir ${h} DIRECTORY)
  install(FILES include/${h} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/${dir})
endforeach()
install(FILES ${AUVLAB_ABI_HEADER} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/auvlab/plugin_api)
