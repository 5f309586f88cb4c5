#include "core/predict/phase.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "core/common/error.h"
#include "core/predict/rng.h"

namespace unscatter {
namespace {

TEST(HenyeyGreenstein, MeanCosineIsGBySampling) {
  // 1e6 samples: the mean's standard error is sd / 1000 (sd of the cosine <= 0.58); the bound
  // is 5 standard errors of the sample itself, which a correct sampler fails once in 1.7e6.
  for (double g : {0.0, 1e-7, 1e-4, 0.4, 0.9, -0.5, 0.99}) {
    const HenyeyGreenstein phase(g);
    PathRng rng(7, 0, 0);
    const int n = 1000000;
    double sum = 0.0, sum2 = 0.0;
    for (int i = 0; i < n; ++i) {
      const double c = phase.sample_cos(rng.uniform());
      ASSERT_GE(c, -1.0);
      ASSERT_LE(c, 1.0);
      sum += c;
      sum2 += c * c;
    }
    const double mean = sum / n;
    const double se = std::sqrt((sum2 / n - mean * mean) / n);
    EXPECT_NEAR(mean, g, 5.0 * se + 1e-12) << "g = " << g;
  }
}

TEST(HenyeyGreenstein, SamplesFollowTheDensity) {
  // Histogram of 1e6 sampled cosines in 40 bins against the integral of eval() over each bin:
  // each count within 5 binomial standard deviations.
  const double g = 0.4;
  const HenyeyGreenstein phase(g);
  PathRng rng(11, 0, 0);
  const int n = 1000000, bins = 40;
  std::vector<int> counts(bins, 0);
  for (int i = 0; i < n; ++i) {
    const double c = phase.sample_cos(rng.uniform());
    counts[std::min(bins - 1, int((c + 1.0) * 0.5 * bins))]++;
  }
  for (int b = 0; b < bins; ++b) {
    double p = 0.0;  // 2 pi int p(mu) dmu over the bin, midpoint rule
    const int steps = 200;
    const double lo = -1.0 + 2.0 * b / bins, width = 2.0 / bins;
    for (int s = 0; s < steps; ++s)
      p += 2.0 * M_PI * phase.eval(lo + (s + 0.5) * width / steps) * width / steps;
    const double expected = p * n;
    EXPECT_NEAR(counts[b], expected, 5.0 * std::sqrt(expected * (1.0 - p)) + 1.0) << "bin " << b;
  }
}

TEST(HenyeyGreenstein, DensityIntegratesToOne) {
  for (double g : {0.0, 0.4, -0.7, 0.9}) {
    const HenyeyGreenstein phase(g);
    const int n = 400000;
    double sum = 0.0;
    for (int i = 0; i < n; ++i) sum += phase.eval(-1.0 + (i + 0.5) * 2.0 / n);
    EXPECT_NEAR(2.0 * M_PI * sum * 2.0 / n, 1.0, 1e-6) << "g = " << g;
  }
  EXPECT_NEAR(HenyeyGreenstein(0.0).eval(0.3), 1.0 / (4.0 * M_PI), 1e-15);
}

TEST(HenyeyGreenstein, RejectsInvalidAnisotropy) {
  EXPECT_THROW(HenyeyGreenstein(1.0), Error);
  EXPECT_THROW(HenyeyGreenstein(-1.0), Error);
  EXPECT_THROW(HenyeyGreenstein(std::nan("")), Error);
}

TEST(RotateDirection, KeepsUnitLengthAndTheAngle) {
  PathRng rng(3, 0, 0);
  const std::vector<glm::dvec3> axes{{0, 0, 1},
                                     {0, 0, -1},
                                     {1, 0, 0},
                                     {0, -1, 0},
                                     glm::normalize(glm::dvec3{1, 2, -3}),
                                     glm::normalize(glm::dvec3{1e-9, 0, -1})};
  for (const glm::dvec3& w : axes) {
    glm::dvec3 sum{0.0};
    const int n = 20000;
    for (int i = 0; i < n; ++i) {
      const double c = 2.0 * rng.uniform() - 1.0;
      const glm::dvec3 d = rotate_direction(w, c, rng.uniform());
      ASSERT_NEAR(glm::length(d), 1.0, 1e-14);
      ASSERT_NEAR(glm::dot(d, w), c, 1e-14);
      sum += d - c * w;  // the part perpendicular to w
    }
    // A uniform azimuth averages the perpendicular part to 0 (sd per component <= 0.71 / sqrt(n)).
    EXPECT_LT(glm::length(sum / double(n)), 5.0 * 0.71 / std::sqrt(double(n)));
  }
}

}  // namespace
}  // namespace unscatter
