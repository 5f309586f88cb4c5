#include "core/predict/rng.h"

#include <cmath>
#include <set>
#include <vector>

#include <gtest/gtest.h>

#include "core/predict/sampling_math.h"

namespace unscatter {
namespace {

TEST(PathRng, SameKeySameStream) {
  PathRng a(1, 2, 3, 4), b(1, 2, 3, 4);
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(a.next_u64(), b.next_u64());
}

TEST(PathRng, EveryKeyWordMatters) {
  std::set<std::uint64_t> first;
  for (std::uint64_t s = 0; s < 4; ++s)
    for (std::uint64_t i = 0; i < 4; ++i)
      for (std::uint64_t p = 0; p < 4; ++p)
        for (std::uint64_t c = 0; c < 4; ++c) first.insert(PathRng(s, i, p, c).next_u64());
  EXPECT_EQ(first.size(), 256u);
  // Swapped key words give different streams.
  EXPECT_NE(PathRng(1, 2, 0).next_u64(), PathRng(2, 1, 0).next_u64());
  EXPECT_NE(PathRng(0, 1, 2).next_u64(), PathRng(0, 2, 1).next_u64());
}

TEST(PathRng, UniformMomentsAndNeighbourCorrelation) {
  // Consecutive paths are the usual case (one block walks paths p, p+1, ...): their streams
  // must look independent. 2e5 paths: the standard error of each statistic is about 1/sqrt(n)
  // times its sd; bounds at 5 of them.
  const int n = 200000;
  double sum = 0.0, sum2 = 0.0, cross = 0.0, previous = 0.5;
  for (int p = 0; p < n; ++p) {
    PathRng rng(0, 0, std::uint64_t(p));
    const double u = rng.uniform_open();
    ASSERT_GT(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
    sum2 += u * u;
    cross += (u - 0.5) * (previous - 0.5);
    previous = u;
  }
  EXPECT_NEAR(sum / n, 0.5, 5.0 * std::sqrt(1.0 / 12.0 / n));
  EXPECT_NEAR(sum2 / n - (sum / n) * (sum / n), 1.0 / 12.0, 5.0 * 0.0745 / std::sqrt(n));
  EXPECT_NEAR(cross / n, 0.0, 5.0 * (1.0 / 12.0) / std::sqrt(n));
}

TEST(SamplingMath, CosSinMatchLibm) {
  // Bound: libm's own rounding of 2 pi u (up to ~1 ulp of 2 pi) dominates.
  PathRng rng(6, 0, 0);
  for (int i = 0; i < 1000000; ++i) {
    const double u = i < 8 ? i / 8.0 : rng.uniform();
    double c, s;
    cos_sin_2pi(u, c, s);
    ASSERT_NEAR(c, std::cos(2.0 * M_PI * u), 1.5e-15) << u;
    ASSERT_NEAR(s, std::sin(2.0 * M_PI * u), 1.5e-15) << u;
  }
}

TEST(SamplingMath, ZigguratIsTheUnitExponential) {
  // 4e6 draws: the empirical CDF at 12 points (wedge, base and tail strips included) against
  // 1 - exp(-x), each within 5 binomial standard deviations; mean and variance 1 within 5
  // standard errors (the variance of the sample variance of Exp(1) is 8 / n).
  const ExponentialZiggurat& z = exponential_ziggurat();
  PathRng rng(9, 0, 0);
  const int n = 4000000;
  const std::vector<double> points{0.01, 0.1, 0.5, 1.0, 2.0, 3.0, 5.0, 7.0, 7.697, 8.0, 10.0, 14.0};
  std::vector<int> below(points.size(), 0);
  double sum = 0.0, sum2 = 0.0;
  for (int i = 0; i < n; ++i) {
    const double x = sample_exponential(rng, z);
    ASSERT_GE(x, 0.0);
    ASSERT_TRUE(std::isfinite(x));
    sum += x;
    sum2 += x * x;
    for (size_t p = 0; p < points.size(); ++p) below[p] += x < points[p];
  }
  for (size_t p = 0; p < points.size(); ++p) {
    const double cdf = 1.0 - std::exp(-points[p]);
    EXPECT_NEAR(below[p], cdf * n, 5.0 * std::sqrt(n * cdf * (1.0 - cdf)) + 1.0) << points[p];
  }
  const double mean = sum / n;
  EXPECT_NEAR(mean, 1.0, 5.0 / std::sqrt(n));
  EXPECT_NEAR(sum2 / n - mean * mean, 1.0, 5.0 * std::sqrt(8.0 / n));
}

// A peek is the draw it announces, and leaves the stream where it was.
TEST(PathRng, PeekAnnouncesADrawWithoutTakingIt) {
  PathRng rng(3, 1, 4, 1);
  for (int skip = 0; skip < 4; ++skip) {
    const std::uint64_t announced = rng.peek_u64(skip);
    PathRng copy = rng;
    for (int i = 0; i < skip; ++i) copy.next_u64();
    EXPECT_EQ(copy.next_u64(), announced) << skip;
  }
  const std::uint64_t next = rng.peek_u64();
  EXPECT_EQ(rng.next_u64(), next);
  EXPECT_NE(rng.peek_u64(), next);
}

}  // namespace
}  // namespace unscatter
