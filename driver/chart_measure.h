#pragma once
// Measurements of a job on the project's test charts (driver/chart_model.h): where a chart
// feature lies among the job's surface samples, and the Michelson contrast of its line pairs in
// a prediction.
#include <optional>
#include <string>
#include <vector>

#include "core/job/job.h"
#include "formats/chart_json.h"

namespace unscatter {

/// Model-frame millimetres of a printer-frame point of the job, for a chart model placed with
/// `up` (only y up, the glTF convention the charts use, is supported: nullopt otherwise).
std::optional<glm::dvec3> chart_model_point(const ChartDescription& chart, const JobState& job,
                                            UpAxis up, const glm::dvec3& printer_mm);

/// Michelson contrast of the line-pair feature `feature_id` of `chart` in `predicted` (linear
/// RGB per surface sample of `job`): the samples on the chart's top side inside the feature,
/// by their phase within the period (michelson_contrast in core/job/evaluation.h). nullopt when
/// the chart has no such feature or no sample falls on it.
std::optional<double> chart_line_pair_contrast(const ChartDescription& chart,
                                               const std::string& feature_id, const JobState& job,
                                               UpAxis up, const std::vector<glm::dvec3>& predicted);

}  // namespace unscatter
