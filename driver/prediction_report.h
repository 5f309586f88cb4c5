#pragma once
// `unscatter predict`: what the predictor says a print will look like, per surface sample,
// against the colour the texture asks for there. The numbers the compensation stage will drive
// down: an uncompensated (direct-mode) print washes out and blurs, and this report says by how
// much (CIEDE2000 between target and predicted colour under uniform white light).
#include <cstdint>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "core/predict/surface_prediction.h"
#include "core/voxelize/solution_grid.h"

namespace unscatter {

/// CIEDE2000 between each sample's target and predicted colour, summarised.
struct PredictionSummary {
  size_t samples = 0;
  double mean_delta_e = 0.0;
  double median_delta_e = 0.0;
  double p95_delta_e = 0.0;
  double max_delta_e = 0.0;
  glm::dvec3 mean_target{0.0};     ///< linear RGB, over the samples
  glm::dvec3 mean_predicted{0.0};  ///< linear RGB, over the samples
  double largest_stderr = 0.0;     ///< of any sample's channel
};

/// Writes `dir`/prediction.tsv (one row per sample: position, normal, target and predicted
/// linear RGB, standard errors, CIEDE2000) and `dir`/report.json (`job` merged with the
/// summary, spp, seed, seconds and the walk's counters). Written into `dir`.partial and renamed
/// at the end, so `dir` is either complete or absent; an existing `dir` is replaced only with
/// `replace`. Returns the summary it wrote. Throws OutputError.
PredictionSummary write_prediction_report(const std::filesystem::path& dir,
                                          const SolutionGrid& grid,
                                          const SurfacePrediction& prediction,
                                          const SurfacePredictionOptions& options,
                                          nlohmann::json job, bool replace);

}  // namespace unscatter
