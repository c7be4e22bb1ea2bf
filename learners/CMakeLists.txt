# Learner plugins (LibTorch). Only files here include <torch/torch.h>.
if(NOT Torch_FOUND)
  message(WARNING "LibTorch not found: learner plugins are not built")
  return()
endif()

# Torch-free pieces shared by every learner (replay, sum tree).
add_library(auvlab_learning_common STATIC common/sum_tree.cpp common/replay_buffer.cpp)
target_include_directories(auvlab_learning_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_link_libraries(auvlab_learning_common PUBLIC auvlab::core)
set_target_properties(auvlab_learning_common PROPERTIES POSITION_INDEPENDENT_CODE ON)
auvlab_warnings(auvlab_learning_common)

# Dense layers and batched products on oneDNN's sgemm (common/dnnl_gemm.h) and the one-pass Adam on
# flat parameters (common/flat_adam.h), for every torch learner.
add_library(auvlab_torch_kernels STATIC common/dnnl_gemm.cpp common/flat_adam.cpp common/caching_cpu_allocator.cpp)
target_include_directories(auvlab_torch_kernels PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_link_libraries(auvlab_torch_kernels PUBLIC ${TORCH_LIBRARIES} PRIVATE DNNL::dnnl)
set_target_properties(auvlab_torch_kernels PROPERTIES POSITION_INDEPENDENT_CODE ON)
# sqrt without errno, so the Adam loop vectorizes (LibTorch itself is built with it).
set_source_files_properties(common/flat_adam.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
auvlab_warnings(auvlab_torch_kernels)

# The DHEA-MECD networks as a static library, so the tests can use them directly.
add_library(auvlab_dhea_network STATIC dhea_mecd/network.cpp dhea_mecd/fused_encoder.cpp
            dhea_mecd/fused_experts.cpp dhea_mecd/fused_actor.cpp dhea_mecd/zero_state_gru_kernel.cpp
            dhea_mecd/recurrent_gru_kernel.cpp dhea_mecd/dropout_mask.cpp dhea_mecd/encoder_grouping.cpp)
target_include_directories(auvlab_dhea_network PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/dhea_mecd)
# The fused kernels' loops are reductions over rows (means, variances, dot products): reassociation
# lets GCC vectorize them. Still one fixed summation order per build, so runs stay deterministic.
set_source_files_properties(dhea_mecd/fused_encoder.cpp dhea_mecd/fused_experts.cpp dhea_mecd/fused_actor.cpp
                            dhea_mecd/zero_state_gru_kernel.cpp dhea_mecd/recurrent_gru_kernel.cpp
                            PROPERTIES COMPILE_OPTIONS "-fassociative-math;-fno-signed-zeros;-fno-trapping-math")
target_link_libraries(auvlab_dhea_network PUBLIC auvlab_torch_kernels auvlab::core ${TORCH_LIBRARIES})
set_target_properties(auvlab_dhea_network PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The learner as a static library (the plugin and the benchmarks link it), and the plugin.
add_library(auvlab_dhea_learner STATIC dhea_mecd/dhea_mecd_learner.cpp dhea_mecd/recurrent_state.cpp)
target_link_libraries(auvlab_dhea_learner PUBLIC auvlab_dhea_network auvlab_learning_common auvlab_torch_learner auvlab::core
                      PRIVATE nlohmann_json::nlohmann_json)
set_target_properties(auvlab_dhea_learner PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_library(auvlab_plugin_dhea_mecd MODULE dhea_mecd/plugin.cpp)
target_link_libraries(auvlab_plugin_dhea_mecd PRIVATE auvlab_dhea_learner)
set_target_properties(auvlab_plugin_dhea_mecd PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${AUVLAB_PLUGIN_OUTPUT_DIR}
                      CXX_VISIBILITY_PRESET hidden)

# The bases every LibTorch learner shares (common/torch_learner.h, and common/replay_learner.h for the
# off-policy ones); then the baseline learners (baselines/): one static library (tests link it) and one
# plugin.
add_library(auvlab_torch_learner STATIC common/torch_learner.cpp common/replay_learner.cpp)
target_include_directories(auvlab_torch_learner PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_link_libraries(auvlab_torch_learner PUBLIC auvlab_learning_common auvlab_torch_kernels ${TORCH_LIBRARIES}
                      PRIVATE nlohmann_json::nlohmann_json)
set_target_properties(auvlab_torch_learner PROPERTIES POSITION_INDEPENDENT_CODE ON)
auvlab_warnings(auvlab_torch_learner)
add_library(auvlab_baselines STATIC baselines/dqn.cpp baselines/pdqn.cpp baselines/ddpg.cpp baselines/sac.cpp
                                    baselines/on_policy.cpp)
target_include_directories(auvlab_baselines PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/baselines)
target_link_libraries(auvlab_baselines PUBLIC auvlab_torch_learner)
set_target_properties(auvlab_baselines PROPERTIES POSITION_INDEPENDENT_CODE ON)
auvlab_warnings(auvlab_baselines)
add_library(auvlab_plugin_baselines MODULE baselines/plugin.cpp)
target_link_libraries(auvlab_plugin_baselines PRIVATE auvlab_baselines)
set_target_properties(auvlab_plugin_baselines PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${AUVLAB_PLUGIN_OUTPUT_DIR}
                      CXX_VISIBILITY_PRESET hidden)
