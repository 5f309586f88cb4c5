#include "core/correspond/iso_layers.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <limits>
#include <numeric>

#include "core/common/error.h"
#include "core/voxelize/voxelize.h"

namespace unscatter {
namespace {

// Distance from `p` to triangle `tri` of the scene [mm].
double triangle_distance(const Scene& scene, uint32_t tri, const glm::dvec3& p) {
  const glm::uvec3& t = scene.triangles[tri];
  const glm::dvec3 a(scene.positions[t.x]), b(scene.positions[t.y]), c(scene.positions[t.z]);
  const glm::dvec3 w = closest_point_barycentric(p, a, b, c);
  return glm::length(w.x * a + w.y * b + w.z * c - p);
}

}  // namespace

Correspondences compute_iso_layers(const SolutionGrid& grid, const Scene& scene,
                                   const WeldedMesh& welded,
                                   const openvdb::Int32Grid& nearest_sample, double max_depth_mm,
                                   double max_height_mm, Interrupter& interrupter) {
  const double h = grid.voxel_mm;
  // Triangles around each welded vertex, for the one-ring of a candidate triangle.
  std::vector<std::vector<uint32_t>> around(welded.points.size());
  if (welded.triangles.size() == scene.triangles.size())
    for (size_t t = 0; t < welded.triangles.size(); ++t)
      for (int c = 0; c < 3; ++c) around[welded.triangles[t][c]].push_back(uint32_t(t));
  interrupter.start("iso-layers");
  std::vector<openvdb::Coord> voxels;
  {
    openvdb::FloatGrid::ConstAccessor sdf(grid.sdf->tree());
    for (auto it = nearest_sample.tree().cbeginValueOn(); it; ++it) {
      if (*it < 0) continue;
      const float d = sdf.getValue(it.getCoord());
      if (d > max_height_mm || d < -max_depth_mm - h) continue;
      voxels.push_back(it.getCoord());
    }
  }
  if (interrupter.wasInterrupted(10)) throw CancelledError("cancelled while building iso-layers");

  const size_t n = voxels.size();
  std::vector<int32_t> nearest(n);
  std::vector<float> depth(n);
  const int max_layer = int(std::lround(max_depth_mm / h));
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 4096),
                    [&](const tbb::blocked_range<size_t>& range) {
                      openvdb::Int32Grid::ConstAccessor index(nearest_sample.tree());
                      openvdb::FloatGrid::ConstAccessor sdf(grid.sdf->tree());
                      for (size_t i = range.begin(); i != range.end(); ++i) {
                        const openvdb::Coord& c = voxels[i];
                        nearest[i] = index.getValue(c);
                        const float signed_distance = sdf.getValue(c);
                        // Outside the level set is exact in its band; so is it inside a repaired
                        // one, whose surface is not the triangles'.
                        if (signed_distance > 0.0f || grid.repaired) {
                          depth[i] = -signed_distance;
                          continue;
                        }
                        const glm::dvec3 centre(c.x() * h, c.y() * h, c.z() * h);
                        uint32_t seen[27];
                        int seen_count = 0;
                        double best = std::numeric_limits<double>::max();
                        for (int dz = -1; dz <= 1; ++dz)
                          for (int dy = -1; dy <= 1; ++dy)
                            for (int dx = -1; dx <= 1; ++dx) {
                              const int s = index.getValue(c.offsetBy(dx, dy, dz));
                              if (s < 0) continue;
                              const uint32_t tri = grid.samples[size_t(s)].triangle;
                              if (std::find(seen, seen + seen_count, tri) != seen + seen_count)
                                continue;
                              seen[seen_count++] = tri;
                              best = std::min(best, triangle_distance(scene, tri, centre));
                            }
                        if (!around.empty()) {
                          std::vector<uint32_t> ring;
                          for (int candidate = 0; candidate < seen_count; ++candidate)
                            for (int corner = 0; corner < 3; ++corner)
                              for (uint32_t t : around[welded.triangles[seen[candidate]][corner]])
                                ring.push_back(t);
                          std::sort(ring.begin(), ring.end());
                          ring.erase(std::unique(ring.begin(), ring.end()), ring.end());
                          for (uint32_t t : ring)
                            best = std::min(best, triangle_distance(scene, t, centre));
                        }
                        depth[i] = float(best);
                      }
                    });
  if (interrupter.wasInterrupted(70)) throw CancelledError("cancelled while building iso-layers");

  // Layer of each voxel; voxels past the deepest layer (the band's last voxel) are dropped.
  std::vector<int> layer(n);
  for (size_t i = 0; i < n; ++i)
    layer[i] = depth[i] <= 0.0f ? 0 : int(std::lround(double(depth[i]) / h));
  std::vector<size_t> order;
  order.reserve(n);
  for (size_t i = 0; i < n; ++i)
    if (layer[i] <= max_layer) order.push_back(i);
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    if (layer[a] != layer[b]) return layer[a] < layer[b];
    const openvdb::Coord &p = voxels[a], &q = voxels[b];
    if (p.z() != q.z()) return p.z() < q.z();
    if (p.y() != q.y()) return p.y() < q.y();
    return p.x() < q.x();
  });

  Correspondences out;
  out.layer_mm = h;
  out.voxel.reserve(order.size());
  out.nearest.reserve(order.size());
  out.depth_mm.reserve(order.size());
  out.layer_begin.assign(size_t(max_layer) + 2, 0);
  for (size_t i : order) {
    out.voxel.push_back(voxels[i]);
    out.nearest.push_back(nearest[i]);
    out.depth_mm.push_back(depth[i]);
    ++out.layer_begin[size_t(layer[i]) + 1];
  }
  std::partial_sum(out.layer_begin.begin(), out.layer_begin.end(), out.layer_begin.begin());
  interrupter.end();
  return out;
}

}  // namespace unscatter
