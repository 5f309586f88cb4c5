#pragma once
// Thick patches predicted the way they are printed (issue #13, item 1): a uniform mixture
// halftoned by the project's own print path (error diffusion at printer resolution, clear
// coat on top), walked by the whole-print engine under light from all around, and the top
// face's centre averaged. Unlike the tonal model, which mixes the materials' coefficients by
// their fractions, this sees what the voxels do: a sparse absorbing voxel shields part of
// itself.
#include <cstddef>
#include <cstdint>
#include <memory>

#include <glm/vec3.hpp>

#include "core/common/interrupter.h"
#include "core/predict/material_grid.h"
#include "core/profile/printer_profile.h"

namespace unscatter {

/// Keeps one stage on the progress line ("halftone patches 40%") while each patch's own stages
/// (voxelize, halftone, predict) run: theirs pass through for cancellation only.
class PatchInterrupter : public Interrupter {
 public:
  explicit PatchInterrupter(Interrupter& outer) : outer_(outer) {}
  /// The outer stage's progress, reported whenever a nested stage asks.
  void set_percent(int percent) { percent_ = percent; }
  bool wasInterrupted(int) override { return outer_.wasInterrupted(percent_); }

 private:
  Interrupter& outer_;
  int percent_ = 0;
};

/// The block a patch is predicted on and how many paths.
struct PatchPredictionOptions {
  /// Side of the square block [mm]: its sides must lie several diffusion lengths (about 1 mm
  /// in white) from the centre the sensors sit in.
  double width_mm = 14.0;
  /// Material thickness [mm]: optically thick (3 mm already is for every mixture of the
  /// reference materials; white core light reaching 5 mm changes R by < 0.001).
  double thickness_mm = 5.0;
  /// Black lining the block's sides and bottom [mm], inside its material thickness: light that
  /// enters there dies instead of reaching the sensors, and light that walks far from them is
  /// absorbed as a semi-infinite slab would lose it. 0 (default): a plain block, lit from all
  /// around as printed (white then shows brighter than the slab: its light crosses 5 mm); the
  /// calibration compares voxels with the homogeneous block of the same geometry, which
  /// cancels that.
  double liner_mm = 0.0;
  /// Side of the centre square of the top face whose surface samples are the sensors [mm].
  double sensor_mm = 3.0;
  std::uint64_t spp = 128;  ///< paths per sensor sample and channel
  std::uint64_t seed = 0;   ///< patch p draws from a seed of (seed, p): patches independent
};

/// What one patch looks like.
struct PatchPrediction {
  glm::dvec3 linear_rgb{0.0};      ///< mean over the sensor samples
  glm::dvec3 stderr_of_mean{0.0};  ///< standard error of that mean, per channel
  std::size_t samples = 0;         ///< sensor samples averaged
  double seconds = 0.0;            ///< halftoning and prediction
};

/// Predicts thick halftoned patches of one block geometry: the block is voxelized, its coat
/// boundary meshed and its sensors chosen once; each patch halftones and walks it anew.
/// predict() may be called from one thread at a time (the walk itself is parallel).
class PatchPredictor {
 public:
  /// Prepares the block for `profile`'s printer grid and coat. Throws Error on options out of
  /// range (a sensor square wider than the block, no thickness).
  PatchPredictor(const PrinterProfile& profile, const PatchPredictionOptions& options = {},
                 Interrupter& interrupter = null_interrupter());
  ~PatchPredictor();
  PatchPredictor(PatchPredictor&&) noexcept;
  PatchPredictor& operator=(PatchPredictor&&) noexcept;

  /// Patch number `patch` (its random numbers) of the uniform mixture `fractions`, with the
  /// materials of `optics` (the profile given at construction when null; another profile's
  /// materials must have the same roles: a synthetic printer, a fit's trial parameters).
  /// Deterministic whatever the thread count. Throws CancelledError when interrupted.
  PatchPrediction predict(const Cmykw& fractions, std::uint64_t patch,
                          const PrinterProfile* optics = nullptr,
                          Interrupter& interrupter = null_interrupter()) const;

  /// The same block (liner included) filled with one homogeneous material of extinction
  /// `sigma_t` [1/mm], single-scattering albedo `albedo` per channel and white's phase
  /// function, with
  /// patch `patch`'s random numbers: the tonal model's assumption in the same geometry, so that
  /// the difference to predict() is what the halftone does (common random numbers make it
  /// cheap to resolve), free of what the block's size does to near-white light.
  PatchPrediction predict_homogeneous(const glm::dvec3& sigma_t, const glm::dvec3& albedo,
                                      std::uint64_t patch, const PrinterProfile* optics = nullptr,
                                      Interrupter& interrupter = null_interrupter()) const;

  /// The voxels predict() walks for `fractions`: the block halftoned as a print's volume is.
  MaterialGrid print_mixture(const Cmykw& fractions,
                             Interrupter& interrupter = null_interrupter()) const;

  /// The block as a layer patch of the calibration chart prints it: `layer` in the top
  /// `layer_mm` of every column of the block's material (below the coat), `base` under it.
  /// The layer is whole printer layers, as the chart's slices are.
  MaterialGrid print_layer(MaterialRole layer, double layer_mm, MaterialRole base,
                           Interrupter& interrupter = null_interrupter()) const;

  /// Walks `voxels` (from print_mixture or print_layer) with the materials of `optics` (the
  /// constructor's profile when null) and patch `patch`'s random numbers: the voxels stay as
  /// printed while a fit tries materials. Deterministic whatever the thread count.
  PatchPrediction walk(const MaterialGrid& voxels, std::uint64_t patch,
                       const PrinterProfile* optics = nullptr,
                       Interrupter& interrupter = null_interrupter()) const;

  /// Number of sensor samples per patch.
  std::size_t sensor_samples() const;
  const PatchPredictionOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace unscatter
