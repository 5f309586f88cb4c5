// Benchmark (disabled in the suite): where the walk spends its events on the 2 cm bench sphere,
// per colour channel and depth below the coat's outer surface. Run as
//   build/tests/walk_profile_test --gtest_also_run_disabled_tests
// (UNSCATTER_BENCH_WALK=today for the walk without the fast walk's speed-ups). It walks every
// 97th surface sample at 16 paths, one thread, through a medium and a boundary that count each
// query: walked collisions, boundary rays (and how many found a crossing before the flight's
// end), clearance and homogeneous-radius look-ups. Depth comes from the distance field, which
// is exact only in its band: the last bin holds everything deeper than 0.7 mm.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "core/job/job.h"
#include "core/predict/print_walk.h"
#include "core/predict/surface_prediction.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {

constexpr int kDepthBins = 4;
constexpr std::array<double, kDepthBins - 1> kDepthEdgesMm = {0.12, 0.42, 0.7};
constexpr std::array<const char*, kDepthBins> kDepthNames = {"coat", "shell", "0.42-0.7", "deeper"};

struct QueryCounts {
  std::array<double, kDepthBins> collisions{}, rays{}, crossings{}, clearances{}, radii{};
};

// Counts per depth bin; the walk runs on one thread, so plain members do.
struct WalkProfile {
  const Boundary& boundary;
  QueryCounts* counts = nullptr;  // the channel being walked
  int bin(const glm::dvec3& p) const {
    const double depth = -boundary.signed_distance(p);
    int b = 0;
    while (b < kDepthBins - 1 && depth >= kDepthEdgesMm[size_t(b)]) ++b;
    return b;
  }
};

struct CountingMedium {
  const GridChannelMedium& medium;
  const WalkProfile& profile;
  double majorant() const { return medium.majorant(); }
  const ScatteringCoefficients& coefficients(const glm::dvec3& p) const {
    profile.counts->collisions[size_t(profile.bin(p))] += 1;
    return medium.coefficients(p);
  }
  double homogeneous_radius(const glm::dvec3& p) const {
    profile.counts->radii[size_t(profile.bin(p))] += 1;
    return medium.homogeneous_radius(p);
  }
};

struct CountingBoundary {
  const PrintBoundary& walls;
  const WalkProfile& profile;
  BoundaryHit intersect(const glm::dvec3& p, const glm::dvec3& d, double tmax) const {
    const size_t b = size_t(profile.bin(p));
    profile.counts->rays[b] += 1;
    const BoundaryHit hit = walls.intersect(p, d, tmax);
    if (hit.distance <= tmax) profile.counts->crossings[b] += 1;
    return hit;
  }
  double clearance(const glm::dvec3& p) const {
    profile.counts->clearances[size_t(profile.bin(p))] += 1;
    return walls.clearance(p);
  }
};

TEST(WalkProfile, DISABLED_TwoCentimetreSphere) {
  const PrinterProfile profile = testing::shipped_profile("j750");
  const JobState job = testing::banded_sphere_job(20.0, profile);
  const MaterialGrid grid = testing::job_material_grid(job, profile);
  const Boundary boundary(job.grid, profile.clear_coat_mm);
  const std::array<GridChannelMedium, 3> channels = {GridChannelMedium(grid, 0, true),
                                                     GridChannelMedium(grid, 1, true),
                                                     GridChannelMedium(grid, 2, true)};
  const char* walk_env = std::getenv("UNSCATTER_BENCH_WALK");
  const bool fast = !(walk_env && std::string(walk_env) == "today");
  const WalkSettings walk = prediction_walk_settings(profile, fast);
  const PrintBoundary walls(boundary);
  WalkProfile where{boundary};
  std::array<QueryCounts, 3> counts;
  std::array<TransportCounters, 3> counters;
  constexpr size_t kStride = 97;
  constexpr std::uint64_t kSpp = 16;
  for (size_t s = 0; s < job.grid.samples.size(); s += kStride) {
    const SurfaceSample& sample = job.grid.samples[s];
    const SensorStart start = boundary.sensor_start(sample);
    for (int c = 0; c < 3; ++c) {
      where.counts = &counts[size_t(c)];
      const CountingMedium medium{channels[size_t(c)], where};
      const CountingBoundary counted{walls, where};
      for (std::uint64_t p = 0; p < kSpp; ++p) {
        PathRng rng(0, s, p, std::uint64_t(c));
        trace_sensor_path(medium, counted, start.point, glm::dvec3(sample.normal), walk, rng,
                          counters[size_t(c)]);
      }
    }
  }
  std::printf("%s walk, per path:\n", fast ? "fast" : "today's");
  for (size_t c = 0; c < 3; ++c) {
    const TransportCounters& k = counters[c];
    const double paths = double(k.paths);
    std::printf(
        "channel %zu: %.0f paths, %.1f walked collisions (%.1f null), %.2f big steps standing "
        "for %.1f, %.2f reflections\n",
        c, paths, double(k.collisions()) / paths, double(k.null_collisions) / paths,
        double(k.shell_steps) / paths, double(k.shell_collisions) / paths,
        double(k.internal_reflections) / paths);
    for (size_t b = 0; b < kDepthBins; ++b) {
      const QueryCounts& q = counts[c];
      std::printf(
          "  %-9s collisions %6.2f  rays %5.2f (crossing %4.2f)  clearances %5.2f  radii %6.2f\n",
          kDepthNames[b], q.collisions[b] / paths, q.rays[b] / paths, q.crossings[b] / paths,
          q.clearances[b] / paths, q.radii[b] / paths);
    }
  }
}

}  // namespace
}  // namespace unscatter
