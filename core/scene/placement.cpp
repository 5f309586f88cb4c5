#include "core/scene/placement.h"

#include <algorithm>
#include <cmath>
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
  if (options.rotation_deg != 0.0) {
    if (!std::isfinite(options.rotation_deg))
      throw InputError(scene.source_path + ": rotation must be a finite angle");
    // Whole quarter turns exactly (no rounding of cos 90 degrees), so a part turned by 90
    // degrees is the same voxels as the model built that way.
    const double turns = options.rotation_deg / 90.0;
    double c = 0.0, s = 0.0;
    if (turns == std::floor(turns)) {
      const int q = ((int(std::fmod(turns, 4.0)) % 4) + 4) % 4;
      c = q == 0 ? 1.0 : q == 2 ? -1.0 : 0.0;
      s = q == 1 ? 1.0 : q == 3 ? -1.0 : 0.0;
    } else {
      const double radians = options.rotation_deg * (3.14159265358979323846 / 180.0);
      c = std::cos(radians);
      s = std::sin(radians);
    }
    auto turn = [c, s](const glm::dvec3& v) {
      return glm::dvec3(c * v.x - s * v.y, s * v.x + c * v.y, v.z);
    };
    for (auto& p : scene.positions) p = glm::vec3(turn(glm::dvec3(p)));
    for (auto& n : scene.normals) n = glm::vec3(turn(glm::dvec3(n)));
    bounds = scene_bounds(scene);
    size = bounds.size();
  }
  const glm::dvec3 offset = glm::dvec3(coat_mm) - bounds.min;
  for (auto& p : scene.positions) p = glm::vec3(glm::dvec3(p) + offset);
  return size;
}

}  // namespace unscatter
