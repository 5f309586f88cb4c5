#include "core/correspond/multi_surface.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <glm/geometric.hpp>
#include <numeric>

#include "core/common/parallel_waves.h"
#include "core/predict/rng.h"

namespace unscatter {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Spherical Fibonacci directions: near-uniform, deterministic.
std::vector<glm::dvec3> fibonacci_sphere(int count) {
  std::vector<glm::dvec3> d(size_t(std::max(count, 1)));
  const double golden = kPi * (3.0 - std::sqrt(5.0));
  for (size_t i = 0; i < d.size(); ++i) {
    const double z = 1.0 - (2.0 * double(i) + 1.0) / double(d.size());
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    d[i] = glm::dvec3(r * std::cos(golden * double(i)), r * std::sin(golden * double(i)), z);
  }
  return d;
}

// A direction from the von Mises-Fisher distribution of mean `mu` and concentration `kappa`
// (Wood 1994, specialised to the sphere).
glm::dvec3 sample_vmf(const glm::dvec3& mu, double kappa, PathRng& rng) {
  const double u = rng.uniform_open();
  const double w =
      std::clamp(1.0 + std::log(u + (1.0 - u) * std::exp(-2.0 * kappa)) / kappa, -1.0, 1.0);
  const double phi = 2.0 * kPi * rng.uniform();
  const glm::dvec3 a = std::abs(mu.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
  const glm::dvec3 t1 = glm::normalize(glm::cross(mu, a));
  const glm::dvec3 t2 = glm::cross(mu, t1);
  const double s = std::sqrt(std::max(0.0, 1.0 - w * w));
  return glm::normalize(w * mu + s * (std::cos(phi) * t1 + std::sin(phi) * t2));
}

struct Candidate {
  glm::dvec3 direction{0.0};
  double distance = 0.0;
  glm::dvec3 point{0.0};
  glm::dvec3 normal{0.0};
};

// One side of the part as the rays see it.
struct Lobe {
  std::vector<Candidate> candidates;  ///< sorted by distance once refined
  glm::dvec3 normal{0.0};             ///< of its first candidate: the side's orientation
};

int find_root(std::vector<int>& parent, int i) {
  while (parent[size_t(i)] != i) i = parent[size_t(i)] = parent[size_t(parent[size_t(i)])];
  return i;
}

bool by_distance(const Candidate& a, const Candidate& b) {
  return a.distance < b.distance || (a.distance == b.distance && a.direction.x < b.direction.x);
}

}  // namespace

size_t compute_further_correspondences(const SolutionGrid& grid, const MeshRays& rays,
                                       const SampleLocator& locator, const ThinParts& thin,
                                       const MultiSurfaceOptions& options, Correspondences& k,
                                       Interrupter& interrupter) {
  std::array<int32_t, Correspondences::kFurther> none;
  none.fill(-1);
  k.further.assign(k.size(), none);
  std::array<float, Correspondences::kFurther> no_distance;
  no_distance.fill(0.0f);
  k.further_mm.assign(k.size(), no_distance);
  const std::vector<glm::dvec3> uniform = fibonacci_sphere(options.directions);
  // Neighbouring uniform directions are about sqrt(4 pi / n) apart; hits within 1.5 of that
  // belong to one lobe when their surfaces agree.
  const double spacing = std::sqrt(4.0 * kPi / double(uniform.size()));
  const double neighbour_cos = std::cos(1.5 * spacing);
  const double separation_mm = options.separation_voxels * grid.voxel_mm;
  const double tnear = 1e-4;

  auto voxel_work = [&](size_t i) {
    const int32_t s0 = k.nearest[i];
    if (s0 < 0 || k.depth_mm[i] < 0.0f || !thin.thin(size_t(s0))) return;
    const double reach = thin.thin_mm - double(k.depth_mm[i]);
    if (reach <= 0.0) return;
    const glm::dvec3 n0 = glm::normalize(glm::dvec3(grid.samples[size_t(s0)].normal));
    const openvdb::Coord& v = k.voxel[i];
    const glm::dvec3 x = glm::dvec3(v.x(), v.y(), v.z()) * grid.voxel_mm;
    // A hit counts when the ray leaves the part there through another side than the nearest.
    auto cast = [&](const glm::dvec3& d) -> std::optional<Candidate> {
      const auto hit = rays.intersect(x, d, reach, tnear);
      if (!hit || glm::dot(hit->normal, d) <= 0.0 || glm::dot(hit->normal, n0) >= 0.0)
        return std::nullopt;
      return Candidate{d, hit->distance, hit->point, hit->normal};
    };
    std::vector<Candidate> first;
    for (const glm::dvec3& d : uniform)
      if (auto c = cast(d)) first.push_back(*c);
    if (first.empty()) return;

    // Cluster the first round's hits: neighbouring directions on agreeing surfaces.
    std::vector<int> parent(first.size());
    std::iota(parent.begin(), parent.end(), 0);
    for (size_t a = 0; a < first.size(); ++a)
      for (size_t b = a + 1; b < first.size(); ++b)
        if (glm::dot(first[a].direction, first[b].direction) > neighbour_cos &&
            glm::dot(first[a].normal, first[b].normal) > 0.7)
          parent[size_t(find_root(parent, int(a)))] = find_root(parent, int(b));
    std::vector<Lobe> lobes;
    std::vector<int> lobe_of(first.size(), -1);
    for (size_t a = 0; a < first.size(); ++a) {
      const int r = find_root(parent, int(a));
      if (lobe_of[size_t(r)] < 0) {
        lobe_of[size_t(r)] = int(lobes.size());
        lobes.emplace_back();
        lobes.back().normal = first[size_t(r)].normal;
      }
      lobes[size_t(lobe_of[size_t(r)])].candidates.push_back(first[a]);
    }

    // Refine each lobe towards its side's closest point.
    PathRng rng(options.seed, uint64_t(i), 0, 0x6d756c7469ull);
    for (Lobe& lobe : lobes) {
      std::sort(lobe.candidates.begin(), lobe.candidates.end(), by_distance);
      for (int round = 0; round < options.rounds; ++round) {
        const size_t t = std::min(lobe.candidates.size(), size_t(std::max(options.tau, 1)));
        glm::dvec3 sum(0.0);
        for (size_t c = 0; c < t; ++c) sum += lobe.candidates[c].direction;
        const double length = glm::length(sum);
        if (!(length > 0.0)) break;
        const glm::dvec3 mu = sum / length;
        // Concentration from the mean resultant length (Banerjee et al. 2005), no wider than the
        // first round's spacing, no narrower than a hundredth of it.
        const double rbar = std::min(length / double(t), 0.999999);
        const double kappa = std::clamp(rbar * (3.0 - rbar * rbar) / (1.0 - rbar * rbar),
                                        1.0 / (spacing * spacing), 1.0e4 / (spacing * spacing));
        const double best_before = lobe.candidates.front().distance;
        for (int j = 0; j < options.round_samples; ++j) {
          const auto c = cast(sample_vmf(mu, kappa, rng));
          if (c && glm::dot(c->normal, lobe.normal) > 0.7) lobe.candidates.push_back(*c);
        }
        std::sort(lobe.candidates.begin(), lobe.candidates.end(), by_distance);
        if (lobe.candidates.front().distance >= best_before - 1e-6 * grid.voxel_mm && round >= 1)
          break;
      }
    }
    std::sort(lobes.begin(), lobes.end(), [](const Lobe& a, const Lobe& b) {
      return by_distance(a.candidates.front(), b.candidates.front());
    });

    // Lobes whose closest points meet are one side; keep the samples of well-separated sides.
    std::vector<glm::dvec3> kept_points;
    int count = 0;
    for (const Lobe& lobe : lobes) {
      const Candidate& best = lobe.candidates.front();
      bool merged = false;
      for (const glm::dvec3& p : kept_points)
        merged = merged || glm::length(p - best.point) < separation_mm;
      if (merged) continue;
      const int32_t s = locator.closest(best.point, best.normal, n0);
      if (s < 0 || s == s0) continue;
      bool repeated = false;
      for (int c = 0; c < count; ++c) repeated = repeated || k.further[i][size_t(c)] == s;
      if (repeated) continue;
      kept_points.push_back(best.point);
      k.further_mm[i][size_t(count)] = float(best.distance);
      k.further[i][size_t(count++)] = s;
      if (count == Correspondences::kFurther) break;
    }
  };

  const uint64_t block = 256;
  parallel_stage_in_waves(
      (k.size() + block - 1) / block, 0, interrupter, "multi-surface correspondences",
      "cancelled in the multi-surface correspondences", [&](uint64_t b) {
        for (size_t i = b * block; i < std::min<size_t>(k.size(), (b + 1) * block); ++i)
          voxel_work(i);
      });
  return size_t(std::count_if(k.further.begin(), k.further.end(),
                              [](const auto& further) { return further[0] >= 0; }));
}

}  // namespace unscatter
