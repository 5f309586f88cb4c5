#include "core/predict/sampling_math.h"

#include <cmath>

namespace unscatter {

ExponentialZiggurat::ExponentialZiggurat() {
  // Marsaglia & Tsang 2000, "The ziggurat method for generating random variables", zigset()
  // for REXP, with 53-bit abscissas (m = 2^53) instead of 32-bit ones.
  constexpr double m = 9007199254740992.0;  // 2^53
  double de = r, te = r;
  const double q = v / std::exp(-de);
  k[0] = std::uint64_t((de / q) * m);
  k[1] = 0;
  w[0] = q / m;
  w[255] = de / m;
  f[0] = 1.0;
  f[255] = std::exp(-de);
  for (int i = 254; i >= 1; --i) {
    de = -std::log(v / de + std::exp(-de));
    k[size_t(i) + 1] = std::uint64_t((de / te) * m);
    te = de;
    f[size_t(i)] = std::exp(-de);
    w[size_t(i)] = de / m;
  }
}

const ExponentialZiggurat& exponential_ziggurat() {
  static const ExponentialZiggurat tables;
  return tables;
}

double sample_exponential_slow(PathRng& rng, const ExponentialZiggurat& z, std::uint64_t bits) {
  for (;;) {
    const unsigned strip = unsigned(bits & 0xff);
    const std::uint64_t j = bits >> 11;
    if (j < z.k[strip]) return double(j) * z.w[strip];
    if (strip == 0) return ExponentialZiggurat::r - std::log(rng.uniform_open());  // the tail
    // A wedge: accept the point (x, y), y uniform over the strip's height, under exp(-x).
    const double x = double(j) * z.w[strip];
    if (z.f[strip] + rng.uniform() * (z.f[strip - 1] - z.f[strip]) < std::exp(-x)) return x;
    bits = rng.next_u64();
  }
}

}  // namespace unscatter
