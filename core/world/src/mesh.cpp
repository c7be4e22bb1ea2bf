#include "auvlab/world/mesh.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include "auvlab/common/error.h"
#include "auvlab/common/file_io.h"

namespace auvlab {

Aabb TriangleMesh::bounds() const {
  Aabb box;
  for (const auto& v : vertices) box.extend(v);
  return box;
}

namespace {
void appendNode(const aiScene* scene, const aiNode* node, const aiMatrix4x4& parent, const Vec3& scale,
                TriangleMesh& out) {
  const aiMatrix4x4 transform = parent * node->mTransformation;
  for (unsigned m = 0; m < node->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[node->mMeshes[m]];
    const int base = static_cast<int>(out.vertices.size());
    for (unsigned i = 0; i < mesh->mNumVertices; ++i) {
      const aiVector3D p = transform * mesh->mVertices[i];
      out.vertices.emplace_back(p.x * scale.x(), p.y * scale.y(), p.z * scale.z());
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines carry no surface
      out.triangles.emplace_back(base + static_cast<int>(face.mIndices[0]),
                                 base + static_cast<int>(face.mIndices[1]),
                                 base + static_cast<int>(face.mIndices[2]));
    }
  }
  for (unsigned c = 0; c < node->mNumChildren; ++c)
    appendNode(scene, node->mChildren[c], transform, scale, out);
}
}  // namespace

std::string meshProblem(const TriangleMesh& mesh) {
  const long n = static_cast<long>(mesh.vertices.size());
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
    if (!mesh.vertices[i].allFinite()) return "vertex " + std::to_string(i) + " is not finite";
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k)
      if (mesh.triangles[t][k] < 0 || mesh.triangles[t][k] >= n)
        return "triangle " + std::to_string(t) + " indexes vertex " + std::to_string(mesh.triangles[t][k]) +
               " of " + std::to_string(n);
  bool surface = false;
  for (const auto& t : mesh.triangles) {
    const Vec3 &a = mesh.vertices[t[0]], &b = mesh.vertices[t[1]], &c = mesh.vertices[t[2]];
    surface = surface || (b - a).cross(c - a).norm() > 1e-12;
  }
  if (!surface)
    return mesh.triangles.empty() ? "has no triangles" : "every triangle is degenerate (zero area)";
  const Aabb box = mesh.bounds();
  if (box.min.cwiseAbs().maxCoeff() > kMaxMeshCoordinate ||
      box.max.cwiseAbs().maxCoeff() > kMaxMeshCoordinate)
    return "extends beyond +-" + std::to_string(static_cast<long>(kMaxMeshCoordinate)) +
           " m (scale or units wrong?)";
  return {};
}

TriangleMesh loadMesh(const std::string& file, const Vec3& scale) {
  const SourceLocation at{file, 0, 0};
  std::string refused;
  const PathKind kind = pathKind(file, &refused);
  if (kind == PathKind::Directory) throw ConfigError(at, "cannot load mesh: is a directory");
  if (kind == PathKind::Unusable) throw ConfigError(at, "cannot load mesh: " + refused);
  // A pipe would block the reader forever and a device has no end: only regular files are read.
  if (kind == PathKind::Other)
    throw ConfigError(at, "cannot load mesh: is not a regular file (a device, pipe or socket)");
  // Only the formats the shipped scenes use and tests/fuzz/fuzz_mesh.cpp fuzzes. assimp picks its
  // importer by the extension, so no other importer parses the bytes; PLY in particular is out: assimp
  // 5.2's PLY importer never returns on some cut headers (tests/fuzz/regressions/mesh/).
  std::string ext = std::filesystem::path(file).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext != ".obj" && ext != ".stl")
    throw ConfigError(at, "mesh format '" + ext + "' is not read by auvlab (Wavefront .obj and .stl are)");
  Assimp::Importer importer;
  // ValidateDataStructure rejects out-of-range face indices and similar damage before we read it.
  const aiScene* scene = importer.ReadFile(
      file, aiProcess_ValidateDataStructure | aiProcess_Triangulate | aiProcess_SortByPType);
  if (!scene || !scene->mRootNode)
    throw ConfigError(at, std::string("cannot load mesh: ") + importer.GetErrorString());
  // Non-finite vertices are refused before joining: the join compares positions, and a NaN one would be
  // merged into some other vertex and go unseen.
  for (unsigned m = 0; m < scene->mNumMeshes; ++m)
    for (unsigned i = 0; i < scene->mMeshes[m]->mNumVertices; ++i) {
      const aiVector3D& v = scene->mMeshes[m]->mVertices[i];
      if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z))
        throw ConfigError(
            at, "bad mesh: vertex " + std::to_string(i) + " of mesh " + std::to_string(m) + " is not finite");
    }
  scene = importer.ApplyPostProcessing(aiProcess_JoinIdenticalVertices);
  if (!scene) throw ConfigError(at, std::string("cannot load mesh: ") + importer.GetErrorString());
  TriangleMesh out;
  appendNode(scene, scene->mRootNode, aiMatrix4x4(), scale, out);
  if (const std::string problem = meshProblem(out); !problem.empty())
    throw ConfigError(at, "bad mesh: " + problem);
  return out;
}

TriangleMesh transformMesh(const TriangleMesh& mesh, const Iso3& X) {
  TriangleMesh out = mesh;
  for (auto& v : out.vertices) v = X * v;
  return out;
}

std::vector<TriangleMesh> tileMesh(const TriangleMesh& mesh, double tile_size, std::vector<int>* tile_of) {
  const Aabb box = mesh.bounds();
  std::map<std::pair<long, long>, std::pair<TriangleMesh, std::map<int, int>>> tiles;
  std::vector<std::pair<long, long>> key_of;
  key_of.reserve(mesh.triangles.size());
  for (const auto& tri : mesh.triangles) {
    const Vec3 centroid = (mesh.vertices[tri[0]] + mesh.vertices[tri[1]] + mesh.vertices[tri[2]]) / 3.0;
    const auto key = std::make_pair(static_cast<long>(std::floor((centroid.x() - box.min.x()) / tile_size)),
                                    static_cast<long>(std::floor((centroid.y() - box.min.y()) / tile_size)));
    key_of.push_back(key);
    auto& [tile, remap] = tiles[key];
    Eigen::Vector3i local;
    for (int k = 0; k < 3; ++k) {
      auto [it, inserted] = remap.try_emplace(tri[k], static_cast<int>(tile.vertices.size()));
      if (inserted) tile.vertices.push_back(mesh.vertices[tri[k]]);
      local[k] = it->second;
    }
    tile.triangles.push_back(local);
  }
  std::vector<TriangleMesh> out;
  std::map<std::pair<long, long>, int> index;
  out.reserve(tiles.size());
  for (auto& [key, entry] : tiles) {
    index[key] = static_cast<int>(out.size());
    out.push_back(std::move(entry.first));
  }
  if (tile_of) {
    tile_of->clear();
    for (const auto& key : key_of) tile_of->push_back(index[key]);
  }
  return out;
}

bool isClosedMesh(const TriangleMesh& mesh) {
  std::map<std::pair<int, int>, int> edges;
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) ++edges[std::minmax(t[k], t[(k + 1) % 3])];
  return !edges.empty() &&
         std::all_of(edges.begin(), edges.end(), [](const auto& e) { return e.second == 2; });
}

namespace {
/// Whether the ray p + s d (s > 0) crosses triangle abc (Moeller-Trumbore).
bool rayCrosses(const Vec3& p, const Vec3& d, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 e1 = b - a, e2 = c - a, h = d.cross(e2);
  const double det = e1.dot(h);
  if (std::abs(det) < 1e-14) return false;
  const Vec3 s = p - a;
  const double u = s.dot(h) / det;
  if (u < 0 || u > 1) return false;
  const Vec3 q = s.cross(e1);
  const double v = d.dot(q) / det;
  return v >= 0 && u + v <= 1 && e2.dot(q) / det > 0;
}
}  // namespace

bool pointInsideClosedMesh(const TriangleMesh& mesh, const Vec3& p) {
  if (!isClosedMesh(mesh) || mesh.bounds().distance(p) > 0) return false;
  // A direction no axis-aligned mesh edge or face lies along, so the ray does not graze one.
  const Vec3 d = Vec3(0.5773, 0.4082, 0.7071).normalized();
  int crossings = 0;
  for (const auto& t : mesh.triangles)
    crossings += rayCrosses(p, d, mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]);
  return crossings % 2 == 1;
}

void writeObj(const TriangleMesh& mesh, const std::string& file, const std::string& comment) {
  std::ofstream out(file);
  if (!out) throw ConfigError(SourceLocation{file, 0, 0}, "cannot write mesh");
  if (!comment.empty()) out << "# " << comment << "\n";
  out << "# " << mesh.vertices.size() << " vertices, " << mesh.triangles.size() << " triangles\n";
  char buf[96];
  for (const auto& v : mesh.vertices) {
    std::snprintf(buf, sizeof buf, "v %.4f %.4f %.4f\n", v.x(), v.y(), v.z());
    out << buf;
  }
  for (const auto& t : mesh.triangles) out << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << '\n';
}

double pointTriangleDistance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, Vec3* closest) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  Vec3 q;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  const double vc = d1 * d4 - d3 * d2, vb = d5 * d2 - d1 * d6, va = d3 * d6 - d5 * d4;
  if (d1 <= 0 && d2 <= 0) {
    q = a;
  } else if (d3 >= 0 && d4 <= d3) {
    q = b;
  } else if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    q = a + ab * (d1 / (d1 - d3));
  } else if (d6 >= 0 && d5 <= d6) {
    q = c;
  } else if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    q = a + ac * (d2 / (d2 - d6));
  } else if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    q = b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  } else {
    const double denom = 1.0 / (va + vb + vc);
    q = a + ab * (vb * denom) + ac * (vc * denom);
  }
  if (closest) *closest = q;
  return (p - q).norm();
}

double segmentSegmentDistanceSq(const Vec3& p1, const Vec3& q1, const Vec3& p2, const Vec3& q2) {
  const Vec3 d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0, t = 0;
  if (a <= 1e-300 && e <= 1e-300) return r.squaredNorm();
  if (a <= 1e-300) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= 1e-300) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > 0 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0) {
        t = 0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1) {
        t = 1;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return (p1 + d1 * s - (p2 + d2 * t)).squaredNorm();
}

double segmentTriangleDistance(const Vec3& p, const Vec3& q, const Vec3& a, const Vec3& b, const Vec3& c) {
  if (p == q) return pointTriangleDistance(p, a, b, c);
  const Vec3 n = (b - a).cross(c - a);
  const double sp = n.dot(p - a), sq = n.dot(q - a);
  if ((sp <= 0 && sq >= 0) || (sp >= 0 && sq <= 0)) {
    if (sp != sq && pointTriangleDistance(p + (q - p) * (sp / (sp - sq)), a, b, c) == 0.0) return 0.0;
  }
  const double d2 = std::min({segmentSegmentDistanceSq(p, q, a, b), segmentSegmentDistanceSq(p, q, b, c),
                              segmentSegmentDistanceSq(p, q, c, a)});
  return std::min({std::sqrt(d2), pointTriangleDistance(p, a, b, c), pointTriangleDistance(q, a, b, c)});
}

}  // namespace auvlab
