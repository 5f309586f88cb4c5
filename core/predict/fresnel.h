#pragma once
// The smooth dielectric boundary of a print (DESIGN section 4 "Predict"): unpolarized Fresnel
// reflectance and transmittance, refraction and total internal reflection. Indices are relative:
// eta = n_transmitted / n_incident (entering a print of n = 1.5 from air: eta = 1.5; leaving it:
// eta = 1 / 1.5).
#include <optional>

#include <glm/vec3.hpp>

namespace unscatter {

/// Unpolarized Fresnel reflectance of a smooth interface for light arriving at angle
/// acos(cos_i) (cos_i in [0, 1], measured from the normal) with relative index eta = n_t / n_i.
/// 1 under total internal reflection; ((eta - 1) / (eta + 1))^2 at normal incidence.
double fresnel_reflectance(double cos_i, double eta);

/// 1 - fresnel_reflectance(cos_i, eta): the fraction of power that crosses the interface.
inline double fresnel_transmittance(double cos_i, double eta) {
  return 1.0 - fresnel_reflectance(cos_i, eta);
}

/// True when light at angle acos(cos_i) cannot leave (eta < 1 and sin_i > eta).
bool total_internal_reflection(double cos_i, double eta);

/// The mirror direction of `d` about the unit normal `n` (either orientation).
inline glm::dvec3 reflect(const glm::dvec3& d, const glm::dvec3& n) {
  const double dn = d.x * n.x + d.y * n.y + d.z * n.z;
  return d - 2.0 * dn * n;
}

/// The refracted unit direction of the unit direction `d` through an interface with unit normal
/// `n` (either orientation) and relative index eta = n_t / n_i; nothing under total internal
/// reflection.
std::optional<glm::dvec3> refract(const glm::dvec3& d, const glm::dvec3& n, double eta);

}  // namespace unscatter
