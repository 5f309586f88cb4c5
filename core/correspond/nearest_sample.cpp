#include "core/correspond/nearest_sample.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <limits>

#include "core/common/error.h"

namespace unscatter {

namespace {

// For each voxel of `voxels`, the sample among its 26 neighbours' (and its own) samples that
// lies closest to its centre. Reads the index tree only, so it runs in parallel.
std::vector<int> closest_neighbour_samples(const SolutionGrid& grid,
                                           const openvdb::Int32Tree& index_tree,
                                           const std::vector<openvdb::Coord>& voxels) {
  const double h = grid.voxel_mm;
  std::vector<int> choice(voxels.size(), -1);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, voxels.size(), 1024),
                    [&](const tbb::blocked_range<size_t>& range) {
                      openvdb::Int32Grid::ConstAccessor index(index_tree);
                      for (size_t i = range.begin(); i != range.end(); ++i) {
                        const openvdb::Coord& c = voxels[i];
                        const glm::vec3 centre(float(c.x() * h), float(c.y() * h),
                                               float(c.z() * h));
                        float best = std::numeric_limits<float>::max();
                        int best_sample = -1;
                        for (int dz = -1; dz <= 1; ++dz)
                          for (int dy = -1; dy <= 1; ++dy)
                            for (int dx = -1; dx <= 1; ++dx) {
                              const int s = index.getValue(c.offsetBy(dx, dy, dz));
                              if (s < 0) continue;
                              const glm::vec3 d = grid.samples[size_t(s)].position - centre;
                              const float dist = glm::dot(d, d);
                              if (dist < best || (dist == best && s < best_sample)) {
                                best = dist;
                                best_sample = s;
                              }
                            }
                        choice[i] = best_sample;
                      }
                    });
  return choice;
}

}  // namespace

openvdb::Int32Grid::Ptr compute_nearest_samples(const SolutionGrid& grid, double max_depth_mm,
                                                double max_height_mm, Interrupter& interrupter) {
  interrupter.start("nearest samples");
  const double h = grid.voxel_mm;
  openvdb::Int32Grid::Ptr nearest = openvdb::Int32Grid::create(-1);
  nearest->setTransform(grid.sdf->transform().copy());
  nearest->setName("nearest_surface_sample");
  auto& index_tree = nearest->tree();

  std::vector<openvdb::Coord> front;
  front.reserve(grid.samples.size());
  for (size_t s = 0; s < grid.samples.size(); ++s) {
    index_tree.setValue(grid.samples[s].voxel, int(s));
    front.push_back(grid.samples[s].voxel);
  }

  std::vector<openvdb::Coord> assigned;
  const int layers = int(std::ceil(std::max(max_depth_mm, max_height_mm) / h)) + 1;
  openvdb::FloatGrid::ConstAccessor sdf(grid.sdf->tree());
  for (int layer = 1; layer <= layers && !front.empty(); ++layer) {
    if (interrupter.wasInterrupted(100 * layer / layers))
      throw CancelledError("cancelled while finding nearest surface samples");
    // Candidates: unassigned neighbours of the front inside the band, each listed once.
    std::vector<openvdb::Coord> next;
    {
      openvdb::Int32Grid::Accessor index(index_tree);
      for (const openvdb::Coord& c : front)
        for (int dz = -1; dz <= 1; ++dz)
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
              const openvdb::Coord n = c.offsetBy(dx, dy, dz);
              if (index.getValue(n) != -1) continue;
              const float d = sdf.getValue(n);
              if (d > max_height_mm || d < -max_depth_mm) continue;
              index.setValue(n, -2);  // pending: claimed for this wavefront
              next.push_back(n);
            }
    }
    // Choose from samples assigned before this wavefront; write afterwards.
    const std::vector<int> choice = closest_neighbour_samples(grid, index_tree, next);
    for (size_t i = 0; i < next.size(); ++i) index_tree.setValue(next[i], choice[i]);
    assigned.insert(assigned.end(), next.begin(), next.end());
    front.swap(next);
  }
  // The wavefront only sees samples that arrived from the previous layer, and a voxel reached
  // first along a diagonal keeps a sample that is not its nearest (flat parts, where the
  // surface voxels form a broad plate). Passes over every voxel, each seeing all neighbours'
  // current samples, let the better samples travel on, one voxel a pass, until nothing changes.
  for (int pass = 0; pass < 4 * layers; ++pass) {
    if (interrupter.wasInterrupted(-1))
      throw CancelledError("cancelled while finding nearest surface samples");
    const std::vector<int> choice = closest_neighbour_samples(grid, index_tree, assigned);
    size_t changed = 0;
    for (size_t i = 0; i < assigned.size(); ++i)
      if (index_tree.getValue(assigned[i]) != choice[i]) {
        index_tree.setValue(assigned[i], choice[i]);
        ++changed;
      }
    if (changed == 0) break;
  }
  interrupter.end();
  return nearest;
}

}  // namespace unscatter
