#include "core/predict/slab.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <string>

#include <tbb/task_arena.h>

#include "core/common/error.h"
#include "core/common/parallel_waves.h"
#include "core/common/sample_mean.h"

namespace unscatter {
namespace {

// Paths per block: the unit of work and of the fixed-order reduction. A constant of the
// algorithm (never derived from the thread count), so the sums are the same bytes for any
// number of threads. 512 paths of a white slab take a few ms: small enough for a responsive
// cancel, large enough that scheduling costs nothing.
constexpr std::uint64_t kBlockPaths = 512;

// Per-channel sums of one block, in path order.
struct BlockSums {
  double top = 0.0, top2 = 0.0;        // contributions leaving through the top face
  double bottom = 0.0, bottom2 = 0.0;  // ... through the bottom face
  double all2 = 0.0;                   // (top + bottom)^2 per path (a path leaves once)
  TransportCounters counters;
};

double value_for(const std::vector<double>& values, int channel, const char* what, size_t layer) {
  if (values.empty()) throw Error("slab layer " + std::to_string(layer + 1) + " has no " + what);
  return values.size() == 1 ? values[0] : values[size_t(channel)];
}

// Walks the paths [begin, end) of one channel.
template <class Medium>
BlockSums run_block(const Medium& medium, const SlabBoundary& boundary, const WalkSettings& walk,
                    std::uint64_t seed, int channel, std::uint64_t begin, std::uint64_t end) {
  BlockSums sums;
  const glm::dvec3 start{0.0, 0.0, 0.0};
  const glm::dvec3 normal{0.0, 0.0, 1.0};
  for (std::uint64_t path = begin; path < end; ++path) {
    // Sample index 0: the slab has one sensor; the channel is the stream.
    PathRng rng(seed, 0, path, std::uint64_t(channel));
    const PathExit exit =
        trace_sensor_path(medium, boundary, start, normal, walk, rng, sums.counters);
    const double w = exit.weight;
    if (exit.face == kTopFace) {
      sums.top += w;
      sums.top2 += w * w;
    } else if (exit.face == kBottomFace) {
      sums.bottom += w;
      sums.bottom2 += w * w;
    }
    sums.all2 += w * w;
  }
  return sums;
}

}  // namespace

int SlabSpec::channels() const {
  if (layers.empty()) throw Error("a slab needs at least one layer");
  if (!(index_of_refraction > 0.0) || !std::isfinite(index_of_refraction))
    throw Error("slab index of refraction " + std::to_string(index_of_refraction) + " must be > 0");
  if (!(coat_top_mm >= 0.0) || !(coat_bottom_mm >= 0.0) || !std::isfinite(coat_top_mm) ||
      !std::isfinite(coat_bottom_mm))
    throw Error("slab clear coat thickness must be finite and >= 0 mm");
  if (!(coat_sigma_a >= 0.0) || !std::isfinite(coat_sigma_a))
    throw Error("clear coat absorption must be finite and >= 0 1/mm");
  size_t channels = 1;
  for (const SlabLayer& layer : layers)
    for (const auto* list : {&layer.albedo, &layer.sigma_t, &layer.g})
      channels = std::max(channels, list->size());
  for (size_t i = 0; i < layers.size(); ++i) {
    const SlabLayer& layer = layers[i];
    const std::string name = "slab layer " + std::to_string(i + 1);
    for (const auto& [list, what] :
         {std::pair{&layer.albedo, "albedo"}, std::pair{&layer.sigma_t, "sigma_t"},
          std::pair{&layer.g, "g"}}) {
      if (list->empty()) throw Error(name + " has no " + what);
      if (list->size() != 1 && list->size() != channels)
        throw Error(name + " gives " + std::to_string(list->size()) + " values of " + what +
                    " where the slab has " + std::to_string(channels) + " channels");
    }
    if (!(layer.thickness_mm > 0.0) || !std::isfinite(layer.thickness_mm))
      throw Error(name + " thickness " + std::to_string(layer.thickness_mm) +
                  " mm must be finite and > 0");
  }
  return int(channels);
}

double SlabSpec::thickness_mm() const {
  double total = coat_top_mm + coat_bottom_mm;
  for (const SlabLayer& layer : layers) total += layer.thickness_mm;
  return total;
}

SlabSpec homogeneous_slab(std::vector<double> albedo, std::vector<double> sigma_t,
                          double thickness_mm, std::vector<double> g, SlabLight light) {
  SlabSpec spec;
  spec.layers.push_back({std::move(albedo), std::move(sigma_t), std::move(g), thickness_mm});
  spec.light = light;
  return spec;
}

LayeredMedium::LayeredMedium(std::vector<ScatteringCoefficients> layers,
                             const std::vector<double>& thickness)
    : layers_(std::move(layers)) {
  if (layers_.empty() || layers_.size() != thickness.size())
    throw Error("a layered medium needs one thickness per layer, and at least one layer");
  double z = 0.0;
  for (size_t i = 0; i < layers_.size(); ++i) {
    z -= thickness[i];
    bottom_z_.push_back(z);
    majorant_ = std::max(majorant_, layers_[i].sigma_t);
  }
}

SlabResult predict_slab(const SlabSpec& spec, const SlabOptions& options,
                        Interrupter& interrupter) {
  const auto started = std::chrono::steady_clock::now();
  const int channels = spec.channels();
  if (options.spp < 2) throw Error("a slab prediction needs spp >= 2 (for its standard error)");
  if (options.threads < 0) throw Error("thread count must be >= 0");

  // The media of each channel, coats included as layers of clear (no scattering).
  const size_t channel_count = static_cast<size_t>(channels);
  std::vector<std::vector<ScatteringCoefficients>> channel_layers(channel_count);
  std::vector<double> thickness;
  const ScatteringCoefficients coat = ScatteringCoefficients::make(spec.coat_sigma_a, 0.0, 0.0);
  if (spec.coat_top_mm > 0.0) {
    for (auto& layers : channel_layers) layers.push_back(coat);
    thickness.push_back(spec.coat_top_mm);
  }
  for (size_t i = 0; i < spec.layers.size(); ++i) {
    const SlabLayer& layer = spec.layers[i];
    for (int c = 0; c < channels; ++c) {
      const std::string name = "slab layer " + std::to_string(i + 1) + ": ";
      try {
        const double sigma_t = value_for(layer.sigma_t, c, "sigma_t", i);
        const double albedo = value_for(layer.albedo, c, "albedo", i);
        const double g = value_for(layer.g, c, "g", i);
        channel_layers[size_t(c)].push_back(
            options.shell_tracing ? ScatteringCoefficients::make_with_shells(sigma_t, albedo, g)
                                  : ScatteringCoefficients::make(sigma_t, albedo, g));
      } catch (const Error& e) {
        throw Error(name + e.what());
      }
    }
    thickness.push_back(layer.thickness_mm);
  }
  if (spec.coat_bottom_mm > 0.0) {
    for (auto& layers : channel_layers) layers.push_back(coat);
    thickness.push_back(spec.coat_bottom_mm);
  }
  const bool homogeneous = thickness.size() == 1;
  std::vector<std::optional<HomogeneousMedium>> homogeneous_media(channel_count);
  std::vector<std::optional<LayeredMedium>> layered_media(channel_count);
  for (int c = 0; c < channels; ++c) {
    if (homogeneous)
      homogeneous_media[size_t(c)].emplace(channel_layers[size_t(c)][0]);
    else
      layered_media[size_t(c)].emplace(channel_layers[size_t(c)], thickness);
  }
  const SlabBoundary boundary(spec.thickness_mm());
  WalkSettings walk = options.walk;
  walk.eta_inside = spec.index_of_refraction;

  // Work items: (channel, block) in a fixed order; each writes only its own slot.
  const std::uint64_t blocks_per_channel = (options.spp + kBlockPaths - 1) / kBlockPaths;
  const std::uint64_t blocks = blocks_per_channel * std::uint64_t(channels);
  std::vector<BlockSums> block_sums(blocks);
  auto run_item = [&](std::uint64_t item) {
    const int c = int(item / blocks_per_channel);
    const std::uint64_t begin = (item % blocks_per_channel) * kBlockPaths;
    const std::uint64_t end = std::min(options.spp, begin + kBlockPaths);
    block_sums[item] =
        homogeneous
            ? run_block(*homogeneous_media[size_t(c)], boundary, walk, options.seed, c, begin, end)
            : run_block(*layered_media[size_t(c)], boundary, walk, options.seed, c, begin, end);
  };

  // Waves of blocks between which the calling thread reports progress and may cancel (the
  // interrupter is only ever called from this thread).
  parallel_stage_in_waves(blocks, options.threads, interrupter, "slab", "slab prediction cancelled",
                          run_item);

  // Fixed-order reduction.
  SlabResult result;
  result.spp = options.spp;
  const double n = double(options.spp);
  for (int c = 0; c < channels; ++c) {
    BlockSums total;
    for (std::uint64_t b = 0; b < blocks_per_channel; ++b) {
      const BlockSums& s = block_sums[std::uint64_t(c) * blocks_per_channel + b];
      total.top += s.top;
      total.top2 += s.top2;
      total.bottom += s.bottom;
      total.bottom2 += s.bottom2;
      total.all2 += s.all2;
      result.counters += s.counters;
    }
    const auto [top, top_se] = sample_mean(total.top, total.top2, n);
    const auto [bottom, bottom_se] = sample_mean(total.bottom, total.bottom2, n);
    const auto [all, all_se] = sample_mean(total.top + total.bottom, total.all2, n);
    result.reflectance_top.push_back(top);
    result.reflectance_top_stderr.push_back(top_se);
    result.reflectance_all.push_back(all);
    result.reflectance_all_stderr.push_back(all_se);
    result.transmittance.push_back(bottom);
    result.transmittance_stderr.push_back(bottom_se);
  }
  result.reflectance =
      spec.light == SlabLight::All ? result.reflectance_all : result.reflectance_top;
  result.reflectance_stderr =
      spec.light == SlabLight::All ? result.reflectance_all_stderr : result.reflectance_top_stderr;
  result.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return result;
}

}  // namespace unscatter
