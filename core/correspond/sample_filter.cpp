#include "core/correspond/sample_filter.h"

#include <cmath>
#include <glm/exponential.hpp>
#include <glm/geometric.hpp>

namespace unscatter {

SampleFilter::SampleFilter(const SolutionGrid& grid, double sigma_voxels) {
  const size_t n = grid.samples.size();
  begin_.assign(n + 1, 0);
  if (!(sigma_voxels > 0.0)) {
    for (size_t s = 0; s < n; ++s) {
      neighbour_.push_back(int32_t(s));
      weight_.push_back(1.0);
      begin_[s + 1] = neighbour_.size();
    }
    return;
  }
  double total_flat = 0.0, moment_flat = 0.0;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      const double w = std::exp(-0.5 * double(dx * dx + dy * dy) / (sigma_voxels * sigma_voxels));
      total_flat += w;
      moment_flat += w * double(dx * dx);
    }
  pass_variance_ = moment_flat / total_flat;
  const openvdb::Int32Grid::Ptr index = grid.sample_index();
  openvdb::Int32Grid::ConstAccessor access(index->tree());
  for (size_t s = 0; s < n; ++s) {
    const SurfaceSample& me = grid.samples[s];
    const size_t first = neighbour_.size();
    double total = 0.0;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int32_t t = access.getValue(me.voxel.offsetBy(dx, dy, dz));
          if (t < 0 || !same_face(grid.samples[size_t(t)], me)) continue;
          const double d2 = double(dx * dx + dy * dy + dz * dz);
          const double w = std::exp(-0.5 * d2 / (sigma_voxels * sigma_voxels));
          neighbour_.push_back(t);
          weight_.push_back(w);
          total += w;
        }
    for (size_t i = first; i < neighbour_.size(); ++i) weight_[i] /= total;
    begin_[s + 1] = neighbour_.size();
  }
}

std::vector<glm::dvec3> SampleFilter::apply(const std::vector<glm::dvec3>& values) const {
  std::vector<glm::dvec3> out(values.size(), glm::dvec3(0.0));
  for (size_t s = 0; s < values.size(); ++s)
    for (size_t i = begin_[s]; i < begin_[s + 1]; ++i)
      out[s] += weight_[i] * values[size_t(neighbour_[i])];
  return out;
}

std::vector<glm::dvec3> SampleFilter::apply_to_stderr(
    const std::vector<glm::dvec3>& stderr_of_mean) const {
  std::vector<glm::dvec3> out(stderr_of_mean.size(), glm::dvec3(0.0));
  for (size_t s = 0; s < stderr_of_mean.size(); ++s) {
    for (size_t i = begin_[s]; i < begin_[s + 1]; ++i) {
      const glm::dvec3& e = stderr_of_mean[size_t(neighbour_[i])];
      out[s] += weight_[i] * weight_[i] * e * e;
    }
    out[s] = glm::sqrt(out[s]);
  }
  return out;
}

std::vector<glm::dvec3> smooth_over_surface(const SolutionGrid& grid,
                                            const std::vector<glm::dvec3>& values,
                                            double sigma_mm) {
  if (!(sigma_mm > 0.0)) return values;
  const SampleFilter filter(grid, 1.0);
  const double variance = (sigma_mm / grid.voxel_mm) * (sigma_mm / grid.voxel_mm);
  const int passes = std::max(1, int(std::lround(variance / filter.pass_variance())));
  std::vector<glm::dvec3> out = values;
  for (int p = 0; p < passes; ++p) out = filter.apply(out);
  return out;
}

}  // namespace unscatter
