// Benchmark (disabled in the suite): predict every surface sample of a 2 cm sphere, white with
// a 0.3 mm coloured shell, with the reference profile. Run as
//   UNSCATTER_BENCH_SPP=64 build/tests/sphere_predict_bench_test --gtest_also_run_disabled_tests
// UNSCATTER_BENCH_RUNS (default "fast,today") lists the walks to run in one process: "fast"
// (the engine), "today" (big steps without the fast walk's speed-ups, the baseline) and
// "plain" (every collision walked); it prints each, and the first's speed and all-sample means
// against each other's, in units of their combined standard error. UNSCATTER_BENCH_DIAMETER_CM
// (default 2) sizes the sphere, for the cost against size (tests/bench/size_bench.sh).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

#include "core/job/job.h"
#include "core/predict/shell_tracing.h"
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
  const JobState job = testing::banded_sphere_job(2.0 * radius_mm, profile);
  const MaterialGrid medium = testing::job_material_grid(job, profile);
  const Boundary boundary = Boundary(job.grid, profile.clear_coat_mm);
  std::printf("%.0f mm sphere: job and boundary built in %.1f s\n", 2.0 * radius_mm,
              std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
  const char* env = std::getenv("UNSCATTER_BENCH_SPP");
  SurfacePredictionOptions options;
  options.spp = env ? std::strtoull(env, nullptr, 10) : 64;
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
  // The runs, in order: "fast" (this engine), "today" (big steps without the fast walk's
  // speed-ups: the baseline of BENCHMARKS.md "Faster walk"), "plain" (every collision walked).
  const char* runs_env = std::getenv("UNSCATTER_BENCH_RUNS");
  const std::string runs = runs_env ? runs_env : "fast,today";
  // The shell tables are built once per process on first use (~3 s): before any run is timed.
  for (const Material& material : profile.materials)
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < kShellRadii; ++k) ShellTables::for_g(material.g[c]).entry(k, 0);
  std::vector<std::pair<std::string, SurfacePrediction>> done;
  size_t from = 0;
  while (from <= runs.size()) {
    const size_t comma = std::min(runs.find(',', from), runs.size());
    const std::string name = runs.substr(from, comma - from);
    from = comma + 1;
    if (name.empty()) continue;
    ASSERT_TRUE(name == "fast" || name == "today" || name == "plain") << name;
    options.shell_tracing = name != "plain";
    options.fast_walk = name == "fast";
    done.emplace_back(name, predict_surface_samples(job.grid, medium, boundary, profile, options));
    report(name.c_str(), done.back().second);
  }
  for (size_t r = 1; r < done.size(); ++r) {
    const SurfacePrediction &a = done[0].second, &b = done[r].second;
    glm::dvec3 var_a, var_b;
    const glm::dvec3 mean_a = all_sample_mean(a, var_a), mean_b = all_sample_mean(b, var_b);
    std::printf("%s against %s: %.2fx the speed; all-sample means", done[0].first.c_str(),
                done[r].first.c_str(), b.seconds / a.seconds);
    for (int c = 0; c < 3; ++c)
      std::printf(" %.5f vs %.5f (%+.2f se)", mean_a[c], mean_b[c],
                  (mean_a[c] - mean_b[c]) / std::sqrt(var_a[c] + var_b[c]));
    std::printf("\n");
  }
}

}  // namespace
}  // namespace unscatter
