# Google Benchmark programs. scripts/bench.sh builds them and prints the table.
add_executable(bench_world bench_world.cpp)
target_link_libraries(bench_world PRIVATE auvlab::core benchmark::benchmark)
target_compile_definitions(bench_world PRIVATE AUVLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
auvlab_warnings(bench_world)
set_target_properties(bench_world PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
add_dependencies(bench_world auvlab_plugin_ompl)

if(TARGET auvlab_dhea_learner)
  add_executable(bench_learner bench_learner.cpp)
  target_link_libraries(bench_learner PRIVATE auvlab_dhea_learner benchmark::benchmark)
  target_compile_definitions(bench_learner PRIVATE AUVLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_target_properties(bench_learner PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
endif()
