#include "core/predict/surface_prediction.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstdio>
#include <cstring>

#include "core/job/job.h"
#include "formats/mesh_io.h"
#include "formats/profile_json.h"
#include "tests/test_meshes.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {

PrinterProfile j750() {
  return testing::shipped_profile("j750");
}

struct PredictedPrint {
  JobState job;
  SurfacePrediction prediction;
};

SurfacePrediction predict(const JobState& job, const PrinterProfile& profile, std::uint64_t spp,
                          std::uint64_t seed = 0, bool shell_tracing = true) {
  const MaterialGrid medium = testing::job_material_grid(job, profile);
  const Boundary boundary = Boundary(job.grid, profile.clear_coat_mm);
  SurfacePredictionOptions options;
  options.spp = spp;
  options.seed = seed;
  options.shell_tracing = shell_tracing;
  return predict_surface_samples(job.grid, medium, boundary, profile, options);
}

// Energy: with coloured materials of albedo 1 and a coat that neither scatters nor absorbs,
// every path must leave again, each with exactly the weight it entered with, 0.96 (the
// Fresnel transmittance at normal incidence), whatever the geometry. A path lost to a boundary
// or sensor mistake on the Duck's curved surfaces makes a sample's mean fall below 0.96 by at
// least 0.96 / spp, far more than the 1e-9 of rounding allowed here; with standard errors of
// zero, "within 3 standard errors" is this rounding bound.
TEST(SurfacePrediction, NonAbsorbingDuckReturnsTheFresnelTransmittanceAtEverySample) {
  UNSCATTER_SHARED_DATA(data);
  PrinterProfile profile = j750();
  for (Material& m : profile.materials) {
    if (m.role == MaterialRole::Clear)
      m.sigma_t = glm::dvec3(0.0);
    else
      m.albedo = glm::dvec3(1.0);
  }
  Diagnostics diagnostics;
  Scene duck = load_mesh(data / "meshes/duck/Duck.glb", diagnostics);
  JobSettings settings = testing::direct_settings();
  settings.placement.size_mm = 4.0;
  const JobState job =
      prepare_job(std::move(duck), profile, settings, null_interrupter(), diagnostics);
  const SurfacePrediction prediction = predict(job, profile, 2);
  ASSERT_EQ(prediction.mean.size(), job.grid.samples.size());
  EXPECT_GT(prediction.mean.size(), 1000u);
  EXPECT_EQ(prediction.counters.truncated, 0u);
  for (size_t s = 0; s < prediction.mean.size(); ++s)
    for (int c = 0; c < 3; ++c)
      ASSERT_NEAR(prediction.mean[s][c], 0.96,
                  std::max(3.0 * prediction.stderr_of_mean[s][c], 1e-9))
          << "sample " << s << " channel " << c;
}

class SpherePrediction : public ::testing::Test {
 protected:
  void SetUp() override {
    profile = j750();
    Scene sphere = testing::make_icosphere(1.5, {0, 0, 0}, 4);
    sphere.colors.assign(sphere.positions.size(), glm::vec3(0.8f, 0.3f, 0.2f));
    Diagnostics diagnostics;
    job = prepare_job(std::move(sphere), profile, testing::direct_settings(), null_interrupter(),
                      diagnostics);
  }
  PrinterProfile profile;
  JobState job;
};

TEST_F(SpherePrediction, SameBytesWithOneAndTwoThreads) {
  SurfacePrediction one, two;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = predict(job, profile, 4, 7);
  }
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    two = predict(job, profile, 4, 7);
  }
  ASSERT_EQ(one.mean.size(), two.mean.size());
  EXPECT_EQ(std::memcmp(one.mean.data(), two.mean.data(), one.mean.size() * sizeof(glm::dvec3)), 0);
  EXPECT_EQ(std::memcmp(one.stderr_of_mean.data(), two.stderr_of_mean.data(),
                        one.mean.size() * sizeof(glm::dvec3)),
            0);
}

// 4x the paths must halve the error. Measured as the spread between two independent runs
// (different seeds) over ~3900 samples, which is unbiased whatever the distribution of path
// weights (the per-sample standard-error estimate is biased low at 8 heavy-tailed paths); the
// ratio is then known to about 3%, and 10% is the tolerance.
TEST_F(SpherePrediction, ErrorFallsAsOneOverSqrtSpp) {
  auto rms_difference = [&](std::uint64_t spp, glm::dvec3* mean) {
    const SurfacePrediction a = predict(job, profile, spp, 1), b = predict(job, profile, spp, 2);
    glm::dvec3 sum2(0.0);
    if (mean) *mean = glm::dvec3(0.0);
    for (size_t s = 0; s < a.mean.size(); ++s) {
      const glm::dvec3 d = a.mean[s] - b.mean[s];
      sum2 += d * d;
      if (mean) *mean += a.mean[s] / double(a.mean.size());
    }
    return glm::sqrt(sum2 / double(a.mean.size()));
  };
  glm::dvec3 mean;
  const glm::dvec3 few = rms_difference(8, nullptr), many = rms_difference(32, &mean);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(few[c] / many[c], 2.0, 0.2) << "channel " << c;
  // A reddish surface colour predicts reddish, below the Fresnel bound.
  EXPECT_GT(mean.x, mean.y);
  EXPECT_GT(mean.x, mean.z);
  EXPECT_LT(mean.x, 0.96);
}

// Big steps (shell tracing through the white core) must not change the prediction: the mean
// over all samples per channel with and without them agrees within 3 combined standard errors
// (independent paths per sample, so the standard error of the all-sample mean is the root sum
// of the per-sample ones over the sample count). A sphere big enough for a white core of a few
// millimetres, where the steps happen.
TEST(SurfacePrediction, BigStepsAgreeWithThePlainWalk) {
  const PrinterProfile profile = j750();
  Scene sphere = testing::make_icosphere(3.0, {0, 0, 0}, 4);
  sphere.colors.assign(sphere.positions.size(), glm::vec3(0.8f, 0.3f, 0.2f));
  Diagnostics diagnostics;
  const JobState job = prepare_job(std::move(sphere), profile, testing::direct_settings(),
                                   null_interrupter(), diagnostics);
  const SurfacePrediction big = predict(job, profile, 8, 3, true);
  const SurfacePrediction plain = predict(job, profile, 8, 4, false);
  EXPECT_GT(big.counters.shell_steps, 0u);
  EXPECT_EQ(plain.counters.shell_steps, 0u);
  const double n = double(big.mean.size());
  glm::dvec3 mean_big(0.0), mean_plain(0.0), var_big(0.0), var_plain(0.0);
  for (size_t s = 0; s < big.mean.size(); ++s) {
    mean_big += big.mean[s] / n;
    mean_plain += plain.mean[s] / n;
    var_big += big.stderr_of_mean[s] * big.stderr_of_mean[s] / (n * n);
    var_plain += plain.stderr_of_mean[s] * plain.stderr_of_mean[s] / (n * n);
  }
  for (int c = 0; c < 3; ++c) {
    const double combined = std::sqrt(var_big[c] + var_plain[c]);
    std::printf("[ info ] channel %d: %.5f with big steps, %.5f without (combined se %.5f)\n", c,
                mean_big[c], mean_plain[c], combined);
    EXPECT_NEAR(mean_big[c], mean_plain[c], 3.0 * combined) << "channel " << c;
  }
  std::printf("[ info ] collisions %.3g with big steps (%llu steps), %.3g without\n",
              double(big.counters.collisions()), (unsigned long long)big.counters.shell_steps,
              double(plain.counters.collisions()));
}

}  // namespace
}  // namespace unscatter
