#include "formats/chart_json.h"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/common/error.h"

namespace unscatter {

namespace {

using nlohmann::json;

// `count` finite numbers of array `value`, or a thrown InputError naming `what`.
std::vector<double> finite_numbers(const json& value, size_t count, const std::string& label,
                                   const std::string& what) {
  if (!value.is_array() || value.size() != count)
    throw InputError(label + ": " + what + " must be an array of " + std::to_string(count) +
                     " numbers");
  std::vector<double> out;
  for (const json& v : value) {
    if (!v.is_number() || !std::isfinite(v.get<double>()))
      throw InputError(label + ": " + what + " must be finite numbers");
    out.push_back(v.get<double>());
  }
  return out;
}

// The string member `key` of `object`, `fallback` when absent; an InputError when it is there
// but not a string.
std::string string_member(const json& object, const char* key, const std::string& fallback,
                          const std::string& label, const std::string& what) {
  const auto it = object.find(key);
  if (it == object.end()) return fallback;
  if (!it->is_string()) throw InputError(label + ": " + what + "." + key + " must be a string");
  return it->get<std::string>();
}

}  // namespace

const ChartLinePairs* ChartDescription::find_line_pairs(const std::string& id) const {
  for (const ChartLinePairs& f : line_pairs)
    if (f.id == id) return &f;
  return nullptr;
}

ChartDescription parse_chart_description(const std::string& text, const std::string& label) {
  json chart;
  try {
    chart = json::parse(text);
  } catch (const json::exception& e) {
    throw InputError(label + ": not valid JSON (" + std::string(e.what()) + ")");
  }
  if (!chart.is_object() || !chart.contains("format") || chart["format"] != "unscatter-chart/1")
    throw InputError(label + ": not a chart description (format is not unscatter-chart/1)");
  if (!chart.contains("bounds_mm") || !chart["bounds_mm"].is_object() ||
      !chart.contains("features") || !chart["features"].is_array())
    throw InputError(label + ": chart description without bounds_mm or features");
  const json& bounds = chart["bounds_mm"];
  if (!bounds.contains("min") || !bounds.contains("max"))
    throw InputError(label + ": bounds_mm needs min and max");
  const auto lo = finite_numbers(bounds["min"], 3, label, "bounds_mm.min");
  const auto hi = finite_numbers(bounds["max"], 3, label, "bounds_mm.max");
  ChartDescription out;
  out.bounds_min = glm::dvec3(lo[0], lo[1], lo[2]);
  out.bounds_max = glm::dvec3(hi[0], hi[1], hi[2]);
  if (!(out.bounds_min.x < out.bounds_max.x))
    throw InputError(label + ": bounds_mm min.x must be below max.x");

  size_t index = 0;
  for (const json& feature : chart["features"]) {
    const std::string what = "features[" + std::to_string(index++) + "]";
    if (!feature.is_object()) throw InputError(label + ": " + what + " must be an object");
    const std::string kind = string_member(feature, "kind", "", label, what);
    const std::string id = string_member(feature, "id", "", label, what);
    if (kind != "line_pairs") continue;
    ChartLinePairs pairs;
    pairs.id = id;
    pairs.bottom = feature.contains("face") && feature["face"] == "bottom";
    if (!feature.contains("rect_mm") || !feature.contains("period_mm"))
      throw InputError(label + ": " + what + " (line_pairs) needs rect_mm and period_mm");
    const auto rect = finite_numbers(feature["rect_mm"], 4, label, what + ".rect_mm");
    pairs.x0 = rect[0], pairs.z0 = rect[1], pairs.x1 = rect[2], pairs.z1 = rect[3];
    if (!(pairs.x0 < pairs.x1) || !(pairs.z0 < pairs.z1))
      throw InputError(label + ": " + what + ".rect_mm must have x0 < x1 and z0 < z1");
    const auto period =
        finite_numbers(json::array({feature["period_mm"]}), 1, label, what + ".period_mm");
    if (!(period[0] > 0.0)) throw InputError(label + ": " + what + ".period_mm must be positive");
    pairs.period_mm = period[0];
    const std::string orientation = string_member(feature, "orientation", "x", label, what);
    if (orientation != "x" && orientation != "z")
      throw InputError(label + ": " + what + ".orientation must be \"x\" or \"z\"");
    pairs.along_x = orientation == "x";
    out.line_pairs.push_back(pairs);
  }
  return out;
}

ChartDescription read_chart_description(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot read the chart description");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_chart_description(text.str(), path.string());
}

}  // namespace unscatter
