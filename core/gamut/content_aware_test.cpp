// Content-aware gamut mapping (§6.2) with the shipped j750 pair gamut on a 0.5 mm slab: a pair
// the wall cannot show (black over white) moves into the pair gamut of its thickness, clearly
// closer in CIE94 than the per-channel clip; a pair it can show (the same grey on both faces)
// stays.
#include "core/gamut/content_aware.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "core/color/color.h"
#include "core/job/job.h"
#include "tests/test_meshes.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {

struct Slab {
  PrinterProfile profile = testing::shipped_profile("j750");
  JobState job;
  Slab() {
    JobSettings settings;
    settings.placement.up = UpAxis::Z;
    settings.multi_connections = false;
    settings.content_aware = false;
    Diagnostics diagnostics;
    job = prepare_job(testing::make_box({5.0, 5.0, 0.5}), profile, settings, null_interrupter(),
                      diagnostics);
  }
  bool central_face(size_t s) const {
    const glm::dvec3 p = glm::dvec3(job.grid.samples[s].position) - glm::dvec3(job.coat_mm);
    return std::abs(job.grid.samples[s].normal.z) > 0.99f && p.x > 1.0 && p.x < 4.0 && p.y > 1.0 &&
           p.y < 4.0;
  }
};

TEST(ContentAware, BlackOverWhiteMovesIntoThePairGamut) {
  Slab slab;
  ASSERT_FALSE(slab.profile.pair_gamut.empty());
  const auto& samples = slab.job.grid.samples;
  const glm::vec3 dark = glm::vec3(slab.job.gamut.map_linear_rgb(glm::dvec3(0.03)));
  const glm::vec3 light = glm::vec3(slab.job.gamut.map_linear_rgb(glm::dvec3(0.8)));
  std::vector<glm::vec3> targets(samples.size());
  for (size_t s = 0; s < samples.size(); ++s)
    targets[s] = samples[s].normal.z > 0.5f ? dark : light;
  const ContentAwareMapping m = map_thin_pairs(slab.job.grid, slab.job.thin,
                                               slab.profile.pair_gamut, slab.job.gamut, targets);
  std::printf("%zu thin pairs, %zu moved, %zu LCh colours\n", m.thin_pairs, m.moved_count,
              m.lch_samples);
  EXPECT_GT(m.lch_samples, 1000u);
  const PairGamut pg = symmetric_pair_gamut(slab.profile.pair_gamut);
  const size_t t = pg.thickness_index(0.5);
  size_t checked = 0;
  for (size_t s = 0; s < samples.size(); ++s) {
    if (!slab.central_face(s) || samples[s].normal.z < 0.0f) continue;  // the dark top face
    const int32_t o = slab.job.thin.opposite[size_t(s)];
    ASSERT_GE(o, 0);
    ASSERT_TRUE(m.moved[s]);
    ++checked;
    const glm::dvec3 a(m.targets[s]), b(m.targets[size_t(o)]);
    EXPECT_TRUE(pg.contains(t, a, b, 1e-6)) << a.x << " " << b.x;
    // Closer to the asked pair than the per-channel clip onto each hull.
    glm::dvec3 ca(0.0), cb(0.0);
    for (int c = 0; c < 3; ++c) {
      const glm::dvec2 q = hull_nearest(pg.hulls[t][size_t(c)],
                                        glm::dvec2(0.5 * (dark[c] + light[c]), light[c] - dark[c]));
      ca[c] = q.x - 0.5 * q.y;
      cb[c] = q.x + 0.5 * q.y;
    }
    auto cost = [&](const glm::dvec3& x, const glm::dvec3& y) {
      const double d1 = cie94(linear_rgb_to_lab(glm::dvec3(dark)), linear_rgb_to_lab(x));
      const double d2 = cie94(linear_rgb_to_lab(glm::dvec3(light)), linear_rgb_to_lab(y));
      return d1 * d1 + d2 * d2;
    };
    // Clearly closer: the clip moves both faces by the same linear amount, which lifts the
    // dark face far in L* (measured 1926 against the clip's 2768).
    EXPECT_LT(cost(a, b), 0.8 * cost(ca, cb));
    if (checked == 1)
      std::printf(
          "dark %.3f over light %.3f -> %.3f %.3f %.3f over %.3f %.3f %.3f; CIE94 cost %.1f "
          "(clip %.1f)\n",
          dark.x, light.x, a.x, a.y, a.z, b.x, b.y, b.z, cost(a, b), cost(ca, cb));
    // The wall shows less difference than was asked, but keeps its sign.
    EXPECT_LT(a.y, b.y);
  }
  EXPECT_GT(checked, 1000u);
}

TEST(ContentAware, AnAchievablePairStays) {
  Slab slab;
  const glm::vec3 grey = glm::vec3(slab.job.gamut.map_linear_rgb(glm::dvec3(0.3)));
  std::vector<glm::vec3> targets(slab.job.grid.samples.size(), grey);
  const ContentAwareMapping m = map_thin_pairs(slab.job.grid, slab.job.thin,
                                               slab.profile.pair_gamut, slab.job.gamut, targets);
  EXPECT_GT(m.thin_pairs, 1000u);
  for (size_t s = 0; s < targets.size(); ++s)
    if (slab.central_face(s)) {
      EXPECT_FALSE(m.moved[s]);
      EXPECT_EQ(m.targets[s], grey);
    }
}

}  // namespace
}  // namespace unscatter
