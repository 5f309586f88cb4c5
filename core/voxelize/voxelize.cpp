#include "core/voxelize/voxelize.h"

#include <openvdb/tools/MeshToVolume.h>
#include <openvdb/util/NullInterrupter.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>

#include "core/common/error.h"

namespace unscatter {
namespace {

// Forwards OpenVDB's interrupter calls to ours.
class VdbInterrupter : public openvdb::util::NullInterrupter {
 public:
  explicit VdbInterrupter(Interrupter& target) : target_(target) {}
  void start(const char*) override {}
  void end() override {}
  bool wasInterrupted(int percent = -1) override { return target_.wasInterrupted(percent); }

 private:
  Interrupter& target_;
};

}  // namespace

VoxelClass SolutionGrid::classify(const openvdb::Coord& voxel) const {
  return classify_distance(sdf->tree().getValue(voxel), voxel_mm);
}

std::vector<glm::vec3> SolutionGrid::targets() const {
  std::vector<glm::vec3> out(samples.size());
  for (size_t s = 0; s < samples.size(); ++s) out[s] = samples[s].target;
  return out;
}

openvdb::CoordBBox SolutionGrid::band_bounds() const {
  return sdf->evalActiveVoxelBoundingBox();
}

glm::dvec3 closest_point_barycentric(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b,
                                     const glm::dvec3& c) {
  // Ericson, Real-Time Collision Detection, 5.1.5: Voronoi regions of the triangle.
  const glm::dvec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
  if (d1 <= 0.0 && d2 <= 0.0) return {1, 0, 0};
  const glm::dvec3 bp = p - b;
  const double d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
  if (d3 >= 0.0 && d4 <= d3) return {0, 1, 0};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    const double v = d1 / (d1 - d3);
    return {1 - v, v, 0};
  }
  const glm::dvec3 cp = p - c;
  const double d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
  if (d6 >= 0.0 && d5 <= d6) return {0, 0, 1};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    const double w = d2 / (d2 - d6);
    return {1 - w, 0, w};
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {0, 1 - w, w};
  }
  const double denom = va + vb + vc;
  if (!(std::abs(denom) > 0.0)) return {1.0 / 3, 1.0 / 3, 1.0 / 3};  // degenerate triangle
  const double v = vb / denom, w = vc / denom;
  return {1 - v - w, v, w};
}

SolutionGrid voxelize(const Scene& scene, const WeldedMesh& welded, const VoxelizeOptions& options,
                      Interrupter& interrupter) {
  openvdb::initialize();
  const double h = options.voxel_mm;
  SolutionGrid grid;
  grid.voxel_mm = h;
  grid.exterior_band_mm = options.exterior_band_mm;
  grid.interior_band_mm = options.interior_band_mm;

  interrupter.start("voxelize");
  // OpenVDB's mesh adapter expects points in index space.
  std::vector<openvdb::Vec3s> points(welded.points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    const glm::vec3& p = welded.points[i];
    points[i] = openvdb::Vec3s(float(p.x / h), float(p.y / h), float(p.z / h));
  }
  std::vector<openvdb::Vec3I> triangles(welded.triangles.size());
  for (size_t i = 0; i < triangles.size(); ++i)
    triangles[i] =
        openvdb::Vec3I(welded.triangles[i].x, welded.triangles[i].y, welded.triangles[i].z);
  openvdb::tools::QuadAndTriangleDataAdapter<openvdb::Vec3s, openvdb::Vec3I> mesh(points,
                                                                                  triangles);
  auto transform = openvdb::math::Transform::createLinearTransform(h);
  openvdb::Int32Grid closest_triangle;
  VdbInterrupter vdb_interrupter(interrupter);
  // One extra voxel on each band so that distances are exact where they are used.
  const float exterior_voxels = float(options.exterior_band_mm / h + 1.0);
  const float interior_voxels = float(options.interior_band_mm / h + 1.0);
  grid.sdf = openvdb::tools::meshToVolume<openvdb::FloatGrid>(
      vdb_interrupter, mesh, *transform, exterior_voxels, interior_voxels, 0, &closest_triangle);
  if (interrupter.wasInterrupted()) throw CancelledError("cancelled while voxelizing");
  grid.sdf->setName("signed_distance_mm");

  // Surface voxels, collected per leaf in parallel and then put in (z, y, x) order so that
  // sample indices do not depend on scheduling.
  std::vector<const openvdb::FloatTree::LeafNodeType*> leaves;
  grid.sdf->tree().getNodes(leaves);
  std::vector<std::vector<openvdb::Coord>> per_leaf(leaves.size());
  tbb::parallel_for(size_t(0), leaves.size(), [&](size_t l) {
    for (auto it = leaves[l]->cbeginValueOn(); it; ++it)
      if (classify_distance(*it, h) == VoxelClass::Surface) per_leaf[l].push_back(it.getCoord());
  });
  std::vector<openvdb::Coord> surface;
  for (const auto& v : per_leaf) surface.insert(surface.end(), v.begin(), v.end());
  std::sort(surface.begin(), surface.end(), [](const openvdb::Coord& a, const openvdb::Coord& b) {
    if (a.z() != b.z()) return a.z() < b.z();
    if (a.y() != b.y()) return a.y() < b.y();
    return a.x() < b.x();
  });
  if (surface.empty())
    throw InputError(scene.source_path + ": the model is smaller than one voxel (" +
                     std::to_string(h) + " mm)");

  grid.samples.resize(surface.size());
  const auto& closest_tree = closest_triangle.tree();
  tbb::parallel_for(tbb::blocked_range<size_t>(0, surface.size(), 1024),
                    [&](const tbb::blocked_range<size_t>& range) {
                      openvdb::Int32Grid::ConstAccessor acc(closest_tree);
                      for (size_t s = range.begin(); s != range.end(); ++s) {
                        const openvdb::Coord& c = surface[s];
                        const int tri = acc.getValue(c);
                        SurfaceSample& sample = grid.samples[s];
                        sample.voxel = c;
                        const glm::dvec3 centre(c.x() * h, c.y() * h, c.z() * h);
                        if (tri < 0 || size_t(tri) >= scene.triangles.size()) {
                          sample.position = glm::vec3(centre);
                          continue;
                        }
                        const glm::uvec3 t = scene.triangles[size_t(tri)];
                        const glm::dvec3 bary = closest_point_barycentric(
                            centre, glm::dvec3(scene.positions[t.x]),
                            glm::dvec3(scene.positions[t.y]), glm::dvec3(scene.positions[t.z]));
                        sample.triangle = uint32_t(tri);
                        sample.position = glm::vec3(bary.x * glm::dvec3(scene.positions[t.x]) +
                                                    bary.y * glm::dvec3(scene.positions[t.y]) +
                                                    bary.z * glm::dvec3(scene.positions[t.z]));
                        sample.normal = surface_normal(scene, size_t(tri), glm::vec3(bary));
                        sample.target = surface_color(scene, size_t(tri), glm::vec3(bary));
                      }
                    });
  interrupter.end();
  return grid;
}

}  // namespace unscatter
