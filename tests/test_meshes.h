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

/// A convex hexahedron from its 8 corners (bottom face 0-3, top face 4-7, each counter-clockwise
/// seen from above), 12 triangles wound outward, white vertex colours.
inline Scene make_hexahedron(const std::vector<glm::dvec3>& corners) {
  Scene scene;
  scene.source_path = "hexahedron";
  for (const auto& p : corners) scene.positions.emplace_back(p);
  scene.colors.assign(corners.size(), glm::vec3(1.0f));
  glm::dvec3 centre(0.0);
  for (const auto& p : corners) centre += p / double(corners.size());
  const unsigned quads[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                                {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
  for (const auto& q : quads)
    for (const glm::uvec3 tri : {glm::uvec3(q[0], q[1], q[2]), glm::uvec3(q[0], q[2], q[3])}) {
      const glm::dvec3 a = corners[tri.x], b = corners[tri.y], c = corners[tri.z];
      const bool outward = glm::dot(glm::cross(b - a, c - a), (a + b + c) / 3.0 - centre) > 0.0;
      scene.triangles.push_back(outward ? tri : glm::uvec3(tri.x, tri.z, tri.y));
      scene.triangle_material.push_back(0);
    }
  scene.materials.push_back(SurfaceMaterial{});
  return scene;
}

/// A wedge along x: `length` long, `width` wide (y), thickness (z) growing linearly from `thin`
/// at x = 0 to `thick` at x = length.
inline Scene make_wedge(double length, double width, double thin, double thick) {
  Scene scene = make_hexahedron({{0, 0, 0},
                                 {length, 0, 0},
                                 {length, width, 0},
                                 {0, width, 0},
                                 {0, 0, thin},
                                 {length, 0, thick},
                                 {length, width, thick},
                                 {0, width, thin}});
  scene.source_path = "wedge";
  return scene;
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
