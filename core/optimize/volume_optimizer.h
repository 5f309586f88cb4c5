#pragma once
// The full-volume optimizer of paper §3.1: every voxel's albedo per channel of a slab test bed
// (slab_test_bed.h) fitted by least squares to the targets, within the box [min_albedo, 1].
//
// Method: projected Levenberg-Marquardt on the Monte Carlo residuals. Each evaluation predicts
// the bed with its Jacobian (same paths); variables at a bound whose gradient points out of the
// box are held; the step of the free ones is the damped minimum-norm one,
//   delta = -J^T (J J^T + mu I)^-1 r,
// solved in the space of the residuals (3 per sensor: far fewer than the variables) and
// projected onto the box. A step is kept only when it lowers the cost, else mu grows; the same
// seed at every evaluation (common random numbers) makes the cost a deterministic function of
// the albedos, so that comparison is not a coin toss. The final figures come from a prediction
// with another seed, so the noise the optimizer may have fitted does not flatter them.
// Metrics: L2 in linear RGB, or CIE76 (the residual in CIELAB, its Jacobian through the
// derivative of Lab at the prediction).
#include <cstdint>
#include <functional>
#include <vector>

#include "core/common/interrupter.h"
#include "core/halftone/cmykw_mixture.h"
#include "core/optimize/slab_test_bed.h"

namespace unscatter {

/// What the optimizer minimizes.
enum class VolumeMetric {
  LinearRgb,  ///< sum of squared linear RGB differences of appearance and target
  Cie76,      ///< sum of squared CIELAB distances (CIE dE76^2)
};

/// Where the optimizer starts (paper §3.1 tries several to hedge against local optima).
enum class VolumeStart {
  White,           ///< every voxel the bulk white
  Random,          ///< an appearance uniform in [0, 1] per voxel and channel, inverted
  ExtrudedTarget,  ///< every column its face's target (two-sided: each half its face's)
};

/// How the optimizer runs.
struct VolumeOptimizerOptions {
  VolumeMetric metric = VolumeMetric::LinearRgb;
  /// With a curve, the variables are appearances u in [0, 1], albedo = R^-1(white_reflectance
  /// * u) (the paper's inverse albedo mapping): a thick slab's appearance is then u itself, and
  /// the cost is far nearer quadratic than in the albedo, whose effect is steep near 1 and flat
  /// below 0.5. Without one (null), the albedos themselves. The curve must outlive the call.
  const ReflectanceCurve* curve = nullptr;
  int max_iterations = 30;
  /// Paths, seed and threads of every evaluation (its `gradient` is set as needed).
  TestBedOptions prediction;
  /// Paths and seed of the final, independent evaluation (0 paths: prediction.spp).
  std::uint64_t final_spp = 0;
  std::uint64_t final_seed = 0x5eed;
  /// Lower bound of the box: d C / d albedo = C n / albedo needs albedo > 0; 1e-4 absorbs
  /// 99.99 % at the first collision, as black as 0.
  double min_albedo = 1e-4;
  /// Stop when an accepted step lowers the cost by less than this share of it.
  double tolerance = 1e-3;
  /// Initial damping mu, as a share of the mean diagonal of J J^T.
  double initial_damping = 1.0;
  /// Rejected steps in a row (each raising mu 4x) before the optimizer stops.
  int max_rejections = 5;
};

/// What one iteration did.
struct VolumeIteration {
  int iteration = 0;     ///< 1, 2, ...
  double rms = 0.0;      ///< after the step, in the metric's units (see volume_rms)
  double cost = 0.0;     ///< 1/2 sum of squared residuals after the step
  double damping = 0.0;  ///< mu of the accepted step
  int rejected = 0;      ///< trial steps rejected before it
  int free_variables = 0;
  double predict_seconds = 0.0;  ///< evaluations (paths and Jacobian), rejected ones included
  double solve_seconds = 0.0;    ///< the normal equations
  double seconds = 0.0;
};

/// The optimizer's result.
struct VolumeOptimization {
  AlbedoVolume volume;
  /// The independent final prediction (final_spp, final_seed), without Jacobian.
  TestBedPrediction prediction;
  double rms = 0.0;                          ///< of `prediction`
  double start_rms = 0.0;                    ///< of the start, on the optimizer's own evaluation
  double start_seconds = 0.0;                ///< that evaluation's
  std::vector<glm::dvec3> start_appearance;  ///< that evaluation's appearance per sensor
  std::vector<VolumeIteration> iterations;
  bool converged = false;  ///< stopped by the tolerance or by rejections, not the cap
  double seconds = 0.0;
};

/// The albedo whose thick slab shows `appearance` (in [0, 1]; 1 = R_mc(1)) per channel.
glm::dvec3 albedo_for_appearance(const ReflectanceCurve& curve, double white_reflectance,
                                 const glm::dvec3& appearance);

/// A start of the optimizer (`seed` for VolumeStart::Random).
AlbedoVolume initial_volume(const SlabTestBed& bed, VolumeStart start,
                            const ReflectanceCurve& curve, std::uint64_t seed = 0);

/// RMS error of appearances against the bed's targets (sensor order): LinearRgb over every
/// channel of every sensor; Cie76 the root mean square dE76 over sensors.
double volume_rms(const SlabTestBed& bed, const std::vector<glm::dvec3>& appearance,
                  VolumeMetric metric);

/// Hears of an accepted iterate: what the iteration did, the albedos and their evaluation.
using VolumeIterationCallback =
    std::function<void(const VolumeIteration&, const AlbedoVolume&, const TestBedPrediction&)>;

/// Optimizes from `start` (clamped into the box). `on_iteration` hears of every iteration;
/// `interrupter` gets stage "test bed" per evaluation, and CancelledError ends the run (the
/// caller may keep the last iterate it heard of). Deterministic whatever the thread count.
VolumeOptimization optimize_volume(const SlabTestBed& bed, AlbedoVolume start,
                                   const VolumeOptimizerOptions& options = {},
                                   const VolumeIterationCallback& on_iteration = {},
                                   Interrupter& interrupter = null_interrupter());

/// Mean absorption (1 - albedo, over channels and voxels) of each depth layer, front first: where
/// the optimizer put its absorbers.
std::vector<double> absorption_by_layer(const SlabTestBed& bed, const AlbedoVolume& volume);

}  // namespace unscatter
