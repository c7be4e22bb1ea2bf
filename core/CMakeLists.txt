# auvlab::core: the world (scene files, meshes, collision, dynamics, current, noise), the tracking
# environment, the built-in agents, the plugin API and the supervisor, and the run machinery. No torch
# here: learners are plugins. The application layer (experiments, Slurm, status, report, `auvlab view`
# of a run directory, collision regression, tuning, the planner benchmark and the command line) is
# core/app, built into the `auvlab` executable and not into the library users link.
#
# Layers, lowest first (docs/world.md draws them). Each folder core/LAYER holds one layer: its headers
# under LAYER/include/auvlab/LAYER/ (the #include spelling "auvlab/LAYER/x.h") and its sources under
# LAYER/src/. A layer is an OBJECT library that sees only its own headers and those of the layers below
# it, so an #include that points up fails to build (tests/integration/test_layers.cpp checks the graph
# of the folders too).
set(AUVLAB_CORE_LAYERS common config scene world execution env agents plugin_api supervisor run)
set_property(GLOBAL PROPERTY AUVLAB_LAYERS ${AUVLAB_CORE_LAYERS} app)

# auvlab_layer(NAME SOURCES...): the layer's OBJECT library auvlab_layer_NAME, linking the layer below
# (and so every lower one) for its headers.
set(below "")
function(auvlab_layer name)
  add_library(auvlab_layer_${name} OBJECT ${ARGN})
  target_include_directories(auvlab_layer_${name}
    PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/${name}/include>
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/${name}/src)
  if(below)
    target_link_libraries(auvlab_layer_${name} PUBLIC auvlab_layer_${below})
  endif()
  auvlab_warnings(auvlab_layer_${name})
  set(below ${name} PARENT_SCOPE)
endfunction()

auvlab_layer(common
  common/src/error.cpp common/src/file_io.cpp common/src/install_layout.cpp common/src/loaded_library.cpp
  common/src/process.cpp common/src/revision.cpp common/src/rng.cpp common/src/stop_signal.cpp)
auvlab_layer(config config/src/config_node.cpp config/src/params.cpp config/src/schema.cpp)
auvlab_layer(scene scene/src/scene_loader.cpp)
auvlab_layer(world
  world/src/display_mesh.cpp world/src/fcl_collision_world.cpp world/src/height_field.cpp
  world/src/mesh.cpp world/src/noise.cpp world/src/ocean_current.cpp world/src/scene_assets.cpp
  world/src/targets.cpp world/src/vehicle.cpp)
auvlab_layer(execution execution/src/execution_layer.cpp)
auvlab_layer(env env/src/observation.cpp env/src/tracking_env.cpp)
auvlab_layer(agents agents/src/builtin_agents.cpp)
auvlab_layer(plugin_api plugin_api/src/planner.cpp plugin_api/src/planner_agent.cpp plugin_api/src/registry.cpp)
auvlab_layer(supervisor supervisor/src/supervisor.cpp)
auvlab_layer(run
  run/src/checkpoint.cpp run/src/compute_kernels.cpp run/src/episode_runner.cpp run/src/episode_view.cpp
  run/src/job_agent.cpp run/src/run_directory.cpp run/src/run_lock.cpp run/src/trainer.cpp)

# What the layers use beyond each other (headers only for an OBJECT library; auvlab_core links them).
target_link_libraries(auvlab_layer_common PUBLIC Eigen3::Eigen)
foreach(layer config scene run)
  target_link_libraries(auvlab_layer_${layer} PRIVATE yaml-cpp)
endforeach()
target_link_libraries(auvlab_layer_world PRIVATE fcl ccd assimp::assimp auvlab::bullet)
foreach(layer world plugin_api supervisor run)
  target_link_libraries(auvlab_layer_${layer} PRIVATE spdlog::spdlog)
endforeach()
target_link_libraries(auvlab_layer_run PRIVATE nlohmann_json::nlohmann_json)

# The binary's own revision, fixed when it is built (not read from whatever tree is current when it
# runs): regenerated at every build, rewritten only when it changes (only common/src/revision.cpp reads it).
set(AUVLAB_REVISION_HEADER ${CMAKE_BINARY_DIR}/generated/auvlab_revision.h)
add_custom_target(auvlab_revision
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${AUVLAB_REVISION_HEADER}
          -P ${PROJECT_SOURCE_DIR}/cmake/AuvlabRevision.cmake
  BYPRODUCTS ${AUVLAB_REVISION_HEADER}
  COMMENT "git revision" VERBATIM)
add_dependencies(auvlab_layer_common auvlab_revision)
target_include_directories(auvlab_layer_common PRIVATE ${CMAKE_BINARY_DIR}/generated)
file(RELATIVE_PATH lib_to_data ${CMAKE_INSTALL_FULL_LIBDIR} ${CMAKE_INSTALL_FULL_DATADIR}/auvlab)
target_compile_definitions(auvlab_layer_common PRIVATE AUVLAB_LIB_TO_DATA="${lib_to_data}")
target_compile_definitions(auvlab_layer_run PRIVATE AUVLAB_VERSION="${PROJECT_VERSION}")

# The public headers: the plugin API, what a plugin built outside the tree includes (the agent, learner,
# planner and collision interfaces and what they include; not TrackingEnv: agents see it through
# env/agent_view.h, learners see only the observation). They are installed and their hash is the ABI
# tag; the other headers stay private (tests/integration/test_plugin_abi.cpp checks the list is closed
# under #include and that a change to a private header keeps the tag). auvlab/LAYER/x.h is
# core/LAYER/include/auvlab/LAYER/x.h.
set(AUVLAB_PUBLIC_HEADERS
  auvlab/agents/agent.h auvlab/common/enum_names.h auvlab/common/error.h
  auvlab/common/math.h auvlab/common/rng.h auvlab/config/describe.h auvlab/config/params.h
  auvlab/env/agent_view.h auvlab/env/episode_record.h auvlab/env/observation.h
  auvlab/execution/hybrid_action.h auvlab/plugin_api/learner.h auvlab/plugin_api/params.h
  auvlab/plugin_api/planner.h auvlab/plugin_api/registry.h auvlab/plugin_api/typed_params.h
  auvlab/scene/scene_types.h auvlab/world/collision_world.h auvlab/world/height_field.h auvlab/world/mesh.h
  auvlab/world/scene_assets.h auvlab/world/vehicle.h)
set_property(GLOBAL PROPERTY AUVLAB_PUBLIC_HEADERS ${AUVLAB_PUBLIC_HEADERS})
set(AUVLAB_CORE_INCLUDE_DIRS ${AUVLAB_CORE_LAYERS})
list(TRANSFORM AUVLAB_CORE_INCLUDE_DIRS REPLACE "(.+)" "${CMAKE_CURRENT_SOURCE_DIR}/\\1/include")
set_property(GLOBAL PROPERTY AUVLAB_CORE_INCLUDE_DIRS ${AUVLAB_CORE_INCLUDE_DIRS})
set(public_header_files "")
foreach(h IN LISTS AUVLAB_PUBLIC_HEADERS)
  string(REGEX REPLACE "^auvlab/([a-z_]+)/.*" "\\1" layer ${h})
  list(APPEND public_header_files ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/include/${h})
endforeach()
# Their ABI tag (auvlab/plugin_api/abi_tag.h): regenerated when a public header changes.
set(AUVLAB_GENERATED_INCLUDE ${CMAKE_BINARY_DIR}/generated/include)
set(AUVLAB_ABI_HEADER ${AUVLAB_GENERATED_INCLUDE}/auvlab/plugin_api/abi_tag.h)
string(REPLACE ";" "\\;" public_header_arg "${AUVLAB_PUBLIC_HEADERS}")
string(REPLACE ";" "\\;" include_dirs_arg "${AUVLAB_CORE_INCLUDE_DIRS}")
add_custom_command(OUTPUT ${AUVLAB_ABI_HEADER}
  COMMAND ${CMAKE_COMMAND} "-DINCLUDE_DIRS=${include_dirs_arg}" "-DHEADERS=${public_header_arg}"
          -DVERSION=${PROJECT_VERSION} -DOUT=${AUVLAB_ABI_HEADER} -P ${PROJECT_SOURCE_DIR}/cmake/AuvlabAbiTag.cmake
  DEPENDS ${public_header_files} ${PROJECT_SOURCE_DIR}/cmake/AuvlabAbiTag.cmake
  COMMENT "plugin ABI tag" VERBATIM)
add_custom_target(auvlab_abi_tag DEPENDS ${AUVLAB_ABI_HEADER})
add_dependencies(auvlab_layer_plugin_api auvlab_abi_tag)
target_include_directories(auvlab_layer_plugin_api PUBLIC $<BUILD_INTERFACE:${AUVLAB_GENERATED_INCLUDE}>)

# Shared, so the executable and every plugin use one copy of the core (one registry, one typeinfo): the
# layers' objects in one library.
set(layer_objects "")
foreach(layer IN LISTS AUVLAB_CORE_LAYERS)
  list(APPEND layer_objects $<TARGET_OBJECTS:auvlab_layer_${layer}>)
endforeach()
add_library(auvlab_core SHARED ${layer_objects})
add_library(auvlab::core ALIAS auvlab_core)
foreach(dir IN LISTS AUVLAB_CORE_INCLUDE_DIRS)
  target_include_directories(auvlab_core PUBLIC $<BUILD_INTERFACE:${dir}>)
endforeach()
target_include_directories(auvlab_core PUBLIC $<BUILD_INTERFACE:${AUVLAB_GENERATED_INCLUDE}>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(auvlab_core
  PUBLIC Eigen3::Eigen
  PRIVATE yaml-cpp fcl ccd assimp::assimp auvlab::bullet spdlog::spdlog nlohmann_json::nlohmann_json
          Threads::Threads ${CMAKE_DL_LIBS})
set_target_properties(auvlab_core PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib EXPORT_NAME core)

# The application layer: a static library of its own on top of the core, linked by the executable and
# the tests of its commands (the Python module links the core only).
add_library(auvlab_app STATIC
  app/src/child_commands.cpp app/src/episode_view.cpp app/src/experiment.cpp app/src/experiment_cost.cpp
  app/src/experiment_status.cpp app/src/planner_benchmark.cpp app/src/regress.cpp
  app/src/regress_compare.cpp app/src/report.cpp app/src/slurm_backend.cpp)
target_include_directories(auvlab_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/app/include
                                      PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/app/src)
target_link_libraries(auvlab_app PUBLIC auvlab::core PRIVATE yaml-cpp spdlog::spdlog nlohmann_json::nlohmann_json)
auvlab_warnings(auvlab_app)

add_executable(auvlab app/src/main.cpp)
target_link_libraries(auvlab PRIVATE auvlab_app CLI11::CLI11 spdlog::spdlog)
auvlab_warnings(auvlab)
set_target_properties(auvlab PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin
  INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

# The report script and the viewer's page where the core looks for them (common/install_layout.h):
# BUILD/share/auvlab/{report,view}.
foreach(file auvlab_report.py experiment_files.py paired.py seed_stats.py seed_tables.py paper_claims.py)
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
  string(REGEX REPLACE "^auvlab/([a-z_]+)/.*" "\\1" layer ${h})
  install(FILES ${layer}/include/${h} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/${dir})
endforeach()
install(FILES ${AUVLAB_ABI_HEADER} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/auvlab/plugin_api)
