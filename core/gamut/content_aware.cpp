#include "core/gamut/content_aware.h"

#include <algorithm>
#include <cmath>
#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <limits>
#include <numeric>
#include <optional>

#include "core/color/color.h"
#include "core/common/error.h"
#include "core/common/parallel_waves.h"
#include "core/correspond/sample_filter.h"

namespace unscatter {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The achievable colours of the printer gamut on a regular LCh lattice.
struct LchSampling {
  std::vector<glm::dvec3> lab, rgb;
};

LchSampling sample_lch(const PrinterGamut& gamut, const ContentAwareOptions& o) {
  LchSampling out;
  const double lo = gamut.empty() ? 0.0 : gamut.min_lightness();
  const double hi = gamut.empty() ? 100.0 : gamut.max_lightness();
  for (double l = lo; l <= hi + 1e-9; l += o.lightness_step)
    for (double c = 0.0; c <= 150.0; c += o.chroma_step)
      for (double h = 0.0; h < 360.0 - 1e-9; h += o.hue_step_deg) {
        const glm::dvec3 lab(l, c * std::cos(h * kPi / 180.0), c * std::sin(h * kPi / 180.0));
        const glm::dvec3 rgb = lab_to_linear_rgb(lab);
        if (glm::any(glm::lessThan(rgb, glm::dvec3(-1e-6))) ||
            glm::any(glm::greaterThan(rgb, glm::dvec3(1.0 + 1e-6))))
          continue;
        if (!gamut.empty() && !gamut.contains_lab(lab)) continue;
        out.lab.push_back(lab);
        out.rgb.push_back(glm::clamp(rgb, 0.0, 1.0));
        if (c == 0.0) break;  // one neutral per lightness
      }
  return out;
}

// The `count` sampled colours closest to `lab` in CIE94: the Euclidean distance (never below
// CIE94's) preselects four times as many.
std::vector<std::pair<double, size_t>> nearest(const LchSampling& lch, const glm::dvec3& lab,
                                               int count) {
  std::vector<std::pair<double, size_t>> euclid(lch.lab.size());
  for (size_t i = 0; i < lch.lab.size(); ++i) {
    const glm::dvec3 d = lch.lab[i] - lab;
    euclid[i] = {glm::dot(d, d), i};
  }
  const size_t pre = std::min(euclid.size(), size_t(4 * count));
  std::partial_sort(euclid.begin(), euclid.begin() + std::ptrdiff_t(pre), euclid.end());
  std::vector<std::pair<double, size_t>> out;
  for (size_t i = 0; i < pre; ++i)
    out.push_back({cie94(lab, lch.lab[euclid[i].second]), euclid[i].second});
  std::sort(out.begin(), out.end());
  out.resize(std::min(out.size(), size_t(count)));
  return out;
}

// The values y of one channel that a wall allows on the other face opposite x: the points
// ((x + y) / 2, |y - x|) lie on two rays from (x, 0), one for y above x and one below; each
// meets the convex hull in a segment of u = |y - x| (Cyrus-Beck). Returns the y in those
// segments closest to `wanted`, or nullopt when neither ray meets the hull.
std::optional<double> closest_allowed(const PairHull& hull, double x, double wanted) {
  if (hull.size() < 3) return std::nullopt;
  std::optional<double> best;
  for (const double sign : {1.0, -1.0}) {
    double u0 = 0.0, u1 = sign > 0.0 ? 1.0 - x : x;
    const glm::dvec2 p0(x, 0.0), dir(0.5 * sign, 1.0);
    for (size_t i = 0; i < hull.size() && u0 <= u1; ++i) {
      const glm::dvec2 a = hull[i], e = hull[(i + 1) % hull.size()] - a;
      const double f0 = e.x * (p0.y - a.y) - e.y * (p0.x - a.x);  // >= 0 inside
      const double slope = e.x * dir.y - e.y * dir.x;
      if (std::abs(slope) < 1e-15) {
        if (f0 < -1e-12) u1 = -1.0;
      } else if (slope > 0.0) {
        u0 = std::max(u0, -f0 / slope);
      } else {
        u1 = std::min(u1, -f0 / slope);
      }
    }
    if (u0 > u1) continue;
    const double lo = sign > 0.0 ? x + u0 : x - u1, hi = sign > 0.0 ? x + u1 : x - u0;
    const double y = std::clamp(wanted, lo, hi);
    if (!best || std::abs(y - wanted) < std::abs(*best - wanted)) best = y;
  }
  return best;
}

// The other face's colour closest (per channel) to `wanted` that the wall allows opposite `x`.
std::optional<glm::dvec3> allowed_opposite(const PairGamut& gamut, size_t t, const glm::dvec3& x,
                                           const glm::dvec3& wanted) {
  glm::dvec3 y(0.0);
  for (int c = 0; c < 3; ++c) {
    const auto v = closest_allowed(gamut.hulls[t][size_t(c)], x[c], wanted[c]);
    if (!v) return std::nullopt;
    y[c] = *v;
  }
  return y;
}

}  // namespace

ContentAwareMapping map_thin_pairs(const SolutionGrid& grid, const ThinParts& thin,
                                   const PairGamut& stored_pair_gamut,
                                   const PrinterGamut& printer_gamut,
                                   const std::vector<glm::vec3>& targets,
                                   const ContentAwareOptions& options, Interrupter& interrupter) {
  const PairGamut pair_gamut = symmetric_pair_gamut(stored_pair_gamut);
  if (pair_gamut.empty()) throw Error("content-aware gamut mapping: the profile has no pair gamut");
  const size_t n = grid.samples.size();
  if (targets.size() != n || thin.opposite.size() != n)
    throw Error("content-aware gamut mapping: targets and samples differ in number");
  ContentAwareMapping out;
  out.targets = targets;
  out.moved.assign(n, 0);
  std::vector<glm::dvec3> colours(targets.begin(), targets.end());
  const std::vector<glm::dvec3> smooth = smooth_over_surface(grid, colours, options.smoothing_mm);
  const LchSampling lch = sample_lch(printer_gamut, options);
  out.lch_samples = lch.lab.size();
  for (size_t s = 0; s < n; ++s) out.thin_pairs += thin.thin(s) && thin.opposite[s] >= 0 ? 1 : 0;

  auto map_one = [&](size_t s) {
    const int32_t o = thin.opposite[s];
    if (o < 0 || !thin.thin(s)) return;
    const glm::dvec3 a = glm::clamp(smooth[s], 0.0, 1.0);
    const glm::dvec3 b = glm::clamp(smooth[size_t(o)], 0.0, 1.0);
    const size_t t = pair_gamut.thickness_index(double(thin.thickness_mm[s]));
    if (pair_gamut.contains(t, a, b, 1e-6)) return;
    const glm::dvec3 lab_a = linear_rgb_to_lab(a), lab_b = linear_rgb_to_lab(b);
    // Always achievable: each channel's pair moved to the nearest point of its hull.
    glm::dvec3 best_a(0.0), best_b(0.0);
    for (int c = 0; c < 3; ++c) {
      const glm::dvec2 q = hull_nearest(pair_gamut.hulls[t][size_t(c)],
                                        glm::dvec2(0.5 * (a[c] + b[c]), std::abs(a[c] - b[c])));
      const double sign = a[c] >= b[c] ? 1.0 : -1.0;
      best_a[c] = std::clamp(q.x + 0.5 * sign * q.y, 0.0, 1.0);
      best_b[c] = std::clamp(q.x - 0.5 * sign * q.y, 0.0, 1.0);
    }
    auto squared = [](double x) { return x * x; };
    double best_cost = squared(cie94(lab_a, linear_rgb_to_lab(best_a))) +
                       squared(cie94(lab_b, linear_rgb_to_lab(best_b)));
    // Candidates: either face keeps its colour or takes one of its nearest achievable LCh
    // colours, and the other face takes the closest colour the wall allows opposite it.
    auto consider = [&](const glm::dvec3& x, bool x_is_a) {
      const glm::dvec3& other = x_is_a ? b : a;
      const auto y = allowed_opposite(pair_gamut, t, x, other);
      if (!y) return;
      const glm::dvec3& ca = x_is_a ? x : *y;
      const glm::dvec3& cb = x_is_a ? *y : x;
      const double cost = squared(cie94(lab_a, linear_rgb_to_lab(ca))) +
                          squared(cie94(lab_b, linear_rgb_to_lab(cb)));
      if (cost < best_cost) {
        best_cost = cost;
        best_a = ca;
        best_b = cb;
      }
    };
    consider(a, true);
    consider(b, false);
    // A pair far outside the wall's gamut (black over white at 0.5 mm) has its closest pair
    // far from both colours, beyond the nearest LCh samples, and the per-channel clip splits
    // the move evenly in linear RGB, which costs the dark face most: walk each face from its
    // colour towards its clip (in CIELAB and in linear RGB) and let the other face answer.
    const glm::dvec3 clip_a = best_a, clip_b = best_b;
    const glm::dvec3 lab_clip_a = linear_rgb_to_lab(clip_a), lab_clip_b = linear_rgb_to_lab(clip_b);
    for (int k = 1; k < options.line_steps; ++k) {
      const double f = double(k) / double(options.line_steps);
      consider(a + f * (clip_a - a), true);
      consider(b + f * (clip_b - b), false);
      consider(glm::clamp(lab_to_linear_rgb(lab_a + f * (lab_clip_a - lab_a)), 0.0, 1.0), true);
      consider(glm::clamp(lab_to_linear_rgb(lab_b + f * (lab_clip_b - lab_b)), 0.0, 1.0), false);
    }
    for (const auto& [d, i] : nearest(lch, lab_a, options.candidates))
      if (d * d < best_cost) consider(lch.rgb[i], true);
    for (const auto& [d, j] : nearest(lch, lab_b, options.candidates))
      if (d * d < best_cost) consider(lch.rgb[j], false);
    // Not clipped into the printer gamut again: the pair gamut's pairs are what the optimizer
    // reached with printable albedos, and a second clip would undo the pair.
    out.targets[s] = glm::vec3(glm::clamp(glm::dvec3(targets[s]) + best_a - a, 0.0, 1.0));
    out.moved[s] = 1;
  };
  const uint64_t block = 512;
  parallel_stage_in_waves((n + block - 1) / block, 0, interrupter, "content-aware gamut map",
                          "cancelled in the content-aware gamut mapping", [&](uint64_t b) {
                            for (size_t s = b * block; s < std::min<size_t>(n, (b + 1) * block);
                                 ++s)
                              map_one(s);
                          });
  out.moved_count = size_t(std::count(out.moved.begin(), out.moved.end(), uint8_t(1)));
  return out;
}

}  // namespace unscatter
