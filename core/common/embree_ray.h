#pragma once
// One Embree ray query set up the same way wherever the project casts rays (the coat boundary,
// the model's own triangles).
#include <embree3/rtcore.h>

#include <cmath>
#include <glm/vec3.hpp>
#include <limits>

namespace unscatter {

/// A ray-hit record for origin + t * direction, t in [tnear, tmax] (tmax infinite: unbounded),
/// with no hit yet.
inline RTCRayHit embree_ray(const glm::dvec3& origin, const glm::dvec3& direction, double tnear,
                            double tmax) {
  RTCRayHit rayhit;
  rayhit.ray.org_x = float(origin.x);
  rayhit.ray.org_y = float(origin.y);
  rayhit.ray.org_z = float(origin.z);
  rayhit.ray.dir_x = float(direction.x);
  rayhit.ray.dir_y = float(direction.y);
  rayhit.ray.dir_z = float(direction.z);
  rayhit.ray.tnear = float(tnear);
  rayhit.ray.tfar = std::isfinite(tmax) ? float(tmax) : std::numeric_limits<float>::infinity();
  rayhit.ray.time = 0.0f;
  rayhit.ray.mask = 0xFFFFFFFFu;
  rayhit.ray.id = 0;
  rayhit.ray.flags = 0;
  rayhit.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rayhit.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rayhit.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  return rayhit;
}

}  // namespace unscatter
