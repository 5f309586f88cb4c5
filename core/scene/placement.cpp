#include "core/scene/placement.h"

#include <algorithm>
#include <glm/geometric.hpp>
#include <utility>

#include "core/common/error.h"

namespace unscatter {

glm::dvec3 model_to_printer_axes(const glm::dvec3& v, UpAxis up) {
  switch (up) {
    case UpAxis::Y:
      return {v.x, -v.z, v.y};
    case UpAxis::X:
      return {v.y, v.z, v.x};
    case UpAxis::Z:
      break;
  }
  return v;
}

glm::dvec3 place_in_printer_frame(Scene& scene, const PlacementOptions& options, double coat_mm) {
  const double unit_mm = options.unit_mm.value_or(scene.native_unit_mm.value_or(1.0));
  if (!(unit_mm > 0.0)) throw InputError(scene.source_path + ": unit must be positive");
  const glm::dvec3 scale = options.scale * unit_mm;
  if (scale.x == 0.0 || scale.y == 0.0 || scale.z == 0.0)
    throw InputError(scene.source_path + ": --scale must not be zero on any axis");

  for (auto& p : scene.positions)
    p = glm::vec3(model_to_printer_axes(glm::dvec3(p) * scale, options.up));
  // Normals transform with the inverse transpose of the (diagonal) scale.
  for (auto& n : scene.normals) {
    const glm::dvec3 m = model_to_printer_axes(glm::dvec3(n) / scale, options.up);
    const double len = glm::length(m);
    n = len > 0.0 ? glm::vec3(m / len) : glm::vec3(0.0f);
  }
  if (scale.x * scale.y * scale.z < 0.0)
    for (auto& t : scene.triangles) std::swap(t.y, t.z);

  Bounds bounds = scene_bounds(scene);
  glm::dvec3 size = bounds.size();
  if (options.size_mm) {
    const double longest = std::max(size.x, std::max(size.y, size.z));
    if (!(*options.size_mm > 0.0) || longest <= 0.0)
      throw InputError(scene.source_path +
                       ": --size-mm needs a positive size and a non-flat model");
    const double fit = *options.size_mm / longest;
    for (auto& p : scene.positions) p = glm::vec3(glm::dvec3(p) * fit);
    bounds = scene_bounds(scene);
    size = bounds.size();
  }
  const glm::dvec3 offset = glm::dvec3(coat_mm) - bounds.min;
  for (auto& p : scene.positions) p = glm::vec3(glm::dvec3(p) + offset);
  return size;
}

}  // namespace unscatter
