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

double PairGamut::max_difference(size_t t, int channel) const {
  double largest = 0.0;
  for (const glm::dvec2& v : hulls.at(t)[size_t(channel)]) largest = std::max(largest, v.y);
  return largest;
}

}  // namespace unscatter
