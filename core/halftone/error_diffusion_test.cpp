#include "core/halftone/error_diffusion.h"

#include <gtest/gtest.h>

#include <random>

namespace unscatter {
namespace {

std::array<double, kMixingMaterials> mean_fractions(const std::vector<uint8_t>& chosen,
                                                    const std::vector<uint8_t>& region,
                                                    uint8_t which) {
  std::array<double, kMixingMaterials> mean{};
  size_t n = 0;
  for (size_t p = 0; p < chosen.size(); ++p)
    if (region[p] == which) {
      mean[chosen[p]] += 1.0;
      ++n;
    }
  for (double& m : mean) m /= double(n);
  return mean;
}

TEST(ErrorDiffusion, UniformSliceKeepsItsMeanMixture) {
  const int w = 300, h = 200;
  const std::vector<Cmykw> mixtures = {{0.2f, 0.1f, 0.05f, 0.0f, 0.65f},
                                       {0.0f, 0.0f, 0.0f, 0.03f, 0.97f},
                                       {0.5f, 0.5f, 0.0f, 0.0f, 0.0f},
                                       {0.11f, 0.23f, 0.37f, 0.07f, 0.22f}};
  for (const Cmykw& mix : mixtures) {
    std::vector<Cmykw> desired(size_t(w * h), mix);
    std::vector<uint8_t> region(size_t(w * h), 1), chosen;
    diffuse_errors(w, h, desired, region, chosen);
    const auto mean = mean_fractions(chosen, region, 1);
    for (int m = 0; m < kMixingMaterials; ++m)
      EXPECT_NEAR(mean[size_t(m)], mix[size_t(m)], 0.01) << "material " << m;
  }
}

TEST(ErrorDiffusion, RegionsKeepTheirOwnMeanAndFixedPixelsStayOut) {
  // A ring of shell (region 1) around a white core (region 2), in an empty frame (region 0):
  // a thin shell must keep its mixture even though it touches the core.
  const int w = 240, h = 240;
  std::vector<Cmykw> desired(size_t(w * h), Cmykw{0, 0, 0, 0, 1});
  std::vector<uint8_t> region(size_t(w * h), 0), chosen;
  const Cmykw shell{0.3f, 0.0f, 0.2f, 0.1f, 0.4f};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double r = std::hypot(x - w / 2.0, y - h / 2.0);
      const size_t p = size_t(y * w + x);
      if (r < 100) region[p] = 2;
      if (r >= 100 && r < 103) {
        region[p] = 1;
        desired[p] = shell;
      }
    }
  diffuse_errors(w, h, desired, region, chosen);
  const auto mean = mean_fractions(chosen, region, 1);
  for (int m = 0; m < kMixingMaterials; ++m) EXPECT_NEAR(mean[size_t(m)], shell[size_t(m)], 0.02);
  const auto core = mean_fractions(chosen, region, 2);
  EXPECT_DOUBLE_EQ(core[4], 1.0);
}

TEST(ErrorDiffusion, EveryPixelGetsExactlyOneMaterialAndResultIsDeterministic) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  const int w = 64, h = 48;
  std::vector<Cmykw> desired(size_t(w * h));
  for (auto& d : desired) {
    float sum = 0;
    for (auto& f : d) sum += (f = u(rng));
    for (auto& f : d) f /= sum;
  }
  std::vector<uint8_t> region(size_t(w * h), 1), a, b;
  diffuse_errors(w, h, desired, region, a);
  diffuse_errors(w, h, desired, region, b);
  EXPECT_EQ(a, b);
  for (uint8_t m : a) EXPECT_LT(m, kMixingMaterials);
}

}  // namespace
}  // namespace unscatter
