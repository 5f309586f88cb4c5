// One path for all three channels (spectral tracking, Kutz et al. 2017) against three walks of
// one channel each, on laterally infinite slabs of the print's materials: the measurement behind
// transport.h's choice of one walk per channel. Written as a disabled gtest case, so the build
// makes it with the suite and ctest skips it. Run:
//   BUILD/tests/spectral_tracking_bench_test --gtest_also_run_disabled_tests
// UNSCATTER_BENCH_PATHS sets the paths per case (default 100000).
//
// Both walks are written here the same way (the project's random numbers, exponential sampler,
// Henyey-Greenstein and Fresnel; no big steps, no clear coat), so their times compare. Every
// material of a print shares sigma_t per channel (6 / 9 / 24 1/mm); only the albedo differs.
//  - separate: channel c walks against its own majorant sigma_t,c, so it never makes a null
//    collision, and its weight is multiplied by the albedo at each collision;
//  - spectral: one walk against the largest sigma_t (24), carrying a weight per channel. At each
//    tentative collision it chooses a real or a null collision with probabilities from the
//    weighted coefficients (Kutz et al.'s "max" or "average" scheme), and each channel's weight
//    takes the ratio of its own probability to the chosen one. A channel whose sigma_t is the
//    majorant (blue) has no null part, so a null collision ends its weight.
// Efficiency is 1 / (variance x time): the ratio below is separate's variance x time over
// spectral's, per channel, so above 1 means spectral wins.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <gtest/gtest.h>

#include "core/predict/fresnel.h"
#include "core/predict/phase.h"
#include "core/predict/rng.h"
#include "core/predict/sampling_math.h"
#include "core/predict/transport.h"

namespace unscatter {
namespace {

constexpr std::array<double, 3> kSigmaT{6.0, 9.0, 24.0};  // 1/mm, every material
constexpr double kMajorant = 24.0;
constexpr double kIndex = 1.5;
constexpr double kG = 0.4;
constexpr std::uint64_t kMaxCollisions = 2000000;

// A slab of `top_mm` of one material over `below` down to `thickness_mm` (z from 0 down).
struct BenchSlab {
  const char* name;
  std::array<double, 3> top_albedo;
  double top_mm;
  std::array<double, 3> below_albedo;
  double thickness_mm;
  const std::array<double, 3>& albedo(double z) const {
    return -z < top_mm ? top_albedo : below_albedo;
  }
};

enum class Flight { Collision, Reflected, Left };

// One flight of optical length Exp(1) against `inv_majorant`: to a tentative collision, or to
// the boundary, where the path reflects with the Fresnel probability (the same for every
// channel) or leaves.
Flight fly(const BenchSlab& slab, double inv_majorant, double& z, glm::dvec3& d, PathRng& rng,
           const ExponentialZiggurat& exponential) {
  const double zn = z + sample_exponential(rng, exponential) * inv_majorant * d.z;
  if (zn <= 0.0 && zn >= -slab.thickness_mm) {
    z = zn;
    return Flight::Collision;
  }
  z = d.z > 0.0 ? 0.0 : -slab.thickness_mm;
  const double reflectance = fresnel_reflectance(std::abs(d.z), 1.0 / kIndex);
  if (reflectance >= 1.0 || rng.uniform() < reflectance) {
    d.z = -d.z;
    return Flight::Reflected;
  }
  return Flight::Left;
}

// One channel's path (light from all around: any exit counts); its exit weight.
double separate_path(const BenchSlab& slab, int c, const HenyeyGreenstein& phase, PathRng& rng,
                     const ExponentialZiggurat& exponential, std::uint64_t& collisions) {
  double z = 0.0, w = fresnel_transmittance(1.0, kIndex);
  glm::dvec3 d{0.0, 0.0, -1.0};
  const double inv = 1.0 / kSigmaT[size_t(c)];
  for (std::uint64_t n = 0; n < kMaxCollisions; ++n) {
    const Flight flight = fly(slab, inv, z, d, rng, exponential);
    if (flight == Flight::Left) return w;
    if (flight == Flight::Reflected) continue;
    ++collisions;
    w *= slab.albedo(z)[size_t(c)];
    if (w < kRouletteWeight) {
      if (!(rng.uniform() * kRouletteWeight < w)) return 0.0;
      w = kRouletteWeight;
    }
    const double u1 = rng.uniform(), u2 = rng.uniform();
    d = scatter_direction(phase, d, u1, u2);
  }
  return 0.0;
}

enum class Scheme { Max, Average };

// One path for all channels; its exit weights.
std::array<double, 3> spectral_path(const BenchSlab& slab, Scheme scheme,
                                    const HenyeyGreenstein& phase, PathRng& rng,
                                    const ExponentialZiggurat& exponential,
                                    std::uint64_t& collisions) {
  const double w0 = fresnel_transmittance(1.0, kIndex);
  std::array<double, 3> w{w0, w0, w0};
  double z = 0.0;
  glm::dvec3 d{0.0, 0.0, -1.0};
  const double inv = 1.0 / kMajorant;
  for (std::uint64_t n = 0; n < kMaxCollisions; ++n) {
    const Flight flight = fly(slab, inv, z, d, rng, exponential);
    if (flight == Flight::Left) return w;
    if (flight == Flight::Reflected) continue;
    ++collisions;
    // Weighted real and null parts of each channel (absorption stays in the albedo weight).
    double real = 0.0, null = 0.0;
    for (size_t c = 0; c < 3; ++c) {
      const double r = kSigmaT[c] * w[c], nn = (kMajorant - kSigmaT[c]) * w[c];
      if (scheme == Scheme::Max) {
        real = std::max(real, r);
        null = std::max(null, nn);
      } else {
        real += r;
        null += nn;
      }
    }
    const double p_real = real / (real + null);
    const std::array<double, 3>& albedo = slab.albedo(z);
    if (rng.uniform() < p_real) {
      for (size_t c = 0; c < 3; ++c) w[c] *= kSigmaT[c] / (kMajorant * p_real) * albedo[c];
      const double u1 = rng.uniform(), u2 = rng.uniform();
      d = scatter_direction(phase, d, u1, u2);
    } else {
      for (size_t c = 0; c < 3; ++c)
        w[c] *= (kMajorant - kSigmaT[c]) / (kMajorant * (1.0 - p_real));
    }
    // Roulette on the largest weight, every weight scaled alike.
    const double largest = std::max({w[0], w[1], w[2]});
    if (largest < kRouletteWeight) {
      if (!(largest > 0.0) || !(rng.uniform() * kRouletteWeight < largest)) return {0.0, 0.0, 0.0};
      for (double& x : w) x *= kRouletteWeight / largest;
    }
  }
  return {0.0, 0.0, 0.0};
}

struct Moments {
  double sum = 0.0, sum2 = 0.0;
  void add(double x) {
    sum += x;
    sum2 += x * x;
  }
  double mean(double n) const { return sum / n; }
  double variance(double n) const { return std::max(0.0, sum2 / n - (sum / n) * (sum / n)); }
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

TEST(SpectralTrackingBench, DISABLED_OnePathForThreeChannelsAgainstThree) {
  const char* env = std::getenv("UNSCATTER_BENCH_PATHS");
  const std::uint64_t paths = env ? std::strtoull(env, nullptr, 10) : 100000;
  const HenyeyGreenstein phase(kG);
  const ExponentialZiggurat& exponential = exponential_ziggurat();
  // j750's calibrated white and cyan (driver/profiles/j750.json).
  const std::array<double, 3> white{0.9998336400251224, 0.9998336400251224, 0.9998336400251224};
  const std::array<double, 3> cyan{0.055877277897389444, 0.8427895810427709, 0.9739686853831442};
  const BenchSlab slabs[] = {
      {"white, 10 mm", white, 10.0, white, 10.0},
      {"cyan, 10 mm", cyan, 10.0, cyan, 10.0},
      {"cyan 0.3 mm over white, 10 mm", cyan, 0.3, white, 10.0},
  };
  std::printf("%llu paths per case, one thread\n", static_cast<unsigned long long>(paths));
  for (const BenchSlab& slab : slabs) {
    // Three walks of one channel each.
    std::array<Moments, 3> sep;
    std::uint64_t sep_collisions = 0;
    auto t0 = std::chrono::steady_clock::now();
    for (int c = 0; c < 3; ++c)
      for (std::uint64_t p = 0; p < paths; ++p) {
        PathRng rng(1, 0, p, std::uint64_t(c));
        sep[size_t(c)].add(separate_path(slab, c, phase, rng, exponential, sep_collisions));
      }
    const double sep_seconds = seconds_since(t0);
    const double n = double(paths);
    std::printf("%s\n  separate: %.2f s, %.1f collisions/path (of 3)\n", slab.name, sep_seconds,
                double(sep_collisions) / (3.0 * n));
    for (Scheme scheme : {Scheme::Max, Scheme::Average}) {
      std::array<Moments, 3> spec;
      std::uint64_t spec_collisions = 0;
      t0 = std::chrono::steady_clock::now();
      for (std::uint64_t p = 0; p < paths; ++p) {
        PathRng rng(2, 0, p, 0);
        const std::array<double, 3> w =
            spectral_path(slab, scheme, phase, rng, exponential, spec_collisions);
        for (size_t c = 0; c < 3; ++c) spec[c].add(w[c]);
      }
      const double spec_seconds = seconds_since(t0);
      std::printf("  spectral (%s): %.2f s, %.1f collisions/path\n",
                  scheme == Scheme::Max ? "max" : "average", spec_seconds,
                  double(spec_collisions) / n);
      for (size_t c = 0; c < 3; ++c) {
        const double vs = sep[c].variance(n), vp = spec[c].variance(n);
        const double se = std::sqrt((vs + vp) / n);
        std::printf(
            "    %c: separate %.5f (sd %.4f), spectral %.5f (sd %.4f), %+.1f se apart; "
            "efficiency ratio %.3g\n",
            "RGB"[c], sep[c].mean(n), std::sqrt(vs), spec[c].mean(n), std::sqrt(vp),
            se > 0.0 ? (spec[c].mean(n) - sep[c].mean(n)) / se : 0.0,
            vp > 0.0 ? (vs * sep_seconds) / (vp * spec_seconds) : 0.0);
        // Both are unbiased; a variance this large can still hide a bias, so only a wide check.
        EXPECT_LT(std::abs(spec[c].mean(n) - sep[c].mean(n)), 5.0 * se + 1e-12)
            << slab.name << " channel " << c;
      }
    }
  }
}

}  // namespace
}  // namespace unscatter
