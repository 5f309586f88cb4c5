#pragma once
// Fitting the printer's materials to a measured calibration chart (`calibrate --measured`): each
// material's absorption and scattering per R, G, B channel, by inverse Monte Carlo against the
// chart's patches as they print (calibration_chart.h), and the synthetic printer that tests it.
//
// Forward model: every patch is its own block (the chart's patch side and height, the clear
// coat on top, lit from all around, the top centre's samples as the aperture), with the voxels
// printed once (print_mixture, print_layer) and walked with trial materials
// (PatchPredictor::walk): the fit changes materials, never the voxels, and common random numbers
// make the differences between trials smooth.
//
// What is fitted: sigma_a and sigma_s of white, black, cyan, magenta and yellow per channel
// (so sigma_t is fitted too: thin layers over a contrasting base show it, thick patches only
// the ratio). Clear and every material's g stay as the base has them: clear's absorption over
// the chart's 2 mm is 0.2 %, below what a chart measured to dE00 0.3 resolves.
//
// How: block-coordinate Gauss-Newton, one material at a time (its patches: its thick patch and
// its layers; clear's layers count for the base under them), forward differences in log sigma with
// the same random numbers, per channel (a patch's channel depends on that channel's coefficients
// only; dE00, the residual, couples them), with a prior at the base's values (what the chart cannot
// see stays there), step-limited and backtracking (a step is kept only when the walked patches
// agree better); a few sweeps over the materials. Only patches of pure materials are fitted:
// halftoned mixtures are what the tonal model (halftone_calibration.h) is fitted to afterwards.
#include <array>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec3.hpp>
#include <nlohmann/json_fwd.hpp>

#include "calibration/calibration_chart.h"
#include "calibration/patch_prediction.h"
#include "core/common/interrupter.h"
#include "core/profile/printer_profile.h"
#include "formats/measured_patches_io.h"

namespace unscatter {

/// One chart patch and its measured colour.
struct ChartMeasurement {
  CalibrationPatch patch;
  glm::dvec3 linear_rgb{0.0};
};

/// Matches a measurement file to the chart: every chart patch measured once, no other patch,
/// names (where the file has them) equal to the chart's (case and spaces aside). Throws
/// InputError naming `file`, the patch and what differs, with the chart's `chart_source`.
std::vector<ChartMeasurement> match_chart_measurements(const std::vector<CalibrationPatch>& chart,
                                                       const std::vector<MeasuredPatch>& measured,
                                                       const std::string& file,
                                                       const std::string& chart_source);

/// The patch block of a chart: its patch side and height, a 3 mm aperture.
PatchPredictionOptions chart_patch_block(const CalibrationChartOptions& chart,
                                         std::uint64_t spp = 64, std::uint64_t seed = 0);

/// How well the chart determines a material (relative standard deviation, 1 sd, per channel,
/// from the data alone at the fit's last step; 99 where the chart does not see it at all): of
/// sigma_t, and of the smaller of albedo and 1 - albedo.
struct MaterialUncertainty {
  glm::dvec3 sigma_t{99.0}, albedo{99.0};
};

/// Materials a fit steps through in each sweep: white, black, cyan, magenta, yellow.
inline constexpr int kFittedMaterials = 5;

/// Where a fit stands between two material steps. A fit resumed from it, with the same
/// measurement and options, ends exactly as one never stopped: every walk draws the random
/// numbers of its patch and seed, whatever walked before.
struct MaterialFitState {
  int sweeps_done = 0;  ///< finished sweeps
  int steps_done = 0;   ///< materials of the sweep under way that are done (0..5)
  /// ln sigma_a and ln sigma_s per channel of each material (Cmykw order; the fitted ones).
  std::array<glm::dvec3, kMixingMaterials> log_sigma_a{}, log_sigma_s{};
  std::vector<glm::dvec3> current;  ///< each measured patch's colour as last walked
  std::array<MaterialUncertainty, kMixingMaterials> uncertainty{};
  std::vector<double> mean_de00;  ///< after each finished sweep
};

/// The state as JSON and back (numbers round-trip exactly); from_json throws InputError
/// naming `source` when a field is missing or of the wrong kind.
nlohmann::json material_fit_state_json(const MaterialFitState& state);
MaterialFitState material_fit_state_from_json(const nlohmann::json& j, const std::string& source);

/// How the fit runs.
struct MaterialFitOptions {
  PatchPredictionOptions block = chart_patch_block(CalibrationChartOptions{});
  int sweeps = 5;               ///< rounds over the five materials
  double log_step = 0.05;       ///< forward-difference step in ln sigma
  double max_log_change = 0.5;  ///< largest change of ln sigma in one step
  /// The measurement's error [dE00] (a device's and the print's): weighs data against prior.
  double measurement_de00 = 0.3;
  /// Prior on each ln sigma: the base's value, give or take this (0.3: 35 %, wider than a
  /// resin batch or another printer of the class differs).
  double prior_log_sd = 0.3;
  /// Hears where the fit stands after every material step (to checkpoint it).
  std::function<void(const MaterialFitState&)> on_step;
  /// Continues from a state on_step gave for the same measurement and options.
  std::optional<MaterialFitState> resume;
};

/// One patch's fit result.
struct MaterialFitPatch {
  int id = 0;
  std::string name;
  bool fitted = false;  ///< a pure-material patch the materials were fitted to
  glm::dvec3 measured{0.0}, before{0.0}, after{0.0};  ///< linear RGB
  double de00_before = 0.0, de00_after = 0.0;         ///< against measured
};

/// What the fit found.
struct MaterialFit {
  std::vector<Material> materials;  ///< the profile's materials, fitted ones replaced
  std::vector<MaterialFitPatch> patches;
  /// Mean dE00 over the fitted patches after each sweep, as walked in it.
  std::vector<double> mean_de00;
  /// Per material, Cmykw order (white, black, cyan, magenta, yellow fitted; clear untouched).
  std::array<MaterialUncertainty, kMixingMaterials> uncertainty{};
  PatchPredictionOptions block;  ///< the patch block it walked
  double seconds = 0.0;
};

/// Mean dE00 of all patches against the measurement with the base's materials and the fitted
/// ones, and the largest with the fitted ones.
struct MaterialFitSummary {
  double mean_before = 0.0, mean_after = 0.0, max_after = 0.0;
};
MaterialFitSummary summarize_material_fit(const MaterialFit& fit);

/// Fits `profile`'s materials to `measured` (halftoning with `profile`'s settings). Progress is
/// one stage per sweep; throws CancelledError when interrupted, InputError when no patch of a
/// material is measured.
MaterialFit fit_materials(const PrinterProfile& profile,
                          const std::vector<ChartMeasurement>& measured,
                          const MaterialFitOptions& options = {},
                          Interrupter& interrupter = null_interrupter(),
                          std::ostream* log = nullptr);

/// Predicts the chart's patches as `profile` prints them, walked with `optics`'s materials
/// (profile's when null): what a printer with those materials would show (linear RGB).
std::vector<glm::dvec3> predict_chart_patches(const PrinterProfile& profile,
                                              const std::vector<CalibrationPatch>& chart,
                                              const PatchPredictionOptions& block,
                                              const PrinterProfile* optics = nullptr,
                                              Interrupter& interrupter = null_interrupter());

/// A synthetic printer: `profile` with white, black, cyan, magenta and yellow changed per
/// channel by a factor of 1 +- (min..max) in sigma_t, and by as much in the smaller of albedo and
/// 1 - albedo (an albedo near 1 cannot grow by 5 %, and 5 % less of white's 0.9998 would be
/// another resin: what a thick patch shows is 1 - albedo), signs and sizes drawn from `seed`.
PrinterProfile synthetic_printer(const PrinterProfile& profile, double min_change = 0.05,
                                 double max_change = 0.20, std::uint64_t seed = 0);

/// A measuring device's error: each colour moved in a direction drawn from `seed` (per patch)
/// by exactly `de00` in CIEDE2000 (D50 Lab, as devices report).
std::vector<MeasuredPatch> measure_with_noise(const std::vector<CalibrationPatch>& chart,
                                              const std::vector<glm::dvec3>& linear_rgb,
                                              double de00, std::uint64_t seed);

/// The fitted quantity of a material's channel the synthetic printer changes and the fit is
/// judged by: sigma_t, and the smaller of albedo and 1 - albedo.
struct MaterialParameterError {
  double sigma_t = 0.0;  ///< |fitted / true - 1|
  double albedo = 0.0;   ///< |fitted / true - 1| of the smaller of albedo and 1 - albedo
};
MaterialParameterError material_parameter_error(const Material& fitted, const Material& truth,
                                                int channel);

/// Writes the fit's patches (id, name, fitted, measured, before, after, dE00 both) as TSV with
/// '#' lines from `comment`; throws OutputError.
void write_material_fit_tsv(const MaterialFit& fit, const std::filesystem::path& path,
                            const std::string& comment);

}  // namespace unscatter
