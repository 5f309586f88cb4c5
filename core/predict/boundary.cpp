#include "core/predict/boundary.h"

#include <embree3/rtcore.h>
#include <openvdb/tools/Count.h>
#include <openvdb/tools/Interpolation.h>
#include <openvdb/tools/VolumeToMesh.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <string>
#include <vector>

#include "core/common/error.h"
#include "core/job/job.h"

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
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::string embree_error;

  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }

  glm::dvec3 vertex(uint32_t v) const {
    const float* p = &vertices[size_t(v) * 3];
    return glm::dvec3(p[0], p[1], p[2]);
  }

  // Clearance table: a lower bound of the distance to the boundary for every point of each
  // cube cell, in units of kClearanceUnitMm, over the boundary's bounding box (DESIGN section 7:
  // most collisions happen deep inside, and the walk asks after every one).
  static constexpr double kClearanceUnitMm = 0.02;
  glm::dvec3 table_origin{0.0};
  double cell_mm = 0.0;
  glm::ivec3 cells{0};
  std::vector<uint8_t> table;
  double field_reach = 0.0;  // the largest clearance the distance field can give

  double sample_sdf(const glm::dvec3& point_mm) const {
    // A fresh unregistered accessor per call keeps concurrent queries independent and cheap
    // (a registered one costs a concurrent-map insert); the tree is never modified.
    openvdb::FloatGrid::ConstUnsafeAccessor accessor(sdf->tree());
    const openvdb::Vec3d index =
        sdf->transform().worldToIndex(openvdb::Vec3d(point_mm.x, point_mm.y, point_mm.z));
    return double(openvdb::tools::BoxSampler::sample(accessor, index));
  }

  double table_clearance(const glm::dvec3& point_mm) const {
    const glm::dvec3 f = (point_mm - table_origin) / cell_mm;
    if (!(f.x >= 0.0 && f.y >= 0.0 && f.z >= 0.0 && f.x < double(cells.x) &&
          f.y < double(cells.y) && f.z < double(cells.z)))
      return 0.0;
    const size_t index =
        (size_t(f.z) * size_t(cells.y) + size_t(f.y)) * size_t(cells.x) + size_t(f.x);
    return double(table[index]) * kClearanceUnitMm;
  }

  void build_clearance_table(double max_cells);

  // Keeps Embree's first error for the exception the constructor throws.
  static void record_error(void* user, RTCError code, const char* message) {
    auto* impl = static_cast<Impl*>(user);
    if (impl->embree_error.empty())
      impl->embree_error =
          "Embree error " + std::to_string(int(code)) + ": " + (message ? message : "(no message)");
  }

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

  b.device = rtcNewDevice(nullptr);
  if (!b.device)
    throw Error("boundary: cannot create an Embree device (error " +
                std::to_string(int(rtcGetDeviceError(nullptr))) + ")");
  rtcSetDeviceErrorFunction(b.device, Impl::record_error, &b);
  b.scene = rtcNewScene(b.device);
  rtcSetSceneFlags(b.scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(b.scene, RTC_BUILD_QUALITY_HIGH);
  RTCGeometry geometry = rtcNewGeometry(b.device, RTC_GEOMETRY_TYPE_TRIANGLE);
  rtcSetGeometryBuildQuality(geometry, RTC_BUILD_QUALITY_HIGH);
  rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                             b.vertices.data(), 0, 3 * sizeof(float), points.size());
  rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, b.indices.data(),
                             0, 3 * sizeof(uint32_t), b.indices.size() / 3);
  rtcCommitGeometry(geometry);
  rtcAttachGeometry(b.scene, geometry);
  rtcReleaseGeometry(geometry);
  rtcCommitScene(b.scene);
  if (!b.embree_error.empty()) throw Error("boundary: " + b.embree_error);
  if (interrupter.wasInterrupted()) throw CancelledError("cancelled while building the boundary");
  b.build_clearance_table(32.0e6);
  // Past the band the field holds its most negative value (or minus the background).
  const float deepest =
      std::min(openvdb::tools::minMax(grid.sdf->tree()).min(), -grid.sdf->background());
  b.field_reach = coat_mm - double(deepest) - grid.voxel_mm;
  interrupter.end();
}

Boundary::~Boundary() = default;
Boundary::Boundary(Boundary&&) noexcept = default;
Boundary& Boundary::operator=(Boundary&&) noexcept = default;

std::optional<BoundaryCrossing> Boundary::intersect(const glm::dvec3& origin_mm,
                                                    const glm::dvec3& direction, double tmax,
                                                    double tnear) const {
  const Impl& b = *impl_;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rayhit;
  rayhit.ray.org_x = float(origin_mm.x);
  rayhit.ray.org_y = float(origin_mm.y);
  rayhit.ray.org_z = float(origin_mm.z);
  rayhit.ray.dir_x = float(direction.x);
  rayhit.ray.dir_y = float(direction.y);
  rayhit.ray.dir_z = float(direction.z);
  rayhit.ray.tnear = float(tnear);
  rayhit.ray.tfar = std::isfinite(tmax) ? float(tmax) : std::numeric_limits<float>::infinity();
  rayhit.ray.time = 0.0f;
  rayhit.ray.mask = 0xFFFFFFFFu;
  rayhit.ray.id = 0;
  rayhit.ray.flags = 0;
  rayhit.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rayhit.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rayhit.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(b.scene, &context, &rayhit);
  if (rayhit.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;

  BoundaryCrossing hit;
  hit.distance = double(rayhit.ray.tfar);
  hit.point = origin_mm + hit.distance * direction;
  hit.triangle = rayhit.hit.primID;
  // The normal from our own (outward-wound) triangle rather than Embree's Ng, whose sign
  // follows Embree's winding convention.
  const size_t t = size_t(hit.triangle) * 3;
  const glm::dvec3 v0 = b.vertex(b.indices[t]);
  const glm::dvec3 n = glm::cross(b.vertex(b.indices[t + 1]) - v0, b.vertex(b.indices[t + 2]) - v0);
  const double length = glm::length(n);
  hit.normal = length > 0.0 ? n / length : b.sdf_gradient(hit.point);
  return hit;
}

double Boundary::signed_distance(const glm::dvec3& point_mm) const {
  return impl_->sample_sdf(point_mm) - impl_->coat_mm;
}

double Boundary::clearance(const glm::dvec3& point_mm) const {
  // max(table bound, field bound), with the field sampled only where it could win: deep inside
  // the table's bound (one load) is enough, and the field's value is capped by its band.
  const double from_table = impl_->table_clearance(point_mm);
  if (from_table >= impl_->field_reach) return from_table;
  // One voxel of margin for the field's error and for the mesh's chords.
  return std::max(from_table, -signed_distance(point_mm) - impl_->voxel_mm);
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
size_t Boundary::vertex_count() const {
  return (impl_->vertices.size() - 1) / 3;
}
glm::dvec3 Boundary::bounds_min() const {
  return impl_->lo;
}
glm::dvec3 Boundary::bounds_max() const {
  return impl_->hi;
}

Boundary build_boundary(const PreparedJob& job, const PrinterProfile& profile,
                        Interrupter& interrupter) {
  return Boundary(job.grid, profile.clear_coat_mm, interrupter);
}

}  // namespace unscatter
