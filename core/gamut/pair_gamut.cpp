#include "core/gamut/pair_gamut.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

namespace unscatter {
namespace {

double cross(const glm::dvec2& o, const glm::dvec2& a, const glm::dvec2& b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

}  // namespace

PairHull convex_hull(std::vector<glm::dvec2> points) {
  std::sort(points.begin(), points.end(), [](const glm::dvec2& a, const glm::dvec2& b) {
    return a.x < b.x || (a.x == b.x && a.y < b.y);
  });
  points.erase(std::unique(points.begin(), points.end()), points.end());
  if (points.size() < 3) return points;
  PairHull hull(2 * points.size());
  size_t k = 0;
  for (size_t i = 0; i < points.size(); ++i) {  // lower chain
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], points[i]) <= 0.0) --k;
    hull[k++] = points[i];
  }
  for (size_t i = points.size() - 1, lower = k + 1; i-- > 0;) {  // upper chain
    while (k >= lower && cross(hull[k - 2], hull[k - 1], points[i]) <= 0.0) --k;
    hull[k++] = points[i];
  }
  hull.resize(k - 1);  // the last point is the first
  return hull;
}

bool hull_contains(const PairHull& hull, const glm::dvec2& point, double tolerance) {
  if (hull.empty()) return false;
  if (hull.size() == 1) return glm::length(hull[0] - point) <= tolerance;
  for (size_t i = 0; i < hull.size(); ++i) {
    const glm::dvec2& a = hull[i];
    const glm::dvec2& b = hull[(i + 1) % hull.size()];
    const double length = glm::length(b - a);
    if (cross(a, b, point) < -tolerance * std::max(length, 1e-300)) return false;
    if (hull.size() == 2) {  // a segment: also within its ends
      const double along = glm::dot(point - a, b - a) / (length * length);
      return std::abs(cross(a, b, point)) <= tolerance * length && along >= -tolerance &&
             along <= 1.0 + tolerance;
    }
  }
  return true;
}

glm::dvec2 hull_nearest(const PairHull& hull, const glm::dvec2& point) {
  if (hull.empty()) return point;
  if (hull.size() == 1) return hull[0];
  if (hull.size() > 2 && hull_contains(hull, point)) return point;
  glm::dvec2 best = hull[0];
  double best_d2 = glm::dot(point - best, point - best);
  const size_t edges = hull.size() == 2 ? 1 : hull.size();
  for (size_t i = 0; i < edges; ++i) {
    const glm::dvec2& a = hull[i];
    const glm::dvec2& b = hull[(i + 1) % hull.size()];
    const glm::dvec2 ab = b - a;
    const double l2 = glm::dot(ab, ab);
    const double t = l2 > 0.0 ? std::clamp(glm::dot(point - a, ab) / l2, 0.0, 1.0) : 0.0;
    const glm::dvec2 q = a + t * ab;
    const double d2 = glm::dot(point - q, point - q);
    if (d2 < best_d2) {
      best_d2 = d2;
      best = q;
    }
  }
  return best;
}

PairGamut symmetric_pair_gamut(const PairGamut& gamut) {
  PairGamut out = gamut;
  for (auto& per_channel : out.hulls)
    for (PairHull& hull : per_channel) {
      std::vector<glm::dvec2> points = hull;
      for (const glm::dvec2& p : hull) points.emplace_back(p.x, -p.y);
      PairHull both = convex_hull(points);
      // Cut at d = 0: the hull is symmetric, so its upper half is the upper vertices plus the
      // crossings of the d = 0 line.
      PairHull upper;
      for (size_t i = 0; i < both.size(); ++i) {
        const glm::dvec2& a = both[i];
        const glm::dvec2& b = both[(i + 1) % both.size()];
        if (a.y >= 0.0) upper.push_back(a);
        if ((a.y < 0.0) != (b.y < 0.0)) {
          const double t = a.y / (a.y - b.y);
          upper.emplace_back(a.x + t * (b.x - a.x), 0.0);
        }
      }
      hull = convex_hull(upper);
    }
  return out;
}

size_t PairGamut::thickness_index(double thickness_mm_value) const {
  size_t t = 0;
  while (t + 1 < thickness_mm.size() && thickness_mm[t + 1] <= thickness_mm_value) ++t;
  return t;
}

bool PairGamut::contains(size_t t, const glm::dvec3& c, const glm::dvec3& c_other,
                         double tolerance) const {
  for (int ch = 0; ch < 3; ++ch) {
    const glm::dvec2 p(0.5 * (c[ch] + c_other[ch]), std::abs(c[ch] - c_other[ch]));
    if (!hull_contains(hulls.at(t)[size_t(ch)], p, tolerance)) return false;
  }
  return true;
}

double PairGamut::max_difference(size_t t, int channel) const {
  double largest = 0.0;
  for (const glm::dvec2& v : hulls.at(t)[size_t(channel)]) largest = std::max(largest, v.y);
  return largest;
}

}  // namespace unscatter
