#pragma once
// The refinement loop (§5.5, DESIGN section 1): halftone the solution, predict every surface
// sample through the halftoned print, update the solution with Algorithm 1, repeat.
//
// Noise must not drive the update. Three things keep it out: common random numbers (every
// iteration draws path p of sample s from the same stream, so the prediction's noise does not
// change from one iteration to the next unless the print does), more paths as the loop goes on
// (`spp` doubles from `start_spp` to `spp`, reusing the earlier paths), and a small Gaussian
// filter on the residual over neighbouring samples of the same side, whose residual is then
// shrunk towards 0 by a multiple of its standard error (soft threshold): a difference the paths
// cannot tell from noise moves nothing. Without it, noise darkens white areas: a white voxel
// can be darkened but not lightened, so noise of either sign ends as net darkening.
#include <cstdint>
#include <functional>
#include <vector>

#include <glm/vec3.hpp>

#include "core/common/interrupter.h"
#include "core/correspond/iso_layers.h"
#include "core/halftone/printer_slices.h"
#include "core/predict/boundary.h"
#include "core/profile/printer_profile.h"
#include "core/refine/algorithm1.h"
#include "core/refine/initialize.h"
#include "core/voxelize/solution_grid.h"

namespace unscatter {

/// How the loop runs.
struct RefineLoopSettings {
  int iterations = 6;            ///< most updates of the solution
  std::uint64_t spp = 64;        ///< paths per sample and channel of the last iterations
  std::uint64_t start_spp = 16;  ///< ... of the first; doubled every second iteration
  std::uint64_t seed = 0;
  double converged_delta_e = 0.05;     ///< stop when the mean CIEDE2000 changes less than this
  double residual_sigma_voxels = 0.6;  ///< Gaussian filter of the residual; 0: none
  double noise_threshold = 1.5;  ///< soft threshold on the residual, in standard errors; 0: none
  RefineParameters parameters;
};

/// What one iteration measured (its prediction of the solution it started from).
struct IterationRecord {
  int iteration = 0;  ///< 0: the initial solution
  std::uint64_t spp = 0;
  double mean_delta_e = 0.0;  ///< CIEDE2000 of prediction against target, mean over samples
  double p95_delta_e = 0.0;
  double halftone_seconds = 0.0, predict_seconds = 0.0, refine_seconds = 0.0;
};

/// The loop's state: enough to resume after any finished iteration.
struct RefineLoopState {
  int next_iteration = 0;  ///< iterations done
  bool finished = false;
  SolutionValues values;  ///< the current solution
  SolutionValues best;    ///< the solution with the lowest predicted mean CIEDE2000 so far
  double best_mean_delta_e = -1.0;
  int best_iteration = -1;
  std::vector<IterationRecord> history;
};

/// Paths per sample of iteration `iteration` under `settings`.
std::uint64_t iteration_spp(const RefineLoopSettings& settings, int iteration);

/// CIEDE2000 between each target and prediction (clamped to [0, 1]) (linear RGB).
std::vector<double> delta_e_per_sample(const std::vector<glm::vec3>& targets,
                                       const std::vector<glm::dvec3>& predicted);

/// Runs the loop from `state` (fresh: values set, next_iteration 0) until `settings.iterations`
/// updates are done or the mean CIEDE2000 stops changing; `after_iteration` runs after each one
/// (a checkpoint). `targets` are the mapped targets, one per sample of `grid`. The solution left
/// in state.best is the one to print. Deterministic whatever the thread count; throws
/// CancelledError on interruption.
/// The update step: the solution from the (filtered) residual per sample. Algorithm 1 for the
/// compensate mode, the planar columns for the baseline.
using RefineUpdate =
    std::function<void(const std::vector<glm::dvec3>& residual, SolutionValues& values)>;

void run_refine_loop(const SolutionGrid& grid, const Correspondences& correspondences,
                     const std::vector<glm::vec3>& targets, const Boundary& boundary,
                     const PrinterGrid& printer, const PrinterProfile& profile,
                     const RefineLoopSettings& settings, const RefineUpdate& update,
                     RefineLoopState& state,
                     const std::function<void(const RefineLoopState&)>& after_iteration,
                     Interrupter& interrupter);

}  // namespace unscatter
