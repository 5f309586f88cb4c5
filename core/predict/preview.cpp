#include "core/predict/preview.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>

#include <glm/geometric.hpp>

#include "core/color/color.h"
#include "core/common/error.h"
#include "core/job/job.h"
#include "core/predict/fresnel.h"
#include "core/predict/rng.h"
#include "core/predict/transport.h"

namespace unscatter {
namespace {

// One colour channel of the material grid as the walk sees it (the pattern of
// surface_prediction.cpp): a coefficient table per label. Big steps (shell tracing) only when
// the grid can say how far its material around a point extends (homogeneous_radius_mm); a
// template so that this compiles against a grid with or without it.
template <class Grid>
class PreviewChannelMedium {
 public:
  static constexpr bool kHasRadius = requires(const Grid& g, const glm::dvec3& p) {
    g.homogeneous_radius_mm(p);
  };

  PreviewChannelMedium(const Grid& grid, int channel, bool shells) : grid_(grid) {
    for (int label = 0; label < 256; ++label) {
      const LabelOptics& o = grid.optics(uint8_t(label));
      const bool present = grid.label_counts()[size_t(label)] > 0;
      table_[size_t(label)] =
          kHasRadius && shells && present
              ? ScatteringCoefficients::make_with_shells(o.sigma_t[channel], o.albedo[channel],
                                                         o.g[channel])
              : ScatteringCoefficients::make(o.sigma_t[channel], o.albedo[channel], o.g[channel]);
    }
    majorant_ = grid.majorant()[channel];
  }
  double majorant() const { return majorant_; }
  const ScatteringCoefficients& coefficients(const glm::dvec3& p) const {
    return table_[grid_.label_at(p)];
  }
  double homogeneous_radius(const glm::dvec3& p) const requires kHasRadius {
    return grid_.homogeneous_radius_mm(p);
  }

 private:
  const Grid& grid_;
  std::array<ScatteringCoefficients, 256> table_;
  double majorant_ = 0.0;
};

// The coat's outer surface as the walk sees it; a crossing at the origin itself is skipped.
class PreviewBoundary {
 public:
  explicit PreviewBoundary(const Boundary& boundary) : boundary_(boundary) {}
  BoundaryHit intersect(const glm::dvec3& p, const glm::dvec3& d) const {
    BoundaryHit hit;
    if (const auto crossing = boundary_.intersect(p, d, std::numeric_limits<double>::infinity(),
                                                  Boundary::kEpsilonMm)) {
      hit.distance = crossing->distance;
      hit.normal = crossing->normal;
      hit.face = 0;
    }
    return hit;
  }
  double clearance(const glm::dvec3& p) const { return boundary_.clearance(p); }

 private:
  const Boundary& boundary_;
};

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

PreviewImage render_preview(const PreparedJob& job, const MaterialGrid& medium,
                            const Boundary& boundary, const PrinterProfile& profile,
                            const PreviewOptions& options, Interrupter& interrupter) {
  const auto started = std::chrono::steady_clock::now();
  if (options.width < 1 || options.width > 16384)
    throw Error("preview width must be 1 to 16384 pixels");
  if (options.paths < 1) throw Error("preview needs at least 1 path per pixel");
  if (!(options.field_of_view_deg > 0.0 && options.field_of_view_deg < 170.0))
    throw Error("preview field of view must be in (0, 170) degrees");
  if (!(options.distance_factor > 0.0)) throw Error("preview distance factor must be positive");

  // Camera: looks at the object's box centre from the asked direction, far enough that the
  // boundary's bounding sphere fits the field of view.
  const Bounds object = scene_bounds(job.scene);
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
  const glm::dvec3 eye = target + distance * towards_camera;
  const glm::dvec3 forward = -towards_camera;
  glm::dvec3 right = glm::cross(forward, glm::dvec3(0.0, 0.0, 1.0));
  if (glm::length(right) < 1e-9) right = glm::dvec3(1.0, 0.0, 0.0);  // looking straight down/up
  right = glm::normalize(right);
  const glm::dvec3 up = glm::cross(right, forward);
  const double tan_half = std::tan(half_fov);

  const std::array<PreviewChannelMedium<MaterialGrid>, 3> channels = {
      PreviewChannelMedium<MaterialGrid>(medium, 0, options.shell_tracing),
      PreviewChannelMedium<MaterialGrid>(medium, 1, options.shell_tracing),
      PreviewChannelMedium<MaterialGrid>(medium, 2, options.shell_tracing)};
  const PreviewBoundary walls(boundary);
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

  // Waves of rows between which this thread reports progress and may cancel.
  interrupter.start("preview");
  const int wave = 16;
  for (int first = 0; first < h; first += wave) {
    const int last = std::min(h, first + wave);
    tbb::parallel_for(tbb::blocked_range<int>(first, last, 1),
                      [&](const tbb::blocked_range<int>& range) {
                        for (int y = range.begin(); y != range.end(); ++y) render_row(y);
                      });
    if (interrupter.wasInterrupted(int(100 * last / h)))
      throw CancelledError("cancelled while rendering the preview");
  }
  interrupter.end();
  image.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return image;
}

}  // namespace unscatter
