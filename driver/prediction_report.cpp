#include "driver/prediction_report.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <system_error>
#include <vector>

#include "core/color/color.h"
#include "core/common/error.h"
#include "core/common/quantile.h"
#include "core/refine/refine_loop.h"
#include "formats/atomic_output.h"
#include "formats/json_text.h"

namespace unscatter {

namespace fs = std::filesystem;

namespace {

void write_tsv(const fs::path& path, const SolutionGrid& grid, const SurfacePrediction& prediction,
               const std::vector<double>& delta_e) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw OutputError(path.string() + ": cannot create");
  out << "# unscatter predict: linear RGB under uniform white light, subsurface only; "
         "positions [mm] in the printer frame\n"
         "sample\tx\ty\tz\tnx\tny\tnz\ttarget_r\ttarget_g\ttarget_b\tpredicted_r\tpredicted_g\t"
         "predicted_b\tstderr_r\tstderr_g\tstderr_b\tdelta_e00\n";
  char row[512];
  for (size_t s = 0; s < grid.samples.size(); ++s) {
    const SurfaceSample& q = grid.samples[s];
    const glm::dvec3& m = prediction.mean[s];
    const glm::dvec3& e = prediction.stderr_of_mean[s];
    std::snprintf(row, sizeof row,
                  "%zu\t%.4f\t%.4f\t%.4f\t%.4f\t%.4f\t%.4f\t%.5f\t%.5f\t%.5f\t%.5f\t%.5f\t%.5f\t"
                  "%.5f\t%.5f\t%.5f\t%.3f\n",
                  s, q.position.x, q.position.y, q.position.z, q.normal.x, q.normal.y, q.normal.z,
                  q.target.x, q.target.y, q.target.z, m.x, m.y, m.z, e.x, e.y, e.z, delta_e[s]);
    out << row;
  }
  out.flush();
  if (!out) throw OutputError(path.string() + ": write failed");
}

// The summary, from each sample's CIEDE2000 (taken by value: sorted here).
PredictionSummary summarize(const SolutionGrid& grid, const SurfacePrediction& prediction,
                            std::vector<double> delta_e) {
  PredictionSummary summary;
  summary.samples = grid.samples.size();
  if (summary.samples == 0) return summary;
  const double n = double(summary.samples);
  for (size_t s = 0; s < summary.samples; ++s) {
    summary.mean_delta_e += delta_e[s] / n;
    summary.mean_target += glm::dvec3(grid.samples[s].target) / n;
    summary.mean_predicted += prediction.mean[s] / n;
    for (int c = 0; c < 3; ++c)
      summary.largest_stderr = std::max(summary.largest_stderr, prediction.stderr_of_mean[s][c]);
  }
  std::sort(delta_e.begin(), delta_e.end());
  summary.median_delta_e = sorted_quantile(delta_e, 0.5);
  summary.p95_delta_e = sorted_quantile(delta_e, 0.95);
  summary.max_delta_e = delta_e.back();
  return summary;
}

}  // namespace

PredictionSummary write_prediction_report(const fs::path& dir, const SolutionGrid& grid,
                                          const SurfacePrediction& prediction,
                                          const SurfacePredictionOptions& options,
                                          nlohmann::json job, bool replace) {
  if (prediction.mean.size() != grid.samples.size())
    throw Error("prediction report: " + std::to_string(prediction.mean.size()) +
                " predictions for " + std::to_string(grid.samples.size()) + " samples");
  std::error_code ec;
  if (fs::exists(dir, ec) && !replace)
    throw OutputError(dir.string() + ": already exists (use --force to replace it)");
  const fs::path partial = partial_path(dir);
  fs::remove_all(partial, ec);
  try {
    fs::create_directories(partial);
    const std::vector<double> delta_e = delta_e_per_sample(grid.targets(), prediction.mean);
    write_tsv(partial / "prediction.tsv", grid, prediction, delta_e);

    const PredictionSummary s = summarize(grid, prediction, delta_e);
    const TransportCounters& k = prediction.counters;
    job["prediction"] = {
        {"samples", s.samples},
        {"spp", options.spp},
        {"seed", options.seed},
        {"big_steps", options.shell_tracing},
        {"fast_walk", options.fast_walk},
        {"seconds", prediction.seconds},
        {"largest_stderr", s.largest_stderr},
        {"delta_e00",
         {{"mean", s.mean_delta_e},
          {"median", s.median_delta_e},
          {"p95", s.p95_delta_e},
          {"max", s.max_delta_e}}},
        {"mean_linear_rgb",
         {{"target", {s.mean_target.x, s.mean_target.y, s.mean_target.z}},
          {"predicted", {s.mean_predicted.x, s.mean_predicted.y, s.mean_predicted.z}}}},
        {"counters",
         {{"paths", k.paths},
          {"real_collisions", k.real_collisions},
          {"null_collisions", k.null_collisions},
          {"big_steps", k.shell_steps},
          {"collisions_in_big_steps", k.shell_collisions},
          {"boundary_hits", k.boundary_hits},
          {"truncated", k.truncated}}},
        // Seconds each process spent walking its share (one entry without scale-out).
        {"rank_busy_seconds", prediction.rank_busy_seconds}};
    {
      std::ofstream out(partial / "report.json", std::ios::binary);
      out << json_text(job, 2) << "\n";
      out.flush();
      if (!out) throw OutputError((partial / "report.json").string() + ": write failed");
    }
    commit_partial_folder(partial, dir);
    return s;
  } catch (const fs::filesystem_error& e) {
    fs::remove_all(partial, ec);
    throw OutputError(dir.string() + ": " + e.code().message());
  } catch (...) {
    fs::remove_all(partial, ec);
    throw;
  }
}

}  // namespace unscatter
