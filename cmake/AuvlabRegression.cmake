# auvlab_add_regression_suite(NAME SUITE RECORD [PLUGINS target...] [CASES case...] [JOBS n])
#
# Registers a collision-regression suite (`auvlab regress`, docs/regression-tests.md) with ctest: one
# test NAME.CASE per case, each `auvlab regress SUITE --check RECORD --case CASE`, with the PLUGINS
# (targets of this project) loaded by --plugin, so that a change to a plugin that collides more, comes
# closer to obstacles or leaves the recorded trajectories fails the project's own `ctest`. The cases
# are read from the suite with `auvlab regress SUITE --list` when CMake configures, unless CASES names
# them. Each test reruns its case into its own folder under the build tree (tests may run in parallel).
# Tests carry the label `collision-regression`; a case that regresses exits 6, which ctest reports as a
# failure with the case's findings and the command that replays the episode.
#
# Record the baseline once, and again after a deliberate change (reviewed in the record's diff):
#   auvlab --plugin PLUGIN.so regress SUITE --record RECORD
#
# AUVLAB_EXECUTABLE names the auvlab binary (set by auvlabConfig.cmake; in auvlab's own tree, the
# `auvlab` target).
function(auvlab_add_regression_suite name)
  cmake_parse_arguments(R "" "SUITE;RECORD;JOBS" "PLUGINS;CASES" ${ARGN})
  if(NOT R_SUITE OR NOT R_RECORD)
    message(FATAL_ERROR "auvlab_add_regression_suite(${name}): SUITE and RECORD are required")
  endif()
  get_filename_component(suite "${R_SUITE}" ABSOLUTE)
  get_filename_component(record "${R_RECORD}" ABSOLUTE)
  set(exe "${AUVLAB_EXECUTABLE}")
  if(TARGET auvlab)
    set(exe "$<TARGET_FILE:auvlab>")
  endif()
  set(plugin_args)
  foreach(plugin IN LISTS R_PLUGINS)
    list(APPEND plugin_args --plugin "$<TARGET_FILE:${plugin}>")
  endforeach()
  set(cases ${R_CASES})
  if(NOT cases)
    execute_process(COMMAND "${AUVLAB_EXECUTABLE}" regress "${suite}" --list
                    OUTPUT_VARIABLE listed ERROR_VARIABLE error RESULT_VARIABLE rc)
    if(NOT rc EQUAL 0)
      message(FATAL_ERROR "auvlab_add_regression_suite(${name}): `auvlab regress ${suite} --list` failed: ${error}")
    endif()
    string(REPLACE "\n" ";" cases "${listed}")
    list(FILTER cases EXCLUDE REGEX "^$")
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${suite}")
  endif()
  foreach(case IN LISTS cases)
    add_test(NAME ${name}.${case}
             COMMAND ${exe} ${plugin_args} regress "${suite}" --check "${record}" --case "${case}"
                     --work "${CMAKE_CURRENT_BINARY_DIR}/${name}.check/${case}"
                     --junit "${CMAKE_CURRENT_BINARY_DIR}/${name}.check/${case}.xml")
    set_tests_properties(${name}.${case} PROPERTIES LABELS collision-regression)
  endforeach()
endfunction()
