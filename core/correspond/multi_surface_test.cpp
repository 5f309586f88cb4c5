// Thin parts and multi-surface correspondences (§5.2, §6.2) on shapes whose sides are known in
// closed form: a slab (every sample's thickness and opposite sample are exact) and a wedge
// from 0.25 to 4 mm, where further correspondences must appear only in the part thinner than
// 3 mm and each must point to a sample on another side.
#include "core/correspond/multi_surface.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <glm/geometric.hpp>

#include "core/job/job.h"
#include "tests/test_meshes.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {

JobState prepared(Scene scene, bool multi_connections, MultiSurfaceOptions options = {}) {
  JobSettings settings;  // compensate
  settings.placement.up = UpAxis::Z;
  settings.multi_connections = multi_connections;
  settings.content_aware = false;
  settings.multi_surface = options;
  Diagnostics diagnostics;
  return prepare_job(std::move(scene), testing::shipped_profile("j750"), settings,
                     null_interrupter(), diagnostics);
}

TEST(ThinParts, SlabSamplesSeeTheOtherFaceStraightBelow) {
  const double t = 0.5;
  const JobState job = prepared(testing::make_box({6.0, 6.0, t}), false);
  const double h = job.grid.voxel_mm;
  size_t faces = 0;
  for (size_t s = 0; s < job.grid.samples.size(); ++s) {
    const SurfaceSample& sample = job.grid.samples[s];
    if (std::abs(sample.normal.z) < 0.99f) continue;
    const glm::dvec3 p(sample.position);
    // Away from the rims, where the inward ray meets a side face instead.
    if (p.x < job.coat_mm + 0.5 || p.x > job.coat_mm + 5.5 || p.y < job.coat_mm + 0.5 ||
        p.y > job.coat_mm + 5.5)
      continue;
    ++faces;
    ASSERT_TRUE(job.thin.thin(s));
    // The mesh's own faces in float: 1e-5 mm.
    EXPECT_NEAR(job.thin.thickness_mm[s], t, 1e-4);
    const int32_t o = job.thin.opposite[s];
    ASSERT_GE(o, 0);
    const SurfaceSample& other = job.grid.samples[size_t(o)];
    EXPECT_LT(glm::dot(other.normal, sample.normal), -0.99f);
    // The closest sample to the crossing straight below: samples sit on voxel columns, so at
    // most half a voxel diagonal away laterally.
    EXPECT_LE(glm::length(glm::dvec2(other.position.x - p.x, other.position.y - p.y)),
              0.5 * std::sqrt(2.0) * h + 1e-6);
  }
  EXPECT_GT(faces, 5000u);
}

TEST(ThinParts, ThickPartsAreNotThin) {
  const JobState job = prepared(testing::make_box({7.0, 7.0, 7.0}), false);
  size_t centre_faces = 0;
  for (size_t s = 0; s < job.grid.samples.size(); ++s) {
    const glm::dvec3 p = glm::dvec3(job.grid.samples[s].position) - glm::dvec3(job.coat_mm);
    // Face centres: the inward normal crosses 7 mm.
    const glm::dvec3 off = glm::abs(p - glm::dvec3(3.5));
    int central = 0;
    for (int c = 0; c < 3; ++c) central += off[c] < 0.4 ? 1 : 0;
    if (central < 2) continue;
    ++centre_faces;
    EXPECT_FALSE(job.thin.thin(s)) << "sample " << s;
    EXPECT_EQ(job.thin.opposite[s], -1);
  }
  EXPECT_GT(centre_faces, 100u);
  EXPECT_EQ(job.multi_connected_voxels, 0u);
}

TEST(MultiSurface, WedgeConnectsOnlyItsThinPartToAnotherSide) {
  // 0.25 mm at x = 0 to 4 mm at x = 12 mm, 7 mm wide (thicker than 3 mm across y, so the side
  // faces are never thin against each other). Reduced refinement (2 rounds of 32) to keep the
  // test short; the wedge's flat sides are found by the first round already.
  const double length = 12.0, width = 7.0, thin = 0.25, thick = 4.0;
  MultiSurfaceOptions options;
  options.rounds = 2;
  options.round_samples = 32;
  const JobState job = prepared(testing::make_wedge(length, width, thin, thick), true, options);
  const Correspondences& k = job.correspondences;
  ASSERT_EQ(k.further.size(), k.size());
  const double h = job.grid.voxel_mm;
  auto thickness_at = [&](double x_mm) {
    return thin + (thick - thin) * std::clamp((x_mm - job.coat_mm) / length, 0.0, 1.0);
  };
  size_t connected = 0, thin_interior = 0, thin_missing = 0, thick_interior = 0, wrong = 0;
  for (size_t i = 0; i < k.size(); ++i) {
    if (k.depth_mm[i] < 0.0f) continue;
    const glm::dvec3 x = glm::dvec3(k.voxel[i].x(), k.voxel[i].y(), k.voxel[i].z()) * h;
    const double local = thickness_at(x.x);
    const glm::dvec3 n0(job.grid.samples[size_t(k.nearest[i])].normal);
    const bool has = k.further[i][0] >= 0;
    const bool away_from_ends = x.x > job.coat_mm + 1.0 && x.x < job.coat_mm + length - 1.5 &&
                                x.y > job.coat_mm + 0.5 && x.y < job.coat_mm + width - 0.5;
    if (has) {
      ++connected;
      // Only where the part is thinner than 3 mm (to the voxel's offset from its sample along
      // the slope, at most 3 mm * sin(17 deg)).
      if (away_from_ends && local > 3.0 + 0.3) ++wrong;
      EXPECT_TRUE(job.thin.thin(size_t(k.nearest[i])));
    }
    // Voxels nearest to the top or bottom face (those nearest to a side face are in a part
    // 7 mm thick across, and the top and bottom are not another side of a side face).
    if (away_from_ends && local < 2.5 && std::abs(n0.z) > 0.5) {
      ++thin_interior;
      if (!has) ++thin_missing;
    }
    if (away_from_ends && local > 3.3 && has) ++thick_interior;
    for (int c = 0; c < Correspondences::kFurther && k.further[i][size_t(c)] >= 0; ++c) {
      const SurfaceSample& other = job.grid.samples[size_t(k.further[i][size_t(c)])];
      // On another side: normals more than 90 degrees apart, and within the 3 mm reach.
      EXPECT_LT(glm::dot(glm::dvec3(other.normal), n0), 0.0);
      EXPECT_LE(glm::length(glm::dvec3(other.position) - x) + k.depth_mm[i], 3.0 + 2.0 * h);
      if (c > 0) {
        EXPECT_NE(k.further[i][size_t(c)], k.further[i][size_t(c) - 1]);
      }
    }
  }
  std::printf("%zu voxels connected (%zu reported); thin interior %zu, %zu without; thick %zu\n",
              connected, job.multi_connected_voxels, thin_interior, thin_missing, thick_interior);
  EXPECT_EQ(connected, job.multi_connected_voxels);
  EXPECT_EQ(wrong, 0u);
  EXPECT_EQ(thick_interior, 0u);
  EXPECT_GT(thin_interior, 10000u);
  // Every voxel of the clearly thin part sees the other face.
  EXPECT_EQ(thin_missing, 0u);
}

}  // namespace
}  // namespace unscatter
