# Planner plugins. ompl/: RRTConnect, RRT*, PRM*, BIT* and Informed RRT* from OMPL, one MODULE.
if(NOT TARGET auvlab::ompl)
  message(WARNING "OMPL not found: planner plugins are not built")
  return()
endif()
add_library(auvlab_plugin_ompl MODULE ompl/ompl_planner.cpp ompl/ompl_plugin.cpp)
target_link_libraries(auvlab_plugin_ompl PRIVATE auvlab::core auvlab::ompl)
set_target_properties(auvlab_plugin_ompl PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${AUVLAB_PLUGIN_OUTPUT_DIR} PREFIX "lib" CXX_VISIBILITY_PRESET hidden)
auvlab_warnings(auvlab_plugin_ompl)
