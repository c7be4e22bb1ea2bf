# GoogleTest suites, run through ctest (ctest -L LABEL; docs/testing.md lists them with their times).
# A test's folder is its label; fixtures/ holds the plugins the tests load, fuzz/ and sanitizers/ the
# tools of scripts/fuzz.sh and scripts/sanitize.sh.
#   unit         each test a few seconds at most, in-process (scripts/test.sh -L unit: the fast loop)
#   collision    FCL and Bullet against the brute-force reference
#   regression   golden poses and episodes of the shipped scenes
#   planning     the OMPL planners (time-bounded) and the supervisor
#   learning     the learners' updates, training, checkpoints and seeded learning tests (minutes each)
#   integration  what drives the `auvlab` binary or another program: command line, experiments, view
#                page, install, crash test, Python
#   slurm        against a real single-node Slurm
include(GoogleTest)

add_library(auvlab_test_support INTERFACE)
target_compile_definitions(auvlab_test_support INTERFACE
  AUVLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}" AUVLAB_BINARY_DIR="${CMAKE_BINARY_DIR}")
target_include_directories(auvlab_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(auvlab_test_support INTERFACE auvlab::core GTest::gtest GTest::gtest_main)

# auvlab_test(NAME LABEL SOURCES... [LIBS ...])
function(auvlab_test name label)
  cmake_parse_arguments(T "" "" "LIBS" ${ARGN})
  add_executable(${name} ${T_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE auvlab_test_support ${T_LIBS})
  auvlab_warnings(${name})
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
endfunction()

auvlab_test(test_config unit unit/test_config.cpp)
auvlab_test(test_noise unit unit/test_noise.cpp)
auvlab_test(test_current unit unit/test_current.cpp)
auvlab_test(test_dynamics unit unit/test_dynamics.cpp)
auvlab_test(test_env unit unit/test_env.cpp)
auvlab_test(test_cli integration integration/test_cli.cpp integration/test_plugin_commands.cpp)
target_link_libraries(test_cli PRIVATE nlohmann_json::nlohmann_json)
auvlab_test(test_stop_signal unit unit/test_stop_signal.cpp)
auvlab_test(test_input_contract integration integration/test_input_contract.cpp integration/test_input_contract_files.cpp)
add_dependencies(test_input_contract auvlab auvlab_plugin_ompl auvlab_plugin_baselines)
auvlab_test(test_collision collision collision/test_collision.cpp LIBS fcl ccd auvlab::bullet)
add_dependencies(test_collision auvlab_plugin_collision_bullet)
auvlab_test(test_seabed_field collision collision/test_seabed_field.cpp)
auvlab_test(test_regression regression regression/test_regression.cpp)

# Plugin libraries for the loader's tests (a good one, a wrong ABI, no entry symbols), kept out of the
# main plugin folder so `auvlab plugins` does not list them.
set(AUVLAB_TEST_PLUGIN_DIR ${CMAKE_BINARY_DIR}/test-plugins)
foreach(lib test_agent_plugin bad_abi no_symbols)
  add_library(auvlab_plugin_${lib} MODULE fixtures/plugins/${lib}.cpp)
  target_link_libraries(auvlab_plugin_${lib} PRIVATE auvlab::core)
  set_target_properties(auvlab_plugin_${lib} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${AUVLAB_TEST_PLUGIN_DIR}
                        CXX_VISIBILITY_PRESET hidden)
endforeach()
# The plugin a collision-regression suite is recorded with, and a changed build of it (same alias, same
# file name, another folder) that steers at obstacles: tests/integration/test_regress.cpp.
foreach(variant steer steer_closer)
  add_library(auvlab_plugin_test_${variant} MODULE fixtures/plugins/test_steer_plugin.cpp)
  target_link_libraries(auvlab_plugin_test_${variant} PRIVATE auvlab::core)
  set_target_properties(auvlab_plugin_test_${variant} PROPERTIES OUTPUT_NAME auvlab_plugin_test_steer
                        LIBRARY_OUTPUT_DIRECTORY ${AUVLAB_TEST_PLUGIN_DIR}/${variant} CXX_VISIBILITY_PRESET hidden)
endforeach()
target_compile_definitions(auvlab_plugin_test_steer_closer PRIVATE AUVLAB_TEST_STEER_CLOSER)
target_compile_definitions(test_cli PRIVATE AUVLAB_TEST_PLUGIN_DIR="${AUVLAB_TEST_PLUGIN_DIR}")
add_dependencies(test_cli auvlab auvlab_plugin_bad_abi auvlab_plugin_ompl)
auvlab_test(test_regress integration integration/test_regress.cpp LIBS auvlab_app)
target_compile_definitions(test_regress PRIVATE AUVLAB_TEST_PLUGIN_DIR="${AUVLAB_TEST_PLUGIN_DIR}")
add_dependencies(test_regress auvlab auvlab_plugin_test_steer auvlab_plugin_test_steer_closer auvlab_plugin_ompl)
# The project's own collision-regression suite, run by the command users run (tests/regression/suites/).
add_test(NAME Regression.ShippedScenesSuite
  COMMAND $<TARGET_FILE:auvlab> regress ${CMAKE_CURRENT_SOURCE_DIR}/regression/suites/shipped.yaml
          --check ${CMAKE_CURRENT_SOURCE_DIR}/regression/suites/shipped.record --jobs 2
          --work ${CMAKE_CURRENT_BINARY_DIR}/shipped.check --junit ${CMAKE_CURRENT_BINARY_DIR}/shipped.check.xml)
set_tests_properties(Regression.ShippedScenesSuite PROPERTIES LABELS regression TIMEOUT 300)
auvlab_test(test_plugins unit unit/test_plugins.cpp)
# The plugin API's header list (core/CMakeLists.txt) and the script that hashes it into the ABI tag (the
# test runs that script with cmake -P, so it is an integration test).
get_property(public_headers GLOBAL PROPERTY AUVLAB_PUBLIC_HEADERS)
list(JOIN public_headers " " public_headers)
auvlab_test(test_plugin_abi integration integration/test_plugin_abi.cpp)
get_property(core_include_dirs GLOBAL PROPERTY AUVLAB_CORE_INCLUDE_DIRS)
list(JOIN core_include_dirs " " core_include_dirs)
target_compile_definitions(test_plugin_abi PRIVATE AUVLAB_PUBLIC_HEADER_LIST="${public_headers}"
  AUVLAB_CORE_INCLUDE_DIR_LIST="${core_include_dirs}" AUVLAB_CMAKE_COMMAND="${CMAKE_COMMAND}")
# The layers of core/ (core/CMakeLists.txt's AUVLAB_LAYERS): the folders' include graph and the build's
# include roots (it reads compile_commands.json, so it is an integration test).
get_property(layers GLOBAL PROPERTY AUVLAB_LAYERS)
list(JOIN layers " " layers)
auvlab_test(test_layers integration integration/test_layers.cpp)
target_compile_definitions(test_layers PRIVATE AUVLAB_LAYER_LIST="${layers}")
target_link_libraries(test_layers PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(test_plugins PRIVATE AUVLAB_TEST_PLUGIN_DIR="${AUVLAB_TEST_PLUGIN_DIR}")
add_dependencies(test_plugins auvlab_plugin_test_agent_plugin auvlab_plugin_bad_abi auvlab_plugin_no_symbols auvlab auvlab_plugin_ompl)
if(TARGET auvlab_plugin_dhea_mecd)
  auvlab_test(test_learner_plugins unit unit/test_learner_plugins.cpp)
  add_dependencies(test_learner_plugins auvlab_plugin_dhea_mecd auvlab_plugin_baselines)
endif()
auvlab_test(test_planners planning planning/test_planners.cpp)
target_link_libraries(test_planners PRIVATE nlohmann_json::nlohmann_json)
# Time-bounded planning: run alone so a concurrent test does not steal its budget.
set_property(TARGET test_planners APPEND PROPERTY CTEST_DISCOVERED_TEST_PROPERTIES RUN_SERIAL TRUE)
add_dependencies(test_planners auvlab_plugin_ompl auvlab)
auvlab_test(test_supervisor planning planning/test_supervisor.cpp)
add_dependencies(test_supervisor auvlab_plugin_ompl)

# Learner tests (LibTorch): only when the learners are built.
if(TARGET auvlab_dhea_network)
  auvlab_test(test_sum_tree unit unit/test_sum_tree.cpp LIBS auvlab_learning_common)
  auvlab_test(test_dhea_network unit unit/test_dhea_network.cpp unit/dhea_reference.cpp LIBS auvlab_dhea_network)
  auvlab_test(test_dnnl_gemm unit unit/test_dnnl_gemm.cpp LIBS auvlab_torch_kernels)
  auvlab_test(test_flat_adam unit unit/test_flat_adam.cpp LIBS auvlab_torch_kernels)
  auvlab_test(test_caching_cpu_allocator unit unit/test_caching_cpu_allocator.cpp LIBS auvlab_torch_kernels)
  auvlab_test(test_dhea_update learning learning/test_dhea_update.cpp LIBS auvlab_dhea_learner)
  auvlab_test(test_dhea_paper learning learning/test_dhea_paper.cpp LIBS auvlab_dhea_learner)
  auvlab_test(test_dhea_training learning learning/test_dhea_training.cpp)
  add_dependencies(test_dhea_training auvlab auvlab_plugin_dhea_mecd)
  auvlab_test(test_dhea_learning learning learning/test_dhea_learning.cpp)
  target_link_libraries(test_dhea_learning PRIVATE nlohmann_json::nlohmann_json)
  add_dependencies(test_dhea_learning auvlab auvlab_plugin_dhea_mecd)
  auvlab_test(test_baselines unit unit/test_baselines.cpp LIBS auvlab_baselines)
  auvlab_test(test_update_schedule unit unit/test_update_schedule.cpp LIBS auvlab_baselines auvlab_dhea_learner)
  auvlab_test(test_baseline_learning learning learning/test_baseline_learning.cpp)
  target_link_libraries(test_baseline_learning PRIVATE nlohmann_json::nlohmann_json)
  add_dependencies(test_baseline_learning auvlab auvlab_plugin_baselines)
endif()

# The experiment runner and the report (drives the binary; trains tiny DHEA-MECD cells).
if(TARGET auvlab_plugin_dhea_mecd)
  auvlab_test(test_experiment integration integration/test_experiment.cpp)
  target_link_libraries(test_experiment PRIVATE nlohmann_json::nlohmann_json)
  add_dependencies(test_experiment auvlab auvlab_plugin_dhea_mecd)
endif()
# `auvlab tune` (issue 38): a real Optuna study of tiny DQN trials, its records, a stop and --resume.
if(TARGET auvlab_plugin_baselines)
  auvlab_test(test_tune integration integration/test_tune.cpp)
  target_link_libraries(test_tune PRIVATE nlohmann_json::nlohmann_json)
  add_dependencies(test_tune auvlab auvlab_plugin_baselines)
endif()
auvlab_test(test_episode_view unit unit/test_episode_view.cpp LIBS auvlab_app)
target_link_libraries(test_episode_view PRIVATE nlohmann_json::nlohmann_json)

# `auvlab view`'s page in headless Chromium (Debian's chromium, software WebGL): it loads without a
# console error, the canvas is drawn, and the time slider moves the vehicle (issue 17).
add_test(NAME View.ThePageLoadsDrawsAndReplaysInHeadlessChromium
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/scripts/test_view.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(View.ThePageLoadsDrawsAndReplaysInHeadlessChromium PROPERTIES LABELS integration TIMEOUT 300)

# `auvlab report`'s page (issue 39): report.html holds report.md's tables, header and rows, cell for cell,
# and headless Chromium shows them row by row beside the figures; the report says on stderr what it does.
add_test(NAME Report.ThePageHoldsEveryTableRowByRowAndChromiumShowsIt
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/scripts/test_report_page.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(Report.ThePageHoldsEveryTableRowByRowAndChromiumShowsIt PROPERTIES LABELS integration TIMEOUT 300)

# The Slurm backend against a real single-node Slurm, started for these tests and stopped after them
# (scripts/slurm-local.sh; the stop fails if a daemon is left running).
if(TARGET auvlab_plugin_dhea_mecd)
  set(AUVLAB_SLURM_TEST_DIR ${CMAKE_BINARY_DIR}/slurm-test-cluster)
  add_test(NAME SlurmCluster.Start COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/slurm-local.sh start ${AUVLAB_SLURM_TEST_DIR})
  add_test(NAME SlurmCluster.StopLeavesNothingRunning COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/slurm-local.sh stop ${AUVLAB_SLURM_TEST_DIR})
  set_tests_properties(SlurmCluster.Start PROPERTIES FIXTURES_SETUP slurm_cluster LABELS slurm)
  set_tests_properties(SlurmCluster.StopLeavesNothingRunning PROPERTIES FIXTURES_CLEANUP slurm_cluster LABELS slurm)
  add_executable(test_slurm slurm/test_slurm.cpp)
  target_link_libraries(test_slurm PRIVATE auvlab_test_support nlohmann_json::nlohmann_json)
  auvlab_warnings(test_slurm)
  add_dependencies(test_slurm auvlab auvlab_plugin_dhea_mecd)
  gtest_discover_tests(test_slurm DISCOVERY_TIMEOUT 60 PROPERTIES LABELS slurm FIXTURES_REQUIRED slurm_cluster
    ENVIRONMENT "SLURM_CONF=${AUVLAB_SLURM_TEST_DIR}/slurm.conf" TIMEOUT 900)
endif()

# The installed package: install, build examples/agent_plugin against it, run it (issue 17).
add_test(NAME Install.AnOutOfTreePluginBuildsAgainstTheInstalledPackageAndRuns
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/scripts/test_install.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(Install.AnOutOfTreePluginBuildsAgainstTheInstalledPackageAndRuns PROPERTIES
  LABELS integration TIMEOUT 600)

# The Python module's tests (pytest, Debian's python3-pytest), against the built module and binary.
if(TARGET _auvlab)
  add_test(NAME Python.Pytest COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/integration/python)
  set_tests_properties(Python.Pytest PROPERTIES LABELS integration TIMEOUT 600 ENVIRONMENT
    "PYTHONPATH=${CMAKE_BINARY_DIR}/python;AUVLAB_BINARY=${CMAKE_BINARY_DIR}/bin/auvlab;PYTHONDONTWRITEBYTECODE=1")
endif()

# The dependency audit (scripts/audit-deps.py) flags a file from no package and passes packaged ones.
add_test(NAME AuditDeps.FlagsUnpackagedFiles COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/scripts/test_audit_deps.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(AuditDeps.FlagsUnpackagedFiles PROPERTIES LABELS integration)

# The byte-identity check of seeded outputs (scripts/compare-runs.py, used by scripts/seeded-identity.sh):
# equal reruns pass with their timings ignored, a changed, missing or extra file fails, named.
add_test(NAME CompareRuns.IgnoresTimingsAndNamesEveryDifference COMMAND bash
         ${CMAKE_CURRENT_SOURCE_DIR}/integration/scripts/test_compare_runs.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(CompareRuns.IgnoresTimingsAndNamesEveryDifference PROPERTIES LABELS integration TIMEOUT 300)

# Tuned values into an experiment file (scripts/apply-tuned.py): studies' bests in, ablations keep their
# switch, comments and untuned entries untouched, idempotent.
add_test(NAME ApplyTuned.EntriesTakeTheirStudysBestAndAblationsKeepTheirSwitch COMMAND bash
         ${CMAKE_CURRENT_SOURCE_DIR}/integration/scripts/test_apply_tuned.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(ApplyTuned.EntriesTakeTheirStudysBestAndAblationsKeepTheirSwitch PROPERTIES LABELS integration)

# The shipped grids' learner entries are the committed studies' best values (a study rerun or an entry
# edited by hand without scripts/apply-tuned.py fails here, naming the entry).
foreach(grid paper-heldout paper)
  add_test(NAME ApplyTuned.TheShippedGridsHoldTheirStudysValues_${grid} COMMAND python3
           ${PROJECT_SOURCE_DIR}/scripts/apply-tuned.py ${PROJECT_SOURCE_DIR}/experiments/${grid}.yaml
           ${PROJECT_SOURCE_DIR}/docs/results/paper-heldout/tuning --check)
  set_tests_properties(ApplyTuned.TheShippedGridsHoldTheirStudysValues_${grid} PROPERTIES LABELS integration)
endforeach()

# Hard stops lose nothing: kill -9 of train, run and experiment at seeded random moments, then resume,
# byte-identical to an uninterrupted run (scripts/crash-test.sh; CI runs 3 trials, one per command).
add_test(NAME CrashSafety.KillNineThenResumeIsByteIdentical COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/crash-test.sh 3 1)
set_tests_properties(CrashSafety.KillNineThenResumeIsByteIdentical PROPERTIES
  LABELS integration ENVIRONMENT "BUILD_DIR=${CMAKE_BINARY_DIR}" TIMEOUT 600 RUN_SERIAL TRUE)
