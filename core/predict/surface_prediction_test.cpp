#include "core/predict/surface_prediction.h"

#include <gtest/gtest.h>

#include <tbb/global_control.h>
#include <glm/common.hpp>
#include <glm/vector_relational.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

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

// A direct-mode sphere of one reddish colour (icosphere of 4 subdivisions).
JobState reddish_sphere_job(double radius_mm, const PrinterProfile& profile) {
  Scene sphere = testing::make_icosphere(radius_mm, {0, 0, 0}, 4);
  sphere.colors.assign(sphere.positions.size(), glm::vec3(0.8f, 0.3f, 0.2f));
  Diagnostics diagnostics;
  return prepare_job(std::move(sphere), profile, testing::direct_settings(), null_interrupter(),
                     diagnostics);
}

// Which walk: the engine (fast), big steps without the fast walk's speed-ups (today's), or every
// collision walked (plain, the reference).
enum class Walk { Fast, Today, Plain };

SurfacePrediction predict(const JobState& job, const PrinterProfile& profile, std::uint64_t spp,
                          std::uint64_t seed = 0, Walk walk = Walk::Fast) {
  const MaterialGrid medium = testing::job_material_grid(job, profile);
  const Boundary boundary = Boundary(job.grid, profile.clear_coat_mm);
  SurfacePredictionOptions options;
  options.spp = spp;
  options.seed = seed;
  options.shell_tracing = walk != Walk::Plain;
  options.fast_walk = walk == Walk::Fast;
  return predict_surface_samples(job.grid, medium, boundary, profile, options);
}

// Energy: with coloured materials of albedo 1 and a coat that neither scatters nor absorbs,
// every path must leave again, each with exactly the weight it entered with, 0.96 (the
// Fresnel transmittance at normal incidence), whatever the geometry. A path lost to a boundary
// or sensor mistake on the Duck's curved surfaces makes a sample's mean fall below 0.96 by at
// least 0.96 / spp, far more than the 1e-9 of rounding allowed here. Every path must also be
// counted as leaving: none ended inside (roulette cannot play at weight 0.96 and albedo 1) and
// none was stopped at the collision cap.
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
  EXPECT_EQ(prediction.counters.terminated, 0u);
  EXPECT_EQ(prediction.counters.paths, prediction.mean.size() * 3 * 2);
  EXPECT_EQ(prediction.counters.exits, prediction.counters.paths);
  for (size_t s = 0; s < prediction.mean.size(); ++s)
    for (int c = 0; c < 3; ++c)
      ASSERT_NEAR(prediction.mean[s][c], 0.96, 1e-9) << "sample " << s << " channel " << c;
}

// Absolute checks of the whole-print predictor: the top-centre samples of a wide flat box of
// one material must see what a laterally infinite slab of that material shows under light from
// all around, the adding-doubling table's R_uniform (DESIGN section 4). Each channel gets its
// own extinction, so one box checks three optical thicknesses. The box's material thickness is
// what the printer voxels make of it (whole 0.027 mm layers), and each channel's optical
// thickness is set from that, so the table's row is the print's geometry exactly. The box is
// 20 mm wide: the samples within 1.5 mm of the centre lie 8.5 mm from its sides, several
// diffusion lengths. The coat's absorption (0.001/mm) is set to 0: it is the one thing the
// slab lacks, and at albedo 0.999 a path crosses the coat often enough (every total internal
// reflection at its outer face is two crossings) to lose 0.001-0.002 of R there, 10 standard
// errors of this test.
struct AddingDoublingRow {
  double albedo, optical_thickness, r_uniform;
};

std::vector<AddingDoublingRow> adding_doubling_rows(const std::filesystem::path& file) {
  std::ifstream in(file);
  EXPECT_TRUE(in) << file;
  std::vector<AddingDoublingRow> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    double a, b, g, n, ur1, ut1, r_diffuse, r_uniform;
    if (fields >> a >> b >> g >> n >> ur1 >> ut1 >> r_diffuse >> r_uniform)
      rows.push_back({a, b, r_uniform});
  }
  return rows;
}

void check_box_against_adding_doubling(double albedo, double thickness_mm,
                                       const glm::dvec3& optical_thickness, std::uint64_t spp) {
  UNSCATTER_SHARED_DATA(data);
  const auto rows = adding_doubling_rows(data / "reference/slab_reflectance_adding_doubling.tsv");
  PrinterProfile profile = j750();
  Diagnostics diagnostics;
  const JobState job = prepare_job(testing::make_box({20.0, thickness_mm, 20.0}), profile,
                                   testing::direct_settings(), null_interrupter(), diagnostics);
  // The samples of the top face's centre.
  glm::dvec3 lo(1e9), hi(-1e9);
  for (const SurfaceSample& s : job.grid.samples) {
    lo = glm::min(lo, glm::dvec3(s.position));
    hi = glm::max(hi, glm::dvec3(s.position));
  }
  const glm::dvec3 centre = 0.5 * (lo + hi);
  SolutionGrid top = job.grid;
  top.samples.clear();
  for (const SurfaceSample& s : job.grid.samples)
    if (s.normal.z > 0.99f && std::abs(s.position.x - centre.x) < 1.5 &&
        std::abs(s.position.y - centre.y) < 1.5)
      top.samples.push_back(s);
  ASSERT_GT(top.samples.size(), 500u);

  // The white material's thickness in printer voxels, under the centre.
  const int white = profile.material_index(MaterialRole::White);
  const MaterialGrid first = testing::job_material_grid(job, profile);
  const PrinterGrid& printer = first.printer();
  const int i = int(centre.x / printer.pitch_x_mm), j = int(centre.y / printer.pitch_y_mm);
  int layers = 0;
  for (int k = 0; k < printer.nz; ++k) {
    const uint8_t label = first.label(i, j, k);
    ASSERT_TRUE(label == white || label == profile.material_index(MaterialRole::Clear) ||
                label == kEmptyVoxel)
        << "a white box prints other materials: label " << int(label) << " at layer " << k;
    layers += label == white;
  }
  const double material_mm = layers * printer.layer_mm;
  ASSERT_NEAR(material_mm, thickness_mm, printer.layer_mm);

  for (Material& m : profile.materials) {
    if (m.role == MaterialRole::Clear) {
      m.sigma_t = glm::dvec3(0.0);
    } else {
      m.albedo = glm::dvec3(albedo);
      m.sigma_t = optical_thickness / material_mm;
    }
  }
  const MaterialGrid medium = testing::job_material_grid(job, profile);
  const Boundary boundary(job.grid, profile.clear_coat_mm);
  SurfacePredictionOptions options;
  options.spp = spp;
  options.seed = 11;
  const SurfacePrediction p = predict_surface_samples(top, medium, boundary, profile, options);
  const double n = double(top.samples.size());
  for (int c = 0; c < 3; ++c) {
    double mean = 0.0, variance = 0.0;
    for (size_t s = 0; s < p.mean.size(); ++s) {
      mean += p.mean[s][c] / n;
      variance += p.stderr_of_mean[s][c] * p.stderr_of_mean[s][c] / (n * n);
    }
    const double se = std::sqrt(variance);
    double expected = -1.0;
    for (const AddingDoublingRow& row : rows)
      if (row.albedo == albedo && row.optical_thickness == optical_thickness[c])
        expected = row.r_uniform;
    ASSERT_GE(expected, 0.0) << "no table row for albedo " << albedo << ", b "
                             << optical_thickness[c];
    std::printf("[ info ] albedo %g, %.3f mm, b %g: %.5f (table %.5f, se %.5f, %zu samples)\n",
                albedo, material_mm, optical_thickness[c], mean, expected, se, p.mean.size());
    EXPECT_LT(se, 0.0012) << "channel " << c;
    EXPECT_NEAR(mean, expected, 3.0 * se) << "channel " << c << ", b " << optical_thickness[c];
  }
  EXPECT_EQ(p.counters.truncated, 0u);
}

TEST(SurfacePrediction, OneMillimetreWallMatchesAddingDoubling) {
  check_box_against_adding_doubling(0.99, 1.0, {3.0, 10.0, 60.0}, 128);
}

// The printers' white regime (albedo near 1): long walks, big steps in the wall's core.
TEST(SurfacePrediction, OneMillimetreWhiteWallMatchesAddingDoubling) {
  check_box_against_adding_doubling(0.999, 1.0, {3.0, 10.0, 60.0}, 128);
}

TEST(SurfacePrediction, ThickBoxMatchesAddingDoubling) {
  check_box_against_adding_doubling(0.99, 5.0, {60.0, 1000.0, 1000.0}, 160);
}

class SpherePrediction : public ::testing::Test {
 protected:
  void SetUp() override {
    profile = j750();
    job = reddish_sphere_job(1.5, profile);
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

// Scale-out (sample_ranks.h): a rank of three that does not talk to the others (its sums
// keep its own share) walks only its blocks. The three shares cover every sample exactly once,
// and their sum, in any order, is the one process's prediction to the byte.
class LoneRank final : public SampleRanks {
 public:
  LoneRank(int rank, int size) : rank_(rank), size_(size) {}
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  void sum_all(double*, std::size_t) override {}
  void sum_all(std::uint64_t*, std::size_t) override {}
  std::vector<double> gather_all(double value) override {
    std::vector<double> all(std::size_t(size_), 0.0);
    all[std::size_t(rank_)] = value;
    return all;
  }

 private:
  int rank_, size_;
};

TEST_F(SpherePrediction, SharesOfThreeRanksSumToTheOneProcessBytes) {
  const SurfacePrediction whole = predict(job, profile, 4, 7);
  std::vector<SurfacePrediction> shares;
  for (int r = 0; r < 3; ++r) {
    LoneRank rank(r, 3);
    set_sample_ranks(&rank);
    shares.push_back(predict(job, profile, 4, 7));
    set_sample_ranks(nullptr);
    EXPECT_EQ(shares.back().rank_busy_seconds.size(), 3u);
  }
  ASSERT_EQ(sample_ranks().size(), 1) << "set_sample_ranks(nullptr) restores one process";
  const size_t n = whole.mean.size();
  ASSERT_GT(n, 1000u);
  std::vector<int> walked(n, 0);
  std::vector<glm::dvec3> mean(n, glm::dvec3(0.0)), stderr_of_mean(n, glm::dvec3(0.0));
  TransportCounters counters;
  for (int r = 2; r >= 0; --r) {
    const SurfacePrediction& share = shares[size_t(r)];
    ASSERT_EQ(share.mean.size(), n);
    std::uint64_t share_samples = 0;
    for (size_t s = 0; s < n; ++s) {
      if (share.mean[s] == glm::dvec3(0.0)) continue;
      ++walked[s];
      ++share_samples;
      mean[s] += share.mean[s];
      stderr_of_mean[s] += share.stderr_of_mean[s];
    }
    counters += share.counters;
    // Dealt blocks of 16: each rank a third of the samples, give or take a block.
    EXPECT_NEAR(double(share_samples), double(n) / 3.0, 16.0) << "rank " << r;
  }
  // A sample whose paths all died reads 0 in the whole too; every other was walked once.
  size_t lit = 0;
  for (size_t s = 0; s < n; ++s) lit += whole.mean[s] != glm::dvec3(0.0);
  EXPECT_EQ(size_t(std::count(walked.begin(), walked.end(), 1)), lit)
      << "every sample walked by exactly one rank";
  EXPECT_EQ(std::memcmp(mean.data(), whole.mean.data(), n * sizeof(glm::dvec3)), 0);
  EXPECT_EQ(std::memcmp(stderr_of_mean.data(), whole.stderr_of_mean.data(), n * sizeof(glm::dvec3)),
            0);
  EXPECT_EQ(counters.paths, whole.counters.paths);
  EXPECT_EQ(counters.collisions(), whole.counters.collisions());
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
// over all samples per channel with and without them agrees within 3 combined standard errors,
// at enough paths that 3 standard errors is below 0.002. The noise is measured, not taken from
// the per-sample estimate (biased low at few heavy-tailed paths): two runs per walk with other
// seeds, whose difference at sample s, d_s, gives d_s^2 / 2 as an unbiased estimate of one
// run's variance there; the two runs' mean over n samples then has variance
// sum_s d_s^2 / (4 n^2). A sphere big enough for a white core of a few millimetres, where the
// steps happen.
TEST(SurfacePrediction, BigStepsAgreeWithThePlainWalk) {
  const PrinterProfile profile = j750();
  const JobState job = reddish_sphere_job(3.0, profile);
  constexpr std::uint64_t kSpp = 32;
  struct WalkMean {
    glm::dvec3 mean{0.0}, stderr_of_mean{0.0};
    TransportCounters counters;
  };
  auto run = [&](Walk walk, std::uint64_t seed_a, std::uint64_t seed_b) {
    const SurfacePrediction a = predict(job, profile, kSpp, seed_a, walk);
    const SurfacePrediction b = predict(job, profile, kSpp, seed_b, walk);
    const double n = double(a.mean.size());
    WalkMean out;
    glm::dvec3 spread(0.0);
    for (size_t s = 0; s < a.mean.size(); ++s) {
      out.mean += (a.mean[s] + b.mean[s]) / (2.0 * n);
      const glm::dvec3 d = a.mean[s] - b.mean[s];
      spread += d * d;
    }
    out.stderr_of_mean = glm::sqrt(spread / (4.0 * n * n));
    out.counters = a.counters;
    out.counters += b.counters;
    return out;
  };
  const WalkMean big = run(Walk::Fast, 3, 5), plain = run(Walk::Plain, 4, 6);
  EXPECT_GT(big.counters.shell_steps, 0u);
  EXPECT_EQ(plain.counters.shell_steps, 0u);
  for (int c = 0; c < 3; ++c) {
    const double combined = std::hypot(big.stderr_of_mean[c], plain.stderr_of_mean[c]);
    std::printf("[ info ] channel %d: %.5f with big steps, %.5f without (combined se %.5f)\n", c,
                big.mean[c], plain.mean[c], combined);
    EXPECT_LT(3.0 * combined, 0.002) << "channel " << c << ": too few paths to tell";
    EXPECT_NEAR(big.mean[c], plain.mean[c], 3.0 * combined) << "channel " << c;
  }
  std::printf("[ info ] collisions %.3g with big steps (%llu steps), %.3g without\n",
              double(big.counters.collisions()), (unsigned long long)big.counters.shell_steps,
              double(plain.counters.collisions()));
}

// The fast walk changes the cost, not the walk: its rays that look ahead, reused clearances and
// prefetches draw no random number and take the same decisions, so with the same seed it walks
// the same paths as the walk before it. Only rounding can part them (a ray cast from an earlier
// point of the same line meets the boundary a few 1e-7 mm elsewhere, which may move a later
// collision into the next voxel): nearly every sample must be the same to 1e-12, and the rest
// must leave the all-sample means within a tenth of their standard error.
TEST(SurfacePrediction, FastWalkWalksTheSamePaths) {
  const PrinterProfile profile = j750();
  const JobState job = reddish_sphere_job(3.0, profile);
  const SurfacePrediction fast = predict(job, profile, 8, 11, Walk::Fast);
  const SurfacePrediction before = predict(job, profile, 8, 11, Walk::Today);
  ASSERT_EQ(fast.mean.size(), before.mean.size());
  const double n = double(fast.mean.size());
  size_t same = 0;
  glm::dvec3 mean_fast(0.0), mean_before(0.0), variance(0.0);
  for (size_t s = 0; s < fast.mean.size(); ++s) {
    variance += before.stderr_of_mean[s] * before.stderr_of_mean[s] / (n * n);
    same +=
        glm::all(glm::lessThanEqual(glm::abs(fast.mean[s] - before.mean[s]), glm::dvec3(1e-12)));
    mean_fast += fast.mean[s] / n;
    mean_before += before.mean[s] / n;
  }
  std::printf(
      "[ info ] %zu of %zu samples the same; all-sample means %.6f %.6f %.6f against "
      "%.6f %.6f %.6f\n",
      same, fast.mean.size(), mean_fast.x, mean_fast.y, mean_fast.z, mean_before.x, mean_before.y,
      mean_before.z);
  EXPECT_GE(double(same), 0.99 * n);
  for (int c = 0; c < 3; ++c) {
    std::printf("[ info ] channel %d: all-sample standard error %.6f\n", c, std::sqrt(variance[c]));
    EXPECT_NEAR(mean_fast[c], mean_before[c], 0.1 * std::sqrt(variance[c])) << c;
  }
  EXPECT_GT(fast.counters.shell_steps, 0u);  // the prefetches had steps to serve
  EXPECT_NEAR(double(fast.counters.shell_steps), double(before.counters.shell_steps),
              1e-3 * double(before.counters.shell_steps));
}

}  // namespace
}  // namespace unscatter
