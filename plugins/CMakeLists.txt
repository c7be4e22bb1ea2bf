# The backends other than planners and learners, one folder per role, each built as a plugin the core
# loads by name (docs/plugins.md):
#   collision_bullet/  the Bullet collision world (the built-in one is FCL, in the core)
# The OMPL planner plugins are in planners/ and the LibTorch learner plugins in learners/, beside this
# folder (the design's top-level layout). Their interfaces are the core's public headers under
# auvlab/plugin_api/ (learner, planner, registry) and auvlab/world/collision_world.h.
add_subdirectory(collision_bullet)
