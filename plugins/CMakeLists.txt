# The backends, one folder per role, each built as a plugin the core loads by name (docs/plugins.md):
#   collision_bullet/  the Bullet collision world (the built-in one is FCL, in the core)
#   planners/          OMPL's planners (planners/ompl/)
#   learners/          the LibTorch learners: DHEA-MECD (learners/dhea_mecd/), the baselines
#                      (learners/baselines/) and what they share (learners/common/)
# Their interfaces are the core's public headers under auvlab/plugin_api/ (learner, planner, registry)
# and auvlab/world/collision_world.h.
add_subdirectory(collision_bullet)
add_subdirectory(planners)
add_subdirectory(learners)
