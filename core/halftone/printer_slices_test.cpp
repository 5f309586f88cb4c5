// The fast slice halftoning (lattice planes read once per slice pair, cells labelled whole,
// diffusion over the colour shell's spans) gives the labels of the reference, which samples
// both grids at every printer voxel and diffuses whole slices, voxel for voxel.
#include "core/halftone/printer_slices.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <mutex>

#include "core/job/job.h"
#include "tests/test_meshes.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {

// A 3 mm sphere whose vertex colours are bands of red, blue, yellow and black, so that the
// shell holds every mixing material.
JobState banded_sphere_job(const PrinterProfile& profile) {
  Scene sphere = testing::make_icosphere(3.0, {0, 0, 0}, 4);
  const glm::vec3 colours[4] = {
      {0.8f, 0.1f, 0.1f}, {0.1f, 0.5f, 0.8f}, {0.9f, 0.8f, 0.1f}, {0.05f, 0.05f, 0.05f}};
  for (const glm::vec3& p : sphere.positions)
    sphere.colors.push_back(colours[int(std::floor((p.z + 3.0f) / 0.75f)) % 4]);
  Diagnostics diagnostics;
  return prepare_job(std::move(sphere), profile, testing::direct_settings(), null_interrupter(),
                     diagnostics);
}

std::map<int, std::vector<uint8_t>> all_slices(const JobState& job,
                                               const openvdb::Vec3SGrid& solution,
                                               const PrinterProfile& profile,
                                               const HalftoneOptions& options) {
  std::map<int, std::vector<uint8_t>> slices;
  std::mutex mutex;
  halftone_slices(job.grid, solution, profile, job.printer, options,
                  [&](const MaterialSlice& slice) {
                    std::lock_guard<std::mutex> lock(mutex);
                    slices[slice.index] = slice.labels;
                  });
  return slices;
}

// Both the direct mode's 0.1 mm shell (cells decided whole: empty, clear and white core) and
// the compensate mode's unbounded one (every inside voxel diffused): the same labels, and every
// material appears, so equality is not that of two empty volumes.
TEST(PrinterSlices, FastHalftoningGivesTheReferenceLabels) {
  const PrinterProfile profile = testing::shipped_profile("j750");
  const JobState job = banded_sphere_job(profile);
  const openvdb::Vec3SGrid::Ptr solution = job_solution_volume(job);
  for (const double shell : {job.halftone.colored_shell_mm, HalftoneOptions{}.colored_shell_mm}) {
    SCOPED_TRACE("colour shell " + std::to_string(shell) + " mm");
    HalftoneOptions fast;
    fast.colored_shell_mm = shell;
    HalftoneOptions reference = fast;
    reference.reference_sampling = true;
    const auto got = all_slices(job, *solution, profile, fast);
    const auto want = all_slices(job, *solution, profile, reference);
    ASSERT_EQ(got.size(), size_t(job.printer.nz));
    ASSERT_EQ(want.size(), got.size());
    std::map<int, uint64_t> counts;
    for (const auto& [k, labels] : want) {
      const std::vector<uint8_t>& fast_labels = got.at(k);
      ASSERT_EQ(fast_labels.size(), labels.size());
      for (size_t p = 0; p < labels.size(); ++p) {
        ASSERT_EQ(int(fast_labels[p]), int(labels[p])) << "slice " << k << " voxel " << p;
        ++counts[labels[p]];
      }
    }
    EXPECT_GT(counts[kEmptyVoxel], 0u);
    for (int role = 0; role <= int(MaterialRole::Clear); ++role)
      EXPECT_GT(counts[profile.material_index(MaterialRole(role))], 0u)
          << "no " << profile.materials[size_t(profile.material_index(MaterialRole(role)))].name;
  }
}

// A single slice halftoned on its own (fresh planes) equals the same slice of the whole run
// (planes handed on from the slice below), including slices that start a new plane pair.
TEST(PrinterSlices, OneSliceAloneEqualsTheSameSliceOfTheStack) {
  const PrinterProfile profile = testing::shipped_profile("j750");
  const JobState job = banded_sphere_job(profile);
  const openvdb::Vec3SGrid::Ptr solution = job_solution_volume(job);
  const auto stack = all_slices(job, *solution, profile, job.halftone);
  for (int k = 0; k < job.printer.object_slices; k += 7) {
    const MaterialSlice alone =
        halftone_slice(job.grid, *solution, profile, job.printer, job.halftone, k);
    EXPECT_EQ(alone.labels, stack.at(k)) << "slice " << k;
  }
}

}  // namespace
}  // namespace unscatter
