#include "core/optimize/volume_optimizer.h"

#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "core/common/error.h"
#include "core/optimize/test_bed_heuristic.h"
#include "core/profile/printer_profile.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {

ReflectanceCurve reference_curve() {
  return ReflectanceCurve::from_table(testing::shipped_profile("j750").reflectance_curve);
}

// Strong texture gradients: 4-voxel stripes of a dark blue and a light yellow, under a ramp.
std::vector<glm::dvec3> striped_target(int roi) {
  std::vector<glm::dvec3> target;
  for (int y = 0; y < roi; ++y)
    for (int x = 0; x < roi; ++x) {
      const double ramp = double(y) / double(roi - 1);
      target.push_back((x / 4) % 2 == 0 ? glm::dvec3(0.05, 0.08, 0.3 + 0.2 * ramp)
                                        : glm::dvec3(0.8, 0.7 - 0.3 * ramp, 0.15));
    }
  return target;
}

SlabTestBed reduced_one_sided_bed() {
  SlabTestBed bed;
  bed.roi = 8;
  bed.layers = 8;
  bed.thickness_mm = 3.0;
  bed.optimized_depth_mm = 8 * bed.pitch_mm;
  bed.front_target = striped_target(bed.roi);
  return bed;
}

TEST(VolumeOptimizer, BeatsTheHeuristicAndKeepsAbsorbersNearTheSurface) {
  // Paper §3.1 finding 2 and §3.2: on a one-sided slab the optimizer's error is below Elek et
  // al.'s heuristic (0.120 against 0.152 in the paper), and its absorbers sit near the surface.
  const SlabTestBed bed = reduced_one_sided_bed();
  const ReflectanceCurve curve = reference_curve();
  VolumeOptimizerOptions options;
  options.prediction.spp = 256;
  options.final_spp = 1024;
  options.max_iterations = 15;
  const VolumeOptimization optimum = optimize_volume(
      bed, initial_volume(bed, VolumeStart::ExtrudedTarget, curve), options,
      [](const VolumeIteration& it, const AlbedoVolume&, const TestBedPrediction&) {
        std::printf("iteration %d: rms %.4f mu %.3g rejected %d free %d %.2f s\n", it.iteration,
                    it.rms, it.damping, it.rejected, it.free_variables, it.seconds);
      });
  HeuristicOptions heuristic;
  heuristic.prediction.spp = 256;
  heuristic.final_spp = 1024;
  heuristic.iterations = 15;
  const HeuristicResult elek = run_test_bed_heuristic(bed, curve, heuristic);
  std::printf("optimizer %.4f (start %.4f), heuristic %.4f (best iteration %d)\n", optimum.rms,
              optimum.start_rms, elek.rms, elek.best_iteration);
  EXPECT_LT(optimum.rms, elek.rms);
  EXPECT_LT(optimum.rms, 0.8 * optimum.start_rms);
  const std::vector<double> absorption = absorption_by_layer(bed, optimum.volume);
  for (double a : absorption) std::printf("%.3f ", a);
  std::printf("\n");
  // The front quarter of the layers holds more absorption than the back quarter.
  EXPECT_GT(absorption[0] + absorption[1], 2.0 * (absorption[6] + absorption[7]));
}

}  // namespace
}  // namespace unscatter
