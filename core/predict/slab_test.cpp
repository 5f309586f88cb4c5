#include "core/predict/slab.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "core/common/error.h"
#include "core/predict/shell_tracing.h"
#include "core/predict/slab_layer_text.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {

// The accuracy asked of the engine: a standard error of 0.001 or below, and agreement within
// max(3 standard errors, 0.003) with the adding-doubling table. spp is chosen per row from a
// bound, so the run does not depend on luck: every contribution lies in [0, 0.96] (the entry
// weight; roulette survivors carry 0.5), so its variance is at most 0.96 R - R^2. The target
// 0.0007 is below the required 0.001 (asserted on the achieved value) so that the 0.003 floor
// of the tolerance is >= 4.3 standard errors: with ~80 comparisons a correct engine then fails
// one of them with probability ~0.1% whenever a change of the walk redraws the paths (at
// 0.00095 it would be ~8%: 3 standard errors each).
constexpr double kTargetStderr = 0.0007;
constexpr double kRequiredStderr = 0.001;

std::uint64_t spp_for(std::initializer_list<double> expected_values,
                      double target_stderr = kTargetStderr) {
  double variance = 0.0;
  for (double r : expected_values) variance = std::max(variance, 0.96 * r - r * r);
  const double spp = std::ceil(variance / (target_stderr * target_stderr));
  // Whole blocks of 512 paths; at least 8 of them so tiny reflectances get a stable stderr.
  return std::max<std::uint64_t>(4096, (std::uint64_t(spp) + 511) / 512 * 512);
}

// Reflectances far below 0.1 (albedo 0.3: R about 0.008) need a relative bound: the absolute
// 0.003 would pass a walk that is off by a third. Such a value is asked to 2 % of itself (floor
// 2e-4, for values that are zero or nearly), and its target standard error keeps the same 4.3
// standard errors of margin as the 0.003 above (which is this rule for values >= 0.15).
double tolerance_floor(double expected) {
  return std::min(0.003, std::max(0.02 * expected, 2e-4));
}
double target_stderr_for(double expected) {
  return std::min(kTargetStderr, tolerance_floor(expected) / 4.3);
}
// Paths per channel that give every value its target standard error (by the variance bound
// above), in whole blocks of 512.
std::uint64_t spp_for_relative(std::initializer_list<double> expected_values) {
  double spp = 4096.0;
  for (double r : expected_values) {
    const double variance = std::max(0.96 * r - r * r, 1e-6);
    const double se = target_stderr_for(r);
    spp = std::max(spp, std::ceil(variance / (se * se)));
  }
  return (std::uint64_t(spp) + 511) / 512 * 512;
}

std::vector<std::vector<std::string>> read_tsv(const std::filesystem::path& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in) << "cannot read " << path;
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> fields;
    std::stringstream ss(line);
    std::string field;
    while (std::getline(ss, field, '\t')) fields.push_back(field);
    rows.push_back(fields);
  }
  return rows;
}

// ---------------------------------------------------------------------------------------------
// Homogeneous slabs against adding-doubling (Prahl's `ad`)

// Columns: albedo, optical_thickness, g, n_slab, UR1_total, UT1_total, R_diffuse, R_uniform.
void check_adding_doubling_rows(double albedo) {
  UNSCATTER_SHARED_DATA(data);
  const auto rows = read_tsv(data / "reference" / "slab_reflectance_adding_doubling.tsv");
  int checked = 0;
  for (const auto& row : rows) {
    ASSERT_EQ(row.size(), 8u);
    const double a = std::stod(row[0]), b = std::stod(row[1]), g = std::stod(row[2]),
                 n = std::stod(row[3]), ut1 = std::stod(row[5]), r_diffuse = std::stod(row[6]),
                 r_uniform = std::stod(row[7]);
    if (a != albedo) continue;
    // Optical thickness b at sigma_t = 6 / mm (the white material's red channel).
    SlabSpec spec = homogeneous_slab({a}, {6.0}, b / 6.0, {g});
    spec.index_of_refraction = n;
    SlabOptions options;
    options.spp = spp_for_relative({r_uniform, r_diffuse, ut1});
    // Each row its own paths: the deep rows of an absorbing albedo would otherwise replay the
    // same walks, which never reach their bottoms, and agree with each other by construction.
    options.seed = std::uint64_t(checked + 1) * 1000 + std::uint64_t(albedo * 1e5);
    const SlabResult r = predict_slab(spec, options);
    const double se_all = r.reflectance_all_stderr[0], se_top = r.reflectance_top_stderr[0],
                 se_t = r.transmittance_stderr[0];
    std::printf(
        "AD a=%-7g b=%-5g  all %.5f (ref %.5f, se %.5f)  top %.5f (ref %.5f, se %.5f)  "
        "T %.5f (ref %.5f, se %.5f)  spp %llu  %.2f s\n",
        a, b, r.reflectance_all[0], r_uniform, se_all, r.reflectance_top[0], r_diffuse, se_top,
        r.transmittance[0], ut1, se_t, static_cast<unsigned long long>(r.spp), r.seconds);
    SCOPED_TRACE("albedo " + row[0] + ", optical thickness " + row[1]);
    // The variance bound makes the achieved standard error at most the target (up to its own
    // estimation noise).
    EXPECT_LE(se_all, std::min(kRequiredStderr, 1.2 * target_stderr_for(r_uniform)));
    EXPECT_LE(se_top, std::min(kRequiredStderr, 1.2 * target_stderr_for(r_diffuse)));
    EXPECT_NEAR(r.reflectance_all[0], r_uniform,
                std::max(3.0 * se_all, tolerance_floor(r_uniform)));
    EXPECT_NEAR(r.reflectance_top[0], r_diffuse,
                std::max(3.0 * se_top, tolerance_floor(r_diffuse)));
    // Not an acceptance item, but reciprocity makes it the table's UT1: same tolerance.
    EXPECT_NEAR(r.transmittance[0], ut1, std::max(3.0 * se_t, tolerance_floor(ut1)));
    EXPECT_EQ(r.counters.truncated, 0u);
    ++checked;
  }
  EXPECT_EQ(checked, 4) << "rows of albedo " << albedo;
}

TEST(SlabAddingDoubling, Albedo0_3) {
  check_adding_doubling_rows(0.3);
}
TEST(SlabAddingDoubling, Albedo0_7) {
  check_adding_doubling_rows(0.7);
}
TEST(SlabAddingDoubling, Albedo0_9) {
  check_adding_doubling_rows(0.9);
}
TEST(SlabAddingDoubling, Albedo0_99) {
  check_adding_doubling_rows(0.99);
}
TEST(SlabAddingDoubling, Albedo0_999) {
  check_adding_doubling_rows(0.999);
}
TEST(SlabAddingDoubling, Albedo0_99947) {
  check_adding_doubling_rows(0.99947);
}

// ---------------------------------------------------------------------------------------------
// Layered slabs against MCML

TEST(SlabLayeredMcml, EveryRowBothLights) {
  UNSCATTER_SHARED_DATA(data);
  const auto rows = read_tsv(data / "reference" / "slab_layered_mcml.tsv");
  ASSERT_EQ(rows.size(), 3u);
  for (const auto& row : rows) {
    ASSERT_EQ(row.size(), 5u);
    const double rd = std::stod(row[2]), tt = std::stod(row[3]), r_uniform = std::stod(row[4]);
    // Layers "albedo:sigma_t:thickness" top first, g = 0.4, n = 1.5 (the file's header), read
    // with the slab command's own parser.
    SlabSpec spec;
    std::stringstream layers(row[1]);
    std::string layer;
    while (layers >> layer) spec.layers.push_back(parse_slab_layer(layer, {0.4}));
    SlabOptions options;
    // A smaller standard error than the AD rows get: P2's Rd (0.59350) lies 0.0016 below what
    // this engine (0.59510 +- 0.00008, 2e7 paths) and an independent plain walk (std::mt19937,
    // analog absorption: 0.59516 +- 0.00015, 1e7 paths) both give, 6 times MCML's stated noise.
    // At se 0.0003 that offset leaves the 0.003 tolerance 4.7 standard errors of margin.
    options.spp = spp_for({rd, r_uniform, tt}, 0.0003);
    const SlabResult r = predict_slab(spec, options);
    const double se_top = r.reflectance_top_stderr[0], se_all = r.reflectance_all_stderr[0],
                 se_t = r.transmittance_stderr[0];
    std::printf(
        "MCML %s  top %.5f (Rd %.5f, se %.5f)  all %.5f (ref %.5f, se %.5f)  T %.3g (Tt %.3g)  "
        "spp %llu  %.2f s\n",
        row[0].c_str(), r.reflectance_top[0], rd, se_top, r.reflectance_all[0], r_uniform, se_all,
        r.transmittance[0], tt, static_cast<unsigned long long>(r.spp), r.seconds);
    SCOPED_TRACE(row[0] + " " + row[1]);
    EXPECT_LE(se_top, kRequiredStderr);
    EXPECT_LE(se_all, kRequiredStderr);
    // The README's tolerance: MCML's own noise (5e-4) added to ours.
    auto tolerance = [](double se) { return std::max(3.0 * std::hypot(se, 5e-4), 0.003); };
    EXPECT_NEAR(r.reflectance_top[0], rd, tolerance(se_top));
    EXPECT_NEAR(r.reflectance_all[0], r_uniform, tolerance(se_all));
    EXPECT_NEAR(r.transmittance[0], tt, tolerance(se_t));
  }
}

// ---------------------------------------------------------------------------------------------
// Energy

TEST(SlabEnergy, AlbedoOneReturnsTheFresnelTransmittanceAtAnyThickness) {
  // With albedo 1 no weight is ever lost, so every path leaves with its entry weight 0.96 and
  // the estimate is 0.96 up to rounding (the issue allows 0.003). Optical thicknesses from
  // 0.06 to 1200; RGB with different sigma_t; few paths suffice because the variance is 0.
  for (double thickness_mm : {0.01, 0.1, 1.0, 10.0, 50.0}) {
    SlabOptions options;
    options.spp = thickness_mm > 20.0 ? 512 : 2048;
    const SlabSpec all = homogeneous_slab({1.0}, {6.0, 9.0, 24.0}, thickness_mm, {0.4});
    const SlabResult r = predict_slab(all, options);
    SlabSpec top_spec = all;
    top_spec.light = SlabLight::Top;
    const SlabResult top = predict_slab(top_spec, options);
    for (int c = 0; c < 3; ++c) {
      SCOPED_TRACE("thickness " + std::to_string(thickness_mm) + " mm, channel " +
                   std::to_string(c));
      EXPECT_NEAR(r.reflectance[size_t(c)], 0.96, 1e-9);
      EXPECT_NEAR(top.reflectance[size_t(c)] + top.transmittance[size_t(c)], 0.96, 1e-9);
      EXPECT_NEAR(top.reflectance[size_t(c)], r.reflectance_top[size_t(c)], 0.0);
    }
    EXPECT_EQ(r.counters.truncated, 0u);
    EXPECT_EQ(r.counters.exits, r.counters.paths);
  }
}

TEST(SlabEnergy, AlbedoOneLayersCoatsAndNullCollisions) {
  // Layers of different sigma_t (so delta tracking makes null collisions in the thinner ones)
  // and non-absorbing clear coats on both faces: still nothing is lost.
  // One g for all layers: shell tables are built per g (seconds each), and big steps are what
  // this test is about too (the 24 / mm layer is 12 mean free paths thick).
  SlabSpec spec;
  spec.layers.push_back({{1.0}, {2.0}, {0.4}, 0.3});
  spec.layers.push_back({{1.0}, {24.0}, {0.4}, 0.5});
  spec.layers.push_back({{1.0}, {0.5}, {0.4}, 2.0});
  spec.coat_top_mm = spec.coat_bottom_mm = 0.12;
  spec.coat_sigma_a = 0.0;
  SlabOptions options;
  options.spp = 4096;
  const SlabResult r = predict_slab(spec, options);
  EXPECT_NEAR(r.reflectance[0], 0.96, 1e-9);
  EXPECT_NEAR(r.reflectance_top[0] + r.transmittance[0], 0.96, 1e-9);
  EXPECT_GT(r.counters.null_collisions, r.counters.real_collisions / 10);
  EXPECT_GT(r.counters.shell_steps, 0u);
}

TEST(SlabEnergy, ClearSlabRunsStraightAndMatchesTheClosedForm) {
  // No scattering: the path crosses straight down and up, reflecting with F = 0.04 at each
  // face and losing exp(-sigma_a d) per crossing. With x = exp(-sigma_a d), F = 0.04, T = 0.96:
  //   through the bottom: T * T x / (1 - F^2 x^2),  through the top: T * T F x^2 / (1 - F^2 x^2).
  // Contributions are 0 or 0.96, so 4 standard errors bound the noise.
  const double sigma_a = 0.5, d = 1.0;
  SlabSpec spec = homogeneous_slab({0.0}, {sigma_a}, d, {0.0});
  SlabOptions options;
  options.spp = 100000;
  const SlabResult r = predict_slab(spec, options);
  const double x = std::exp(-sigma_a * d), f = 0.04, t = 0.96;
  const double bottom = t * t * x / (1.0 - f * f * x * x);
  const double top = t * t * f * x * x / (1.0 - f * f * x * x);
  EXPECT_NEAR(r.transmittance[0], bottom, 4.0 * r.transmittance_stderr[0]);
  EXPECT_NEAR(r.reflectance_top[0], top, 4.0 * r.reflectance_top_stderr[0] + 1e-6);
  EXPECT_EQ(r.counters.boundary_hits, r.counters.internal_reflections + r.counters.exits);
  // Vacuum-like clear (sigma_t = 0): no collision at all, everything leaves.
  const SlabResult vacuum = predict_slab(homogeneous_slab({0.0}, {0.0}, 1.0, {0.0}), options);
  EXPECT_NEAR(vacuum.reflectance[0], 0.96, 1e-12);
  EXPECT_EQ(vacuum.counters.collisions(), 0u);
}

TEST(SlabEnergy, ClearCoatWithoutAbsorptionChangesNothing) {
  // An index-matched, non-absorbing coat only moves where a laterally infinite slab starts:
  // the reflectance must agree with the uncoated slab within the combined noise (4 sigma).
  SlabSpec bare = homogeneous_slab({0.9}, {6.0}, 0.5, {0.4});
  SlabSpec coated = bare;
  coated.coat_top_mm = coated.coat_bottom_mm = 0.12;
  coated.coat_sigma_a = 0.0;
  SlabOptions options;
  options.spp = 65536;
  const SlabResult a = predict_slab(bare, options), b = predict_slab(coated, options);
  EXPECT_NEAR(a.reflectance[0], b.reflectance[0],
              4.0 * std::hypot(a.reflectance_stderr[0], b.reflectance_stderr[0]));
  EXPECT_NEAR(a.transmittance[0], b.transmittance[0],
              4.0 * std::hypot(a.transmittance_stderr[0], b.transmittance_stderr[0]));
  // The same coat absorbing strongly (1 / mm over 2 x 0.12 mm and more) darkens it.
  coated.coat_sigma_a = 1.0;
  const SlabResult dark = predict_slab(coated, options);
  EXPECT_LT(dark.reflectance[0], a.reflectance[0] - 0.05);
}

// ---------------------------------------------------------------------------------------------
// Big steps (shell tracing)

TEST(SlabShellTracing, SameMeanAsThePlainWalk) {
  // The adding-doubling rows above run with big steps (the default); here the two walks meet
  // head to head on a thick white slab (and an albedo-1 slab's transmittance, which depends on
  // where the steps put the paths), with independent seeds, within 4 combined standard errors.
  struct Case {
    double albedo, sigma_t, thickness_mm;
  };
  for (const Case& k : {Case{0.99947, 24.0, 10.0}, Case{1.0, 6.0, 5.0}, Case{0.999, 9.0, 1.0}}) {
    SlabSpec spec = homogeneous_slab({k.albedo}, {k.sigma_t}, k.thickness_mm, {0.4});
    SlabOptions options;
    options.spp = 65536;
    options.shell_tracing = false;
    const SlabResult plain = predict_slab(spec, options);
    options.shell_tracing = true;
    options.seed = 1;
    const SlabResult shells = predict_slab(spec, options);
    SCOPED_TRACE("albedo " + std::to_string(k.albedo) + ", sigma_t " + std::to_string(k.sigma_t));
    EXPECT_EQ(plain.counters.shell_steps, 0u);
    EXPECT_GT(shells.counters.shell_steps, 0u);
    EXPECT_LT(shells.counters.collisions(), plain.counters.collisions());
    EXPECT_NEAR(
        plain.reflectance_top[0], shells.reflectance_top[0],
        4.0 * std::hypot(plain.reflectance_top_stderr[0], shells.reflectance_top_stderr[0]));
    EXPECT_NEAR(plain.transmittance[0], shells.transmittance[0],
                4.0 * std::hypot(plain.transmittance_stderr[0], shells.transmittance_stderr[0]));
    if (k.albedo == 1.0) {
      EXPECT_NEAR(shells.reflectance_all[0], 0.96, 1e-9);
    }
  }
}

TEST(SlabShellTracing, TablesAreSane) {
  const ShellTables& tables = ShellTables::for_g(0.4);
  EXPECT_EQ(&tables, &ShellTables::for_g(0.4));  // cached
  EXPECT_EQ(tables.pick(3.9), -1);
  EXPECT_EQ(tables.pick(4.0), 0);
  EXPECT_EQ(tables.pick(5.0), 0);
  EXPECT_EQ(tables.pick(1e9), kShellRadii - 1);
  for (int k = 0; k < kShellRadii; ++k) {
    EXPECT_LE(tables.radius(k), tables.radius(std::min(k + 1, kShellRadii - 1)));
    double mean_cos_exit = 0.0, uncollided = 0.0;
    for (std::uint32_t i = 0; i < kShellEntries; ++i) {
      const ShellExit& e = tables.entry(k, i);
      const double length2 = double(e.exit_radial) * e.exit_radial +
                             double(e.exit_tangent) * e.exit_tangent +
                             double(e.exit_binormal) * e.exit_binormal;
      ASSERT_NEAR(length2, 1.0, 1e-5);
      ASSERT_GE(e.exit_radial, 0.0f);  // leaving the sphere
      ASSERT_LE(std::abs(e.cos_exit), 1.0f);
      mean_cos_exit += e.cos_exit;
      uncollided += e.collisions == 0;
    }
    mean_cos_exit /= kShellEntries;
    const double r = tables.radius(k);
    // The first flight leaves the sphere with probability exp(-R): those walks exit straight
    // ahead with no collision (binomial, 5 standard deviations).
    const double p0 = std::exp(-r), n = double(kShellEntries);
    EXPECT_NEAR(uncollided, p0 * n, 5.0 * std::sqrt(n * p0 * (1.0 - p0)) + 1.0) << r;
    // Forward scattering (g > 0) leaves a memory of the start direction that fades with R.
    EXPECT_GT(mean_cos_exit, 0.0) << r;
    EXPECT_LT(mean_cos_exit, 0.5) << r;
    // Diffusion: a walk from the centre needs about R^2 (1 - g) / 2 collisions to leave a
    // sphere of optical radius R (0.3 R^2 at g = 0.4); the walks are short enough at R = 4 for
    // the exact count to sit ~40% above that, so a factor-2 band.
    EXPECT_GT(tables.mean_collisions(k), 0.15 * r * r) << r;
    EXPECT_LT(tables.mean_collisions(k), 0.6 * r * r) << r;
  }
}

// ---------------------------------------------------------------------------------------------
// Determinism and convergence

SlabSpec mixed_spec() {
  SlabSpec spec;
  spec.layers.push_back({{0.99947, 0.95, 0.9}, {6.0, 9.0, 24.0}, {0.4}, 0.1});
  spec.layers.push_back({{0.5}, {6.0, 9.0, 24.0}, {0.4}, 0.05});
  spec.layers.push_back({{0.99947}, {6.0, 9.0, 24.0}, {0.4}, 1.0});
  spec.coat_top_mm = 0.12;
  return spec;
}

bool same_bytes(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

void expect_same_bytes(const SlabResult& a, const SlabResult& b) {
  EXPECT_TRUE(same_bytes(a.reflectance, b.reflectance));
  EXPECT_TRUE(same_bytes(a.reflectance_stderr, b.reflectance_stderr));
  EXPECT_TRUE(same_bytes(a.transmittance, b.transmittance));
  EXPECT_TRUE(same_bytes(a.transmittance_stderr, b.transmittance_stderr));
  EXPECT_TRUE(same_bytes(a.reflectance_top, b.reflectance_top));
  EXPECT_EQ(a.counters.real_collisions, b.counters.real_collisions);
  EXPECT_EQ(a.counters.null_collisions, b.counters.null_collisions);
}

TEST(SlabDeterminism, SameBytesForOneAndTwoThreads) {
  const SlabSpec spec = mixed_spec();
  SlabOptions options;
  options.spp = 5000;  // not a multiple of the block size: the last block is partial
  options.seed = 42;
  SlabResult one, two;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = predict_slab(spec, options);
  }
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    two = predict_slab(spec, options);
  }
  expect_same_bytes(one, two);
  EXPECT_GT(one.counters.shell_steps, 0u);  // big steps are part of what must be reproducible
  // The explicit thread option too.
  options.threads = 1;
  const SlabResult arena_one = predict_slab(spec, options);
  options.threads = 2;
  const SlabResult arena_two = predict_slab(spec, options);
  expect_same_bytes(one, arena_one);
  expect_same_bytes(one, arena_two);
  // And the seed matters.
  options.seed = 43;
  const SlabResult other = predict_slab(spec, options);
  EXPECT_NE(other.reflectance[0], one.reflectance[0]);
}

TEST(SlabDeterminism, LightTopIsTheTopPartOfTheSamePaths) {
  SlabSpec spec = mixed_spec();
  SlabOptions options;
  options.spp = 2048;
  const SlabResult all = predict_slab(spec, options);
  spec.light = SlabLight::Top;
  const SlabResult top = predict_slab(spec, options);
  EXPECT_TRUE(same_bytes(top.reflectance, all.reflectance_top));
  EXPECT_TRUE(same_bytes(top.transmittance, all.transmittance));
  for (int c = 0; c < 3; ++c)
    EXPECT_NEAR(all.reflectance[size_t(c)],
                all.reflectance_top[size_t(c)] + all.transmittance[size_t(c)], 1e-12);
}

TEST(SlabConvergence, StandardErrorFallsAsOneOverSqrtSpp) {
  // 4x the paths must halve the standard error. The estimated standard error has a relative
  // sd of about sqrt((kurtosis - 1) / (4 N)); contributions here are bounded (0..0.96, mostly
  // 0 or near 0.96), kurtosis < 4, so at N = 16384 that is < 0.7%: a 5% band is > 7 sd wide.
  // The means must agree within their combined noise (4 sd).
  const SlabSpec spec = homogeneous_slab({0.9}, {6.0}, 0.5, {0.4});
  SlabOptions options;
  options.spp = 16384;
  const SlabResult small = predict_slab(spec, options);
  options.spp = 65536;
  options.seed = 1;  // independent paths
  const SlabResult large = predict_slab(spec, options);
  for (auto [se_small, se_large] :
       {std::pair{small.reflectance_stderr[0], large.reflectance_stderr[0]},
        std::pair{small.transmittance_stderr[0], large.transmittance_stderr[0]}}) {
    EXPECT_NEAR(se_small / se_large, 2.0, 0.1);
  }
  EXPECT_NEAR(small.reflectance[0], large.reflectance[0],
              4.0 * std::hypot(small.reflectance_stderr[0], large.reflectance_stderr[0]));
}

// ---------------------------------------------------------------------------------------------
// Interface

TEST(SlabInterface, ProgressAndCancel) {
  struct Recorder : Interrupter {
    std::vector<int> percents;
    int starts = 0, ends = 0;
    int cancel_after = -1;
    void start(const char*) override { ++starts; }
    void end() override { ++ends; }
    bool wasInterrupted(int percent) override {
      percents.push_back(percent);
      return cancel_after >= 0 && int(percents.size()) > cancel_after;
    }
  };
  const SlabSpec spec = homogeneous_slab({0.9}, {6.0}, 1.0);
  SlabOptions options;
  options.spp = 100000;
  Recorder progress;
  predict_slab(spec, options, progress);
  EXPECT_EQ(progress.starts, 1);
  EXPECT_EQ(progress.ends, 1);
  ASSERT_FALSE(progress.percents.empty());
  EXPECT_TRUE(std::is_sorted(progress.percents.begin(), progress.percents.end()));
  EXPECT_EQ(progress.percents.back(), 100);

  Recorder cancel;
  cancel.cancel_after = 1;
  EXPECT_THROW(predict_slab(spec, options, cancel), CancelledError);
  EXPECT_EQ(cancel.ends, 1);
}

TEST(SlabInterface, RejectsInvalidSpecs) {
  SlabOptions options;
  options.spp = 16;
  EXPECT_THROW(predict_slab(SlabSpec{}, options), Error);
  EXPECT_THROW(predict_slab(homogeneous_slab({1.2}, {6.0}, 1.0), options), Error);
  EXPECT_THROW(predict_slab(homogeneous_slab({0.5}, {-1.0}, 1.0), options), Error);
  EXPECT_THROW(predict_slab(homogeneous_slab({0.5}, {6.0}, 0.0), options), Error);
  EXPECT_THROW(predict_slab(homogeneous_slab({0.5}, {6.0}, 1.0, {1.0}), options), Error);
  EXPECT_THROW(predict_slab(homogeneous_slab({0.5, 0.6}, {6.0, 7.0, 8.0}, 1.0), options), Error);
  SlabSpec bad_ior = homogeneous_slab({0.5}, {6.0}, 1.0);
  bad_ior.index_of_refraction = 0.0;
  EXPECT_THROW(predict_slab(bad_ior, options), Error);
  options.spp = 1;
  EXPECT_THROW(predict_slab(homogeneous_slab({0.5}, {6.0}, 1.0), options), Error);
  // One value per list broadcasts to the channels the others give.
  options.spp = 16;
  EXPECT_EQ(
      predict_slab(homogeneous_slab({0.5}, {6.0, 9.0, 24.0}, 1.0), options).reflectance.size(), 3u);
}

}  // namespace
}  // namespace unscatter
