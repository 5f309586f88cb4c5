#include "core/optimize/slab_test_bed.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <string>

#include <tbb/task_arena.h>

#include "core/common/error.h"
#include "core/common/parallel_waves.h"
#include "core/common/sample_mean.h"
#include "core/predict/slab.h"

namespace unscatter {
namespace {

// One channel of the test bed: voxels down to depth_mm (edge-padded laterally), bulk below.
class TestBedMedium {
 public:
  TestBedMedium(const SlabTestBed& bed, const AlbedoVolume& volume, int channel)
      : roi_(bed.roi),
        layers_(bed.layers),
        periodic_(bed.edges == TestBedEdges::Periodic),
        inv_pitch_(1.0 / bed.pitch_mm),
        inv_layer_(1.0 / bed.layer_mm()),
        depth_(bed.depth_mm()),
        sigma_t_(bed.sigma_t[channel]) {
    voxels_.reserve(volume.size());
    for (const glm::dvec3& albedo : volume)
      voxels_.push_back(ScatteringCoefficients::make(sigma_t_, albedo[channel], bed.g));
    if (bed.sides == TestBedSides::OneSided && depth_ < bed.thickness_mm)
      bulk_ = ScatteringCoefficients::make_with_shells(sigma_t_, bed.bulk_albedo[channel], bed.g);
  }
  double majorant() const { return sigma_t_; }
  /// The voxel variable whose albedo rules p (-1 in the bulk).
  int voxel_index(const glm::dvec3& p) const {
    if (p.z < -depth_) return -1;
    const int x = lateral(int(std::floor(p.x * inv_pitch_)));
    const int y = lateral(int(std::floor(p.y * inv_pitch_)));
    const int z = std::clamp(int(-p.z * inv_layer_), 0, layers_ - 1);
    return (z * roi_ + y) * roi_ + x;
  }
  /// The region's column of lateral voxel index i (Repeat: the nearest edge; Periodic: i mod
  /// roi).
  int lateral(int i) const {
    if (periodic_) return ((i % roi_) + roi_) % roi_;
    return std::clamp(i, 0, roi_ - 1);
  }
  const ScatteringCoefficients& coefficients(const glm::dvec3& p) const {
    const int v = voxel_index(p);
    return v < 0 ? bulk_ : voxels_[size_t(v)];
  }
  /// Big steps only in the bulk, and never into the layers: a step's collisions could not be
  /// told apart by voxel.
  double homogeneous_radius(const glm::dvec3& p) const {
    return p.z < -depth_ ? -depth_ - p.z : 0.0;
  }

 private:
  int roi_, layers_;
  bool periodic_;
  double inv_pitch_, inv_layer_, depth_, sigma_t_;
  std::vector<ScatteringCoefficients> voxels_;
  ScatteringCoefficients bulk_;
};

// Records the voxel of every real collision of one path.
struct CollisionVoxels {
  const TestBedMedium* medium;
  std::vector<int>* hits;
  void real_collision(const glm::dvec3& p, const ScatteringCoefficients&) {
    const int v = medium->voxel_index(p);
    if (v >= 0) hits->push_back(v);
  }
  void big_step(const glm::dvec3&, const ScatteringCoefficients&, std::uint64_t) {}
};

}  // namespace

void SlabTestBed::validate() const {
  auto fail = [](const std::string& what) { throw Error("slab test bed: " + what); };
  if (!(thickness_mm > 0.0) || !std::isfinite(thickness_mm))
    fail("thickness " + std::to_string(thickness_mm) + " mm must be > 0");
  if (roi < 1 || roi > 1024) fail("roi " + std::to_string(roi) + " must be in [1, 1024]");
  if (layers < 1 || layers > 1024)
    fail("layers " + std::to_string(layers) + " must be in [1, 1024]");
  if (!(pitch_mm > 0.0) || !std::isfinite(pitch_mm)) fail("pitch must be > 0 mm");
  if (sides == TestBedSides::OneSided &&
      (!(optimized_depth_mm > 0.0) || optimized_depth_mm > thickness_mm))
    fail("optimized depth " + std::to_string(optimized_depth_mm) + " mm must be in (0, " +
         std::to_string(thickness_mm) + "]");
  for (int c = 0; c < 3; ++c) {
    if (!(sigma_t[c] > 0.0) || !std::isfinite(sigma_t[c])) fail("sigma_t must be > 0 1/mm");
    if (!(bulk_albedo[c] > 0.0) || bulk_albedo[c] > 1.0) fail("bulk albedo must be in (0, 1]");
  }
  if (!(g > -1.0 && g < 1.0)) fail("g must be in (-1, 1)");
  if (!(index_of_refraction > 0.0)) fail("index of refraction must be > 0");
  if (!(white_reflectance > 0.0 && white_reflectance <= 1.0))
    fail("white reflectance must be in (0, 1]");
  const size_t pixels = size_t(roi) * size_t(roi);
  if (front_target.size() != pixels)
    fail("front target has " + std::to_string(front_target.size()) + " pixels, not " +
         std::to_string(pixels));
  if (sides == TestBedSides::TwoSided && back_target.size() != pixels)
    fail("back target has " + std::to_string(back_target.size()) + " pixels, not " +
         std::to_string(pixels));
}

double SlabTestBed::depth_mm() const {
  return sides == TestBedSides::TwoSided ? thickness_mm : optimized_depth_mm;
}

std::vector<glm::dvec3> SlabTestBed::targets() const {
  std::vector<glm::dvec3> all = front_target;
  if (sides == TestBedSides::TwoSided)
    all.insert(all.end(), back_target.begin(), back_target.end());
  return all;
}

TestBedPrediction predict_test_bed(const SlabTestBed& bed, const AlbedoVolume& volume,
                                   const TestBedOptions& options, Interrupter& interrupter) {
  const auto started = std::chrono::steady_clock::now();
  bed.validate();
  if (volume.size() != size_t(bed.voxels()))
    throw Error("slab test bed: the volume has " + std::to_string(volume.size()) +
                " voxels, the bed " + std::to_string(bed.voxels()));
  for (size_t v = 0; v < volume.size(); ++v)
    for (int c = 0; c < 3; ++c)
      if (!(volume[v][c] >= 0.0 && volume[v][c] <= 1.0))
        throw Error("slab test bed: voxel " + std::to_string(v) + " has albedo " +
                    std::to_string(volume[v][c]) + " outside [0, 1]");
  if (options.spp < 2) throw Error("slab test bed: spp must be >= 2");
  if (options.threads < 0) throw Error("thread count must be >= 0");
  if (!(options.roulette_weight >= 0.0 && options.roulette_weight <= 1.0))
    throw Error("slab test bed: roulette weight must be in [0, 1]");

  const std::array<TestBedMedium, 3> media = {
      TestBedMedium(bed, volume, 0), TestBedMedium(bed, volume, 1), TestBedMedium(bed, volume, 2)};
  std::array<std::vector<double>, 3> inverse_albedo;
  for (int c = 0; c < 3; ++c)
    for (const glm::dvec3& a : volume)
      inverse_albedo[size_t(c)].push_back(a[c] > 0.0 ? 1.0 / a[c] : 0.0);
  const SlabBoundary boundary(bed.thickness_mm);
  WalkSettings walk;
  walk.eta_inside = bed.index_of_refraction;
  walk.reuse_clearance = true;
  walk.roulette_weight = options.roulette_weight;

  const int sensors = bed.sensors();
  const int pixels = bed.roi * bed.roi;
  const size_t voxels = size_t(bed.voxels());
  TestBedPrediction result;
  result.appearance.assign(size_t(sensors), glm::dvec3(0.0));
  result.appearance_stderr.assign(size_t(sensors), glm::dvec3(0.0));
  if (options.gradient)
    for (auto& j : result.jacobian) j.assign(size_t(sensors) * voxels, 0.0);
  const std::uint64_t items = std::uint64_t(sensors) * 3;
  std::vector<TransportCounters> item_counters(items);
  const double scale = 1.0 / (double(options.spp) * bed.white_reflectance);

  // Work item (channel, sensor): its paths, its slot of the results, its row of the Jacobian.
  auto run_item = [&](std::uint64_t item) {
    const int c = int(item % 3);
    const int s = int(item / 3);
    const bool back = s >= pixels;
    const int pixel = s % pixels;
    const TestBedMedium& medium = media[size_t(c)];
    const glm::dvec3 normal{0.0, 0.0, back ? -1.0 : 1.0};
    const double z = back ? -bed.thickness_mm : 0.0;
    double* row = options.gradient ? &result.jacobian[size_t(c)][size_t(s) * voxels] : nullptr;
    const std::vector<double>& inverse = inverse_albedo[size_t(c)];
    TransportCounters& counters = item_counters[item];
    std::vector<int> hits;
    double sum = 0.0, sum2 = 0.0;
    for (std::uint64_t p = 0; p < options.spp; ++p) {
      PathRng rng(options.seed, std::uint64_t(s), p, std::uint64_t(c));
      // Anywhere on the pixel: the sensor sees its whole footprint.
      const double x = (pixel % bed.roi + rng.uniform()) * bed.pitch_mm;
      const double y = (pixel / bed.roi + rng.uniform()) * bed.pitch_mm;
      const glm::dvec3 start{x, y, z};
      double w = 0.0;
      if (row) {
        hits.clear();
        w = trace_sensor_path(medium, boundary, start, normal, walk, rng, counters,
                              CollisionVoxels{&medium, &hits})
                .weight;
        if (w > 0.0)
          for (const int v : hits) row[v] += w * inverse[size_t(v)];
      } else {
        w = trace_sensor_path(medium, boundary, start, normal, walk, rng, counters).weight;
      }
      sum += w;
      sum2 += w * w;
    }
    const SampleMean m = sample_mean(sum, sum2, double(options.spp));
    result.appearance[size_t(s)][c] = m.mean / bed.white_reflectance;
    result.appearance_stderr[size_t(s)][c] = m.standard_error / bed.white_reflectance;
    if (row)
      for (size_t v = 0; v < voxels; ++v) row[v] *= scale;
  };

  parallel_stage_in_waves(items, options.threads, interrupter, "test bed",
                          "test bed prediction cancelled", run_item);
  for (const TransportCounters& counters : item_counters) result.counters += counters;
  result.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return result;
}

}  // namespace unscatter
