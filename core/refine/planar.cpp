#include "core/refine/planar.h"

#include <algorithm>
#include <cmath>
#include <glm/common.hpp>

#include "core/common/error.h"

namespace unscatter {

PlanarColumns build_planar_columns(const SolutionGrid& grid, const Correspondences& correspondences,
                                   double depth_mm) {
  openvdb::Int32Grid::Ptr index = openvdb::Int32Grid::create(-1);
  {
    openvdb::Int32Grid::Accessor access(index->tree());
    for (size_t i = 0; i < correspondences.size(); ++i)
      access.setValue(correspondences.voxel[i], int32_t(i));
  }
  openvdb::Int32Grid::ConstAccessor access(index->tree());
  const double h = grid.voxel_mm;
  const int steps = int(std::ceil(depth_mm / h));
  PlanarColumns columns;
  columns.begin.reserve(grid.samples.size() + 1);
  columns.begin.push_back(0);
  for (const SurfaceSample& sample : grid.samples) {
    const glm::dvec3 p(sample.position), n(sample.normal);
    int32_t last = -1;
    for (int k = 0; k <= steps; ++k) {
      const glm::dvec3 q = p - double(k) * h * n;
      const openvdb::Coord c(int(std::lround(q.x / h)), int(std::lround(q.y / h)),
                             int(std::lround(q.z / h)));
      const int32_t i = access.getValue(c);
      if (i < 0 || i == last) continue;
      // A voxel nearest to a sample of another face is not under this texel: the column ends.
      const int32_t owner = correspondences.nearest[size_t(i)];
      if (owner >= 0 && !same_face(grid.samples[size_t(owner)], sample)) break;
      columns.voxel.push_back(size_t(i));
      last = i;
    }
    columns.begin.push_back(columns.voxel.size());
  }
  return columns;
}

LayerStandIns find_layer_stand_ins(const Correspondences& correspondences,
                                   const PlanarColumns& columns) {
  const size_t layers = size_t(std::max(correspondences.layers(), 0));
  const size_t samples = columns.begin.empty() ? 0 : columns.begin.size() - 1;
  std::vector<int32_t> layer_of(correspondences.size(), -1);
  for (size_t z = 0; z < layers; ++z)
    for (size_t i = correspondences.layer_begin[z]; i < correspondences.layer_begin[z + 1]; ++i)
      layer_of[i] = int32_t(z);
  // covered[s * layers + z]: sample s owns a voxel of layer z, or has its stand-in there.
  std::vector<uint8_t> covered(samples * layers, 0);
  for (size_t i = 0; i < correspondences.size(); ++i) {
    const int32_t s = correspondences.nearest[i];
    if (s >= 0 && size_t(s) < samples && layer_of[i] >= 0)
      covered[size_t(s) * layers + size_t(layer_of[i])] = 1;
  }
  std::vector<std::vector<std::pair<int32_t, size_t>>> by_layer(layers);  // (sample, voxel)
  for (size_t s = 0; s < samples; ++s)
    for (size_t k = columns.begin[s]; k < columns.begin[s + 1]; ++k) {
      const size_t i = columns.voxel[k];
      const int32_t z = layer_of[i];
      if (z < 0 || covered[s * layers + size_t(z)]) continue;
      covered[s * layers + size_t(z)] = 1;
      by_layer[size_t(z)].push_back({int32_t(s), i});
    }
  LayerStandIns out;
  out.layer_begin.push_back(0);
  for (const auto& layer : by_layer) {
    for (const auto& [s, i] : layer) {
      out.sample.push_back(s);
      out.voxel.push_back(i);
    }
    out.layer_begin.push_back(out.sample.size());
  }
  return out;
}

void refine_planar(const PlanarColumns& columns, const std::vector<glm::dvec3>& residual,
                   const RefineParameters& parameters, SolutionValues& values) {
  if (columns.begin.size() != residual.size() + 1)
    throw Error("planar refine: columns and residuals differ in size");
  std::vector<glm::dvec3> sum(values.size(), glm::dvec3(0.0));
  std::vector<uint32_t> count(values.size(), 0);
  for (size_t s = 0; s < residual.size(); ++s) {
    const glm::dvec3 positive = glm::max(residual[s], 0.0);
    glm::dvec3 carried = glm::min(residual[s], 0.0);
    for (size_t k = columns.begin[s]; k < columns.begin[s + 1]; ++k) {
      const size_t i = columns.voxel[k];
      glm::dvec3 v = glm::dvec3(values[i]) + parameters.c_p * carried;
      carried = glm::clamp(parameters.c_a * v, -2.0, 0.0);
      v = glm::clamp(v + positive, 0.0, 1.0);  // uniform lightening of the whole column
      sum[i] += v;
      ++count[i];
    }
  }
  for (size_t i = 0; i < values.size(); ++i)
    if (count[i]) values[i] = glm::vec3(sum[i] / double(count[i]));
}

}  // namespace unscatter
