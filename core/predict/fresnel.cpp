#include "core/predict/fresnel.h"

#include <algorithm>
#include <cmath>

namespace unscatter {

double fresnel_reflectance(double cos_i, double eta) {
  cos_i = std::clamp(cos_i, 0.0, 1.0);
  // Snell: sin_t = sin_i / eta.
  const double sin_t2 = (1.0 - cos_i * cos_i) / (eta * eta);
  if (sin_t2 >= 1.0) return 1.0;
  const double cos_t = std::sqrt(1.0 - sin_t2);
  const double rs = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
  const double rp = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
  return 0.5 * (rs * rs + rp * rp);
}

bool total_internal_reflection(double cos_i, double eta) {
  cos_i = std::clamp(cos_i, 0.0, 1.0);
  return (1.0 - cos_i * cos_i) >= eta * eta;
}

std::optional<glm::dvec3> refract(const glm::dvec3& d, const glm::dvec3& n, double eta) {
  // Orient the normal against d, so cos_i >= 0.
  double cos_i = -(d.x * n.x + d.y * n.y + d.z * n.z);
  glm::dvec3 normal = n;
  if (cos_i < 0.0) {
    cos_i = -cos_i;
    normal = -n;
  }
  const double inv_eta = 1.0 / eta;
  const double sin_t2 = inv_eta * inv_eta * std::max(0.0, 1.0 - cos_i * cos_i);
  if (sin_t2 >= 1.0) return std::nullopt;
  const double cos_t = std::sqrt(1.0 - sin_t2);
  return inv_eta * d + (inv_eta * cos_i - cos_t) * normal;
}

}  // namespace unscatter
