#pragma once
// The surface a collision shape is drawn with: the episode view (run/episode_view.h) and the Python
// environment's pictures draw obstacles with it.
//
// Thread safety: a free function without shared state.

#include "auvlab/world/collision_world.h"
#include "auvlab/world/mesh.h"

namespace auvlab {

/// The display surface of a collision shape in its own frame S: primitives tessellated (24 segments
/// around, triangles facing outwards, axes as in CollisionShape), meshes as they are.
TriangleMesh displayMesh(const CollisionShape& shape);

}  // namespace auvlab
