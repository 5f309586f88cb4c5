#include "core/predict/surface_prediction.h"

#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <type_traits>

#include "core/common/error.h"
#include "core/common/parallel_waves.h"
#include "core/common/sample_mean.h"
#include "core/predict/print_walk.h"

namespace unscatter {
namespace {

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
  const WalkSettings walk = prediction_walk_settings(profile, options.fast_walk);

  const size_t n = grid.samples.size();
  SurfacePrediction result;
  result.mean.assign(n, glm::dvec3(0.0));
  result.stderr_of_mean.assign(n, glm::dvec3(0.0));
  const size_t blocks = (n + kBlockSamples - 1) / kBlockSamples;
  std::vector<TransportCounters> block_counters(blocks);

  auto run_block = [&](size_t b) {
    TransportCounters& counters = block_counters[b];
    const PrintBoundary walls(boundary);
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
        const SampleMean m = sample_mean(sum, sum2, double(options.spp));
        result.mean[s][c] = m.mean;
        result.stderr_of_mean[s][c] = m.standard_error;
      }
    }
  };

  SampleRanks& ranks = sample_ranks();
  std::vector<size_t> own_blocks;
  for (size_t b = 0; b < blocks; ++b)
    if (rank_walks_block(b, ranks.rank(), ranks.size())) own_blocks.push_back(b);
  interrupter.start("predict");
  const auto walking = std::chrono::steady_clock::now();
  parallel_for_in_waves(own_blocks.size(), 64, interrupter, "cancelled while predicting",
                        [&](std::uint64_t i) { run_block(own_blocks[size_t(i)]); });
  const double busy =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - walking).count();
  interrupter.end();
  for (const TransportCounters& c : block_counters) result.counters += c;
  if (ranks.size() > 1) {
    static_assert(sizeof(glm::dvec3) == 3 * sizeof(double), "dvec3 must be three doubles");
    if (n > 0) {
      ranks.sum_all(&result.mean[0].x, 3 * n);
      ranks.sum_all(&result.stderr_of_mean[0].x, 3 * n);
    }
    // The counters are a plain struct of 64-bit counts: summed as such.
    static_assert(sizeof(TransportCounters) % sizeof(std::uint64_t) == 0 &&
                      std::is_trivially_copyable<TransportCounters>::value,
                  "TransportCounters must hold 64-bit counts only");
    std::array<std::uint64_t, sizeof(TransportCounters) / sizeof(std::uint64_t)> counts;
    std::memcpy(counts.data(), &result.counters, sizeof(TransportCounters));
    ranks.sum_all(counts.data(), counts.size());
    std::memcpy(static_cast<void*>(&result.counters), counts.data(), sizeof(TransportCounters));
  }
  result.rank_busy_seconds = ranks.gather_all(busy);
  result.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return result;
}

}  // namespace unscatter
