# libFuzzer harnesses (AUVLAB_BUILD_FUZZERS=ON with clang; scripts/fuzz.sh configures and runs them).
# The core is built with AUVLAB_SANITIZE=address,undefined,fuzzer-no-link (coverage for the fuzzer),
# each harness links libFuzzer's main.
foreach(harness scene overrides mesh experiment checkpoint)
  add_executable(fuzz_${harness} fuzz_${harness}.cpp)
  target_link_libraries(fuzz_${harness} PRIVATE auvlab_app)  # the core and the application layer
  target_compile_definitions(fuzz_${harness} PRIVATE AUVLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_compile_options(fuzz_${harness} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${harness} PRIVATE -fsanitize=fuzzer)
  set_target_properties(fuzz_${harness} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
endforeach()
