// Benchmark (disabled in the suite): predict every surface sample of a 2 cm sphere, white with
// a 0.3 mm coloured shell, with the reference profile. Run as
//   UNSCATTER_BENCH_SPP=64 build/tests/sphere_predict_bench_test --gtest_also_run_disabled_tests
// It runs with big steps (shell tracing), then without as the baseline of the same run
// (UNSCATTER_BENCH_PLAIN=0 skips the baseline), and prints both, the speed-up and how far the
// all-sample means moved in units of their combined standard error. UNSCATTER_BENCH_DIAMETER_CM
// (default 2) sizes the sphere, for the cost against size (tests/bench/size_bench.sh).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "core/job/job.h"
#include "core/predict/surface_prediction.h"
#include "formats/profile_json.h"
#include "tests/test_meshes.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {

TEST(SpherePredictBench, DISABLED_TwoCentimetreSphere) {
  const PrinterProfile profile = testing::shipped_profile("j750");
  const char* diameter_env = std::getenv("UNSCATTER_BENCH_DIAMETER_CM");
  const double radius_mm = 5.0 * (diameter_env ? std::strtod(diameter_env, nullptr) : 2.0);
  const auto started = std::chrono::steady_clock::now();
  Scene sphere = testing::make_icosphere(radius_mm, {0, 0, 0}, 6);
  // A texture of colour bands (vertex colours) so the shell holds every mixing material.
  for (const glm::vec3& p : sphere.positions) {
    const int band = int(std::floor((p.z + float(radius_mm)) / 2.5f)) % 4;
    const glm::vec3 colours[4] = {
        {0.8f, 0.1f, 0.1f}, {0.1f, 0.5f, 0.8f}, {0.9f, 0.8f, 0.1f}, {0.05f, 0.05f, 0.05f}};
    sphere.colors.push_back(colours[band]);
  }
  Diagnostics diagnostics;
  JobSettings settings = testing::direct_settings();
  settings.direct_shell_mm = 0.3;
  const JobState job =
      prepare_job(std::move(sphere), profile, settings, null_interrupter(), diagnostics);
  const MaterialGrid medium = testing::job_material_grid(job, profile);
  const Boundary boundary = Boundary(job.grid, profile.clear_coat_mm);
  std::printf("%.0f mm sphere: job and boundary built in %.1f s\n", 2.0 * radius_mm,
              std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
  const char* env = std::getenv("UNSCATTER_BENCH_SPP");
  SurfacePredictionOptions options;
  options.spp = env ? std::strtoull(env, nullptr, 10) : 64;
  const char* plain_env = std::getenv("UNSCATTER_BENCH_PLAIN");
  const bool baseline = !(plain_env && std::string(plain_env) == "0");
  auto report = [&](const char* name, const SurfacePrediction& p) {
    const double paths = double(p.counters.paths);
    std::printf(
        "%.0f mm sphere (%s): %zu surface samples, %llu spp: %.1f s; %.3g paths/s, %.3g real + "
        "%.3g "
        "null collisions/s, %.1f collisions/path, %llu big steps standing for %.3g collisions\n",
        2.0 * radius_mm, name, job.grid.samples.size(), (unsigned long long)options.spp, p.seconds,
        paths / p.seconds, double(p.counters.real_collisions) / p.seconds,
        double(p.counters.null_collisions) / p.seconds, double(p.counters.collisions()) / paths,
        (unsigned long long)p.counters.shell_steps, double(p.counters.shell_collisions));
  };
  auto all_sample_mean = [](const SurfacePrediction& p, glm::dvec3& variance) {
    const double n = double(p.mean.size());
    glm::dvec3 mean(0.0);
    variance = glm::dvec3(0.0);
    for (size_t s = 0; s < p.mean.size(); ++s) {
      mean += p.mean[s] / n;
      variance += p.stderr_of_mean[s] * p.stderr_of_mean[s] / (n * n);
    }
    return mean;
  };
  options.shell_tracing = true;
  const SurfacePrediction big =
      predict_surface_samples(job.grid, medium, boundary, profile, options);
  report("big steps", big);
  if (!baseline) return;
  options.shell_tracing = false;
  const SurfacePrediction plain =
      predict_surface_samples(job.grid, medium, boundary, profile, options);
  report("no big steps", plain);
  glm::dvec3 var_big, var_plain;
  const glm::dvec3 mean_big = all_sample_mean(big, var_big),
                   mean_plain = all_sample_mean(plain, var_plain);
  std::printf("speed-up %.2fx in time; all-sample means", plain.seconds / big.seconds);
  for (int c = 0; c < 3; ++c)
    std::printf(" %.5f vs %.5f (%+.2f se)", mean_big[c], mean_plain[c],
                (mean_big[c] - mean_plain[c]) / std::sqrt(var_big[c] + var_plain[c]));
  std::printf("\n");
}

}  // namespace
}  // namespace unscatter
