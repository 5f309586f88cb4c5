#include "core/refine/initialize.h"

#include "core/common/error.h"

namespace unscatter {

SolutionValues initialize_solution(const Correspondences& correspondences,
                                   const std::vector<glm::vec3>& targets, double shell_depth_mm) {
  SolutionValues values(correspondences.size(), glm::vec3(1.0f));
  for (size_t i = 0; i < values.size(); ++i) {
    const int32_t s = correspondences.nearest[i];
    if (s < 0 || size_t(s) >= targets.size())
      throw Error("initialize: voxel without a valid nearest surface sample");
    if (correspondences.depth_mm[i] <= shell_depth_mm) values[i] = targets[size_t(s)];
  }
  return values;
}

openvdb::Vec3SGrid::Ptr solution_volume(const SolutionGrid& grid,
                                        const Correspondences& correspondences,
                                        const SolutionValues& values) {
  if (values.size() != correspondences.size())
    throw Error("solution: " + std::to_string(values.size()) + " values for " +
                std::to_string(correspondences.size()) + " voxels");
  openvdb::Vec3SGrid::Ptr volume = openvdb::Vec3SGrid::create(openvdb::Vec3s(1.0f));
  volume->setTransform(grid.sdf->transform().copy());
  volume->setName("solution_linear_rgb");
  openvdb::Vec3SGrid::Accessor access(volume->tree());
  for (size_t i = 0; i < values.size(); ++i) {
    const glm::vec3& c = values[i];
    access.setValue(correspondences.voxel[i], openvdb::Vec3s(c.x, c.y, c.z));
  }
  return volume;
}

}  // namespace unscatter
