#pragma once
// A Gaussian filter over the surface samples: each sample averages the samples whose voxels
// touch its own (26-neighbourhood) and whose normals agree, so the two faces of a thin wall
// never mix. The refinement loop filters its residual with it; the content-aware gamut mapping
// smooths the surface colours with repeated passes.
#include <cstdint>
#include <glm/vec3.hpp>
#include <vector>

#include "core/voxelize/solution_grid.h"

namespace unscatter {

/// Normalized Gaussian weights of the voxel distance to each sample's neighbours.
class SampleFilter {
 public:
  /// sigma_voxels <= 0: the identity.
  SampleFilter(const SolutionGrid& grid, double sigma_voxels);

  /// One pass over per-sample values.
  std::vector<glm::dvec3> apply(const std::vector<glm::dvec3>& values) const;
  /// The standard error of the filtered value from the samples' own independent errors.
  std::vector<glm::dvec3> apply_to_stderr(const std::vector<glm::dvec3>& stderr_of_mean) const;
  /// Variance [voxels^2] per axis one pass adds on a flat face (passes add variances).
  double pass_variance() const { return pass_variance_; }

 private:
  std::vector<size_t> begin_;
  std::vector<int32_t> neighbour_;
  std::vector<double> weight_;
  double pass_variance_ = 0.0;
};

/// Smooths per-sample colours with a Gaussian of about `sigma_mm` along the surface: repeated
/// passes of a one-voxel filter, as many as make up the variance.
std::vector<glm::dvec3> smooth_over_surface(const SolutionGrid& grid,
                                            const std::vector<glm::dvec3>& values, double sigma_mm);

}  // namespace unscatter
