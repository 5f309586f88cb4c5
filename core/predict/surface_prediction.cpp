#include "core/predict/surface_prediction.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <array>
#include <chrono>
#include <cmath>

#include "core/common/error.h"

namespace unscatter {
namespace {

// One colour channel of the material grid as the walk sees it: a coefficient table per label.
// With `shells`, the labels present carry shell tables too (fetched here, before any parallel
// work) and big steps follow the grid's homogeneous_radius_mm. coefficients() hands out the
// entry with tables only where the ball around p is wide enough for a step: the optics are the
// same either way, but the walk then asks the boundary's clearance (near the surface a distance
// field sample, the dearest part of a collision) only where a step can follow.
class GridChannelMedium {
 public:
  GridChannelMedium(const MaterialGrid& grid, int channel, bool shells) : grid_(grid) {
    for (int label = 0; label < 256; ++label) {
      const LabelOptics& o = grid.optics(uint8_t(label));
      const double sigma_t = o.sigma_t[channel], albedo = o.albedo[channel], g = o.g[channel];
      plain_[size_t(label)] = ScatteringCoefficients::make(sigma_t, albedo, g);
      const bool present = grid.label_counts()[size_t(label)] > 0;
      shells_[size_t(label)] = shells && present
                                   ? ScatteringCoefficients::make_with_shells(sigma_t, albedo, g)
                                   : plain_[size_t(label)];
    }
    majorant_ = grid.majorant()[channel];
  }
  double majorant() const { return majorant_; }
  const ScatteringCoefficients& coefficients(const glm::dvec3& p) const {
    const uint8_t label = grid_.label_at(p);
    const ScatteringCoefficients& c = shells_[label];
    if (c.shells == nullptr || !(grid_.homogeneous_radius_mm(p) * c.sigma_t >= kShellMinRadius))
      return plain_[label];
    return c;
  }
  double homogeneous_radius(const glm::dvec3& p) const { return grid_.homogeneous_radius_mm(p); }

 private:
  const MaterialGrid& grid_;
  std::array<ScatteringCoefficients, 256> plain_, shells_;
  double majorant_ = 0.0;
};

// The coat's outer surface as the walk sees it. A crossing at the origin itself is skipped
// (tnear), since the walk restarts on the boundary after an internal reflection.
class PrintBoundary {
 public:
  explicit PrintBoundary(const Boundary& boundary) : boundary_(boundary) {}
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

// Samples per work item: enough paths that scheduling costs nothing, few enough to cancel fast.
constexpr size_t kBlockSamples = 16;

}  // namespace

SurfacePrediction predict_surface_samples(const SolutionGrid& grid, const MaterialGrid& medium,
                                          const Boundary& boundary, const PrinterProfile& profile,
                                          const SurfacePredictionOptions& options,
                                          Interrupter& interrupter) {
  const auto started = std::chrono::steady_clock::now();
  if (options.spp < 2) throw Error("prediction needs at least 2 paths per sample (--spp)");
  const std::array<GridChannelMedium, 3> channels = {
      GridChannelMedium(medium, 0, options.shell_tracing),
      GridChannelMedium(medium, 1, options.shell_tracing),
      GridChannelMedium(medium, 2, options.shell_tracing)};
  const PrintBoundary walls(boundary);
  WalkSettings walk;
  walk.eta_inside = profile.index_of_refraction;

  const size_t n = grid.samples.size();
  SurfacePrediction result;
  result.mean.assign(n, glm::dvec3(0.0));
  result.stderr_of_mean.assign(n, glm::dvec3(0.0));
  const size_t blocks = (n + kBlockSamples - 1) / kBlockSamples;
  std::vector<TransportCounters> block_counters(blocks);

  auto run_block = [&](size_t b) {
    TransportCounters& counters = block_counters[b];
    for (size_t s = b * kBlockSamples; s < std::min(n, (b + 1) * kBlockSamples); ++s) {
      const SurfaceSample& sample = grid.samples[s];
      const SensorStart start = boundary.sensor_start(sample);
      for (int c = 0; c < 3; ++c) {
        double sum = 0.0, sum2 = 0.0;
        for (std::uint64_t p = 0; p < options.spp; ++p) {
          PathRng rng(options.seed, s, p, std::uint64_t(c));
          const double w = trace_sensor_path(channels[size_t(c)], walls, start.point,
                                             glm::dvec3(sample.normal), walk, rng, counters)
                               .weight;
          sum += w;
          sum2 += w * w;
        }
        const double count = double(options.spp);
        const double mean = sum / count;
        const double variance = std::max(0.0, (sum2 - sum * mean) / (count - 1.0));
        result.mean[s][c] = mean;
        result.stderr_of_mean[s][c] = std::sqrt(variance / count);
      }
    }
  };

  // Waves of blocks between which this thread reports progress and may cancel.
  interrupter.start("predict");
  const size_t wave = 64;
  for (size_t first = 0; first < blocks; first += wave) {
    const size_t last = std::min(blocks, first + wave);
    tbb::parallel_for(tbb::blocked_range<size_t>(first, last, 1),
                      [&](const tbb::blocked_range<size_t>& range) {
                        for (size_t b = range.begin(); b != range.end(); ++b) run_block(b);
                      });
    if (interrupter.wasInterrupted(int(100 * last / blocks)))
      throw CancelledError("cancelled while predicting");
  }
  interrupter.end();
  for (const TransportCounters& c : block_counters) result.counters += c;
  result.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return result;
}

}  // namespace unscatter
