#pragma once
// The transcendental functions of the walk's inner loop: free-flight distances (unit exponential
// variates) and (cos, sin) of a uniform azimuth. Calling libm's log and sincos there cost more
// than the arithmetic around them (every live xmm register is spilled around a call; measured
// with perf on a white slab: the two calls and their spills were ~45% of a collision). The
// ziggurat needs one 64-bit draw and a multiply in 98.9% of cases; the polynomial sincos is
// inline and accurate to an ulp, and gives the same bits with any libm.
#include <array>
#include <bit>
#include <cstdint>

#include "core/predict/rng.h"

namespace unscatter {

/// cos(2 pi u) and sin(2 pi u) for u in [0, 1): the azimuth of a scattering event.
/// Reduced to a quarter turn (exact: u is scaled by 4), then Taylor polynomials on
/// [-pi/4, pi/4], whose truncation error (< 5e-17) is below double rounding.
inline void cos_sin_2pi(double u, double& cos_out, double& sin_out) {
  const double v = 4.0 * u;
  const double q = double(std::int64_t(v + 0.5));  // nearest quarter turn, 0..4
  const double x = (v - q) * 1.5707963267948966;   // in [-pi/4, pi/4]
  const double x2 = x * x;
  // sin x = x (1 - x^2/3! + x^4/5! - ... - x^14/15!), cos x = 1 - x^2/2! + ... + x^16/16!.
  const double s =
      x * (1.0 + x2 * (-1.0 / 6 +
                       x2 * (1.0 / 120 + x2 * (-1.0 / 5040 +
                                               x2 * (1.0 / 362880 +
                                                     x2 * (-1.0 / 39916800 +
                                                           x2 * (1.0 / 6227020800 +
                                                                 x2 * (-1.0 / 1307674368000))))))));
  const double c =
      1.0 +
      x2 * (-0.5 +
            x2 * (1.0 / 24 +
                  x2 * (-1.0 / 720 +
                        x2 * (1.0 / 40320 +
                              x2 * (-1.0 / 3628800 + x2 * (1.0 / 479001600 +
                                                           x2 * (-1.0 / 87178291200 +
                                                                 x2 * (1.0 / 20922789888000))))))));
  switch (int(q) & 3) {
    case 0:
      cos_out = c, sin_out = s;
      break;
    case 1:
      cos_out = -s, sin_out = c;
      break;
    case 2:
      cos_out = -c, sin_out = -s;
      break;
    default:
      cos_out = s, sin_out = -c;
      break;
  }
}

/// Tables of the ziggurat method (Marsaglia & Tsang 2000) for the unit exponential
/// distribution: 256 strips of equal area, strip 0 the base with the tail beyond r.
struct ExponentialZiggurat {
  static constexpr double r = 7.697117470131487;     // right edge of the base strip
  static constexpr double v = 3.949659822581572e-3;  // area of every strip
  std::array<std::uint64_t, 256> k{};  // j < k[i]: the point lies under the curve for sure
  std::array<double, 256> w{};         // x = j * w[i] for a 53-bit integer j
  std::array<double, 256> f{};         // exp(-x) at the strips' edges
  ExponentialZiggurat();
};

/// The process-wide tables (built once, thread-safe).
const ExponentialZiggurat& exponential_ziggurat();

/// The rare case of sample_exponential(): the wedges and the tail (about 1.1% of draws).
double sample_exponential_slow(PathRng& rng, const ExponentialZiggurat& z, std::uint64_t bits);

/// A unit exponential variate (mean 1): what -log(u) gives, at a fraction of its cost. One 64-bit
/// draw in 98.9% of the cases: the low 8 bits pick the strip, the top 53 the abscissa.
inline double sample_exponential(PathRng& rng, const ExponentialZiggurat& z) {
  const std::uint64_t bits = rng.next_u64();
  const unsigned strip = unsigned(bits & 0xff);
  const std::uint64_t j = bits >> 11;
  if (j < z.k[strip]) return double(j) * z.w[strip];
  return sample_exponential_slow(rng, z, bits);
}

}  // namespace unscatter
