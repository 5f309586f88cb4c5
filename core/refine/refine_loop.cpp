#include "core/refine/refine_loop.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include <glm/common.hpp>
#include <glm/exponential.hpp>
#include <glm/geometric.hpp>

#include "core/color/color.h"
#include "core/common/error.h"
#include "core/common/quantile.h"
#include "core/correspond/sample_filter.h"
#include "core/predict/material_grid.h"
#include "core/predict/surface_prediction.h"

namespace unscatter {
namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Names each stage of an iteration after the iteration ("iteration 2/6: predict"), so the
// progress line says where the loop is.
class IterationInterrupter : public Interrupter {
 public:
  IterationInterrupter(Interrupter& inner, std::string prefix)
      : inner_(inner), prefix_(std::move(prefix)) {}
  void start(const char* stage) override {
    name_ = prefix_ + stage;
    inner_.start(name_.c_str());
  }
  void end() override { inner_.end(); }
  bool wasInterrupted(int percent) override { return inner_.wasInterrupted(percent); }

 private:
  Interrupter& inner_;
  std::string prefix_, name_;
};

}  // namespace

std::uint64_t iteration_spp(const RefineLoopSettings& settings, int iteration) {
  std::uint64_t spp = std::max<std::uint64_t>(2, std::min(settings.start_spp, settings.spp));
  for (int i = 1; i < iteration && spp < settings.spp; i += 2) spp *= 2;
  return std::min(spp, settings.spp);
}

std::vector<double> delta_e_per_sample(const std::vector<glm::vec3>& targets,
                                       const std::vector<glm::dvec3>& predicted) {
  std::vector<double> delta_e(targets.size());
  for (size_t s = 0; s < targets.size(); ++s)
    delta_e[s] = ciede2000_linear_rgb(glm::dvec3(targets[s]), predicted[s]);
  return delta_e;
}

void run_refine_loop(const SolutionGrid& grid, const Correspondences& correspondences,
                     const std::vector<glm::vec3>& targets, const Boundary& boundary,
                     const PrinterGrid& printer, const PrinterProfile& profile,
                     const RefineLoopSettings& settings, const RefineUpdate& update,
                     RefineLoopState& state,
                     const std::function<void(const RefineLoopState&)>& after_iteration,
                     Interrupter& interrupter) {
  if (targets.size() != grid.samples.size())
    throw Error("refine: " + std::to_string(targets.size()) + " targets for " +
                std::to_string(grid.samples.size()) + " surface samples");
  if (state.values.size() != correspondences.size())
    throw Error("refine: the solution does not match the correspondences");
  const SampleFilter filter(grid, settings.residual_sigma_voxels);
  HalftoneOptions halftone;  // the solution decides every voxel: no fixed shell
  while (!state.finished) {
    const int it = state.next_iteration;
    IterationRecord record;
    record.iteration = it;
    record.spp = iteration_spp(settings, it);
    char prefix[96];
    if (state.history.empty())
      std::snprintf(prefix, sizeof prefix, "iteration %d/%d: ", it, settings.iterations);
    else
      std::snprintf(prefix, sizeof prefix, "iteration %d/%d (mean dE00 %.2f): ", it,
                    settings.iterations, state.history.back().mean_delta_e);
    IterationInterrupter progress(interrupter, prefix);

    auto started = std::chrono::steady_clock::now();
    const openvdb::Vec3SGrid::Ptr volume = solution_volume(grid, correspondences, state.values);
    const MaterialGrid medium =
        build_material_grid(grid, *volume, printer, halftone, profile, progress);
    record.halftone_seconds = seconds_since(started);

    SurfacePredictionOptions options;
    options.spp = record.spp;
    options.seed = settings.seed;  // common random numbers: the same streams every iteration
    const SurfacePrediction prediction =
        predict_surface_samples(grid, medium, boundary, profile, options, progress);
    record.predict_seconds = prediction.seconds;
    const std::vector<double> delta_e = delta_e_per_sample(targets, prediction.mean);
    for (double d : delta_e) record.mean_delta_e += d / double(delta_e.size());
    record.p95_delta_e = quantile(delta_e, 0.95);

    if (state.best_iteration < 0 || record.mean_delta_e < state.best_mean_delta_e) {
      state.best = state.values;
      state.best_mean_delta_e = record.mean_delta_e;
      state.best_iteration = it;
    }
    // Converged: the mean moved less than the threshold between two predictions at the full
    // paths (earlier, fewer paths make the mean mostly noise, which barely moves).
    const bool converged = !state.history.empty() && record.spp == settings.spp &&
                           state.history.back().spp == record.spp &&
                           std::abs(state.history.back().mean_delta_e - record.mean_delta_e) <
                               settings.converged_delta_e;
    if (it >= settings.iterations || converged) {
      state.history.push_back(record);
      state.finished = true;
      after_iteration(state);
      break;
    }
    started = std::chrono::steady_clock::now();
    std::vector<glm::dvec3> residual(targets.size());
    for (size_t s = 0; s < targets.size(); ++s)
      residual[s] = glm::dvec3(targets[s]) - prediction.mean[s];
    std::vector<glm::dvec3> filtered = filter.apply(residual);
    if (settings.noise_threshold > 0.0) {
      const std::vector<glm::dvec3> noise = filter.apply_to_stderr(prediction.stderr_of_mean);
      for (size_t s = 0; s < filtered.size(); ++s)
        for (int c = 0; c < 3; ++c) {
          const double t = settings.noise_threshold * noise[s][c];
          const double d = filtered[s][c];
          filtered[s][c] = d > t ? d - t : d < -t ? d + t : 0.0;
        }
    }
    update(filtered, state.values);
    record.refine_seconds = seconds_since(started);
    state.history.push_back(record);
    state.next_iteration = it + 1;
    if (interrupter.wasInterrupted(-1)) throw CancelledError("cancelled while refining");
    after_iteration(state);
  }
}

}  // namespace unscatter
