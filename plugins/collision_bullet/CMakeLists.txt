# The Bullet collision backend, an independent cross-check of the built-in FCL backend (the collision
# suite runs against both).
add_library(auvlab_plugin_collision_bullet MODULE bullet_collision_world.cpp)
target_link_libraries(auvlab_plugin_collision_bullet PRIVATE auvlab::core auvlab::bullet)
set_target_properties(auvlab_plugin_collision_bullet PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${AUVLAB_PLUGIN_OUTPUT_DIR} CXX_VISIBILITY_PRESET hidden)
auvlab_warnings(auvlab_plugin_collision_bullet)
