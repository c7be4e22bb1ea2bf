// Meshes from bytes, in every format the shipped scenes and the tests hand to assimp: the first byte
// picks the file's extension (OBJ, binary or ASCII STL, PLY), the rest is the file. Loaded and checked as
// a scene's mesh is (loadMesh: assimp, then meshProblem()).
#include "auvlab/world/mesh.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  static const char* kExtensions[] = {".obj", ".stl", ".ply"};
  const std::string name = std::string("mesh") + kExtensions[data[0] % 3];
  const std::string file = auvlab::fuzz::writeInput(auvlab::fuzz::workDir() / name, data + 1, size - 1);
  auvlab::fuzz::expectOnlyConfigErrors([&] { auvlab::loadMesh(file); });
  return 0;
}
