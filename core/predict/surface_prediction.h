#pragma once
// Predict (§5.4) for a whole print: the sensor of every surface sample (paper Fig. 7) walked
// through the halftoned material grid inside the clear coat's dielectric boundary, under
// uniform white light from all around, subsurface transport only.
#include <cstdint>
#include <glm/vec3.hpp>
#include <vector>

#include "core/common/interrupter.h"
#include "core/predict/boundary.h"
#include "core/predict/material_grid.h"
#include "core/predict/sample_ranks.h"
#include "core/predict/transport.h"
#include "core/profile/printer_profile.h"
#include "core/voxelize/solution_grid.h"

namespace unscatter {

/// How many paths and which random numbers.
struct SurfacePredictionOptions {
  std::uint64_t spp = 64;  ///< paths per sample and channel
  std::uint64_t seed = 0;
  /// Big steps through the deep homogeneous parts of the grid (shell tracing, shell_tracing.h;
  /// MaterialGrid::homogeneous_radius_mm and Boundary::clearance bound them). Off: every
  /// collision is walked (for checks against the plain walk).
  bool shell_tracing = true;
  /// The walk's speed-ups beyond big steps (BENCHMARKS.md "Faster walk"); each keeps the
  /// answer and changes only the cost. Off: the walk as it was before them, the baseline that
  /// tests/bench/sphere_predict_bench_test measures them against.
  bool fast_walk = true;
};

/// Predicted linear RGB per surface sample, with the standard error of each mean.
struct SurfacePrediction {
  std::vector<glm::dvec3> mean;
  std::vector<glm::dvec3> stderr_of_mean;
  TransportCounters counters;
  double seconds = 0.0;
  /// Seconds each rank spent walking its share (sample_ranks.h), in rank order: one entry
  /// without scale-out.
  std::vector<double> rank_busy_seconds;
};

/// Predicts every surface sample of `grid`: a path starts on the boundary above the sample
/// (Boundary::sensor_start), enters along minus the sample's normal with the Fresnel
/// transmittance at normal incidence, and brings its weight when it leaves by any face. Path p
/// of channel c of sample s draws from PathRng(seed, s, p, c), so the bytes of the result depend
/// only on the inputs, never on the thread count. Shared out over sample_ranks(): each rank walks
/// its blocks of samples and every rank returns the whole result, the same bytes as one process.
/// Throws CancelledError on interruption.
SurfacePrediction predict_surface_samples(const SolutionGrid& grid, const MaterialGrid& medium,
                                          const Boundary& boundary, const PrinterProfile& profile,
                                          const SurfacePredictionOptions& options,
                                          Interrupter& interrupter = null_interrupter());

}  // namespace unscatter
