#pragma once
// Thin parts (§6.2, DESIGN section 4 "Content-aware gamut"): a part is thin at a surface sample
// when the distance along its inward normal to the next crossing of the mesh is below 3 mm; the
// sample on the other side there is its opposite sample, whose colour shows through.
#include <cstdint>
#include <glm/vec3.hpp>
#include <vector>

#include "core/common/interrupter.h"
#include "core/correspond/mesh_rays.h"
#include "core/voxelize/solution_grid.h"

namespace unscatter {

/// Finds surface samples near a point by their voxels.
class SampleLocator {
 public:
  explicit SampleLocator(const SolutionGrid& grid);
  /// The sample closest to `point_mm` within `radius_voxels` voxels whose normal makes less than
  /// 90 degrees with `facing` (zero: any) and more than 90 degrees with `away_from` (zero: any);
  /// -1 when none.
  int32_t closest(const glm::dvec3& point_mm, const glm::dvec3& facing, const glm::dvec3& away_from,
                  int radius_voxels = 2) const;

 private:
  const SolutionGrid& grid_;
  openvdb::Int32Grid::Ptr index_;
};

/// Per surface sample: how thick the part is below it and what lies on the other side.
struct ThinParts {
  double thin_mm = 3.0;             ///< a sample is thin below this thickness
  std::vector<float> thickness_mm;  ///< along the inward normal; +inf where no crossing is found
  /// The sample at the crossing, on another side (its normal makes more than 90 degrees with
  /// this one's); -1 for thick parts or when there is none.
  std::vector<int32_t> opposite;

  /// Thinner than thin_mm by more than a micrometre, so a wall exactly thin_mm thick is not.
  bool thin(size_t sample) const { return thickness_mm[sample] < thin_mm - 1e-3; }
  /// Whether thin samples are more than `share` of all (the report's other-side views).
  bool mostly_thick(double share = 0.02) const {
    return double(thin_count()) <= share * double(thickness_mm.size());
  }
  /// Number of thin samples.
  size_t thin_count() const;
};

/// Casts a ray from every surface sample along its inward normal (up to `thin_mm`) and records
/// the thickness and the opposite sample. Deterministic; throws CancelledError on interruption.
ThinParts find_thin_parts(const SolutionGrid& grid, const MeshRays& rays,
                          const SampleLocator& locator, double thin_mm = 3.0,
                          Interrupter& interrupter = null_interrupter());

}  // namespace unscatter
