# Generators of the shipped assets (meshes/ and the generated obstacle lists in scenes/common/).
# Regenerate with: build/bin/auvlab-assetgen --root .   (see docs/scenes.md)
add_executable(auvlab-assetgen assetgen.cpp)
target_link_libraries(auvlab-assetgen PRIVATE auvlab::core)
auvlab_warnings(auvlab-assetgen)
set_target_properties(auvlab-assetgen PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
