#include "core/scene/mesh_repair.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstdio>
#include <glm/geometric.hpp>
#include <limits>
#include <numeric>
#include <unordered_map>

#include "core/scene/winding_number.h"

namespace unscatter {
namespace {

// Loops of open edges next to boundary triangles (holes); those of sheets are their outline.
// Each open edge runs one way (its triangle's winding), so following edge ends traces each
// loop; holes that touch at a corner are traced as separate loops where the walk allows.
void measure_holes(const WeldedMesh& welded, MeshRepair& repair) {
  std::unordered_map<uint64_t, std::pair<uint32_t, uint32_t>> edges;  // edge -> (uses, triangle)
  edges.reserve(welded.triangles.size() * 3);
  for (size_t t = 0; t < welded.triangles.size(); ++t) {
    const glm::uvec3 w = welded.triangles[t];
    if (w.x == w.y || w.y == w.z || w.x == w.z) continue;
    for (int e = 0; e < 3; ++e) {
      uint32_t i = w[e], j = w[(e + 1) % 3];
      if (i > j) std::swap(i, j);
      auto& use = edges[(uint64_t(i) << 32) | j];
      ++use.first;
      use.second = uint32_t(t);
    }
  }
  // Open boundary edges, directed as their triangle winds them, by start vertex.
  std::unordered_multimap<uint32_t, uint32_t> next;
  for (const auto& [edge, use] : edges) {
    if (use.first != 1 || repair.role[use.second] != TriangleRole::Boundary) continue;
    const glm::uvec3 w = welded.triangles[use.second];
    const uint32_t lo = uint32_t(edge >> 32), hi = uint32_t(edge);
    for (int e = 0; e < 3; ++e)
      if ((w[e] == lo && w[(e + 1) % 3] == hi) || (w[e] == hi && w[(e + 1) % 3] == lo))
        next.emplace(w[e], w[(e + 1) % 3]);
  }
  // Walk in a fixed order (smallest start vertex first) so the result does not depend on the
  // hash map's iteration order.
  std::vector<uint32_t> starts;
  for (const auto& [from, to] : next) starts.push_back(from);
  std::sort(starts.begin(), starts.end());
  for (uint32_t start : starts) {
    auto first = next.find(start);
    if (first == next.end()) continue;
    glm::dvec3 lo(welded.points[start]), hi = lo;
    uint32_t at = first->second;
    next.erase(first);
    for (size_t steps = 0; at != start && steps < welded.points.size(); ++steps) {
      lo = glm::min(lo, glm::dvec3(welded.points[at]));
      hi = glm::max(hi, glm::dvec3(welded.points[at]));
      auto step = next.find(at);
      if (step == next.end()) break;  // a non-manifold corner ends the walk
      at = step->second;
      next.erase(step);
    }
    ++repair.hole_loops;
    repair.widest_hole_mm = std::max(repair.widest_hole_mm, 0.5 * glm::length(hi - lo));
  }
}

}  // namespace

MeshRepair analyse_inside_outside(const WeldedMesh& welded, double sheet_mm) {
  MeshRepair repair;
  repair.sheet_mm = sheet_mm;
  repair.pieces = welded.components;
  repair.needed = !is_single_closed_shell(welded);
  if (!repair.needed) return repair;

  const WindingNumber winding(welded.points, welded.triangles);
  repair.role.assign(welded.triangles.size(), TriangleRole::Boundary);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, welded.triangles.size(), 256),
                    [&](const tbb::blocked_range<size_t>& range) {
                      for (size_t t = range.begin(); t != range.end(); ++t) {
                        const glm::uvec3 w = welded.triangles[t];
                        const double w_mid = winding.across(glm::dvec3(welded.points[w.x]),
                                                            glm::dvec3(welded.points[w.y]),
                                                            glm::dvec3(welded.points[w.z]));
                        if (w_mid >= 0.75)
                          repair.role[t] = TriangleRole::Internal;
                        else if (w_mid < 0.25)
                          repair.role[t] = TriangleRole::Sheet;
                      }
                    });
  for (TriangleRole role : repair.role) {
    repair.internal_triangles += role == TriangleRole::Internal;
    repair.sheet_triangles += role == TriangleRole::Sheet;
  }
  measure_holes(welded, repair);
  return repair;
}

std::string MeshRepair::summary() const {
  if (!needed) return "";
  std::string text;
  auto add = [&](const std::string& part) { text += (text.empty() ? "" : "; ") + part; };
  char buffer[160];
  if (hole_loops > 0) {
    std::snprintf(buffer, sizeof buffer, "closed %zu hole%s (widest %.2f mm across)", hole_loops,
                  hole_loops == 1 ? "" : "s", 2.0 * widest_hole_mm);
    add(buffer);
  }
  if (internal_triangles > 0)
    add("left out " + std::to_string(internal_triangles) +
        " triangles inside other parts (overlaps or self-intersections)");
  if (sheet_triangles > 0) {
    if (sheet_mm > 0.0) {
      std::snprintf(buffer, sizeof buffer,
                    "thickened %zu triangles of open sheets to %.2f mm, texture on both faces",
                    sheet_triangles, sheet_mm);
      add(buffer);
    } else {
      add("left out " + std::to_string(sheet_triangles) +
          " triangles of open sheets (--sheet-mm 0)");
    }
  }
  return text;
}

}  // namespace unscatter
