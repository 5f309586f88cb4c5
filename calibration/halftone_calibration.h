#pragma once
// The halftone-aware tonal model (issue #13, item 1): thick single-ink patches halftoned and
// predicted as printed (patch_prediction.h) give each ink's effective fraction per channel
// (HalftoneCoverage, printer_profile.h), the correction the RGB -> CMYKW table and the gamut
// are then built on; and the check that a table keeps its promise on thick halftoned patches.
//
// Why this form: every reference material has the same extinction, so a mixture's albedo is
// linear in the fractions and the tonal model's only error is how much light each ink's voxels
// actually take. That is the effective dot area of print-shop tonal models (the coverage
// curves of the Yule-Nielsen-modified Neugebauer model), here per R, G, B channel because the
// shielding grows with each channel's optical size of a voxel (24/mm in blue: a voxel is one
// to two mean free paths). Single-ink ramps fix it; mixtures of several inks are predicted
// with each ink on its own curve and checked on the ColorChecker.
#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include <glm/common.hpp>
#include <glm/vec3.hpp>

#include "calibration/patch_prediction.h"
#include "core/common/interrupter.h"
#include "core/halftone/cmykw_mixture.h"
#include "core/profile/printer_profile.h"

namespace unscatter {

/// One thick halftoned patch and what the tonal model says of it. Colours are linear RGB.
struct HalftonePatch {
  std::string name;  ///< e.g. "cyan 1/16", "colorchecker 02 light skin"
  Cmykw mixture{};
  glm::dvec3 voxels{0.0};     ///< the halftoned block, predicted
  glm::dvec3 voxels_se{0.0};  ///< its standard error
  /// The same block of the homogeneous material the model says the mixture is (in a fit: the
  /// last one the secant tried).
  glm::dvec3 homogeneous{0.0};
  glm::dvec3 model{0.0};  ///< the model's semi-infinite colour R(albedo)
  /// CIEDE2000 of voxels against homogeneous: in check_tonal_model() the model's error; in a
  /// fit, how close the last homogeneous block the secant walked came (the knot itself is
  /// the fitted value, so the curves go through it).
  double delta_e00 = 0.0;
};

/// How the coverage is fitted.
struct HalftoneFitOptions {
  PatchPredictionOptions block;  ///< patch geometry, paths and seed
  /// Fractions of the single-ink patches, each ink at each (the knots of the curves).
  std::vector<double> knots{1.0 / 1024, 1.0 / 256, 1.0 / 64, 1.0 / 32, 1.0 / 16,
                            0.125,      0.25,      0.5,      0.75};
  /// Channels where an ink's patch differs from white by less than this in R(albedo) keep
  /// e = f: their voxels take no light the channel can tell from white's.
  double min_contrast = 0.002;
  /// Secant steps on the homogeneous block after the first guess through the slab's curve.
  int secant_steps = 2;
  /// Patches of several inks (C, M, Y, K, W fractions) the sharing is fitted to: a sparse ink
  /// beside a denser one, for each channel's absorbers, the same with traces of an ink, and
  /// two light greys (the grey balance a print shop's target has).
  std::vector<Cmykw> pairs{{0.03125f, 0, 0, 0.25f, 0.71875f},
                           {0, 0.03125f, 0, 0.25f, 0.71875f},
                           {0, 0, 0.03125f, 0.25f, 0.71875f},
                           {0.0625f, 0, 0.25f, 0, 0.6875f},
                           {0.25f, 0.0625f, 0, 0, 0.6875f},
                           {0, 0.25f, 0.0625f, 0, 0.6875f},
                           {0.00390625f, 0, 0, 0.0625f, 0.93359375f},
                           {0, 0.00390625f, 0.25f, 0, 0.74609375f},
                           {0.00390625f, 0.25f, 0, 0, 0.74609375f},
                           {0.00390625f, 0.00390625f, 0.0078125f, 0.015625f, 0.96875f},
                           {0.0078125f, 0.0078125f, 0.015625f, 0.0625f, 0.90625f}};
};

/// What a fit produced.
struct HalftoneFit {
  HalftoneCoverage coverage;
  /// The single-ink patches, then the pairs; `model` and `delta_e00` as the fitted model sees
  /// them (a pair's delta_e00: the slab colour of its matched albedo against `model`).
  std::vector<HalftonePatch> patches;
  double seconds = 0.0;
};

/// Predicts the single-ink patches of `profile`'s materials and fits the coverage: per ink,
/// channel and knot, the effective fraction whose homogeneous material, in the same block with
/// the same random numbers, shows what the voxels show (so what the block's size does to
/// near-white light cancels): a first guess R(albedo) + (voxels - homogeneous) of the linear
/// mixture inverted through `curve`, then `secant_steps` secant steps on the block; clamped to
/// [0, 1] and made non-decreasing along the knots. Then the sharing per channel: the values in
/// [0, 1] (steps of 0.05, the three channels jointly) whose model is closest, summed CIEDE2000,
/// to the slab colours of the albedos the pairs match the same way. Deterministic for a seed.
/// Reports progress per patch; throws CancelledError.
HalftoneFit fit_halftone_coverage(const PrinterProfile& profile, const ReflectanceCurve& curve,
                                  const HalftoneFitOptions& options,
                                  Interrupter& interrupter = null_interrupter(),
                                  std::ostream* log = nullptr);

/// Whether `profile`'s table keeps its promise: each of `targets` (linear RGB) is looked up in
/// the table, its mixture halftoned and predicted on `predictor`'s block and compared with the
/// same block of the homogeneous material the profile's tonal model (curve and coverage) says
/// that mixture is, with the same random numbers. Patch k draws from patch number
/// `first_patch` + k.
std::vector<HalftonePatch> check_tonal_model(
    const PrinterProfile& profile, const ReflectanceCurve& curve, const PatchPredictor& predictor,
    const std::vector<glm::dvec3>& targets, const std::vector<std::string>& names,
    std::uint64_t first_patch = 1000, Interrupter& interrupter = null_interrupter(),
    std::ostream* log = nullptr);

/// The 24 ColorChecker colours as check_tonal_model() targets, and their names.
std::vector<glm::dvec3> colorchecker_targets(std::vector<std::string>* names = nullptr);

/// Mean and largest delta_e00 of `patches`.
struct DeltaESummary {
  double mean = 0.0, max = 0.0;
  std::string worst;
};
DeltaESummary summarize_delta_e(const std::vector<HalftonePatch>& patches);

}  // namespace unscatter
