#pragma once
// The full-volume optimization's test bed (paper §3.1, Fig. 2): a laterally infinite slab whose
// voxels carry a continuous albedo per channel, predicted with the derivative of every surface
// value with respect to every voxel's albedo.
//
// Layout: a region of interest of roi x roi voxels at the solution pitch, with `layers` depth
// layers spanning the optimized depth (layer thickness = depth / layers), laterally extended by
// edge padding ("repeat": a point beside the region takes the albedo of the nearest edge voxel,
// so the padding belongs to the edge voxels' variables). One-sided: the layers sit under the
// front face with white bulk behind them down to the back face; two-sided: the layers fill the
// slab and a target lies on each face. sigma_t is fixed (the white material's), faces are smooth
// dielectrics, light comes from all around (a path counts whichever face it leaves by).
//
// Gradient: albedo only weights a path (weight *= albedo at each real collision; the walk's
// geometry never depends on it), so a path's contribution C = w0 * prod albedo has
// dC / d albedo_v = C * n_v / albedo_v, with n_v the path's real collisions in voxel v. The walk
// reports each collision to an observer (transport.h, WalkObserver), which records the voxel:
// path replay reduced to its backward pass, on the very paths of the prediction. Russian roulette
// rescales weights only, so C * n_v / albedo_v stays unbiased under it.
#include <array>
#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include "core/common/interrupter.h"
#include "core/predict/transport.h"

namespace unscatter {

/// Which faces carry a target.
enum class TestBedSides {
  OneSided,  ///< the front face; white bulk behind the optimized layers
  TwoSided,  ///< front and back; the optimized layers fill the slab
};

/// What lies beside the region of interest.
enum class TestBedEdges {
  Repeat,    ///< edge padding: the nearest edge voxel's column (paper §3.1)
  Periodic,  ///< the region repeated: a laterally infinite periodic structure
};

/// The test bed's geometry, materials and targets.
struct SlabTestBed {
  double thickness_mm = 10.0;      ///< the slab, face to face (0.25 to 10 mm)
  int roi = 16;                    ///< region of interest: roi x roi pixels and voxel columns
  double pitch_mm = 25.4 / 300.0;  ///< lateral voxel size (the solution pitch of a J750)
  int layers = 32;                 ///< depth layers (8, 16 or 32 in the paper)
  /// One-sided: depth of the optimized layers below the front face [mm] (at most the thickness);
  /// two-sided: ignored, the layers span the whole slab.
  double optimized_depth_mm = 32 * 25.4 / 300.0;
  TestBedSides sides = TestBedSides::OneSided;
  TestBedEdges edges = TestBedEdges::Repeat;
  glm::dvec3 sigma_t{6.0, 9.0, 24.0};  ///< extinction per channel [1/mm], the white's
  double g = 0.4;                      ///< Henyey-Greenstein anisotropy
  double index_of_refraction = 1.5;
  glm::dvec3 bulk_albedo{0.99947};  ///< one-sided: the white behind the layers
  /// Targets, linear RGB in [0, 1], roi * roi each, row by row (index y * roi + x); the back
  /// target (two-sided) is indexed by the same lateral voxel column it lies on.
  std::vector<glm::dvec3> front_target;
  std::vector<glm::dvec3> back_target;
  /// What a thick slab of albedo 1 reflects (R_mc(1), the Fresnel transmittance 0.96): a
  /// prediction divided by it is the appearance compared with a target.
  double white_reflectance = 0.96;

  /// Throws Error naming the field when the bed is not valid (sizes, ranges, target counts).
  void validate() const;
  /// Depth the layers span [mm].
  double depth_mm() const;
  double layer_mm() const { return depth_mm() / layers; }
  int voxels() const { return roi * roi * layers; }
  /// Sensors: the front pixels, then (two-sided) the back pixels.
  int sensors() const { return roi * roi * (sides == TestBedSides::TwoSided ? 2 : 1); }
  /// Voxel index of column (x, y) at depth layer z (0 under the front face).
  int voxel(int x, int y, int z) const { return (z * roi + y) * roi + x; }
  /// Whether depth layer z belongs to the back face's half (two-sided beds only).
  bool back_half(int z) const { return sides == TestBedSides::TwoSided && 2 * z >= layers; }
  /// The target of every sensor, in sensor order.
  std::vector<glm::dvec3> targets() const;
};

/// Albedo per voxel and channel (SlabTestBed::voxel order).
using AlbedoVolume = std::vector<glm::dvec3>;

/// How to predict the test bed.
struct TestBedOptions {
  std::uint64_t spp = 256;  ///< paths per sensor and channel (>= 2)
  std::uint64_t seed = 0;
  int threads = 0;       ///< 0: the current TBB arena
  bool gradient = true;  ///< also compute the Jacobian
  /// Weight below which Russian roulette plays (WalkSettings::roulette_weight; 0: never, a path
  /// then ends only where it leaves). The optimizer compares predictions of nearby albedos with
  /// the same random numbers; a roulette decision flips as the weights move, and each flip moves
  /// the estimate by about this threshold, so the bed plays it 10x lower than whole prints do
  /// (kRouletteWeight), which keeps the estimate nearly smooth in the albedos. At 0 it is smooth.
  double roulette_weight = 0.05;
};

/// The prediction of every sensor and, with TestBedOptions::gradient, its Jacobian.
struct TestBedPrediction {
  /// Appearance per sensor (reflectance / white_reflectance), linear RGB.
  std::vector<glm::dvec3> appearance;
  std::vector<glm::dvec3> appearance_stderr;
  /// d appearance[s][c] / d albedo[v][c] per channel c, row-major: [s * voxels + v]. A channel's
  /// appearance depends on that channel's albedos only (paths are traced per channel).
  std::array<std::vector<double>, 3> jacobian;
  TransportCounters counters;
  double seconds = 0.0;
};

/// Predicts `volume` in `bed` (see the top of this file). The same bytes for the same inputs
/// whatever the thread count; stage "test bed" on `interrupter` (CancelledError when it asks to
/// stop); Error on an invalid bed or a volume of the wrong size or with albedos outside [0, 1].
TestBedPrediction predict_test_bed(const SlabTestBed& bed, const AlbedoVolume& volume,
                                   const TestBedOptions& options = {},
                                   Interrupter& interrupter = null_interrupter());

}  // namespace unscatter
