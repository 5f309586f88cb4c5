// The halftoned medium of a coloured sphere printed through the real pipeline: the grid holds
// exactly the slices' labels, answers point look-ups by printer voxel, and carries the optics.
#include "core/predict/material_grid.h"

#include <gtest/gtest.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vector_relational.hpp>
#include <mutex>
#include <random>
#include <thread>

#include "core/common/error.h"
#include "core/job/job.h"
#include "formats/profile_json.h"
#include "tests/test_meshes.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {

constexpr double kRadius = 2.0;

class SphereMedium : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    profile_ = new PrinterProfile(testing::shipped_profile("j750"));
    // Colours that need every mixing material: dark blue above, orange below, grey between.
    Scene scene = testing::make_icosphere(kRadius, glm::dvec3(0.0), 5);
    for (const glm::vec3& p : scene.positions) {
      const float t = 0.5f + 0.5f * p.y / float(kRadius);
      scene.colors.push_back(
          glm::mix(glm::vec3(0.8f, 0.3f, 0.02f), glm::vec3(0.02f, 0.04f, 0.3f), t));
    }
    Diagnostics diagnostics;
    JobSettings settings = testing::direct_settings();
    job_ = new JobState(
        prepare_job(std::move(scene), *profile_, settings, null_interrupter(), diagnostics));
    const Bounds b = scene_bounds(job_->scene);
    centre_ = 0.5 * (b.min + b.max);
    slices_ = new std::vector<MaterialSlice>(size_t(job_->printer.nz));
    std::mutex mutex;
    halftone_job(
        *job_, *profile_,
        [&](const MaterialSlice& s) {
          std::lock_guard<std::mutex> lock(mutex);
          (*slices_)[size_t(s.index)] = s;
        },
        null_interrupter());
    grid_ = new MaterialGrid(testing::job_material_grid(*job_, *profile_));
  }
  static void TearDownTestSuite() {
    delete grid_;
    delete slices_;
    delete job_;
    delete profile_;
  }
  // Label of voxel (i, j, k) read straight from the slices (row 0 = maximum y).
  static uint8_t slice_label(int i, int j, int k) {
    const PrinterGrid& p = job_->printer;
    return (*slices_)[size_t(k)].labels[size_t(p.ny - 1 - j) * size_t(p.nx) + size_t(i)];
  }
  static void expect_same_labels(const MaterialGrid& grid) {
    const PrinterGrid& p = job_->printer;
    for (int k = 0; k < p.nz; ++k)
      for (int j = 0; j < p.ny; ++j)
        for (int i = 0; i < p.nx; ++i)
          ASSERT_EQ(grid.label(i, j, k), slice_label(i, j, k)) << i << " " << j << " " << k;
  }

  static inline PrinterProfile* profile_ = nullptr;
  static inline JobState* job_ = nullptr;
  static inline std::vector<MaterialSlice>* slices_ = nullptr;
  static inline MaterialGrid* grid_ = nullptr;
  static inline glm::dvec3 centre_{0.0};
};

TEST_F(SphereMedium, HoldsExactlyTheSlicesLabels) {
  const PrinterGrid& p = grid_->printer();
  EXPECT_EQ(p.nx, job_->printer.nx);
  EXPECT_EQ(p.nz, job_->printer.nz);
  expect_same_labels(*grid_);
  EXPECT_EQ(grid_->label(-1, 0, 0), kEmptyVoxel);
  EXPECT_EQ(grid_->label(0, p.ny, 0), kEmptyVoxel);
  EXPECT_EQ(grid_->label(0, 0, p.nz), kEmptyVoxel);
}

TEST_F(SphereMedium, CountsPerLabelAreTheSlicesCounts) {
  std::array<uint64_t, 256> expected{};
  for (const MaterialSlice& s : *slices_)
    for (uint8_t label : s.labels) ++expected[label];
  EXPECT_EQ(grid_->label_counts(), expected);
  // The colours need more than white and clear.
  int materials = 0;
  for (size_t m = 0; m < profile_->materials.size(); ++m) materials += expected[m] > 0 ? 1 : 0;
  EXPECT_GE(materials, 4);
  const PrinterGrid& p = grid_->printer();
  uint64_t total = 0;
  for (uint64_t c : grid_->label_counts()) total += c;
  EXPECT_EQ(total, uint64_t(p.nx) * uint64_t(p.ny) * uint64_t(p.nz));
}

TEST_F(SphereMedium, LooksUpThePrinterVoxelOfAPoint) {
  const int white = profile_->material_index(MaterialRole::White);
  const int clear = profile_->material_index(MaterialRole::Clear);
  const double coat = profile_->clear_coat_mm;
  EXPECT_EQ(grid_->label_at(centre_), white);
  for (const glm::dvec3& d : testing::sphere_directions(500)) {
    EXPECT_EQ(grid_->label_at(centre_ + 0.5 * kRadius * d), white);
    // Just outside the mesh, inside the coat: clear; beyond the coat: empty.
    EXPECT_EQ(grid_->label_at(centre_ + (kRadius + 0.5 * coat) * d), clear);
    EXPECT_EQ(grid_->label_at(centre_ + (kRadius + coat + 0.18) * d), kEmptyVoxel);
  }
  EXPECT_EQ(grid_->label_at(glm::dvec3(-1e-9, 1.0, 1.0)), kEmptyVoxel);
  EXPECT_EQ(grid_->label_at(glm::dvec3(1.0, 1.0, 1e6)), kEmptyVoxel);
  EXPECT_EQ(grid_->label_at(glm::dvec3(std::nan(""), 1.0, 1.0)), kEmptyVoxel);

  // A point maps to the voxel whose box holds it; the voxel's centre maps back to it.
  std::mt19937_64 rng(3);
  const glm::dvec3 size = grid_->voxel_size_mm();
  const PrinterGrid& p = grid_->printer();
  std::uniform_real_distribution<double> ux(0.0, p.nx * size.x), uy(0.0, p.ny * size.y),
      uz(0.0, p.object_slices * size.z);
  for (int n = 0; n < 20000; ++n) {
    const glm::dvec3 at(ux(rng), uy(rng), uz(rng));
    const glm::ivec3 v = grid_->voxel_of(at);
    const glm::dvec3 lo = grid_->voxel_min_mm(v);
    ASSERT_TRUE(glm::all(glm::lessThanEqual(lo, at + 1e-12)));
    ASSERT_TRUE(glm::all(glm::lessThan(at, lo + size + 1e-12)));
    ASSERT_EQ(grid_->label_at(at), slice_label(v.x, v.y, v.z));
    ASSERT_EQ(grid_->label_at(lo + 0.5 * size), slice_label(v.x, v.y, v.z));
  }
}

TEST_F(SphereMedium, OpticsComeFromTheProfileAndEmptyIsClear) {
  for (size_t m = 0; m < profile_->materials.size(); ++m) {
    const Material& material = profile_->materials[m];
    const LabelOptics& o = grid_->optics(uint8_t(m));
    EXPECT_EQ(o.sigma_t, material.sigma_t);
    EXPECT_EQ(o.albedo, material.albedo);
    EXPECT_EQ(o.sigma_s, material.sigma_s());
    EXPECT_EQ(o.g, material.g);
  }
  const LabelOptics& empty = grid_->optics(kEmptyVoxel);
  EXPECT_EQ(empty.sigma_s, glm::dvec3(0.0));
  EXPECT_NEAR(empty.sigma_t.x, 0.001, 1e-12);
  EXPECT_EQ(grid_->optics_at(glm::dvec3(-1.0)).sigma_t, empty.sigma_t);
  EXPECT_EQ(grid_->optics_at(centre_).sigma_t, profile_->material(MaterialRole::White).sigma_t);
}

TEST_F(SphereMedium, MajorantIsTheLargestExtinctionPresent) {
  glm::dvec3 expected(0.0);
  for (size_t label = 0; label < 256; ++label)
    if (grid_->label_counts()[label] > 0)
      expected = glm::max(expected, grid_->optics(uint8_t(label)).sigma_t);
  EXPECT_EQ(grid_->majorant(), expected);
  EXPECT_EQ(grid_->majorant(), profile_->material(MaterialRole::White).sigma_t);
}

TEST_F(SphereMedium, UniformBricksHoldOneLabel) {
  const glm::ivec3 bricks = grid_->brick_counts();
  const PrinterGrid& p = grid_->printer();
  int uniform = 0, mixed = 0;
  for (int bk = 0; bk < bricks.z; ++bk)
    for (int bj = 0; bj < bricks.y; ++bj)
      for (int bi = 0; bi < bricks.x; ++bi) {
        const int label = grid_->block_label(bi, bj, bk);
        if (label == MaterialGrid::kMixedBrick) {
          ++mixed;
          continue;
        }
        ++uniform;
        for (int k = bk * MaterialGrid::kBrickZ;
             k < std::min(p.nz, (bk + 1) * MaterialGrid::kBrickZ); ++k)
          for (int j = bj * MaterialGrid::kBrickY;
               j < std::min(p.ny, (bj + 1) * MaterialGrid::kBrickY); ++j)
            for (int i = bi * MaterialGrid::kBrickX;
                 i < std::min(p.nx, (bi + 1) * MaterialGrid::kBrickX); ++i)
              ASSERT_EQ(int(slice_label(i, j, k)), label);
      }
  EXPECT_EQ(size_t(mixed), grid_->dense_bricks());
  EXPECT_GT(uniform, 0);
  EXPECT_EQ(grid_->block_label(-1, 0, 0), kEmptyVoxel);
  const double voxels = double(p.nx) * double(p.ny) * double(p.nz);
  std::printf("[ info ] %d x %d x %d voxels, %d of %d bricks dense, %.3f bytes per voxel\n", p.nx,
              p.ny, p.nz, mixed, uniform + mixed, double(grid_->memory_bytes()) / voxels);
  EXPECT_LT(double(grid_->memory_bytes()), voxels);
}

// Conservative: every voxel that meets the ball of homogeneous_radius_mm around a point holds
// the point's label (outside the grid: empty), and the bound is not vacuous in the white core.
TEST_F(SphereMedium, HomogeneousRadiusBallHoldsOneLabel) {
  const PrinterGrid& p = grid_->printer();
  const glm::dvec3 pitch = grid_->voxel_size_mm();
  const glm::dvec3 size = glm::dvec3(p.nx, p.ny, p.nz) * pitch;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int positive = 0;
  double largest = 0.0;
  for (int n = 0; n < 400; ++n) {
    // Half the points anywhere in the grid's box (and a little past it), half near the centre.
    glm::dvec3 point;
    for (int a = 0; a < 3; ++a)
      point[a] = n % 2 ? -0.05 * size[a] + 1.1 * size[a] * unit(rng)
                       : centre_[a] + (unit(rng) - 0.5) * 1.6;
    const double r = grid_->homogeneous_radius_mm(point);
    ASSERT_GE(r, 0.0);
    if (r == 0.0) continue;
    ++positive;
    largest = std::max(largest, r);
    const uint8_t own = grid_->label_at(point);
    const glm::ivec3 lo = grid_->voxel_of(point - glm::dvec3(r)),
                     hi = grid_->voxel_of(point + glm::dvec3(r));
    for (int k = lo.z; k <= hi.z; ++k)
      for (int j = lo.y; j <= hi.y; ++j)
        for (int i = lo.x; i <= hi.x; ++i) {
          const glm::dvec3 vmin = grid_->voxel_min_mm({i, j, k});
          const glm::dvec3 nearest = glm::clamp(point, vmin, vmin + pitch);
          if (glm::distance(nearest, point) >= r) continue;
          ASSERT_EQ(grid_->label(i, j, k), own)
              << "point " << point.x << " " << point.y << " " << point.z << " radius " << r
              << " voxel " << i << " " << j << " " << k;
        }
  }
  std::printf("[ info ] %d of 400 points with a positive radius, largest %.3f mm\n", positive,
              largest);
  EXPECT_GT(positive, 100);
  EXPECT_GT(largest, 0.5);
  EXPECT_EQ(grid_->homogeneous_radius_mm(glm::dvec3(-1.0)), 0.0);
}

TEST_F(SphereMedium, SlicesInAnyOrderFromManyThreadsGiveTheSameGrid) {
  std::vector<int> order(slices_->size());
  for (size_t k = 0; k < order.size(); ++k) order[k] = int(k);
  std::shuffle(order.begin(), order.end(), std::mt19937_64(5));
  MaterialGridBuilder builder(job_->printer, *profile_);
  const SliceSink sink = builder.sink();
  tbb::parallel_for(size_t(0), order.size(), [&](size_t n) { sink((*slices_)[size_t(order[n])]); });
  const MaterialGrid shuffled = builder.finish();
  expect_same_labels(shuffled);
  EXPECT_EQ(shuffled.label_counts(), grid_->label_counts());
  EXPECT_EQ(shuffled.memory_bytes(), grid_->memory_bytes());
}

TEST_F(SphereMedium, ConcurrentLookupsAgreeWithSerialOnes) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-0.5, 2.0 * kRadius + 1.0);
  std::vector<glm::dvec3> points(200000);
  for (glm::dvec3& q : points) q = glm::dvec3(u(rng), u(rng), u(rng));
  std::vector<uint8_t> serial(points.size()), parallel(points.size());
  for (size_t n = 0; n < points.size(); ++n) serial[n] = grid_->label_at(points[n]);
  tbb::parallel_for(size_t(0), points.size(),
                    [&](size_t n) { parallel[n] = grid_->label_at(points[n]); });
  EXPECT_EQ(serial, parallel);
}

TEST_F(SphereMedium, BuilderRefusesBadSlices) {
  MaterialGridBuilder builder(job_->printer, *profile_);
  MaterialSlice wrong = (*slices_)[0];
  wrong.width += 1;
  EXPECT_THROW(builder.add(wrong), Error);
  MaterialSlice outside = (*slices_)[0];
  outside.index = job_->printer.nz;
  EXPECT_THROW(builder.add(outside), Error);
  MaterialSlice bad_label = (*slices_)[0];
  bad_label.labels[0] = uint8_t(profile_->materials.size());
  EXPECT_THROW(builder.add(bad_label), Error);
  builder.add((*slices_)[0]);
  EXPECT_THROW(builder.add((*slices_)[0]), Error);
  EXPECT_THROW(builder.finish(), Error);  // the other slices never came
}

}  // namespace
}  // namespace unscatter
