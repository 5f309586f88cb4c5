// Benchmarks of the Monte Carlo transport core (slab part), written as
// disabled gtest cases so that the build makes them with the suite but ctest skips them. Run:
//   tests/bench/transport_bench.sh [BUILD]
// or  BUILD/tests/transport_bench_test --gtest_also_run_disabled_tests
//
//  - Throughput: paths/s and real / null collisions/s on a white slab (albedo 0.99947 and the
//    calibrated ~0.9998, sigma_t 6 / 9 / 24 1/mm, g 0.4, n 1.5, 10 mm: 60 / 90 / 240 mean free
//    paths, semi-infinite for these paths), 2 threads, with and without a 0.12 mm clear coat
//    (whose null collisions show up), with and without big steps (shell tracing), next to a
//    plain walk written without care (std::mt19937, libm calls, a virtual medium) measured in
//    the same run.
//  - The adding-doubling table at 10x the paths of the test suite (standard error ~0.0003).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_reduce.h>

#include "core/predict/shell_tracing.h"
#include "core/predict/slab.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {

// A plain delta-tracking walk as one would first write it: a virtual medium, std::mt19937_64
// through uniform_real_distribution, std::log / std::cos / std::sin, a fresh boundary test per
// step. Same physics as trace_path (Fresnel exits, albedo weighting, the same roulette), so its
// collisions per path match and only the cost per collision differs.
struct PlainMedium {
  virtual ~PlainMedium() = default;
  virtual double sigma_t(double z) const = 0;
  virtual double albedo(double z) const = 0;
  virtual double g(double z) const = 0;
};
struct PlainHomogeneous : PlainMedium {
  double s, a, gg;
  PlainHomogeneous(double s_, double a_, double g_) : s(s_), a(a_), gg(g_) {}
  double sigma_t(double) const override { return s; }
  double albedo(double) const override { return a; }
  double g(double) const override { return gg; }
};

std::uint64_t plain_walk(const PlainMedium& medium, double majorant, double thickness,
                         std::mt19937_64& gen, double& contribution) {
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  double x = 0, y = 0, z = 0, dx = 0, dy = 0, dz = -1, w = 0.96;
  std::uint64_t collisions = 0;
  for (;;) {
    const double t = -std::log(1.0 - uniform(gen)) / majorant;
    const double zn = z + t * dz;
    if (zn > 0.0 || zn < -thickness) {
      const double plane = zn > 0.0 ? 0.0 : -thickness;
      const double tb = (plane - z) / dz;
      x += tb * dx, y += tb * dy, z = plane;
      const double ci = std::abs(dz), st2 = 2.25 * (1.0 - ci * ci);
      double f = 1.0;
      if (st2 < 1.0) {
        const double ct = std::sqrt(1.0 - st2);
        const double rs = (1.5 * ci - ct) / (1.5 * ci + ct), rp = (ci - 1.5 * ct) / (ci + 1.5 * ct);
        f = 0.5 * (rs * rs + rp * rp);
      }
      if (uniform(gen) < f) {
        dz = -dz;
        continue;
      }
      contribution = w;
      return collisions;
    }
    x += t * dx, y += t * dy, z = zn;
    ++collisions;
    if (uniform(gen) * majorant >= medium.sigma_t(z)) continue;
    w *= medium.albedo(z);
    if (w < 0.5) {
      if (uniform(gen) * 0.5 >= w) {
        contribution = 0.0;
        return collisions;
      }
      w = 0.5;
    }
    const double g = medium.g(z);
    const double s = (1 - g * g) / (1 - g + 2 * g * uniform(gen));
    const double ct = (1 + g * g - s * s) / (2 * g);
    const double st = std::sqrt(1 - ct * ct), phi = 2 * M_PI * uniform(gen);
    const double cp = std::cos(phi), sp = std::sin(phi);
    if (std::abs(dz) > 0.99999) {
      dx = st * cp, dy = st * sp, dz = ct * (dz > 0 ? 1 : -1);
    } else {
      const double tmp = std::sqrt(1 - dz * dz);
      const double nx = st * (dx * dz * cp - dy * sp) / tmp + dx * ct;
      const double ny = st * (dy * dz * cp + dx * sp) / tmp + dy * ct;
      const double nz = -st * cp * tmp + dz * ct;
      dx = nx, dy = ny, dz = nz;
    }
  }
}

struct Throughput {
  double seconds = 0, paths = 0, collisions = 0;
};

Throughput run_plain(double albedo, double sigma_t, double thickness, std::uint64_t paths) {
  const PlainHomogeneous medium(sigma_t, albedo, 0.4);
  const auto start = std::chrono::steady_clock::now();
  const double collisions = tbb::parallel_reduce(
      tbb::blocked_range<std::uint64_t>(0, paths, 256), 0.0,
      [&](const tbb::blocked_range<std::uint64_t>& range, double sum) {
        std::mt19937_64 gen(range.begin());
        for (std::uint64_t i = range.begin(); i != range.end(); ++i) {
          double c;
          sum += double(plain_walk(medium, sigma_t, thickness, gen, c));
        }
        return sum;
      },
      [](double a, double b) { return a + b; });
  Throughput t;
  t.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  t.paths = double(paths);
  t.collisions = collisions;
  return t;
}

TEST(TransportBench, DISABLED_WhiteSlabThroughput) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  const std::uint64_t spp = 40000;
  // Build every radius's table now (once per process; timed separately below), so that the
  // rows measure the walk only.
  const ShellTables& tables_04 = ShellTables::for_g(0.4);
  for (int k = 0; k < kShellRadii; ++k) tables_04.mean_collisions(k);
  std::printf("white slab, 10 mm, g 0.4, n 1.5, %llu paths per channel, 2 threads\n",
              static_cast<unsigned long long>(spp));
  std::printf("%-8s %-5s %-3s %-6s %9s %9s %8s %9s %9s %10s %9s\n", "albedo", "coat", "ch",
              "shells", "paths/s", "coll/path", "steps/p", "real M/s", "null M/s", "plain M/s",
              "speed-up");
  for (double albedo : {0.99947, 0.9998}) {
    for (double coat : {0.0, 0.12}) {
      const double sigma_t[3] = {6.0, 9.0, 24.0};
      for (int c = 0; c < 3; ++c) {
        SlabSpec spec = homogeneous_slab({albedo}, {sigma_t[c]}, 10.0, {0.4});
        spec.coat_top_mm = spec.coat_bottom_mm = coat;
        double plain_paths_per_s = 0.0;
        for (bool shells : {false, true}) {
          SlabOptions options;
          options.spp = spp;
          options.shell_tracing = shells;
          const SlabResult r = predict_slab(spec, options);
          const double paths_per_s = double(r.counters.paths) / r.seconds;
          const double real = double(r.counters.real_collisions) / r.seconds * 1e-6;
          const double null = double(r.counters.null_collisions) / r.seconds * 1e-6;
          const double per_path = double(r.counters.collisions()) / double(r.counters.paths);
          const double steps = double(r.counters.shell_steps) / double(r.counters.paths);
          std::string plain = "-", ratio = "-";
          char buffer[64];
          if (!shells && coat == 0.0) {
            // The careless walk on the same slab (no coat: it knows no layers).
            const Throughput p = run_plain(albedo, sigma_t[c], 10.0, spp / 4);
            const double plain_rate = p.collisions / p.seconds * 1e-6;
            std::snprintf(buffer, sizeof buffer, "%.2f", plain_rate);
            plain = buffer;
            std::snprintf(buffer, sizeof buffer, "%.2fx", (real + null) / plain_rate);
            ratio = buffer;
          }
          if (!shells) plain_paths_per_s = paths_per_s;
          if (shells) {
            // Paths per second against the same engine without big steps, back to back.
            std::snprintf(buffer, sizeof buffer, "%.2fx", paths_per_s / plain_paths_per_s);
            ratio = buffer;
          }
          std::printf("%-8g %-5g %-3s %-6s %9.0f %9.1f %8.1f %9.2f %9.2f %10s %9s  R %.4f\n",
                      albedo, coat, c == 0 ? "R" : (c == 1 ? "G" : "B"), shells ? "on" : "off",
                      paths_per_s, per_path, steps, real, null, plain.c_str(), ratio.c_str(),
                      r.reflectance[0]);
        }
      }
    }
  }
  std::printf(
      "speed-up: shells off = collisions/s over the careless walk's; shells on = paths/s "
      "over shells off\n");
  const auto start = std::chrono::steady_clock::now();
  const ShellTables tables(0.5);
  for (int k = 0; k < kShellRadii; ++k) tables.mean_collisions(k);
  std::printf("building one g's shell tables (all %d radii, 2 threads): %.2f s\n", kShellRadii,
              std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
}

TEST(TransportBench, DISABLED_AddingDoublingLong) {
  // Every row at 10x the test suite's paths (standard error ~0.0003, max 0.0003 x sqrt(1.1)).
  UNSCATTER_SHARED_DATA(data);
  std::ifstream in(data / "reference" / "slab_reflectance_adding_doubling.tsv");
  std::string line;
  double worst = 0.0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream ss(line);
    double a, b, g, n, ur1, ut1, r_diffuse, r_uniform;
    ss >> a >> b >> g >> n >> ur1 >> ut1 >> r_diffuse >> r_uniform;
    SlabSpec spec = homogeneous_slab({a}, {6.0}, b / 6.0, {g});
    spec.index_of_refraction = n;
    double variance = 0.0;
    for (double r : {r_uniform, r_diffuse, ut1}) variance = std::max(variance, 0.96 * r - r * r);
    SlabOptions options;
    options.spp = std::max<std::uint64_t>(40960, std::uint64_t(variance / (0.0003 * 0.0003)));
    options.seed = 1000;
    const SlabResult r = predict_slab(spec, options);
    const double z_all = (r.reflectance_all[0] - r_uniform) / r.reflectance_all_stderr[0];
    const double z_top = (r.reflectance_top[0] - r_diffuse) / r.reflectance_top_stderr[0];
    std::printf(
        "a=%-7g b=%-5g all %.5f (ref %.5f, se %.5f, z %+.1f)  top %.5f (ref %.5f, se %.5f, z "
        "%+.1f)  %.1f s\n",
        a, b, r.reflectance_all[0], r_uniform, r.reflectance_all_stderr[0], z_all,
        r.reflectance_top[0], r_diffuse, r.reflectance_top_stderr[0], z_top, r.seconds);
    worst = std::max({worst, std::abs(r.reflectance_all[0] - r_uniform),
                      std::abs(r.reflectance_top[0] - r_diffuse)});
    // The table carries 5 decimals (rounding 5e-6); ad's 32-point quadrature is good to ~1e-4.
    EXPECT_NEAR(r.reflectance_all[0], r_uniform,
                std::max(3.0 * r.reflectance_all_stderr[0], 0.001));
    EXPECT_NEAR(r.reflectance_top[0], r_diffuse,
                std::max(3.0 * r.reflectance_top_stderr[0], 0.001));
  }
  std::printf("largest |MC - AD|: %.5f\n", worst);
}

}  // namespace
}  // namespace unscatter
