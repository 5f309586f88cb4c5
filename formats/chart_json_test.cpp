// Chart descriptions: what `unscatter chart` writes parses to the line-pair feature the report
// measures; every malformed value the report would use is an InputError naming the file and
// the value, never an exception from deep inside a measurement.
#include "formats/chart_json.h"

#include <gtest/gtest.h>

#include "core/common/error.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {

TEST(ChartJson, ReadsWhatTheChartCommandWrites) {
  testing::TempDir dir;
  std::string log;
  ASSERT_EQ(testing::run_unscatter(
                "chart slab --extent-mm 6 --out '" + (dir.path / "slab.glb").string() + "'", &log),
            0)
      << log;
  const ChartDescription chart = read_chart_description(dir.path / "slab.chart.json");
  EXPECT_EQ(chart.bounds_min, glm::dvec3(-3, 0, -3));
  EXPECT_EQ(chart.bounds_max, glm::dvec3(3, 5, 3));
  const ChartLinePairs* pairs = chart.find_line_pairs("line_pairs_0p5mm");
  ASSERT_NE(pairs, nullptr);
  EXPECT_EQ(pairs->period_mm, 0.5);
  EXPECT_LT(pairs->x0, pairs->x1);
  EXPECT_EQ(chart.find_line_pairs("edge"), nullptr);  // an edge, not line pairs
}

TEST(ChartJson, KeepsTheFacesOfATwoSidedChartApart) {
  const ChartDescription chart = parse_chart_description(
      R"({"format": "unscatter-chart/1", "bounds_mm": {"min": [0, 0, 0], "max": [1, 1, 1]},
          "features": [
            {"kind": "line_pairs", "id": "top", "rect_mm": [0, 0, 1, 1], "period_mm": 0.5},
            {"kind": "line_pairs", "id": "under", "face": "bottom", "rect_mm": [0, 0, 1, 1],
             "period_mm": 0.5, "orientation": "z"}]})",
      "wall.chart.json");
  ASSERT_NE(chart.find_line_pairs("under"), nullptr);
  EXPECT_TRUE(chart.find_line_pairs("under")->bottom);
  EXPECT_FALSE(chart.find_line_pairs("under")->along_x);
  EXPECT_FALSE(chart.find_line_pairs("top")->bottom);
}

TEST(ChartJson, MalformedValuesAreInputErrors) {
  const std::string head =
      R"({"format": "unscatter-chart/1", "bounds_mm": {"min": [0, 0, 0], "max": [1, 1, 1]},)";
  const struct {
    std::string text, expected;
  } cases[] = {
      {"{", "not valid JSON"},
      {R"({"format": 7})", "not a chart description"},
      {R"({"format": "unscatter-chart/1", "features": []})", "without bounds_mm or features"},
      {R"({"format": "unscatter-chart/1", "bounds_mm": {"min": [0, 0]}, "features": []})",
       "bounds_mm needs min and max"},
      {R"({"format": "unscatter-chart/1", "bounds_mm": {"min": [0, 0], "max": [1, 1, 1]},
           "features": []})",
       "bounds_mm.min must be an array of 3 numbers"},
      {R"({"format": "unscatter-chart/1", "bounds_mm": {"min": [2, 0, 0], "max": [1, 1, 1]},
           "features": []})",
       "min.x must be below max.x"},
      {head + R"("features": [3]})", "features[0] must be an object"},
      {head + R"("features": [{"kind": 1}]})", "features[0].kind must be a string"},
      {head + R"("features": [{"kind": "line_pairs", "rect_mm": [0, 0, 1, 1]}]})",
       "needs rect_mm and period_mm"},
      {head + R"("features": [{"kind": "line_pairs", "rect_mm": [0, 0, 1, "1"],
                                "period_mm": 1}]})",
       "features[0].rect_mm must be finite numbers"},
      {head + R"("features": [{"kind": "line_pairs", "rect_mm": [1, 0, 0, 1],
                                "period_mm": 1}]})",
       "x0 < x1"},
      {head + R"("features": [{"kind": "line_pairs", "rect_mm": [0, 0, 1, 1],
                                "period_mm": 0}]})",
       "period_mm must be positive"},
      {head + R"("features": [{"kind": "line_pairs", "rect_mm": [0, 0, 1, 1],
                                "period_mm": 1, "orientation": "y"}]})",
       "orientation must be"},
  };
  for (const auto& c : cases) {
    try {
      parse_chart_description(c.text, "bad.chart.json");
      ADD_FAILURE() << c.text << " parsed";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind("bad.chart.json: ", 0), 0u) << what;
      EXPECT_NE(what.find(c.expected), std::string::npos) << what;
    }
  }
}

}  // namespace
}  // namespace unscatter
