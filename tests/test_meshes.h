#pragma once
// Meshes made by the tests themselves.
#include <cmath>
#include <glm/geometric.hpp>
#include <map>
#include <utility>
#include <vector>

#include "core/scene/scene.h"

namespace unscatter::testing {

/// `count` roughly uniform unit directions (a Fibonacci spiral), deterministic.
inline std::vector<glm::dvec3> sphere_directions(int count) {
  std::vector<glm::dvec3> directions;
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < count; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / count;
    const double r = std::sqrt(1.0 - z * z);
    directions.emplace_back(r * std::cos(golden * i), r * std::sin(golden * i), z);
  }
  return directions;
}

/// An axis-aligned box from the origin to `size` (model units), 12 triangles with outward
/// winding, white vertex colours; its normals are the faces' own.
inline Scene make_box(glm::dvec3 size) {
  return box_scene(size);
}

/// An icosphere of `radius` around `centre` with `subdivisions` levels (20 * 4^n triangles),
/// outward winding and exact vertex normals.
inline Scene make_icosphere(double radius, glm::dvec3 centre, int subdivisions) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<glm::dvec3> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                               {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                               {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (auto& p : v) p = glm::normalize(p);
  std::vector<glm::uvec3> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                               {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                               {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                               {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<unsigned, unsigned>, unsigned> mid;
    auto midpoint = [&](unsigned a, unsigned b) {
      auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back(glm::normalize(v[a] + v[b]));
      return mid[key] = unsigned(v.size() - 1);
    };
    std::vector<glm::uvec3> next;
    for (const auto& tri : f) {
      const unsigned a = midpoint(tri.x, tri.y), b = midpoint(tri.y, tri.z),
                     c = midpoint(tri.z, tri.x);
      next.push_back({tri.x, a, c});
      next.push_back({tri.y, b, a});
      next.push_back({tri.z, c, b});
      next.push_back({a, b, c});
    }
    f.swap(next);
  }
  Scene scene;
  scene.source_path = "icosphere";
  for (const auto& p : v) {
    scene.positions.push_back(glm::vec3(centre + radius * p));
    scene.normals.push_back(glm::vec3(p));
  }
  scene.triangles = f;
  return scene;
}

}  // namespace unscatter::testing
