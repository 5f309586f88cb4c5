#include "core/voxelize/voxelize.h"

#include <openvdb/tools/MeshToVolume.h>
#include <openvdb/tools/SignedFloodFill.h>
#include <openvdb/tools/VolumeToMesh.h>
#include <openvdb/util/NullInterrupter.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>

#include "core/common/error.h"
#include "core/scene/winding_number.h"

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

openvdb::Int32Grid::Ptr SolutionGrid::sample_index() const {
  openvdb::Int32Grid::Ptr index = openvdb::Int32Grid::create(-1);
  openvdb::Int32Grid::Accessor access(index->tree());
  for (size_t s = 0; s < samples.size(); ++s) access.setValue(samples[s].voxel, int32_t(s));
  return index;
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

namespace {

// OpenVDB's mesh adapter expects points in index space.
std::vector<openvdb::Vec3s> index_space_points(const WeldedMesh& welded, double h) {
  std::vector<openvdb::Vec3s> points(welded.points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    const glm::vec3& p = welded.points[i];
    points[i] = openvdb::Vec3s(float(p.x / h), float(p.y / h), float(p.z / h));
  }
  return points;
}

// The level set of the solid a mesh that is not one closed shell stands for: inside where the
// winding number of its volume triangles (all but sheets) is at least 1/2, united with its open
// sheets thickened to the sheet thickness. Distances to the surface triangles (boundary and sheet,
// not internal) carry that sign; the zero crossings of the result are meshed and the level set is
// rebuilt from them, so that a closed hole has a surface and exact distances like any other.
// `closest_triangle` gets the scene triangle nearest to each voxel of a band wide enough to
// cover the closed holes and the sheets' faces.
openvdb::FloatGrid::Ptr repaired_level_set(const Scene& scene, const WeldedMesh& welded,
                                           const MeshRepair& repair, const VoxelizeOptions& options,
                                           openvdb::Int32Grid& closest_triangle,
                                           VdbInterrupter& vdb_interrupter,
                                           Interrupter& interrupter) {
  const double h = options.voxel_mm;
  const bool sheets = repair.sheet_triangles > 0 && repair.sheet_mm > 0.0;
  const double half_sheet = sheets ? 0.5 * repair.sheet_mm : 0.0;
  std::vector<openvdb::Vec3I> surface, sheet;
  std::vector<int32_t> surface_triangle, sheet_triangle;
  bool any_masked_sheet = false;
  for (size_t t = 0; t < welded.triangles.size(); ++t) {
    const TriangleRole role = repair.role[t];
    if (role == TriangleRole::Internal || (role == TriangleRole::Sheet && !sheets)) continue;
    const openvdb::Vec3I corners(welded.triangles[t].x, welded.triangles[t].y,
                                 welded.triangles[t].z);
    surface.push_back(corners);
    surface_triangle.push_back(int32_t(t));
    if (role == TriangleRole::Sheet) {
      sheet.push_back(corners);
      sheet_triangle.push_back(int32_t(t));
      any_masked_sheet |= masked(scene, t);
    }
  }
  if (surface.empty())
    throw InputError(scene.source_path +
                     ": nothing to print: every triangle is inside another part or an open sheet "
                     "left out (--sheet-mm 0)");
  const std::vector<openvdb::Vec3s> points = index_space_points(welded, h);
  auto transform = openvdb::math::Transform::createLinearTransform(h);

  const double reach_mm = std::max({options.exterior_band_mm, options.interior_band_mm,
                                    repair.widest_hole_mm, half_sheet + options.exterior_band_mm}) +
                          2.0 * h;
  const float band = float(reach_mm / h + 1.0);
  openvdb::tools::QuadAndTriangleDataAdapter<openvdb::Vec3s, openvdb::Vec3I> surface_mesh(points,
                                                                                          surface);
  openvdb::FloatGrid::Ptr field = openvdb::tools::meshToVolume<openvdb::FloatGrid>(
      vdb_interrupter, surface_mesh, *transform, band, band,
      openvdb::tools::UNSIGNED_DISTANCE_FIELD, &closest_triangle);
  if (interrupter.wasInterrupted()) throw CancelledError("cancelled while voxelizing");
  for (auto leaf = closest_triangle.tree().beginLeaf(); leaf; ++leaf)
    for (auto it = leaf->beginValueOn(); it; ++it)
      if (*it >= 0 && size_t(*it) < surface_triangle.size()) it.setValue(surface_triangle[*it]);

  openvdb::FloatGrid::Ptr sheet_distance;
  openvdb::Int32Grid sheet_closest;
  if (sheets) {
    const float sheet_band = float((half_sheet + options.exterior_band_mm + 2.0 * h) / h + 1.0);
    openvdb::tools::QuadAndTriangleDataAdapter<openvdb::Vec3s, openvdb::Vec3I> sheet_mesh(points,
                                                                                          sheet);
    sheet_distance = openvdb::tools::meshToVolume<openvdb::FloatGrid>(
        vdb_interrupter, sheet_mesh, *transform, sheet_band, sheet_band,
        openvdb::tools::UNSIGNED_DISTANCE_FIELD, any_masked_sheet ? &sheet_closest : nullptr);
  }

  // Sign by the winding number of the triangles that bound volume, internal ones included.
  // Sheets bound none: a flat one holds w at 1/2 - 0 just behind it, where any rounding would
  // decide; their solid is their thickened band alone.
  std::vector<glm::uvec3> volume_triangles;
  for (size_t t = 0; t < welded.triangles.size(); ++t)
    if (repair.role[t] != TriangleRole::Sheet) volume_triangles.push_back(welded.triangles[t]);
  const WindingNumber winding(welded.points, volume_triangles);
  // A voxel farther than a 4^3 block's diagonal (4 sqrt(3) h = 6.9 h) from every triangle shares
  // one triangle-free ball with its block's corners; nearer, or where the corners come within
  // kBlockMargin of 1/2 (a closing hole, the tree's error), it is evaluated itself.
  const float block_clearance_mm = float(7.0 * h);
  constexpr double kBlockMargin = 0.1;
  std::vector<openvdb::FloatTree::LeafNodeType*> leaves;
  field->tree().getNodes(leaves);
  tbb::parallel_for(
      tbb::blocked_range<size_t>(0, leaves.size(), 16),
      [&](const tbb::blocked_range<size_t>& range) {
        std::unique_ptr<openvdb::FloatGrid::ConstAccessor> sheet_access;
        if (sheet_distance)
          sheet_access =
              std::make_unique<openvdb::FloatGrid::ConstAccessor>(sheet_distance->tree());
        openvdb::Int32Grid::ConstAccessor nearest_sheet(sheet_closest.tree());
        // glTF alphaMode MASK: no sheet where the nearest point's coverage is
        // below the cutoff.
        auto cut_away = [&](const openvdb::Coord& c) {
          if (!any_masked_sheet) return false;
          const int32_t s = nearest_sheet.getValue(c);
          if (s < 0 || size_t(s) >= sheet_triangle.size()) return false;
          const size_t tri = size_t(sheet_triangle[size_t(s)]);
          if (!masked(scene, tri)) return false;
          const glm::uvec3 v = scene.triangles[tri];
          const glm::dvec3 bary = closest_point_barycentric(
              glm::dvec3(c.x(), c.y(), c.z()) * h, glm::dvec3(scene.positions[v.x]),
              glm::dvec3(scene.positions[v.y]), glm::dvec3(scene.positions[v.z]));
          const SurfaceMaterial& m = scene.materials[size_t(scene.triangle_material[tri])];
          return surface_alpha(scene, tri, glm::vec3(bary)) < m.alpha_cutoff;
        };
        auto winding_at = [&](const openvdb::Coord& c) {
          return winding(glm::dvec3(c.x(), c.y(), c.z()) * h);
        };
        for (size_t l = range.begin(); l != range.end(); ++l) {
          if (interrupter.wasInterrupted()) return;
          // Far from every triangle the winding number is harmonic, so a voxel takes the side
          // of its 4^3 block when all eight corners agree with a margin; the corners, a lattice
          // of 3^3 points per leaf, are evaluated once and only when needed.
          const openvdb::Coord origin = leaves[l]->origin();
          double corner[3][3][3];
          bool corners_known = false;
          auto side_from_block = [&](const openvdb::Coord& c) -> int {
            if (!corners_known) {
              for (int i = 0; i < 3; ++i)
                for (int j = 0; j < 3; ++j)
                  for (int k = 0; k < 3; ++k)
                    corner[i][j][k] = winding_at(origin.offsetBy(4 * i, 4 * j, 4 * k));
              corners_known = true;
            }
            const int bx = (c.x() - origin.x()) / 4, by = (c.y() - origin.y()) / 4,
                      bz = (c.z() - origin.z()) / 4;
            double lo = 1e30, hi = -1e30;
            for (int i = 0; i < 2; ++i)
              for (int j = 0; j < 2; ++j)
                for (int k = 0; k < 2; ++k) {
                  lo = std::min(lo, corner[bx + i][by + j][bz + k]);
                  hi = std::max(hi, corner[bx + i][by + j][bz + k]);
                }
            if (lo > 0.5 + kBlockMargin) return -1;  // inside
            if (hi < 0.5 - kBlockMargin) return 1;   // outside
            return 0;
          };
          for (auto it = leaves[l]->beginValueOn(); it; ++it) {
            const openvdb::Coord c = it.getCoord();
            int side = *it > block_clearance_mm ? side_from_block(c) : 0;
            if (side == 0) side = winding_at(c) >= 0.5 ? -1 : 1;
            float f = side < 0 ? -*it : *it;
            if (sheet_access && sheet_access->isValueOn(c) && !cut_away(c))
              f = std::min(f, float(sheet_access->getValue(c) - half_sheet));
            it.setValue(f);
          }
        }
      });
  if (interrupter.wasInterrupted()) throw CancelledError("cancelled while voxelizing");
  openvdb::tools::signedFloodFill(field->tree());

  openvdb::tools::VolumeToMesh mesher(0.0);
  mesher(*field);
  std::vector<openvdb::Vec3s> solid_points(mesher.pointListSize());
  for (size_t i = 0; i < solid_points.size(); ++i)
    solid_points[i] = mesher.pointList()[i] / float(h);  // world [mm] to index space
  std::vector<openvdb::Vec4I> solid_faces;
  for (size_t n = 0; n < mesher.polygonPoolListSize(); ++n) {
    const openvdb::tools::PolygonPool& pool = mesher.polygonPoolList()[n];
    for (size_t q = 0; q < pool.numQuads(); ++q) solid_faces.push_back(pool.quad(q));
    for (size_t t = 0; t < pool.numTriangles(); ++t) {
      const openvdb::Vec3I& tri = pool.triangle(t);
      solid_faces.emplace_back(tri[0], tri[1], tri[2], openvdb::util::INVALID_IDX);
    }
  }
  if (solid_faces.empty())
    throw InputError(scene.source_path + ": the repaired model is smaller than one voxel (" +
                     std::to_string(h) + " mm)");
  openvdb::tools::QuadAndTriangleDataAdapter<openvdb::Vec3s, openvdb::Vec4I> solid_mesh(
      solid_points, solid_faces);
  const float exterior_voxels = float(options.exterior_band_mm / h + 1.0);
  const float interior_voxels = float(options.interior_band_mm / h + 1.0);
  openvdb::FloatGrid::Ptr sdf = openvdb::tools::meshToVolume<openvdb::FloatGrid>(
      vdb_interrupter, solid_mesh, *transform, exterior_voxels, interior_voxels);
  if (interrupter.wasInterrupted()) throw CancelledError("cancelled while voxelizing");
  return sdf;
}

// Outward unit normal of the level set at a voxel, by central differences.
glm::dvec3 level_set_normal(const openvdb::FloatGrid::ConstAccessor& sdf, const openvdb::Coord& c) {
  const glm::dvec3 gradient(sdf.getValue(c.offsetBy(1, 0, 0)) - sdf.getValue(c.offsetBy(-1, 0, 0)),
                            sdf.getValue(c.offsetBy(0, 1, 0)) - sdf.getValue(c.offsetBy(0, -1, 0)),
                            sdf.getValue(c.offsetBy(0, 0, 1)) - sdf.getValue(c.offsetBy(0, 0, -1)));
  const double length = glm::length(gradient);
  return length > 0.0 ? gradient / length : glm::dvec3(0.0, 0.0, 1.0);
}

}  // namespace

SolutionGrid voxelize(const Scene& scene, const WeldedMesh& welded, const VoxelizeOptions& options,
                      Interrupter& interrupter) {
  openvdb::initialize();
  const double h = options.voxel_mm;
  SolutionGrid grid;
  grid.voxel_mm = h;
  grid.exterior_band_mm = options.exterior_band_mm;
  grid.interior_band_mm = options.interior_band_mm;

  interrupter.start("voxelize");
  openvdb::Int32Grid closest_triangle;
  VdbInterrupter vdb_interrupter(interrupter);
  const MeshRepair* repair = options.repair && options.repair->needed ? options.repair : nullptr;
  if (repair) {
    grid.sdf = repaired_level_set(scene, welded, *repair, options, closest_triangle,
                                  vdb_interrupter, interrupter);
    grid.repaired = true;
  } else {
    const std::vector<openvdb::Vec3s> points = index_space_points(welded, h);
    std::vector<openvdb::Vec3I> triangles(welded.triangles.size());
    for (size_t i = 0; i < triangles.size(); ++i)
      triangles[i] =
          openvdb::Vec3I(welded.triangles[i].x, welded.triangles[i].y, welded.triangles[i].z);
    openvdb::tools::QuadAndTriangleDataAdapter<openvdb::Vec3s, openvdb::Vec3I> mesh(points,
                                                                                    triangles);
    auto transform = openvdb::math::Transform::createLinearTransform(h);
    // One extra voxel on each band so that distances are exact where they are used.
    const float exterior_voxels = float(options.exterior_band_mm / h + 1.0);
    const float interior_voxels = float(options.interior_band_mm / h + 1.0);
    grid.sdf = openvdb::tools::meshToVolume<openvdb::FloatGrid>(
        vdb_interrupter, mesh, *transform, exterior_voxels, interior_voxels, 0, &closest_triangle);
    if (interrupter.wasInterrupted()) throw CancelledError("cancelled while voxelizing");
  }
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
                      openvdb::FloatGrid::ConstAccessor sdf(grid.sdf->tree());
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
                        const glm::dvec3 closest = bary.x * glm::dvec3(scene.positions[t.x]) +
                                                   bary.y * glm::dvec3(scene.positions[t.y]) +
                                                   bary.z * glm::dvec3(scene.positions[t.z]);
                        sample.position = glm::vec3(closest);
                        sample.normal = surface_normal(scene, size_t(tri), glm::vec3(bary));
                        sample.target = surface_color(scene, size_t(tri), glm::vec3(bary));
                        // On a closed hole or a sheet's face the surface is the repaired level
                        // set's, not the triangle: the colour comes from the nearest triangle.
                        if (repair && (repair->role[size_t(tri)] == TriangleRole::Sheet ||
                                       glm::length(closest - centre) > h)) {
                          const glm::dvec3 normal = level_set_normal(sdf, c);
                          sample.position = glm::vec3(centre - double(sdf.getValue(c)) * normal);
                          sample.normal = glm::vec3(normal);
                        }
                      }
                    });
  interrupter.end();
  return grid;
}

}  // namespace unscatter
