#include "core/optimize/test_bed_heuristic.h"

#include <chrono>
#include <cmath>

#include "core/common/error.h"
#include "core/refine/initialize.h"

namespace unscatter {
namespace {

// The iso-layer of depth layer z: its distance in layers from the nearer target face.
int iso_layer(const SlabTestBed& bed, int z) {
  return bed.sides == TestBedSides::TwoSided ? std::min(z, bed.layers - 1 - z) : z;
}

}  // namespace

Correspondences test_bed_correspondences(const SlabTestBed& bed) {
  bed.validate();
  Correspondences k;
  k.layer_mm = bed.layer_mm();
  const int pixels = bed.roi * bed.roi;
  const int iso_layers = iso_layer(bed, bed.layers / 2) + 1;
  const int deepest = bed.sides == TestBedSides::TwoSided ? iso_layers : bed.layers;
  for (int layer = 0; layer < deepest; ++layer) {
    k.layer_begin.push_back(k.voxel.size());
    for (int z = 0; z < bed.layers; ++z) {
      if (iso_layer(bed, z) != layer) continue;
      for (int y = 0; y < bed.roi; ++y)
        for (int x = 0; x < bed.roi; ++x) {
          k.voxel.emplace_back(x, y, z);
          const int pixel = y * bed.roi + x;
          k.nearest.push_back(bed.back_half(z) ? pixels + pixel : pixel);
          k.depth_mm.push_back(float((layer + 0.5) * k.layer_mm));
        }
    }
  }
  k.layer_begin.push_back(k.voxel.size());
  return k;
}

PlanarColumns test_bed_planar_columns(const SlabTestBed& bed, const Correspondences& k) {
  // Correspondence index of every voxel.
  std::vector<size_t> index(size_t(bed.voxels()));
  for (size_t i = 0; i < k.size(); ++i)
    index[size_t(bed.voxel(k.voxel[i].x(), k.voxel[i].y(), k.voxel[i].z()))] = i;
  PlanarColumns columns;
  columns.begin.push_back(0);
  const int pixels = bed.roi * bed.roi;
  for (int s = 0; s < bed.sensors(); ++s) {
    const bool back = s >= pixels;
    const int x = (s % pixels) % bed.roi, y = (s % pixels) / bed.roi;
    for (int step = 0; step < bed.layers; ++step) {
      const int z = back ? bed.layers - 1 - step : step;
      if (bed.sides == TestBedSides::TwoSided && bed.back_half(z) != back) break;
      columns.voxel.push_back(index[size_t(bed.voxel(x, y, z))]);
    }
    columns.begin.push_back(columns.voxel.size());
  }
  return columns;
}

HeuristicResult run_test_bed_heuristic(const SlabTestBed& bed, const ReflectanceCurve& curve,
                                       const HeuristicOptions& options, Interrupter& interrupter) {
  const auto started = std::chrono::steady_clock::now();
  if (options.iterations < 0) throw Error("heuristic: iterations must be >= 0");
  const Correspondences k = test_bed_correspondences(bed);
  const PlanarColumns columns = test_bed_planar_columns(bed, k);
  const std::vector<glm::dvec3> targets = bed.targets();
  std::vector<glm::vec3> float_targets(targets.begin(), targets.end());
  // The extrusion reaches at least the first layer (the surface voxel, as on a print).
  SolutionValues values = initialize_solution(
      k, float_targets, std::max(options.shell_depth_mm, 0.5 * k.layer_mm + 1e-9));
  TestBedOptions prediction = options.prediction;
  prediction.gradient = false;

  HeuristicResult result;
  double best = std::numeric_limits<double>::infinity();
  for (int iteration = 0;; ++iteration) {
    AlbedoVolume volume(size_t(bed.voxels()));
    for (size_t i = 0; i < k.size(); ++i)
      volume[size_t(bed.voxel(k.voxel[i].x(), k.voxel[i].y(), k.voxel[i].z()))] =
          albedo_for_appearance(curve, bed.white_reflectance, glm::dvec3(values[i]));
    const TestBedPrediction p = predict_test_bed(bed, volume, prediction, interrupter);
    const double rms = volume_rms(bed, p.appearance, options.metric);
    result.rms_per_iteration.push_back(rms);
    if (rms < best) {
      best = rms;
      result.volume = volume;
      result.best_iteration = iteration;
    }
    if (iteration == options.iterations) break;
    std::vector<glm::dvec3> residual(targets.size());
    for (size_t s = 0; s < targets.size(); ++s) residual[s] = targets[s] - p.appearance[s];
    if (options.update == HeuristicUpdate::Algorithm1)
      refine_solution(k, residual, options.parameters, values);
    else
      refine_planar(columns, residual, options.parameters, values);
  }
  TestBedOptions final_options = prediction;
  final_options.seed = options.final_seed;
  if (options.final_spp > 0) final_options.spp = options.final_spp;
  result.prediction = predict_test_bed(bed, result.volume, final_options, interrupter);
  result.rms = volume_rms(bed, result.prediction.appearance, options.metric);
  result.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return result;
}

}  // namespace unscatter
