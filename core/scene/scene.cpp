#include "core/scene/scene.h"

#include <cmath>
#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <limits>

namespace unscatter {

namespace {

template <typename T>
T interpolate(const std::vector<T>& values, const glm::uvec3& t, const glm::vec3& b) {
  return values[t.x] * b.x + values[t.y] * b.y + values[t.z] * b.z;
}

}  // namespace

glm::vec3 surface_color(const Scene& scene, size_t tri, const glm::vec3& barycentric) {
  const glm::uvec3& t = scene.triangles[tri];
  glm::vec3 color(1.0f);
  // A missing or out-of-range material means the glTF default material: white, untextured.
  const int m = tri < scene.triangle_material.size() ? scene.triangle_material[tri] : -1;
  if (m >= 0 && size_t(m) < scene.materials.size()) {
    const SurfaceMaterial& material = scene.materials[size_t(m)];
    color *= material.base_color_factor;
    if (material.texture >= 0 && size_t(material.texture) < scene.textures.size() &&
        !scene.uvs.empty())
      color *= scene.textures[size_t(material.texture)].sample_bilinear(
          interpolate(scene.uvs, t, barycentric));
  }
  if (!scene.colors.empty()) color *= interpolate(scene.colors, t, barycentric);
  return color;
}

bool masked(const Scene& scene, size_t tri) {
  const int m = tri < scene.triangle_material.size() ? scene.triangle_material[tri] : -1;
  return m >= 0 && size_t(m) < scene.materials.size() &&
         scene.materials[size_t(m)].alpha_cutoff >= 0.0f;
}

float surface_alpha(const Scene& scene, size_t tri, const glm::vec3& barycentric) {
  if (!masked(scene, tri)) return 1.0f;
  const SurfaceMaterial& material = scene.materials[size_t(scene.triangle_material[tri])];
  float alpha = material.base_alpha;
  if (material.texture >= 0 && size_t(material.texture) < scene.textures.size() &&
      !scene.uvs.empty())
    alpha *= scene.textures[size_t(material.texture)].sample_alpha(
        interpolate(scene.uvs, scene.triangles[tri], barycentric));
  return alpha;
}

glm::vec3 surface_normal(const Scene& scene, size_t tri, const glm::vec3& barycentric) {
  const glm::uvec3& t = scene.triangles[tri];
  if (!scene.normals.empty()) {
    const glm::vec3 n = interpolate(scene.normals, t, barycentric);
    // Vertex normals are unit length, so a much shorter blend means they (nearly) cancel or
    // are missing (zero); the face itself is then the better answer.
    const float length = glm::length(n);
    if (length > 1e-4f && std::isfinite(length)) return n / length;
  }
  // Double precision: triangles of a model in metres can be small enough for float's cross
  // product to lose most of its digits.
  const glm::dvec3 p0(scene.positions[t.x]);
  const glm::dvec3 e1 = glm::dvec3(scene.positions[t.y]) - p0;
  const glm::dvec3 e2 = glm::dvec3(scene.positions[t.z]) - p0;
  const glm::dvec3 n = glm::cross(e1, e2);
  const double length = glm::length(n);
  // A zero-area triangle has no direction; a zero vector says so instead of inventing one.
  if (!(length > 0.0) || !std::isfinite(length)) return glm::vec3(0.0f);
  return glm::vec3(n / length);
}

Bounds scene_bounds(const Scene& scene) {
  Bounds bounds;
  if (scene.positions.empty()) return bounds;
  bounds.min = glm::dvec3(std::numeric_limits<double>::infinity());
  bounds.max = glm::dvec3(-std::numeric_limits<double>::infinity());
  for (const glm::vec3& p : scene.positions) {
    const glm::dvec3 d(p);
    bounds.min = glm::min(bounds.min, d);
    bounds.max = glm::max(bounds.max, d);
  }
  return bounds;
}

Scene box_scene(const glm::dvec3& size, const std::string& source_path) {
  Scene scene;
  scene.source_path = source_path;
  for (int i = 0; i < 8; ++i)
    scene.positions.push_back(
        glm::vec3(glm::dvec3(i & 1 ? size.x : 0.0, i & 2 ? size.y : 0.0, i & 4 ? size.z : 0.0)));
  scene.colors.assign(8, glm::vec3(1.0f));
  // Corner i has x = bit 0, y = bit 1, z = bit 2; each face as two counter-clockwise triangles
  // seen from outside.
  scene.triangles = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6},   // z = 0, z = size.z
                     {0, 1, 5}, {0, 5, 4}, {2, 6, 7}, {2, 7, 3},   // y = 0, y = size.y
                     {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};  // x = 0, x = size.x
  return scene;
}

}  // namespace unscatter
