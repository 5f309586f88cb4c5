#include "core/predict/boundary.h"

#include <embree3/rtcore.h>

#include <openvdb/tools/Count.h>
#include <openvdb/tools/Interpolation.h>
#include <openvdb/tools/VolumeToMesh.h>
#include <tbb/parallel_for.h>
#include "core/common/embree_ray.h"
#include "core/common/embree_scene.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <string>
#include <vector>

#include "core/common/error.h"

namespace unscatter {

struct Boundary::Impl {
  double coat_mm = 0.0;
  double voxel_mm = 0.0;
  openvdb::FloatGrid::ConstPtr sdf;
  // Embree reads these in place (shared buffers): x, y, z per vertex plus one float of padding
  // at the end for its 16-byte loads; three indices per triangle, wound so that the right-hand
  // normal points outward.
  std::vector<float> vertices;
  std::vector<uint32_t> indices;
  glm::dvec3 lo{0.0}, hi{0.0};
  EmbreeTriangleScene embree;

  glm::dvec3 vertex(uint32_t v) const {
    const float* p = &vertices[size_t(v) * 3];
    return glm::dvec3(p[0], p[1], p[2]);
  }

  // Clearance table: a lower bound of the distance to the boundary for every point of each
  // cube cell, in units of kClearanceUnitMm, over the boundary's bounding box (DESIGN section 7:
  // most collisions happen deep inside, and the walk asks after every one).
  static constexpr double kClearanceUnitMm = 0.02;
  glm::dvec3 table_origin{0.0};
  double cell_mm = 0.0, inv_cell_mm = 0.0;
  glm::ivec3 cells{0};
  glm::dvec3 table_extent{0.0};  // cells, as doubles
  std::vector<uint8_t> table;
  double field_reach = 0.0;  // the largest clearance the distance field can give

  using SdfAccessor = openvdb::FloatGrid::ConstUnsafeAccessor;

  double sample_sdf(const glm::dvec3& point_mm) const {
    // A fresh unregistered accessor per call keeps concurrent queries independent and cheap
    // (a registered one costs a concurrent-map insert); the tree is never modified.
    const SdfAccessor accessor(sdf->tree());
    const openvdb::Vec3d index =
        sdf->transform().worldToIndex(openvdb::Vec3d(point_mm.x, point_mm.y, point_mm.z));
    return double(openvdb::tools::BoxSampler::sample(accessor, index));
  }

  // The distance field's bound on the distance to the boundary: coat - sdf(p) - one voxel, a
  // margin for the field's error (OpenVDB's interior distances drift by up to a voxel) and
  // the mesh's chords, sdf trilinear as BoxSampler samples it.
  double field_bound(double sdf_value) const { return coat_mm - sdf_value - voxel_mm; }

  // Clearance field: field_bound() at the distance field's lattice points, interpolated
  // trilinearly like the field itself (a weighted mean of lower bounds at the corners bounds
  // coat - sdf(p) - margin from below), in units of kFieldUnitMm rounded down. Held in blocks
  // of 8^3 cells like the tree's leaves, each with the 9^3 lattice points its cells touch; a
  // block whose cells all lie in constant tiles of the tree (far from the band) is stored as
  // one value, the least of those tiles' bounds.
  static constexpr double kFieldUnitMm = 1e-4;
  static constexpr uint32_t kUniformBlock = 0x80000000u;
  static constexpr size_t kBlockPoints = 9 * 9 * 9;
  bool has_field = false;
  glm::dvec3 field_origin{0.0};  // world position of the first cell's lower corner
  double inv_voxel = 0.0;
  glm::ivec3 field_blocks{0};
  glm::dvec3 field_extent{0.0};         // cells, as doubles
  std::vector<uint32_t> field_entries;  // per block: kUniformBlock | units, or pool index
  std::vector<uint16_t> field_pool;     // kBlockPoints per dense block, x fastest

  double field_clearance(const glm::dvec3& point_mm) const {
    const glm::dvec3 f = (point_mm - field_origin) * inv_voxel;
    if (!(f.x >= 0.0 && f.y >= 0.0 && f.z >= 0.0 && f.x < field_extent.x && f.y < field_extent.y &&
          f.z < field_extent.z))
      return 0.0;
    const int i = int(f.x), j = int(f.y), k = int(f.z);
    const uint32_t entry =
        field_entries[(size_t(k >> 3) * size_t(field_blocks.y) + size_t(j >> 3)) *
                          size_t(field_blocks.x) +
                      size_t(i >> 3)];
    if (entry & kUniformBlock) return double(entry & ~kUniformBlock) * kFieldUnitMm;
    const uint16_t* v = &field_pool[size_t(entry) * kBlockPoints +
                                    (size_t(k & 7) * 9 + size_t(j & 7)) * 9 + size_t(i & 7)];
    const double x = f.x - double(i), y = f.y - double(j), z = f.z - double(k);
    auto lerp = [](double a, double b, double t) { return a + (b - a) * t; };
    const double c00 = lerp(v[0], v[1], x), c10 = lerp(v[9], v[10], x);
    const double c01 = lerp(v[81], v[82], x), c11 = lerp(v[90], v[91], x);
    return lerp(lerp(c00, c10, y), lerp(c01, c11, y), z) * kFieldUnitMm;
  }

  void build_clearance_field(size_t max_blocks);

  // max(coarse table, field bound), the field asked only where it could win: its bound is
  // capped by the band's depth.
  double clearance(const glm::dvec3& point_mm) const {
    const double from_table = table_clearance(point_mm);
    if (from_table >= field_reach) return from_table;
    if (has_field) return std::max(from_table, field_clearance(point_mm));
    return std::max(from_table, field_bound(sample_sdf(point_mm)));
  }

  double table_clearance(const glm::dvec3& point_mm) const {
    const glm::dvec3 f = (point_mm - table_origin) * inv_cell_mm;
    if (!(f.x >= 0.0 && f.y >= 0.0 && f.z >= 0.0 && f.x < table_extent.x && f.y < table_extent.y &&
          f.z < table_extent.z))
      return 0.0;
    const size_t index =
        (size_t(f.z) * size_t(cells.y) + size_t(f.y)) * size_t(cells.x) + size_t(f.x);
    return double(table[index]) * kClearanceUnitMm;
  }

  void build_clearance_table(double max_cells);

  // (v1 - v0) x (v2 - v0) of triangle t: outward, with twice its area as length.
  glm::dvec3 area_normal(uint32_t t) const {
    const size_t i = size_t(t) * 3;
    const glm::dvec3 v0 = vertex(indices[i]);
    return glm::cross(vertex(indices[i + 1]) - v0, vertex(indices[i + 2]) - v0);
  }

  // An Embree context that carries the boundary to its filter (Embree hands the filter the
  // context it was given, so the struct may extend it).
  struct ExitingContext {
    RTCIntersectContext context;
    const Impl* boundary;
  };

  // Keeps only crossings at which the ray leaves (direction . outward normal > 0); degenerate
  // triangles, whose neighbours cover the same points, are dropped too.
  static void keep_exiting_crossings(const RTCFilterFunctionNArguments* args) {
    const auto* context = reinterpret_cast<const ExitingContext*>(args->context);
    for (unsigned i = 0; i < args->N; ++i) {
      if (args->valid[i] != -1) continue;
      const glm::dvec3 normal =
          context->boundary->area_normal(RTCHitN_primID(args->hit, args->N, i));
      const glm::dvec3 direction(RTCRayN_dir_x(args->ray, args->N, i),
                                 RTCRayN_dir_y(args->ray, args->N, i),
                                 RTCRayN_dir_z(args->ray, args->N, i));
      if (!(glm::dot(direction, normal) > 0.0)) args->valid[i] = 0;
    }
  }

  std::optional<BoundaryCrossing> trace(const glm::dvec3& origin_mm, const glm::dvec3& direction,
                                        double tmax, double tnear, bool exiting_only) const;

  // Outward direction from the distance field, for degenerate triangles only.
  glm::dvec3 sdf_gradient(const glm::dvec3& p) const {
    const double h = 0.5 * voxel_mm;
    const glm::dvec3 g(sample_sdf(p + glm::dvec3(h, 0, 0)) - sample_sdf(p - glm::dvec3(h, 0, 0)),
                       sample_sdf(p + glm::dvec3(0, h, 0)) - sample_sdf(p - glm::dvec3(0, h, 0)),
                       sample_sdf(p + glm::dvec3(0, 0, h)) - sample_sdf(p - glm::dvec3(0, 0, h)));
    const double length = glm::length(g);
    return length > 0.0 ? g / length : glm::dvec3(0.0, 0.0, 1.0);
  }
};

namespace {

// Felzenszwalb & Huttenlocher's 1D squared distance transform of f (n values, stride apart):
// f[q] becomes min over p of (q - p)^2 + f[p]. v, z, d are scratch of n, n + 1 and n values.
void distance_transform_1d(float* f, size_t stride, int n, std::vector<int>& v,
                           std::vector<float>& z, std::vector<float>& d) {
  constexpr float kInf = std::numeric_limits<float>::infinity();
  int k = 0;
  v[0] = 0;
  z[0] = -kInf;
  z[1] = kInf;
  auto at = [&](int q) { return f[size_t(q) * stride]; };
  for (int q = 1; q < n; ++q) {
    if (at(q) == kInf) continue;
    if (at(v[size_t(k)]) == kInf) {
      v[size_t(k)] = q;
      continue;
    }
    for (;;) {
      const int r = v[size_t(k)];
      const float sq =
          ((at(q) + float(q) * float(q)) - (at(r) + float(r) * float(r))) / (2.0f * float(q - r));
      if (sq <= z[size_t(k)] && k > 0) {
        --k;
        continue;
      }
      ++k;
      v[size_t(k)] = q;
      z[size_t(k)] = sq;
      z[size_t(k) + 1] = kInf;
      break;
    }
  }
  if (at(v[0]) == kInf) return;  // nothing finite on this line
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[size_t(k) + 1] < float(q)) ++k;
    const float dq = float(q - v[size_t(k)]);
    d[size_t(q)] = dq * dq + at(v[size_t(k)]);
  }
  for (int q = 0; q < n; ++q) f[size_t(q) * stride] = d[size_t(q)];
}

}  // namespace

void Boundary::Impl::build_clearance_table(double max_cells) {
  // Cells of two solution voxels, coarser for prints so large that the table would pass
  // max_cells bytes.
  const glm::dvec3 extent = hi - lo;
  cell_mm = std::max(2.0 * voxel_mm, std::cbrt(extent.x * extent.y * extent.z / max_cells));
  table_origin = lo - glm::dvec3(cell_mm);
  cells = glm::ivec3(glm::ceil(extent / cell_mm)) + 2;
  inv_cell_mm = 1.0 / cell_mm;
  table_extent = glm::dvec3(cells);
  const size_t count = size_t(cells.x) * size_t(cells.y) * size_t(cells.z);
  const double half_diagonal = 0.5 * std::sqrt(3.0) * cell_mm;

  // Seeds: cells that may hold a boundary point or lie outside. A boundary point b in the cell
  // of centre c has sdf(c) - coat >= -|b - c| - (SDF and meshing error), so one voxel of margin
  // on top of the half diagonal keeps every boundary point inside a seed cell.
  const float seed_threshold = float(-(half_diagonal + voxel_mm));
  std::vector<float> squared(count);
  tbb::parallel_for(0, cells.z, [&](int k) {
    for (int j = 0; j < cells.y; ++j)
      for (int i = 0; i < cells.x; ++i) {
        const glm::dvec3 centre = table_origin + (glm::dvec3(i, j, k) + 0.5) * cell_mm;
        const bool seed = float(sample_sdf(centre) - coat_mm) > seed_threshold;
        squared[(size_t(k) * size_t(cells.y) + size_t(j)) * size_t(cells.x) + size_t(i)] =
            seed ? 0.0f : std::numeric_limits<float>::infinity();
      }
  });

  // Exact squared distance (in cells) from each cell centre to the nearest seed centre,
  // separably along x, then y, then z.
  const size_t nx = size_t(cells.x), ny = size_t(cells.y), nz = size_t(cells.z);
  auto pass = [&](size_t lines, size_t line_stride_a, size_t lines_a, size_t line_stride_b,
                  size_t stride, int n) {
    tbb::parallel_for(size_t(0), lines, [&](size_t line) {
      thread_local std::vector<int> v;
      thread_local std::vector<float> z, d;
      v.resize(size_t(n));
      z.resize(size_t(n) + 1);
      d.resize(size_t(n));
      const size_t start = (line % lines_a) * line_stride_a + (line / lines_a) * line_stride_b;
      distance_transform_1d(&squared[start], stride, n, v, z, d);
    });
  };
  pass(ny * nz, nx, ny, nx * ny, 1, cells.x);      // lines along x: (j, k)
  pass(nx * nz, 1, nx, nx * ny, nx, cells.y);      // lines along y: (i, k)
  pass(nx * ny, 1, nx * ny, 0, nx * ny, cells.z);  // lines along z: (i, j)

  // A point p of a cell (centre c) and the boundary point b nearest to it (in a seed cell of
  // centre c'): |p - b| >= |c - c'| - |p - c| - |b - c'| >= distance - 2 half diagonals.
  table.resize(count);
  tbb::parallel_for(size_t(0), count, [&](size_t n) {
    const double bound = std::sqrt(double(squared[n])) * cell_mm - 2.0 * half_diagonal;
    // Rounded down, so the table never promises more than the bound.
    table[n] =
        bound <= 0.0 ? uint8_t(0) : uint8_t(std::min(255.0, std::floor(bound / kClearanceUnitMm)));
  });
}

void Boundary::Impl::build_clearance_field(size_t max_blocks) {
  // Only for a translated uniform lattice (what the voxelizer makes), where cell = floor(index).
  const openvdb::math::Transform& transform = sdf->transform();
  if (!transform.isLinear() || !transform.hasUniformScale()) return;
  openvdb::CoordBBox leaves;
  for (auto leaf = sdf->tree().cbeginLeaf(); leaf; ++leaf) leaves.expand(leaf->origin());
  if (leaves.empty()) return;
  // One block of padding below (cells there have upper corners in the lowest leaves) and one
  // above the highest leaf's block.
  const openvdb::Coord first = leaves.min() - openvdb::Coord(8);
  const openvdb::Coord last = leaves.max() + openvdb::Coord(16);
  const glm::ivec3 blocks((last.x() - first.x()) / 8, (last.y() - first.y()) / 8,
                          (last.z() - first.z()) / 8);
  const size_t count = size_t(blocks.x) * size_t(blocks.y) * size_t(blocks.z);
  if (count > max_blocks) return;  // a print this large samples the field itself

  const double unit = kFieldUnitMm;
  auto units = [&](float sdf_value) {
    // Rounded down, so the field never promises more than the bound.
    const double bound = field_bound(double(sdf_value));
    return bound <= 0.0 ? uint32_t(0) : uint32_t(std::min(65535.0, std::floor(bound / unit)));
  };
  auto block_origin = [&](size_t b) {
    const int bi = int(b % size_t(blocks.x)), bj = int((b / size_t(blocks.x)) % size_t(blocks.y)),
              bk = int(b / (size_t(blocks.x) * size_t(blocks.y)));
    return first + openvdb::Coord(8 * bi, 8 * bj, 8 * bk);
  };
  // Pass 1: a block is uniform when neither it nor its seven upper neighbours (which hold its
  // cells' upper corners) is a leaf: the tree is then constant over each of the eight 8^3
  // regions, and the least of their bounds holds for every cell.
  std::vector<uint32_t> entries(count);
  std::vector<uint8_t> dense(count);
  tbb::parallel_for(size_t(0), count, [&](size_t b) {
    const SdfAccessor accessor(sdf->tree());
    const openvdb::Coord origin = block_origin(b);
    uint32_t lowest = 0xFFFFu;
    bool leaf = false;
    for (int c = 0; c < 8 && !leaf; ++c) {
      const openvdb::Coord corner = origin + openvdb::Coord(8 * (c & 1), 4 * (c & 2), 2 * (c & 4));
      leaf = accessor.probeConstLeaf(corner) != nullptr;
      lowest = std::min(lowest, units(accessor.getValue(corner)));
    }
    dense[b] = leaf;
    if (!leaf) entries[b] = kUniformBlock | lowest;
  });
  uint32_t dense_count = 0;
  for (size_t b = 0; b < count; ++b)
    if (dense[b]) entries[b] = dense_count++;
  // Pass 2: each dense block's 9^3 lattice points from the tree's values there.
  field_pool.assign(size_t(dense_count) * kBlockPoints, 0);
  tbb::parallel_for(size_t(0), count, [&](size_t b) {
    if (!dense[b]) return;
    const SdfAccessor accessor(sdf->tree());
    const openvdb::Coord origin = block_origin(b);
    uint16_t* points = &field_pool[size_t(entries[b]) * kBlockPoints];
    for (int k = 0; k < 9; ++k)
      for (int j = 0; j < 9; ++j)
        for (int i = 0; i < 9; ++i)
          points[(k * 9 + j) * 9 + i] =
              uint16_t(units(accessor.getValue(origin + openvdb::Coord(i, j, k))));
  });
  field_entries = std::move(entries);
  field_blocks = blocks;
  field_extent = glm::dvec3(blocks) * 8.0;
  const openvdb::Vec3d corner = transform.indexToWorld(first);
  field_origin = glm::dvec3(corner.x(), corner.y(), corner.z());
  inv_voxel = 1.0 / transform.voxelSize()[0];
  has_field = true;
}

Boundary::Boundary(const SolutionGrid& grid, double coat_mm, Interrupter& interrupter)
    : impl_(std::make_unique<Impl>()) {
  if (!grid.sdf) throw Error("boundary: the solution grid has no signed distance");
  if (coat_mm + grid.voxel_mm > grid.exterior_band_mm)
    throw Error("boundary: the signed distance band (" + std::to_string(grid.exterior_band_mm) +
                " mm outside) does not reach past the clear coat (" + std::to_string(coat_mm) +
                " mm)");
  interrupter.start("mesh boundary");
  Impl& b = *impl_;
  b.coat_mm = coat_mm;
  b.voxel_mm = grid.voxel_mm;
  b.sdf = grid.sdf;

  std::vector<openvdb::Vec3s> points;
  std::vector<openvdb::Vec3I> triangles;
  std::vector<openvdb::Vec4I> quads;
  openvdb::tools::volumeToMesh(*grid.sdf, points, triangles, quads, coat_mm, 0.0);
  if (interrupter.wasInterrupted()) throw CancelledError("cancelled while meshing the boundary");
  if (points.empty() || (triangles.empty() && quads.empty()))
    throw Error("boundary: the clear coat's outer surface is empty");

  b.vertices.reserve(points.size() * 3 + 1);
  b.lo = glm::dvec3(std::numeric_limits<double>::infinity());
  b.hi = -b.lo;
  for (const auto& p : points) {
    for (int a = 0; a < 3; ++a) b.vertices.push_back(p[a]);
    const glm::dvec3 q(p[0], p[1], p[2]);
    b.lo = glm::min(b.lo, q);
    b.hi = glm::max(b.hi, q);
  }
  b.vertices.push_back(0.0f);
  b.indices.reserve(3 * (triangles.size() + 2 * quads.size()));
  for (const auto& t : triangles) b.indices.insert(b.indices.end(), {t[0], t[1], t[2]});
  // Both halves of a quad keep its winding.
  for (const auto& q : quads)
    b.indices.insert(b.indices.end(), {q[0], q[1], q[2], q[0], q[2], q[3]});

  // volumeToMesh winds consistently; which way depends on the library's convention, so decide
  // by the enclosed volume: positive means the right-hand normals point outward.
  double volume6 = 0.0;
  for (size_t t = 0; t < b.indices.size(); t += 3)
    volume6 += glm::dot(b.vertex(b.indices[t]),
                        glm::cross(b.vertex(b.indices[t + 1]), b.vertex(b.indices[t + 2])));
  if (volume6 < 0.0)
    for (size_t t = 0; t < b.indices.size(); t += 3) std::swap(b.indices[t + 1], b.indices[t + 2]);

  b.embree = EmbreeTriangleScene(
      "boundary", b.vertices.data(), points.size(), b.indices.data(), b.indices.size() / 3,
      RTCSceneFlags(RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION),
      RTC_BUILD_QUALITY_HIGH);
  if (interrupter.wasInterrupted()) throw CancelledError("cancelled while building the boundary");
  b.build_clearance_table(32.0e6);
  // Past the band the field holds its most negative value (or minus the background).
  const float deepest =
      std::min(openvdb::tools::minMax(grid.sdf->tree()).min(), -grid.sdf->background());
  b.field_reach = coat_mm - double(deepest) - grid.voxel_mm;
  b.build_clearance_field(size_t(16) << 20);
  interrupter.end();
}

Boundary::~Boundary() = default;
Boundary::Boundary(Boundary&&) noexcept = default;
Boundary& Boundary::operator=(Boundary&&) noexcept = default;

std::optional<BoundaryCrossing> Boundary::intersect(const glm::dvec3& origin_mm,
                                                    const glm::dvec3& direction, double tmax,
                                                    double tnear) const {
  return impl_->trace(origin_mm, direction, tmax, tnear, false);
}

std::optional<BoundaryCrossing> Boundary::exit_crossing(const glm::dvec3& origin_mm,
                                                        const glm::dvec3& direction,
                                                        double tmax) const {
  return impl_->trace(origin_mm, direction, tmax, 0.0, true);
}

std::optional<BoundaryCrossing> Boundary::Impl::trace(const glm::dvec3& origin_mm,
                                                      const glm::dvec3& direction, double tmax,
                                                      double tnear, bool exiting_only) const {
  const Impl& b = *this;
  Impl::ExitingContext exiting;
  rtcInitIntersectContext(&exiting.context);
  exiting.boundary = this;
  if (exiting_only) exiting.context.filter = Impl::keep_exiting_crossings;
  RTCIntersectContext& context = exiting.context;
  RTCRayHit rayhit = embree_ray(origin_mm, direction, tnear, tmax);
  rtcIntersect1(b.embree.scene(), &context, &rayhit);
  if (rayhit.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;

  BoundaryCrossing hit;
  hit.distance = double(rayhit.ray.tfar);
  hit.point = origin_mm + hit.distance * direction;
  hit.triangle = rayhit.hit.primID;
  // The normal from our own (outward-wound) triangle rather than Embree's Ng, whose sign
  // follows Embree's winding convention.
  const glm::dvec3 n = b.area_normal(hit.triangle);
  const double length = glm::length(n);
  hit.normal = length > 0.0 ? n / length : b.sdf_gradient(hit.point);
  return hit;
}

double Boundary::signed_distance(const glm::dvec3& point_mm) const {
  return impl_->sample_sdf(point_mm) - impl_->coat_mm;
}

double Boundary::clearance(const glm::dvec3& point_mm) const {
  return impl_->clearance(point_mm);
}

SensorStart Boundary::sensor_start(const glm::dvec3& position, const glm::dvec3& normal) const {
  SensorStart start;
  if (const auto hit = intersect(position, normal)) {
    start.point = hit->point;
    start.normal = hit->normal;
    start.height_mm = hit->distance;
    start.on_boundary = true;
  } else {
    start.point = position + impl_->coat_mm * normal;
    start.normal = normal;
    start.height_mm = impl_->coat_mm;
  }
  return start;
}

glm::dvec3 Boundary::offset_from(const glm::dvec3& point, const glm::dvec3& normal,
                                 const glm::dvec3& direction) {
  return point + (glm::dot(direction, normal) >= 0.0 ? kEpsilonMm : -kEpsilonMm) * normal;
}

double Boundary::coat_mm() const {
  return impl_->coat_mm;
}
size_t Boundary::triangle_count() const {
  return impl_->indices.size() / 3;
}
std::array<glm::dvec3, 3> Boundary::triangle(size_t t) const {
  const Impl& b = *impl_;
  return {b.vertex(b.indices[3 * t]), b.vertex(b.indices[3 * t + 1]),
          b.vertex(b.indices[3 * t + 2])};
}
size_t Boundary::vertex_count() const {
  return (impl_->vertices.size() - 1) / 3;
}
glm::dvec3 Boundary::bounds_min() const {
  return impl_->lo;
}
glm::dvec3 Boundary::bounds_max() const {
  return impl_->hi;
}

}  // namespace unscatter
