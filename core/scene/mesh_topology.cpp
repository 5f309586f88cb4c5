#include "core/scene/mesh_topology.h"

#include <cmath>
#include <cstdint>
#include <glm/geometric.hpp>
#include <numeric>
#include <unordered_map>
#include <utility>

#include "core/scene/winding_number.h"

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

// Union-find with path halving.
uint32_t find_root(std::vector<uint32_t>& parent, uint32_t v) {
  while (parent[v] != v) v = parent[v] = parent[parent[v]];
  return v;
}

// Numbers the pieces of the welded mesh: triangles joined through shared edges (two shells
// that only touch at a vertex are two pieces).
void number_components(WeldedMesh& welded) {
  const size_t n = welded.triangles.size();
  std::vector<uint32_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0u);
  std::unordered_map<uint64_t, uint32_t> first_user;
  first_user.reserve(n * 3);
  for (size_t t = 0; t < n; ++t)
    for (int e = 0; e < 3; ++e) {
      uint32_t i = welded.triangles[t][e], j = welded.triangles[t][(e + 1) % 3];
      if (i == j) continue;
      if (i > j) std::swap(i, j);
      const auto [it, fresh] = first_user.emplace((uint64_t(i) << 32) | j, uint32_t(t));
      if (!fresh) parent[find_root(parent, uint32_t(t))] = find_root(parent, it->second);
    }
  std::unordered_map<uint32_t, uint32_t> number;
  welded.component.resize(n);
  for (size_t t = 0; t < n; ++t)
    welded.component[t] =
        number.emplace(find_root(parent, uint32_t(t)), uint32_t(number.size())).first->second;
  welded.components = number.size();
}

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
  number_components(welded);
  return welded;
}

bool is_single_closed_shell(const WeldedMesh& welded) {
  return welded.open_edges == 0 && welded.nonmanifold_edges == 0 && welded.components <= 1;
}

bool orient_outward(Scene& scene, WeldedMesh& welded) {
  bool flipped = false;
  std::vector<bool> flip(welded.components, false);
  if (is_single_closed_shell(welded)) {
    flip.assign(flip.size(), welded.signed_volume < 0.0);
  } else {
    // Area-weighted mean winding number at each piece's triangle centroids: +1/2 on an
    // outward-wound closed surface, -1/2 on an inside-out one, about 0 on an open sheet.
    const WindingNumber winding(welded.points, welded.triangles);
    std::vector<double> sum(welded.components, 0.0), area(welded.components, 0.0);
    for (size_t t = 0; t < welded.triangles.size(); ++t) {
      const glm::uvec3 w = welded.triangles[t];
      const glm::dvec3 a(welded.points[w.x]), b(welded.points[w.y]), c(welded.points[w.z]);
      const double triangle_area = 0.5 * glm::length(glm::cross(b - a, c - a));
      if (!(triangle_area > 0.0)) continue;
      sum[welded.component[t]] += triangle_area * winding.across(a, b, c);
      area[welded.component[t]] += triangle_area;
    }
    for (size_t k = 0; k < flip.size(); ++k) flip[k] = area[k] > 0.0 && sum[k] < -0.25 * area[k];
  }
  for (size_t t = 0; t < scene.triangles.size(); ++t) {
    if (!flip[welded.component[t]]) continue;
    std::swap(scene.triangles[t].y, scene.triangles[t].z);
    std::swap(welded.triangles[t].y, welded.triangles[t].z);
    flipped = true;
  }
  if (flipped) {
    welded.signed_volume = 0.0;
    for (const glm::uvec3& w : welded.triangles) {
      const glm::dvec3 a(welded.points[w.x]), b(welded.points[w.y]), c(welded.points[w.z]);
      welded.signed_volume += glm::dot(a, glm::cross(b, c)) / 6.0;
    }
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
