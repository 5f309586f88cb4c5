#include "core/correspond/thin_parts.h"

#include <cmath>
#include <glm/geometric.hpp>
#include <limits>

#include "core/common/parallel_waves.h"

namespace unscatter {

SampleLocator::SampleLocator(const SolutionGrid& grid) : grid_(grid), index_(grid.sample_index()) {}

int32_t SampleLocator::closest(const glm::dvec3& point_mm, const glm::dvec3& facing,
                               const glm::dvec3& away_from, int radius_voxels) const {
  const double h = grid_.voxel_mm;
  const openvdb::Coord c(int(std::lround(point_mm.x / h)), int(std::lround(point_mm.y / h)),
                         int(std::lround(point_mm.z / h)));
  openvdb::Int32Grid::ConstAccessor access(index_->tree());
  const bool away = glm::dot(away_from, away_from) > 0.0;
  int32_t best = -1;
  double best_d2 = std::numeric_limits<double>::max();
  for (int dz = -radius_voxels; dz <= radius_voxels; ++dz)
    for (int dy = -radius_voxels; dy <= radius_voxels; ++dy)
      for (int dx = -radius_voxels; dx <= radius_voxels; ++dx) {
        const int32_t s = access.getValue(c.offsetBy(dx, dy, dz));
        if (s < 0) continue;
        const SurfaceSample& sample = grid_.samples[size_t(s)];
        const glm::dvec3 n(sample.normal);
        if (glm::dot(n, facing) < 0.0) continue;
        if (away && glm::dot(n, away_from) >= 0.0) continue;
        const glm::dvec3 d = glm::dvec3(sample.position) - point_mm;
        const double d2 = glm::dot(d, d);
        // Ties by index, so the answer does not depend on the search order.
        if (d2 < best_d2 || (d2 == best_d2 && s < best)) {
          best_d2 = d2;
          best = s;
        }
      }
  return best;
}

size_t ThinParts::thin_count() const {
  size_t n = 0;
  for (size_t s = 0; s < thickness_mm.size(); ++s) n += thin(s) ? 1 : 0;
  return n;
}

ThinParts find_thin_parts(const SolutionGrid& grid, const MeshRays& rays,
                          const SampleLocator& locator, double thin_mm, Interrupter& interrupter) {
  ThinParts thin;
  thin.thin_mm = thin_mm;
  const size_t n = grid.samples.size();
  thin.thickness_mm.assign(n, std::numeric_limits<float>::infinity());
  thin.opposite.assign(n, -1);
  // Off the sample's own triangle, well above float rounding of positions on tray-sized prints.
  const double tnear = 1e-3;
  const uint64_t block = 4096;
  parallel_stage_in_waves(
      (n + block - 1) / block, 0, interrupter, "thin parts", "cancelled in the thin parts",
      [&](uint64_t b) {
        for (size_t s = b * block; s < std::min<size_t>(n, (b + 1) * block); ++s) {
          const SurfaceSample& sample = grid.samples[s];
          const glm::dvec3 n0 = glm::normalize(glm::dvec3(sample.normal));
          const auto hit = rays.intersect(glm::dvec3(sample.position), -n0, thin_mm, tnear);
          if (!hit) continue;
          thin.thickness_mm[s] = float(hit->distance);
          thin.opposite[s] = locator.closest(hit->point, -n0, n0);
        }
      });
  return thin;
}

}  // namespace unscatter
