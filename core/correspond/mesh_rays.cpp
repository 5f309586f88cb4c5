#include "core/correspond/mesh_rays.h"

#include <embree3/rtcore.h>

#include "core/common/embree_ray.h"
#include "core/common/embree_scene.h"

#include <glm/geometric.hpp>
#include <string>
#include <vector>

#include "core/common/error.h"

namespace unscatter {

struct MeshRays::Impl {
  // Embree reads these in place: x, y, z per vertex plus padding for its 16-byte loads.
  std::vector<float> vertices;
  std::vector<uint32_t> indices;
  std::vector<glm::dvec3> normals;  ///< per triangle, by winding
  EmbreeTriangleScene embree;
};

MeshRays::MeshRays(const Scene& mesh) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  if (mesh.triangles.empty()) throw Error(mesh.source_path + ": no triangles to cast rays at");
  m.vertices.reserve(mesh.positions.size() * 3 + 1);
  for (const glm::vec3& p : mesh.positions) m.vertices.insert(m.vertices.end(), {p.x, p.y, p.z});
  m.vertices.push_back(0.0f);
  m.indices.reserve(mesh.triangles.size() * 3);
  m.normals.reserve(mesh.triangles.size());
  for (const glm::uvec3& t : mesh.triangles) {
    m.indices.insert(m.indices.end(), {t.x, t.y, t.z});
    const glm::dvec3 a(mesh.positions[t.x]), b(mesh.positions[t.y]), c(mesh.positions[t.z]);
    const glm::dvec3 n = glm::cross(b - a, c - a);
    const double length = glm::length(n);
    m.normals.push_back(length > 0.0 ? n / length : glm::dvec3(0.0));
  }
  m.embree = EmbreeTriangleScene(mesh.source_path + ": mesh rays", m.vertices.data(),
                                 mesh.positions.size(), m.indices.data(), mesh.triangles.size(),
                                 RTC_SCENE_FLAG_ROBUST);
}

MeshRays::~MeshRays() = default;
MeshRays::MeshRays(MeshRays&&) noexcept = default;
MeshRays& MeshRays::operator=(MeshRays&&) noexcept = default;

std::optional<MeshHit> MeshRays::intersect(const glm::dvec3& origin_mm, const glm::dvec3& direction,
                                           double tmax, double tnear) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rayhit = embree_ray(origin_mm, direction, tnear, tmax);
  rtcIntersect1(impl_->embree.scene(), &context, &rayhit);
  if (rayhit.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
  MeshHit hit;
  hit.distance = double(rayhit.ray.tfar);
  hit.point = origin_mm + hit.distance * direction;
  hit.triangle = rayhit.hit.primID;
  hit.normal = impl_->normals[hit.triangle];
  return hit;
}

}  // namespace unscatter
