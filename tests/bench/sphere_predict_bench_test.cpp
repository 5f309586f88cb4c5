// Benchmark (disabled in the suite): predict every surface sample of a 2 cm sphere, white with
// a 0.3 mm coloured shell, with the reference profile. Run as
//   UNSCATTER_BENCH_SPP=64 build/tests/sphere_predict_bench_test --gtest_also_run_disabled_tests
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>

#include "core/job/job.h"
#include "core/predict/surface_prediction.h"
#include "formats/profile_json.h"
#include "tests/test_meshes.h"

namespace unscatter {
namespace {

TEST(SpherePredictBench, DISABLED_TwoCentimetreSphere) {
  const PrinterProfile profile =
      load_profile(find_profile("j750", default_profile_dirs()), default_profile_dirs());
  Scene sphere = testing::make_icosphere(10.0, {0, 0, 0}, 6);
  // A texture of colour bands (vertex colours) so the shell holds every mixing material.
  for (const glm::vec3& p : sphere.positions) {
    const int band = int(std::floor((p.z + 10.0f) / 2.5f)) % 4;
    const glm::vec3 colours[4] = {
        {0.8f, 0.1f, 0.1f}, {0.1f, 0.5f, 0.8f}, {0.9f, 0.8f, 0.1f}, {0.05f, 0.05f, 0.05f}};
    sphere.colors.push_back(colours[band]);
  }
  Diagnostics diagnostics;
  JobSettings settings;
  settings.direct_shell_mm = 0.3;
  const PreparedJob job =
      prepare_job(std::move(sphere), profile, settings, null_interrupter(), diagnostics);
  const MaterialGrid medium = build_material_grid(job, profile);
  const Boundary boundary = build_boundary(job, profile);
  const char* env = std::getenv("UNSCATTER_BENCH_SPP");
  SurfacePredictionOptions options;
  options.spp = env ? std::strtoull(env, nullptr, 10) : 64;
  const SurfacePrediction p = predict_surface_samples(job.grid, medium, boundary, profile, options);
  const double paths = double(p.counters.paths);
  std::printf(
      "2 cm sphere: %zu surface samples, %llu spp: %.1f s; %.3g paths/s, %.3g real + %.3g null "
      "collisions/s, %.1f collisions/path, %llu big steps\n",
      job.grid.samples.size(), (unsigned long long)options.spp, p.seconds, paths / p.seconds,
      double(p.counters.real_collisions) / p.seconds,
      double(p.counters.null_collisions) / p.seconds, double(p.counters.collisions()) / paths,
      (unsigned long long)p.counters.shell_steps);
}

}  // namespace
}  // namespace unscatter
