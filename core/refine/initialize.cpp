#include "core/refine/initialize.h"

namespace unscatter {

void initialize_solution(SolutionGrid& grid, double shell_depth_mm) {
  grid.solution = openvdb::Vec3SGrid::create(openvdb::Vec3s(1.0f));
  grid.solution->setTransform(grid.sdf->transform().copy());
  grid.solution->setName("solution_linear_rgb");
  auto& solution = grid.solution->tree();
  openvdb::FloatGrid::ConstAccessor sdf(grid.sdf->tree());
  for (auto it = grid.nearest_sample->tree().cbeginValueOn(); it; ++it) {
    const int s = *it;
    if (s < 0 || sdf.getValue(it.getCoord()) < -shell_depth_mm) continue;
    const glm::vec3& c = grid.samples[size_t(s)].target;
    solution.setValue(it.getCoord(), openvdb::Vec3s(c.x, c.y, c.z));
  }
}

}  // namespace unscatter
