#include "core/predict/preview.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>

#include <glm/geometric.hpp>

#include "core/color/color.h"
#include "core/common/error.h"
#include "core/common/parallel_waves.h"
#include "core/predict/fresnel.h"
#include "core/predict/print_walk.h"
#include "core/predict/rng.h"
#include "core/predict/transport.h"

namespace unscatter {
namespace {

// The jitter of a pixel's primary rays comes from this stream (channels use 0, 1, 2).
constexpr std::uint64_t kJitterStream = 3;

}  // namespace

std::array<std::uint8_t, 3> PreviewImage::srgb8(int x, int y) const {
  const glm::dvec3& c = linear[size_t(y) * size_t(width) + size_t(x)];
  std::array<std::uint8_t, 3> out{};
  for (int k = 0; k < 3; ++k) {
    const double encoded = linear_to_srgb(std::clamp(c[k], 0.0, 1.0));
    out[size_t(k)] = std::uint8_t(std::lround(std::clamp(encoded, 0.0, 1.0) * 255.0));
  }
  return out;
}

PreviewCamera preview_camera(const Bounds& object, const Boundary& boundary,
                             const PreviewOptions& options) {
  // Camera: looks at the object's box centre from the asked direction, far enough that the
  // boundary's bounding sphere fits the field of view.
  const glm::dvec3 target = 0.5 * (object.min + object.max);
  const glm::dvec3 lo = boundary.bounds_min(), hi = boundary.bounds_max();
  const double radius = std::max({glm::length(hi - target), glm::length(lo - target),
                                  glm::length(glm::dvec3(lo.x, hi.y, hi.z) - target),
                                  glm::length(glm::dvec3(hi.x, lo.y, lo.z) - target),
                                  glm::length(glm::dvec3(lo.x, lo.y, hi.z) - target),
                                  glm::length(glm::dvec3(hi.x, hi.y, lo.z) - target),
                                  glm::length(glm::dvec3(lo.x, hi.y, lo.z) - target),
                                  glm::length(glm::dvec3(hi.x, lo.y, hi.z) - target), 1e-3});
  const double deg = std::numbers::pi / 180.0;
  const double half_fov = 0.5 * options.field_of_view_deg * deg;
  const double az = options.azimuth_deg * deg, el = options.elevation_deg * deg;
  const glm::dvec3 towards_camera(std::cos(el) * std::sin(az), -std::cos(el) * std::cos(az),
                                  std::sin(el));
  const double distance = options.distance_factor * radius / std::sin(half_fov);
  PreviewCamera camera;
  camera.eye = target + distance * towards_camera;
  camera.forward = -towards_camera;
  glm::dvec3 right = glm::cross(camera.forward, glm::dvec3(0.0, 0.0, 1.0));
  if (glm::length(right) < 1e-9) right = glm::dvec3(1.0, 0.0, 0.0);  // looking straight down/up
  camera.right = glm::normalize(right);
  camera.up = glm::cross(camera.right, camera.forward);
  camera.tan_half = std::tan(half_fov);
  return camera;
}

glm::dvec3 PreviewCamera::direction(double sx, double sy, int width, int height) const {
  const double u = (2.0 * sx / double(width) - 1.0) * tan_half;
  const double v = (1.0 - 2.0 * sy / double(height)) * tan_half;
  return glm::normalize(forward + u * right + v * up);
}

std::vector<std::optional<glm::dvec3>> preview_primary_hits(const Bounds& object,
                                                            const Boundary& boundary,
                                                            const PreviewOptions& options) {
  const PreviewCamera camera = preview_camera(object, boundary, options);
  const int w = options.width;
  std::vector<std::optional<glm::dvec3>> hits(size_t(w) * size_t(w));
  for (int y = 0; y < w; ++y)
    for (int x = 0; x < w; ++x) {
      const auto crossing =
          boundary.intersect(camera.eye, camera.direction(x + 0.5, y + 0.5, w, w));
      if (crossing) hits[size_t(y) * size_t(w) + size_t(x)] = crossing->point;
    }
  return hits;
}

PreviewImage render_preview(const Bounds& object, const MaterialGrid& medium,
                            const Boundary& boundary, const PrinterProfile& profile,
                            const PreviewOptions& options, Interrupter& interrupter) {
  const auto started = std::chrono::steady_clock::now();
  if (options.width < 1 || options.width > 16384)
    throw Error("preview width must be 1 to 16384 pixels");
  if (options.paths < 1) throw Error("preview needs at least 1 path per pixel");
  if (!(options.field_of_view_deg > 0.0 && options.field_of_view_deg < 170.0))
    throw Error("preview field of view must be in (0, 170) degrees");
  if (!(options.distance_factor > 0.0)) throw Error("preview distance factor must be positive");

  const PreviewCamera camera = preview_camera(object, boundary, options);
  const glm::dvec3 eye = camera.eye, forward = camera.forward, right = camera.right, up = camera.up;
  const double tan_half = camera.tan_half;

  const std::array<GridChannelMedium, 3> channels = {
      GridChannelMedium(medium, 0, options.shell_tracing),
      GridChannelMedium(medium, 1, options.shell_tracing),
      GridChannelMedium(medium, 2, options.shell_tracing)};
  WalkSettings walk;
  walk.eta_inside = profile.index_of_refraction;
  const double eta = profile.index_of_refraction;

  const int w = options.width, h = options.width;
  PreviewImage image;
  image.width = w;
  image.height = h;
  image.linear.assign(size_t(w) * size_t(h), glm::dvec3(0.0));
  image.coverage.assign(size_t(w) * size_t(h), 0.0);

  auto render_row = [&](int y) {
    TransportCounters counters;
    const PrintBoundary walls(boundary);
    for (int x = 0; x < w; ++x) {
      const size_t pixel = size_t(y) * size_t(w) + size_t(x);
      glm::dvec3 sum(0.0);
      std::uint64_t hits = 0;
      for (std::uint64_t p = 0; p < options.paths; ++p) {
        PathRng jitter(options.seed, pixel, p, kJitterStream);
        const double sx = (2.0 * (double(x) + jitter.uniform()) / double(w) - 1.0) * tan_half;
        const double sy = (1.0 - 2.0 * (double(y) + jitter.uniform()) / double(h)) * tan_half;
        const glm::dvec3 direction = glm::normalize(forward + sx * right + sy * up);
        const auto crossing = boundary.intersect(eye, direction);
        if (!crossing) {
          sum += options.background;
          continue;
        }
        ++hits;
        glm::dvec3 normal = crossing->normal;
        double cos_i = -glm::dot(direction, normal);
        if (cos_i < 0.0) {  // grazing rounding: treat the side the ray came from as outside
          normal = -normal;
          cos_i = -cos_i;
        }
        const double reflectance = fresnel_reflectance(std::min(cos_i, 1.0), eta);
        const auto refracted = refract(direction, normal, eta);
        for (int c = 0; c < 3; ++c) {
          PathRng rng(options.seed, pixel, p, std::uint64_t(c));
          double weight = 1.0;
          if (!options.specular) {
            weight = refracted ? 1.0 - reflectance : 0.0;
          } else if (!refracted || rng.uniform() < reflectance) {
            sum[c] += 1.0;  // the mirror image of the uniform white environment
            continue;
          }
          if (!refracted) continue;
          const glm::dvec3 start = Boundary::offset_from(crossing->point, normal, *refracted);
          sum[c] +=
              trace_path(channels[size_t(c)], walls, start, *refracted, weight, walk, rng, counters)
                  .weight;
        }
      }
      image.linear[pixel] = sum / double(options.paths);
      image.coverage[pixel] = double(hits) / double(options.paths);
    }
  };

  interrupter.start("preview");
  parallel_for_in_waves(std::uint64_t(h), 16, interrupter, "cancelled while rendering the preview",
                        [&](std::uint64_t y) { render_row(int(y)); });
  interrupter.end();
  image.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return image;
}

}  // namespace unscatter
