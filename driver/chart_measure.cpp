#include "driver/chart_measure.h"

#include <cmath>

#include "core/common/error.h"
#include "core/job/evaluation.h"

namespace unscatter {

std::optional<glm::dvec3> chart_model_point(const ChartDescription& chart, const JobState& job,
                                            UpAxis up, const glm::dvec3& printer_mm) {
  if (up != UpAxis::Y) return std::nullopt;
  const glm::dvec3& min = chart.bounds_min;
  const glm::dvec3& max = chart.bounds_max;
  const double model_width = max.x - min.x;
  if (!(model_width > 0.0)) return std::nullopt;
  // For y up the printer frame is (x, -z, y) * scale, moved so the coat's box starts at 0.
  const double scale = job.object_size_mm.x / model_width;
  return glm::dvec3(min.x + (printer_mm.x - job.coat_mm) / scale,
                    min.y + (printer_mm.z - job.coat_mm) / scale,
                    max.z - (printer_mm.y - job.coat_mm) / scale);
}

std::optional<double> chart_line_pair_contrast(const ChartDescription& chart,
                                               const std::string& feature_id, const JobState& job,
                                               UpAxis up,
                                               const std::vector<glm::dvec3>& predicted) {
  const ChartLinePairs* feature = chart.find_line_pairs(feature_id);
  if (!feature) return std::nullopt;
  const double x0 = feature->x0, z0 = feature->z0, x1 = feature->x1, z1 = feature->z1;
  const double period = feature->period_mm;
  const bool along_x = feature->along_x;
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

}  // namespace unscatter
