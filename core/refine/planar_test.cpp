// The planar baseline's columns (Elek et al. 2017, paper §4) on a box, where the face each voxel
// lies under is known in closed form: a column runs straight down from its texel and ends where
// the volume lies under another face.
#include "core/refine/planar.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include "core/job/job.h"
#include "tests/test_meshes.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {

// Face of the box nearest to p (0..5: -x, +x, -y, +y, -z, +z) and how much nearer it is than
// the next one [mm].
struct NearestFace {
  int face = -1;
  double margin = 0.0;
};

NearestFace nearest_face(const glm::dvec3& p, double lo, double hi) {
  const std::array<double, 6> d = {p.x - lo, hi - p.x, p.y - lo, hi - p.y, p.z - lo, hi - p.z};
  std::array<int, 6> order = {0, 1, 2, 3, 4, 5};
  std::sort(order.begin(), order.end(), [&](int a, int b) { return d[size_t(a)] < d[size_t(b)]; });
  return {order[0], d[size_t(order[1])] - d[size_t(order[0])]};
}

int face_of_normal(const glm::vec3& n) {
  int axis = 0;
  for (int a = 1; a < 3; ++a)
    if (std::abs(n[a]) > std::abs(n[axis])) axis = a;
  return 2 * axis + (n[axis] > 0.0f ? 1 : 0);
}

TEST(PlanarColumns, EndWhereTheVolumeLiesUnderAnotherFace) {
  const double side = 7.0;
  Scene box = testing::make_box(glm::dvec3(side));
  JobSettings settings;  // compensate: correspondences down to 3 mm
  settings.placement.up = UpAxis::Z;
  Diagnostics diagnostics;
  const JobState job = prepare_job(std::move(box), testing::shipped_profile("j750"), settings,
                                   null_interrupter(), diagnostics);
  const double h = job.grid.voxel_mm, depth = 3.0;
  const double lo = job.coat_mm, hi = job.coat_mm + side;
  const PlanarColumns columns = build_planar_columns(job.grid, job.correspondences, depth);
  ASSERT_EQ(columns.begin.size(), job.grid.samples.size() + 1);

  // A voxel clearly under another face (nearer to it by more than a voxel) must not be in a
  // column: the side faces' columns used to run along the top's and bottom's shells and
  // lightened them with the sides' residual. Mid-face texels, at least 3 mm plus a voxel from
  // every edge, keep their whole 3 mm column.
  size_t foreign = 0, mid = 0, full = 0, voxels = 0;
  for (size_t s = 0; s < job.grid.samples.size(); ++s) {
    const SurfaceSample& sample = job.grid.samples[s];
    const int face = face_of_normal(sample.normal);
    for (size_t k = columns.begin[s]; k < columns.begin[s + 1]; ++k) {
      const openvdb::Coord& c = job.correspondences.voxel[columns.voxel[k]];
      const NearestFace nearest = nearest_face(glm::dvec3(c.x(), c.y(), c.z()) * h, lo, hi);
      if (nearest.face != face && nearest.margin > h) ++foreign;
      ++voxels;
    }
    const glm::dvec3 p(sample.position);
    bool central = true;
    for (int a = 0; a < 3; ++a)
      if (a != face / 2 && std::min(p[a] - lo, hi - p[a]) < depth + h) central = false;
    if (central) {
      ++mid;
      if (columns.begin[s + 1] - columns.begin[s] >= size_t(std::lround(depth / h))) ++full;
    }
  }
  std::printf(
      "%zu samples, %zu column voxels, %zu under another face; %zu of %zu mid-face "
      "columns reach %.1f mm\n",
      job.grid.samples.size(), voxels, foreign, full, mid, depth);
  EXPECT_EQ(foreign, 0u);
  EXPECT_GT(mid, 100u);
  EXPECT_EQ(full, mid);
}

// Under a convex surface a layer holds fewer voxels than the surface has samples, so some samples
// own none of it; each then gets the voxel of its column in that layer. On a flat face every
// sample owns a voxel of every layer and none is needed.
TEST(LayerStandIns, StandInBelowTheSampleWhereItOwnsNoVoxelOfALayer) {
  JobSettings settings;  // compensate: correspondences down to 3 mm
  settings.placement.up = UpAxis::Z;
  Diagnostics diagnostics;
  const JobState sphere =
      prepare_job(testing::make_icosphere(4.0, glm::dvec3(0.0), 5),
                  testing::shipped_profile("j750"), settings, null_interrupter(), diagnostics);
  const Correspondences& k = sphere.correspondences;
  const double h = sphere.grid.voxel_mm;
  const LayerStandIns stand_ins =
      find_layer_stand_ins(k, build_planar_columns(sphere.grid, k, 3.0));
  ASSERT_EQ(stand_ins.layer_begin.size(), size_t(k.layers()) + 1);
  std::vector<std::vector<bool>> owns(sphere.grid.samples.size(),
                                      std::vector<bool>(size_t(k.layers()), false));
  for (int z = 0; z < k.layers(); ++z)
    for (size_t i = k.layer_begin[size_t(z)]; i < k.layer_begin[size_t(z) + 1]; ++i)
      owns[size_t(k.nearest[i])][size_t(z)] = true;
  size_t off_line = 0;
  for (int z = 0; z < k.layers(); ++z) {
    std::vector<bool> seen(sphere.grid.samples.size(), false);
    for (size_t j = stand_ins.layer_begin[size_t(z)]; j < stand_ins.layer_begin[size_t(z) + 1];
         ++j) {
      const size_t s = size_t(stand_ins.sample[j]), i = stand_ins.voxel[j];
      ASSERT_GE(i, k.layer_begin[size_t(z)]);
      ASSERT_LT(i, k.layer_begin[size_t(z) + 1]);
      EXPECT_FALSE(owns[s][size_t(z)]) << "sample " << s << " owns a voxel of layer " << z;
      EXPECT_FALSE(seen[s]) << "sample " << s << " twice in layer " << z;
      seen[s] = true;
      // On the sample's column: within a voxel of the line down its inward normal.
      const SurfaceSample& sample = sphere.grid.samples[s];
      const glm::dvec3 c = glm::dvec3(k.voxel[i].x(), k.voxel[i].y(), k.voxel[i].z()) * h;
      const glm::dvec3 p(sample.position), n(sample.normal);
      const glm::dvec3 along = p + glm::dot(c - p, n) * n;
      if (glm::length(c - along) > h) ++off_line;
    }
  }
  const size_t total = stand_ins.sample.size();
  std::printf("4 mm sphere: %zu samples, %d layers, %zu stand-ins\n", sphere.grid.samples.size(),
              k.layers(), total);
  EXPECT_GT(total, sphere.grid.samples.size());  // about one per sample and several layers
  EXPECT_EQ(off_line, 0u);

  // A slab: no sample needs one.
  const JobState slab =
      prepare_job(testing::make_box(glm::dvec3(8.0, 8.0, 4.0)), testing::shipped_profile("j750"),
                  settings, null_interrupter(), diagnostics);
  const LayerStandIns flat = find_layer_stand_ins(
      slab.correspondences, build_planar_columns(slab.grid, slab.correspondences, 3.0));
  EXPECT_EQ(flat.sample.size(), 0u);
}

}  // namespace
}  // namespace unscatter
