#pragma once
// One Embree device and scene over a triangle mesh held by the caller, built the same way
// wherever the project casts rays (the coat boundary, the model's own triangles).
#include <embree3/rtcore.h>

#include <cstddef>
#include <cstdint>
#include <string>

namespace unscatter {

/// Owns an Embree device and a committed scene of one triangle geometry over shared buffers:
/// `vertices` holds x, y, z per vertex plus one float of padding at the end (Embree's 16-byte
/// loads), `indices` three per triangle; both must outlive the scene. Read-only once built:
/// safe from any number of threads. Moves, does not copy.
class EmbreeTriangleScene {
 public:
  EmbreeTriangleScene() = default;
  /// Builds the scene; throws Error starting with `what` when Embree fails.
  EmbreeTriangleScene(const std::string& what, const float* vertices, size_t vertex_count,
                      const uint32_t* indices, size_t triangle_count, RTCSceneFlags flags,
                      RTCBuildQuality quality = RTC_BUILD_QUALITY_MEDIUM);
  ~EmbreeTriangleScene();
  EmbreeTriangleScene(EmbreeTriangleScene&& other) noexcept;
  EmbreeTriangleScene& operator=(EmbreeTriangleScene&& other) noexcept;
  EmbreeTriangleScene(const EmbreeTriangleScene&) = delete;
  EmbreeTriangleScene& operator=(const EmbreeTriangleScene&) = delete;

  RTCScene scene() const { return scene_; }

 private:
  void release();
  static void record_error(void* user, RTCError code, const char* message);

  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
  std::string error_;  // Embree's first error, for the exception the constructor throws
};

}  // namespace unscatter
