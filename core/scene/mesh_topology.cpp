#include "core/scene/mesh_topology.h"

#include <cmath>
#include <cstdint>
#include <glm/geometric.hpp>
#include <unordered_map>
#include <utility>

namespace unscatter {
namespace {

struct CellKey {
  long long x, y, z;
  bool operator==(const CellKey&) const = default;
};

struct CellHash {
  size_t operator()(const CellKey& k) const {
    size_t h = std::hash<long long>()(k.x);
    h = h * 1000003u ^ std::hash<long long>()(k.y);
    return h * 1000003u ^ std::hash<long long>()(k.z);
  }
};

}  // namespace

WeldedMesh weld_mesh(const Scene& scene, double tolerance) {
  WeldedMesh welded;
  if (tolerance <= 0.0) {
    const Bounds bounds = scene_bounds(scene);
    tolerance = std::max(1e-6 * glm::length(bounds.size()), 1e-12);
  }
  // Vertices are merged when they fall into the same cell of a grid of pitch `tolerance`;
  // checking the neighbouring cells too catches pairs that straddle a cell border.
  std::unordered_map<CellKey, uint32_t, CellHash> cells;
  std::vector<uint32_t> remap(scene.positions.size());
  const double inv = 1.0 / tolerance;
  for (size_t v = 0; v < scene.positions.size(); ++v) {
    const glm::dvec3 p(scene.positions[v]);
    const CellKey key{static_cast<long long>(std::floor(p.x * inv)),
                      static_cast<long long>(std::floor(p.y * inv)),
                      static_cast<long long>(std::floor(p.z * inv))};
    uint32_t found = UINT32_MAX;
    for (long long dz = -1; dz <= 1 && found == UINT32_MAX; ++dz)
      for (long long dy = -1; dy <= 1 && found == UINT32_MAX; ++dy)
        for (long long dx = -1; dx <= 1 && found == UINT32_MAX; ++dx) {
          auto it = cells.find({key.x + dx, key.y + dy, key.z + dz});
          if (it != cells.end() &&
              glm::length(glm::dvec3(welded.points[it->second]) - p) <= tolerance)
            found = it->second;
        }
    if (found == UINT32_MAX) {
      found = static_cast<uint32_t>(welded.points.size());
      welded.points.push_back(scene.positions[v]);
      cells.emplace(key, found);
    }
    remap[v] = found;
  }

  std::unordered_map<uint64_t, uint32_t> edge_use;
  edge_use.reserve(scene.triangles.size() * 3);
  welded.triangles.reserve(scene.triangles.size());
  for (const glm::uvec3& t : scene.triangles) {
    const glm::uvec3 w(remap[t.x], remap[t.y], remap[t.z]);
    welded.triangles.push_back(w);
    if (w.x == w.y || w.y == w.z || w.x == w.z) {
      ++welded.degenerate;
      continue;
    }
    const glm::dvec3 a(welded.points[w.x]), b(welded.points[w.y]), c(welded.points[w.z]);
    welded.signed_volume += glm::dot(a, glm::cross(b, c)) / 6.0;
    for (int e = 0; e < 3; ++e) {
      uint32_t i = w[e], j = w[(e + 1) % 3];
      if (i > j) std::swap(i, j);
      ++edge_use[(uint64_t(i) << 32) | j];
    }
  }
  for (const auto& [edge, uses] : edge_use) {
    if (uses == 1) ++welded.open_edges;
    if (uses > 2) ++welded.nonmanifold_edges;
  }
  return welded;
}

bool orient_outward(Scene& scene, WeldedMesh& welded) {
  bool flipped = false;
  if (welded.signed_volume < 0.0) {
    for (auto& t : scene.triangles) std::swap(t.y, t.z);
    for (auto& t : welded.triangles) std::swap(t.y, t.z);
    welded.signed_volume = -welded.signed_volume;
    flipped = true;
  }
  if (!scene.normals.empty()) {
    // Vertex normals from the file must agree with the face orientation on the whole.
    double agreement = 0.0;
    for (const glm::uvec3& t : scene.triangles) {
      const glm::vec3 a = scene.positions[t.x], b = scene.positions[t.y], c = scene.positions[t.z];
      const glm::vec3 face = glm::cross(b - a, c - a);
      agreement += glm::dot(face, scene.normals[t.x] + scene.normals[t.y] + scene.normals[t.z]);
    }
    if (agreement < 0.0) {
      for (auto& n : scene.normals) n = -n;
      flipped = true;
    }
  }
  return flipped;
}

}  // namespace unscatter
