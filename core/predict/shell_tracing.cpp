#include "core/predict/shell_tracing.h"

#include <bit>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "core/predict/phase.h"
#include "core/predict/rng.h"
#include "core/predict/sampling_math.h"

namespace unscatter {
namespace {

// Seed of the tables: a constant, so every process and machine builds the same entries.
constexpr std::uint64_t kShellSeed = 0x5368656c6c5472ull;  // "ShellTr"

// One walk from the centre of a sphere of optical radius `radius` (sigma_t = 1), starting along
// +z, until it crosses the sphere; albedo 1 (absorption is applied as albedo^n by the caller).
ShellExit simulate_exit(const HenyeyGreenstein& phase, double radius, PathRng& rng,
                        const ExponentialZiggurat& exponential) {
  glm::dvec3 p{0.0}, d{0.0, 0.0, 1.0};
  const double r2 = radius * radius;
  std::uint32_t collisions = 0;
  for (;;) {
    const double t = sample_exponential(rng, exponential);
    const glm::dvec3 q = p + t * d;
    if (glm::dot(q, q) >= r2) {
      // Crossing along the flight: |p + s d| = R, the root s in (0, t].
      const double b = glm::dot(p, d);
      const double c = glm::dot(p, p) - r2;  // < 0 inside
      const double s = -b + std::sqrt(std::max(0.0, b * b - c));
      const glm::dvec3 e = glm::normalize(p + s * d);
      // Frame: e, t = +z's part orthogonal to e, e x t. At the poles (measure zero) any t.
      glm::dvec3 tangent = glm::dvec3{0.0, 0.0, 1.0} - e.z * e;
      const double tl = glm::length(tangent);
      tangent = tl > 1e-12 ? tangent / tl : glm::dvec3{1.0, 0.0, 0.0};
      const glm::dvec3 binormal = glm::cross(e, tangent);
      return {float(e.z), float(glm::dot(d, e)), float(glm::dot(d, tangent)),
              float(glm::dot(d, binormal)), collisions};
    }
    p = q;
    ++collisions;
    const double u1 = rng.uniform();
    const double u2 = rng.uniform();
    d = scatter_direction(phase, d, u1, u2);
  }
}

}  // namespace

ShellTables::ShellTables(double g) : g_(g) {
  static_cast<void>(HenyeyGreenstein(g));  // validates g now, not at the first big step
  for (int k = 0; k < kShellRadii; ++k)
    radii_[size_t(k)] = kShellMinRadius * std::pow(2.0, 0.5 * k);
  entries_.resize(size_t(kShellRadii) << kShellEntryBits);
}

void ShellTables::build(int k) const {
  std::call_once(once_[size_t(k)], [&] {
    const HenyeyGreenstein phase(g_);
    const ExponentialZiggurat& exponential = exponential_ziggurat();
    const std::uint64_t g_key = std::bit_cast<std::uint64_t>(g_);
    const size_t first = size_t(k) << kShellEntryBits;
    // Entry i is a pure function of (g, i): the same bytes for any thread count. Isolated, so
    // that while it waits this thread never picks up an outer task (a walk that could block
    // on this very table).
    tbb::this_task_arena::isolate([&] {
      tbb::parallel_for(tbb::blocked_range<size_t>(first, first + kShellEntries, 256),
                        [&](const tbb::blocked_range<size_t>& range) {
                          for (size_t i = range.begin(); i != range.end(); ++i) {
                            PathRng rng(kShellSeed, g_key, i, 0);
                            entries_[i] = simulate_exit(phase, radii_[size_t(k)], rng, exponential);
                          }
                        });
    });
    built_[size_t(k)].store(true, std::memory_order_release);
  });
}

double ShellTables::mean_collisions(int k) const {
  double sum = 0.0;
  for (std::uint32_t i = 0; i < kShellEntries; ++i) sum += entry(k, i).collisions;
  return sum / kShellEntries;
}

const ShellTables& ShellTables::for_g(double g) {
  static std::mutex mutex;
  static std::map<std::uint64_t, std::unique_ptr<ShellTables>> cache;
  const std::uint64_t key = std::bit_cast<std::uint64_t>(g);
  std::lock_guard<std::mutex> lock(mutex);
  auto& slot = cache[key];
  if (!slot) slot = std::make_unique<ShellTables>(g);
  return *slot;
}

}  // namespace unscatter
