#pragma once
// The pair gamut of thin walls (paper §6.1, DESIGN section 4 "Content-aware gamut"): which pairs
// of colours (c on one face, c' on the other) a two-sided wall of a given thickness can show,
// per channel, as the convex hull of ((c + c') / 2, |c - c'|) over every pair the full-volume
// optimizer reached (calibration/pair_gamut_calibration.h makes it). A thin wall cannot hold a
// large difference: the hulls shrink towards |c - c'| = 0 as the wall thins.
#include <array>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

namespace unscatter {

/// A convex polygon in the (mean, difference) plane, counter-clockwise, first vertex not
/// repeated; one vertex or two for degenerate hulls.
using PairHull = std::vector<glm::dvec2>;

/// The convex hull of `points` (Andrew's monotone chain; collinear points dropped).
PairHull convex_hull(std::vector<glm::dvec2> points);

/// Whether `point` lies in `hull` (edges included, to `tolerance`).
bool hull_contains(const PairHull& hull, const glm::dvec2& point, double tolerance = 1e-12);

/// The point of `hull` closest to `point` (itself when inside).
glm::dvec2 hull_nearest(const PairHull& hull, const glm::dvec2& point);

struct PairGamut;
/// The pair gamut with each hull closed over both orders of the pair: a wall turned over shows
/// (c', c) for (c, c'), so the hull of the signed differences is symmetric about 0 and the
/// pairs between an iterate and its mirror (down to equal colours, which no iterate hits
/// exactly) are achievable too. The hulls keep |c - c'| >= 0.
PairGamut symmetric_pair_gamut(const PairGamut& gamut);

/// The pair gamut of one profile: a hull per thickness and channel.
struct PairGamut {
  std::vector<double> thickness_mm;            ///< increasing
  std::vector<std::array<PairHull, 3>> hulls;  ///< per thickness, per R, G, B

  bool empty() const { return thickness_mm.empty(); }
  /// The index of the hulls for a wall `thickness_mm` thick: the thickest stored one not above
  /// it (a thinner wall holds less, so this errs towards the achievable), the thinnest below
  /// the range. Needs a non-empty gamut.
  size_t thickness_index(double thickness_mm) const;
  /// Whether the pair (c on one face, c' on the other) lies in every channel's hull at
  /// thickness index `t`.
  bool contains(size_t t, const glm::dvec3& c, const glm::dvec3& c_other,
                double tolerance = 1e-9) const;
  /// The largest |c - c'| of channel `channel` at thickness index `t`.
  double max_difference(size_t t, int channel) const;
};

}  // namespace unscatter
