#pragma once
// The Henyey-Greenstein phase function (DESIGN section 4 "Predict"): sampling and evaluation,
// with the constants of the inversion precomputed once per (material, channel), because the walk
// samples it at every real collision.
#include <algorithm>
#include <cmath>

#include <glm/vec3.hpp>

#include "core/predict/sampling_math.h"

namespace unscatter {

/// Below this |g| the phase function is sampled as isotropic. The closed-form inversion divides
/// by 2g; its cancellation error is about 1e-16 / |g|, harmless down to 1e-9, so the switch sits
/// where isotropic sampling changes the mean cosine by less than 1e-6 (far below any Monte
/// Carlo noise the predictor reaches).
inline constexpr double kIsotropicG = 1e-6;

/// Henyey-Greenstein phase function of anisotropy g in (-1, 1): p(cos) = (1 - g^2) /
/// (4 pi (1 + g^2 - 2 g cos)^(3/2)), cos measured between the incoming and outgoing directions
/// (g > 0 scatters forward). Holds the constants of its inverse CDF.
class HenyeyGreenstein {
 public:
  HenyeyGreenstein() : HenyeyGreenstein(0.0) {}
  /// The phase function of anisotropy `g`; throws Error unless -1 < g < 1.
  explicit HenyeyGreenstein(double g);

  /// The anisotropy (mean cosine of the scattering angle).
  double g() const { return g_; }

  /// The cosine of the scattering angle for a uniform number u in [0, 1); its mean is g.
  double sample_cos(double u) const {
    if (isotropic_) return 1.0 - 2.0 * u;
    // Inverse CDF: cos = (1 + g^2 - ((1 - g^2) / (1 - g + 2 g u))^2) / (2 g).
    const double s = one_minus_g2_ / (one_minus_g_ + two_g_ * u);
    const double cos_theta = (one_plus_g2_ - s * s) * inv_two_g_;
    // Rounding may push |cos| a hair past 1 at u -> 0 or 1.
    return cos_theta < -1.0 ? -1.0 : (cos_theta > 1.0 ? 1.0 : cos_theta);
  }

  /// Phase function value [1/sr] at the cosine of the scattering angle.
  double eval(double cos_theta) const;

 private:
  double g_ = 0.0;
  bool isotropic_ = true;
  double one_plus_g2_ = 1.0, one_minus_g2_ = 1.0, one_minus_g_ = 1.0, two_g_ = 0.0,
         inv_two_g_ = 0.0;
};

/// The unit direction at angle acos(cos_theta) from the unit vector `w`, at azimuth 2 pi u
/// about it. Inline: the walk calls it at every real collision.
inline glm::dvec3 rotate_direction(const glm::dvec3& w, double cos_theta, double u) {
  // Duff et al. 2017, "Building an orthonormal basis, revisited": no branch on a threshold, no
  // loss of precision near w = -z.
  const double sign = std::copysign(1.0, w.z);
  const double a = -1.0 / (sign + w.z);
  const double b = w.x * w.y * a;
  const glm::dvec3 t1{1.0 + sign * w.x * w.x * a, sign * b, -sign * w.x};
  const glm::dvec3 t2{b, sign + w.y * w.y * a, -w.y};
  const double sin_theta = std::sqrt(std::max(0.0, 1.0 - cos_theta * cos_theta));
  double cos_phi, sin_phi;
  cos_sin_2pi(u, cos_phi, sin_phi);
  const double x = sin_theta * cos_phi, y = sin_theta * sin_phi;
  return x * t1 + y * t2 + cos_theta * w;
}

/// The direction after a scattering event: `w` rotated by a Henyey-Greenstein angle (u1) at a
/// uniform azimuth (u2).
inline glm::dvec3 scatter_direction(const HenyeyGreenstein& phase, const glm::dvec3& w, double u1,
                                    double u2) {
  return rotate_direction(w, phase.sample_cos(u1), u2);
}

}  // namespace unscatter
