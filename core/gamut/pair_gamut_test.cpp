#include "core/gamut/pair_gamut.h"

#include <gtest/gtest.h>

namespace unscatter {
namespace {

TEST(PairHull, ConvexHullOfASquareWithInnerAndEdgePoints) {
  const PairHull hull = convex_hull({{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0.5, 0.5}, {0.5, 0}, {0, 0}});
  // Counter-clockwise from the lowest-leftmost point; the edge midpoint and the inner point and
  // the duplicate are gone.
  const PairHull expected{{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  EXPECT_EQ(hull, expected);
  EXPECT_TRUE(hull_contains(hull, {0.5, 0.5}));
  EXPECT_TRUE(hull_contains(hull, {1.0, 0.3}));
  EXPECT_FALSE(hull_contains(hull, {1.01, 0.3}));
}

TEST(PairHull, DegenerateHulls) {
  EXPECT_EQ(convex_hull({}).size(), 0u);
  EXPECT_EQ(convex_hull({{0.2, 0.1}, {0.2, 0.1}}).size(), 1u);
  const PairHull segment = convex_hull({{0, 0}, {0.5, 0.5}, {1, 1}});
  ASSERT_EQ(segment.size(), 2u);
  EXPECT_TRUE(hull_contains(segment, {0.25, 0.25}, 1e-9));
  EXPECT_FALSE(hull_contains(segment, {1.5, 1.5}, 1e-9));
  EXPECT_FALSE(hull_contains(segment, {0.25, 0.3}, 1e-9));
}

TEST(PairGamut, LargestDifferencePerChannel) {
  PairGamut gamut;
  gamut.thickness_mm = {0.5};
  gamut.hulls.push_back(
      {PairHull{{0, 0}, {0.5, 0.4}, {1, 0}}, PairHull{{0.2, 0.1}}, PairHull{{0, 0}, {1, 0}}});
  EXPECT_DOUBLE_EQ(gamut.max_difference(0, 0), 0.4);
  EXPECT_DOUBLE_EQ(gamut.max_difference(0, 1), 0.1);
  EXPECT_DOUBLE_EQ(gamut.max_difference(0, 2), 0.0);
}

}  // namespace
}  // namespace unscatter
