#include "core/correspond/mesh_rays.h"

#include <embree3/rtcore.h>

#include "core/common/embree_ray.h"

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
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::string embree_error;

  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
  static void record_error(void* user, RTCError code, const char* message) {
    static_cast<Impl*>(user)->embree_error =
        "Embree error " + std::to_string(int(code)) + ": " + (message ? message : "");
  }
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
  m.device = rtcNewDevice(nullptr);
  if (!m.device) throw Error("mesh rays: cannot create an Embree device");
  rtcSetDeviceErrorFunction(m.device, Impl::record_error, &m);
  m.scene = rtcNewScene(m.device);
  rtcSetSceneFlags(m.scene, RTC_SCENE_FLAG_ROBUST);
  RTCGeometry geometry = rtcNewGeometry(m.device, RTC_GEOMETRY_TYPE_TRIANGLE);
  rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                             m.vertices.data(), 0, 3 * sizeof(float), mesh.positions.size());
  rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, m.indices.data(),
                             0, 3 * sizeof(uint32_t), mesh.triangles.size());
  rtcCommitGeometry(geometry);
  rtcAttachGeometry(m.scene, geometry);
  rtcReleaseGeometry(geometry);
  rtcCommitScene(m.scene);
  if (!m.embree_error.empty()) throw Error(mesh.source_path + ": " + m.embree_error);
}

MeshRays::~MeshRays() = default;
MeshRays::MeshRays(MeshRays&&) noexcept = default;
MeshRays& MeshRays::operator=(MeshRays&&) noexcept = default;

std::optional<MeshHit> MeshRays::intersect(const glm::dvec3& origin_mm, const glm::dvec3& direction,
                                           double tmax, double tnear) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rayhit = embree_ray(origin_mm, direction, tnear, tmax);
  rtcIntersect1(impl_->scene, &context, &rayhit);
  if (rayhit.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
  MeshHit hit;
  hit.distance = double(rayhit.ray.tfar);
  hit.point = origin_mm + hit.distance * direction;
  hit.triangle = rayhit.hit.primID;
  hit.normal = impl_->normals[hit.triangle];
  return hit;
}

}  // namespace unscatter
