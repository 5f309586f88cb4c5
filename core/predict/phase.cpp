#include "core/predict/phase.h"

#include <cmath>
#include <numbers>
#include <string>

#include "core/common/error.h"

namespace unscatter {

HenyeyGreenstein::HenyeyGreenstein(double g) : g_(g) {
  if (!(g > -1.0 && g < 1.0))
    throw Error("Henyey-Greenstein anisotropy g = " + std::to_string(g) + " is outside (-1, 1)");
  isotropic_ = std::abs(g) < kIsotropicG;
  one_plus_g2_ = 1.0 + g * g;
  one_minus_g2_ = 1.0 - g * g;
  one_minus_g_ = 1.0 - g;
  two_g_ = 2.0 * g;
  inv_two_g_ = isotropic_ ? 0.0 : 1.0 / (2.0 * g);
}

double HenyeyGreenstein::eval(double cos_theta) const {
  const double denom = one_plus_g2_ - two_g_ * cos_theta;
  return one_minus_g2_ / (4.0 * std::numbers::pi * denom * std::sqrt(denom));
}

}  // namespace unscatter
