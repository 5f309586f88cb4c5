#pragma once
// Rays against the model's own triangles (not the coat boundary the predictor walks against):
// the thin-part stages (§5.2 multi-surface correspondences, §6.2 opposite sides) ask where a
// ray from inside the part meets the mesh next.
#include <cstdint>
#include <glm/vec3.hpp>
#include <limits>
#include <memory>
#include <optional>

#include "core/scene/scene.h"

namespace unscatter {

/// Where a ray meets the mesh.
struct MeshHit {
  double distance = 0.0;   ///< along the unit ray direction [mm]
  glm::dvec3 point{0.0};   ///< [mm]
  glm::dvec3 normal{0.0};  ///< the triangle's unit normal by its winding (outward for CCW)
  uint32_t triangle = 0;
};

/// An Embree scene over the triangles of a placed scene. Read-only once built: safe from any
/// number of threads. Moves, does not copy.
class MeshRays {
 public:
  /// Builds the scene; throws Error when Embree fails or the mesh has no triangle.
  explicit MeshRays(const Scene& scene);
  ~MeshRays();
  MeshRays(MeshRays&&) noexcept;
  MeshRays& operator=(MeshRays&&) noexcept;
  MeshRays(const MeshRays&) = delete;
  MeshRays& operator=(const MeshRays&) = delete;

  /// First hit along origin + t * direction, t in (tnear, tmax]; `direction` unit length.
  std::optional<MeshHit> intersect(const glm::dvec3& origin_mm, const glm::dvec3& direction,
                                   double tmax = std::numeric_limits<double>::infinity(),
                                   double tnear = 0.0) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace unscatter
