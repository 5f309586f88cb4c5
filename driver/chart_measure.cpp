#include "driver/chart_measure.h"

#include <cmath>
#include <fstream>

#include "core/common/error.h"
#include "core/job/evaluation.h"

namespace unscatter {

std::optional<glm::dvec3> chart_model_point(const nlohmann::json& chart, const JobState& job,
                                            UpAxis up, const glm::dvec3& printer_mm) {
  if (up != UpAxis::Y) return std::nullopt;
  const auto& lo = chart.at("bounds_mm").at("min");
  const auto& hi = chart.at("bounds_mm").at("max");
  const glm::dvec3 min(lo.at(0).get<double>(), lo.at(1).get<double>(), lo.at(2).get<double>());
  const glm::dvec3 max(hi.at(0).get<double>(), hi.at(1).get<double>(), hi.at(2).get<double>());
  const double model_width = max.x - min.x;
  if (!(model_width > 0.0)) return std::nullopt;
  // For y up the printer frame is (x, -z, y) * scale, moved so the coat's box starts at 0.
  const double scale = job.object_size_mm.x / model_width;
  return glm::dvec3(min.x + (printer_mm.x - job.coat_mm) / scale,
                    min.y + (printer_mm.z - job.coat_mm) / scale,
                    max.z - (printer_mm.y - job.coat_mm) / scale);
}

std::optional<double> chart_line_pair_contrast(const nlohmann::json& chart,
                                               const std::string& feature_id, const JobState& job,
                                               UpAxis up,
                                               const std::vector<glm::dvec3>& predicted) {
  const nlohmann::json* feature = nullptr;
  for (const auto& f : chart.at("features"))
    if (f.value("id", "") == feature_id) feature = &f;
  if (!feature || feature->value("kind", "") != "line_pairs") return std::nullopt;
  const auto& rect = feature->at("rect_mm");
  const double x0 = rect.at(0), z0 = rect.at(1), x1 = rect.at(2), z1 = rect.at(3);
  const double period = feature->at("period_mm");
  const bool along_x = feature->value("orientation", "x") == "x";
  // Half a period in from the rectangle's sides: the pattern's ends blur into the background.
  const double margin = 0.5 * period;
  std::vector<glm::dvec3> colours;
  std::vector<double> phase;
  for (size_t s = 0; s < job.grid.samples.size(); ++s) {
    const SurfaceSample& sample = job.grid.samples[s];
    if (sample.normal.z < 0.9f) continue;  // the top side (model +y is printer +z)
    const auto p = chart_model_point(chart, job, up, glm::dvec3(sample.position));
    if (!p) return std::nullopt;
    if (p->x < x0 + margin || p->x > x1 - margin || p->z < z0 + margin || p->z > z1 - margin)
      continue;
    colours.push_back(predicted[s]);
    phase.push_back(((along_x ? p->x - x0 : p->z - z0)) / period);
  }
  if (colours.empty()) return std::nullopt;
  return michelson_contrast(colours, phase);
}

nlohmann::json read_chart_description(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot read the chart description");
  nlohmann::json chart;
  try {
    chart = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path.string() + ": not valid JSON (" + std::string(e.what()) + ")");
  }
  if (!chart.is_object() || chart.value("format", "") != "unscatter-chart/1")
    throw InputError(path.string() + ": not a chart description (format is not unscatter-chart/1)");
  if (!chart.contains("bounds_mm") || !chart.contains("features") || !chart["features"].is_array())
    throw InputError(path.string() + ": chart description without bounds_mm or features");
  return chart;
}

}  // namespace unscatter
