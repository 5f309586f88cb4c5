#pragma once
// Reading a test chart's description (FILE.chart.json beside FILE.glb, written by
// `unscatter chart`; the format is documented in driver/chart_model.h): what the report
// measures, validated once so that measuring cannot meet a malformed value.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

namespace unscatter {

/// A line-pair feature: black and white lines of `period_mm` inside rect (x0, z0)-(x1, z1) of
/// the chart's top, model-frame millimetres.
struct ChartLinePairs {
  std::string id;
  double x0 = 0, z0 = 0, x1 = 0, z1 = 0;
  double period_mm = 0;
  bool along_x = true;  ///< black and white alternate along x (else along z)
  bool bottom = false;  ///< on the bottom face of a two-sided chart (else the top)
};

/// The parts of a chart description the report uses.
struct ChartDescription {
  glm::dvec3 bounds_min{0.0};  ///< model-frame mm
  glm::dvec3 bounds_max{0.0};
  std::vector<ChartLinePairs> line_pairs;

  /// The line-pair feature `id`, if the chart lists one.
  const ChartLinePairs* find_line_pairs(const std::string& id) const;
};

/// Parses `text` (named `label` in messages); throws InputError "<label>: <problem>" when it is
/// not JSON, not format unscatter-chart/1, or a value the report uses is missing or malformed
/// (bounds that are not 3 finite numbers with min < max, a line-pair rectangle that is not
/// 4 finite increasing numbers, a period that is not positive).
ChartDescription parse_chart_description(const std::string& text, const std::string& label);

/// Reads and parses FILE.chart.json; the error names the file.
ChartDescription read_chart_description(const std::filesystem::path& path);

}  // namespace unscatter
