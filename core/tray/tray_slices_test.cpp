// A tray's slices hold each part's own slices, voxel for voxel, at its offset: two different
// parts (one with two copies) against the slices each gives alone.
#include "core/tray/tray_slices.h"

#include <gtest/gtest.h>

#include <map>
#include <mutex>

#include "core/job/job.h"
#include "tests/test_meshes.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {

struct Part {
  JobState job;
  openvdb::Vec3SGrid::Ptr solution;
};

Part make_part(Scene scene, const PrinterProfile& profile) {
  Diagnostics diagnostics;
  Part part{prepare_job(std::move(scene), profile, testing::direct_settings(), null_interrupter(),
                        diagnostics),
            nullptr};
  part.solution = job_solution_volume(part.job);
  return part;
}

std::map<int, MaterialSlice> alone(const Part& part, const PrinterProfile& profile) {
  std::map<int, MaterialSlice> slices;
  std::mutex mutex;
  halftone_slices(part.job.grid, *part.solution, profile, part.job.printer, part.job.halftone,
                  [&](const MaterialSlice& s) {
                    std::lock_guard<std::mutex> lock(mutex);
                    slices[s.index] = s;
                  });
  return slices;
}

TEST(TraySlices, EachPartKeepsItsOwnVoxelsAtItsOffset) {
  const PrinterProfile profile = testing::shipped_profile("j750");
  Scene sphere = testing::make_icosphere(2.0, {0, 0, 0}, 3);
  for (const glm::vec3& p : sphere.positions)
    sphere.colors.push_back(p.z > 0 ? glm::vec3(0.8f, 0.1f, 0.1f) : glm::vec3(0.1f, 0.4f, 0.8f));
  Scene box = testing::make_box({3.0, 2.0, 1.5});
  box.colors.assign(box.positions.size(), glm::vec3(0.9f, 0.8f, 0.1f));
  const Part parts[2] = {make_part(std::move(sphere), profile), make_part(std::move(box), profile)};

  std::vector<TrayPartSource> sources(2);
  const std::vector<std::vector<TrayOffset>> copies = {{{3, 200}, {400, 7}}, {{150, 40}}};
  std::vector<PrinterGrid> grids;
  std::vector<TrayOffset> offsets;
  for (int p = 0; p < 2; ++p) {
    sources[size_t(p)] = {&parts[p].job.grid, parts[p].solution.get(), parts[p].job.printer,
                          parts[p].job.halftone, copies[size_t(p)]};
    for (const TrayOffset& at : copies[size_t(p)]) {
      grids.push_back(parts[p].job.printer);
      offsets.push_back(at);
    }
  }
  const PrinterGrid tray = tray_printer_grid(grids, offsets);
  std::map<int, MaterialSlice> got;
  std::mutex mutex;
  const TrayVoxelCounts counts =
      halftone_tray_slices(sources, profile, tray, [&](const MaterialSlice& s) {
        std::lock_guard<std::mutex> lock(mutex);
        got[s.index] = s;
      });
  ASSERT_EQ(got.size(), size_t(tray.nz));

  // Every tray voxel is the voxel of the part whose box holds it, or empty.
  std::vector<uint64_t> tray_counts(profile.materials.size(), 0);
  std::vector<uint64_t> part_counts[2] = {std::vector<uint64_t>(profile.materials.size(), 0),
                                          std::vector<uint64_t>(profile.materials.size(), 0)};
  const std::map<int, MaterialSlice> own[2] = {alone(parts[0], profile), alone(parts[1], profile)};
  for (int k = 0; k < tray.nz; ++k) {
    const MaterialSlice& slice = got.at(k);
    ASSERT_EQ(slice.width, tray.nx);
    ASSERT_EQ(slice.height, tray.ny);
    std::vector<uint8_t> want(slice.labels.size(), kEmptyVoxel);
    for (int p = 0; p < 2; ++p) {
      if (k >= parts[p].job.printer.nz) continue;
      const MaterialSlice& part = own[p].at(k);
      for (uint8_t label : part.labels)
        if (label != kEmptyVoxel) ++part_counts[p][label];
      for (const TrayOffset& at : copies[size_t(p)])
        for (int r = 0; r < part.height; ++r)
          for (int c = 0; c < part.width; ++c)
            want[size_t(tray.ny - (at.y + part.height) + r) * size_t(tray.nx) + size_t(at.x + c)] =
                part.labels[size_t(r) * size_t(part.width) + size_t(c)];
    }
    ASSERT_EQ(slice.labels, want) << "slice " << k;
    for (uint8_t label : slice.labels)
      if (label != kEmptyVoxel) ++tray_counts[label];
  }
  EXPECT_EQ(counts.material_voxels, tray_counts);
  EXPECT_EQ(counts.part_material_voxels[0], part_counts[0]);
  EXPECT_EQ(counts.part_material_voxels[1], part_counts[1]);
  EXPECT_GT(tray_counts[size_t(profile.material_index(MaterialRole::Yellow))], 0u);
}

}  // namespace
}  // namespace unscatter
