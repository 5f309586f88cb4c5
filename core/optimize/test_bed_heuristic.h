#pragma once
// The heuristics of paper §3.2 on the full-volume optimizer's test bed, for comparison with it:
// the compensate loop's Algorithm 1 (iso-layers = the bed's depth layers, each voxel's nearest
// sample = the pixel of its column on the nearer face) and the planar update of Elek et al. 2017
// (two-sided: each face's columns reach half-way into the slab, the paper's "two halves run
// independently" on a prediction of the whole slab). A voxel's solution value v (the desired
// appearance) takes the albedo whose thick slab shows v, as the optimizer's starts do.
#include <cstdint>
#include <vector>

#include "core/common/interrupter.h"
#include "core/correspond/iso_layers.h"
#include "core/optimize/volume_optimizer.h"
#include "core/refine/algorithm1.h"
#include "core/refine/planar.h"

namespace unscatter {

/// Which update the heuristic runs.
enum class HeuristicUpdate { Algorithm1, Planar };

/// How the heuristic runs.
struct HeuristicOptions {
  HeuristicUpdate update = HeuristicUpdate::Algorithm1;
  int iterations = 12;  ///< updates (each after one prediction)
  RefineParameters parameters;
  /// The start: targets extruded this deep into white (§5.5), and at least into the first layer.
  double shell_depth_mm = 0.1;
  TestBedOptions prediction;    ///< paths and seed of every prediction (no gradient)
  std::uint64_t final_spp = 0;  ///< the independent final prediction (0: prediction.spp)
  std::uint64_t final_seed = 0x5eed;
  VolumeMetric metric = VolumeMetric::LinearRgb;  ///< of the reported RMS
};

/// The heuristic's best iterate (lowest RMS on its own predictions), predicted independently.
struct HeuristicResult {
  AlbedoVolume volume;
  TestBedPrediction prediction;
  double rms = 0.0;
  std::vector<double> rms_per_iteration;  ///< of each prediction, the start's first
  int best_iteration = 0;
  double seconds = 0.0;
};

/// The bed's voxels as correspondences (Correspondences::voxel holds (x, y, depth layer)).
Correspondences test_bed_correspondences(const SlabTestBed& bed);
/// The bed's planar columns: each sensor's voxel column from its face, half-way through a
/// two-sided bed, the whole optimized depth of a one-sided one.
PlanarColumns test_bed_planar_columns(const SlabTestBed& bed, const Correspondences& k);

/// Runs the heuristic on the bed (see the top of this file); `curve` maps appearance to albedo.
HeuristicResult run_test_bed_heuristic(const SlabTestBed& bed, const ReflectanceCurve& curve,
                                       const HeuristicOptions& options = {},
                                       Interrupter& interrupter = null_interrupter());

}  // namespace unscatter
