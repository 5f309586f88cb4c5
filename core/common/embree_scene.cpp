#include "core/common/embree_scene.h"

#include <utility>

#include "core/common/error.h"

namespace unscatter {

void EmbreeTriangleScene::record_error(void* user, RTCError code, const char* message) {
  auto* self = static_cast<EmbreeTriangleScene*>(user);
  if (self->error_.empty())
    self->error_ =
        "Embree error " + std::to_string(int(code)) + ": " + (message ? message : "(no message)");
}

EmbreeTriangleScene::EmbreeTriangleScene(const std::string& what, const float* vertices,
                                         size_t vertex_count, const uint32_t* indices,
                                         size_t triangle_count, RTCSceneFlags flags,
                                         RTCBuildQuality quality) {
  device_ = rtcNewDevice(nullptr);
  if (!device_)
    throw Error(what + ": cannot create an Embree device (error " +
                std::to_string(int(rtcGetDeviceError(nullptr))) + ")");
  // The error callback keeps a pointer to this object: it is only called while building here,
  // and a moved-to scene never builds again.
  rtcSetDeviceErrorFunction(device_, record_error, this);
  scene_ = rtcNewScene(device_);
  rtcSetSceneFlags(scene_, flags);
  rtcSetSceneBuildQuality(scene_, quality);
  RTCGeometry geometry = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
  rtcSetGeometryBuildQuality(geometry, quality);
  rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, vertices, 0,
                             3 * sizeof(float), vertex_count);
  rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, indices, 0,
                             3 * sizeof(uint32_t), triangle_count);
  rtcCommitGeometry(geometry);
  rtcAttachGeometry(scene_, geometry);
  rtcReleaseGeometry(geometry);
  rtcCommitScene(scene_);
  rtcSetDeviceErrorFunction(device_, nullptr, nullptr);
  if (!error_.empty()) {
    const std::string message = what + ": " + error_;
    release();
    throw Error(message);
  }
}

EmbreeTriangleScene::~EmbreeTriangleScene() {
  release();
}

EmbreeTriangleScene::EmbreeTriangleScene(EmbreeTriangleScene&& other) noexcept
    : device_(std::exchange(other.device_, nullptr)),
      scene_(std::exchange(other.scene_, nullptr)),
      error_(std::move(other.error_)) {}

EmbreeTriangleScene& EmbreeTriangleScene::operator=(EmbreeTriangleScene&& other) noexcept {
  if (this != &other) {
    release();
    device_ = std::exchange(other.device_, nullptr);
    scene_ = std::exchange(other.scene_, nullptr);
    error_ = std::move(other.error_);
  }
  return *this;
}

void EmbreeTriangleScene::release() {
  if (scene_) rtcReleaseScene(scene_);
  if (device_) rtcReleaseDevice(device_);
  scene_ = nullptr;
  device_ = nullptr;
}

}  // namespace unscatter
