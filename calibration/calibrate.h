#pragma once
// `unscatter calibrate`: from a base profile (and optionally measured patch colours) to a
// calibrated child profile: per-material albedos, inverted from the thick-slab reflectance curve
// at each material's display colour, and the RGB -> CMYKW look-up table built from them
// (DESIGN section 3, "Reference optical parameters", and section 4, Halftone). The child
// `inherits` its base, so the vendor's file is never edited; without --out it is a user profile,
// user_profile_dir()/<id>.json.
//
// The host wires it as
//   unscatter calibrate [--base NAME|PATH] [--out PROFILE.json] [--table-size N]
//       [--mixture-levels N] [--patches CSV] [--reflectance elek2017-eq4|monte-carlo]
//       [--curve-spp N] [--tonal-model linear|halftone] [--patch-spp N]
//       [--measured FILE.csv [--chart PATCHES.csv] [--fit-spp N] [--fit-sweeps N] [--resume]]
//       [--seed N] [--id ID] [--name TEXT] [--threads N]
// filling CalibrateOptions and calling calibrate_command().
#include <array>
#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <glm/vec3.hpp>
#include <nlohmann/json_fwd.hpp>

#include "calibration/halftone_calibration.h"
#include "calibration/material_fit.h"
#include "core/common/interrupter.h"
#include "core/halftone/cmykw_mixture.h"
#include "core/profile/printer_profile.h"

namespace unscatter {

/// How the table's tonal model mixes the materials (halftone_calibration.h).
enum class TonalModel {
  Linear,    ///< coefficients mixed by the volume fractions
  Halftone,  ///< by each ink's effective fraction, fitted to predicted halftoned patches
};

/// What `unscatter calibrate` needs. Defaults are those of the shipped j750 profile.
struct CalibrateOptions {
  std::string base = "polyjet-base";  ///< base profile: a name (looked up in profile_dirs) or path
  /// The calibrated profile to write, e.g. "my-j750.json", wherever the user says (even into a
  /// vendor folder: the shipped j750 is made so). Empty: user_profile_dir()/<id>.json, refused
  /// when there is no user folder or it is one of the vendor folders.
  std::filesystem::path out;
  std::vector<std::filesystem::path> profile_dirs;  ///< empty: default_profile_dirs()
  ReflectanceModel reflectance_model = ReflectanceModel::ElekEq4;
  /// R_mc as (albedo, R) pairs for reflectance_model MonteCarlo; empty: traced here
  /// (reflectance_mc.h, with the base's g and index of refraction) and written beside the table.
  std::vector<std::pair<double, double>> monte_carlo_curve;
  /// Sensor paths per node when R_mc is traced here (--curve-spp).
  std::uint64_t curve_spp = std::uint64_t(1) << 18;
  int mixture_levels = 14;  ///< C, M, Y, K levels of the mixture grid
  int table_size = 33;      ///< nodes per axis of the RGB -> CMYKW table
  /// Optional CSV of measured thick-patch colours, "material,R,G,B" (8-bit sRGB; material is a
  /// role such as "cyan" or a material name such as "VeroCyan-V"); overrides display_srgb.
  std::filesystem::path patches;
  TonalModel tonal_model = TonalModel::Linear;
  /// The halftone patches (tonal_model Halftone): block, paths per sample (--patch-spp), knots.
  HalftoneFitOptions halftone;
  /// tonal_model Halftone with this coverage: no fit (rebuilding a table on a stored fit, as
  /// a test of the shipped profile does); empty: fitted here.
  HalftoneCoverage coverage;
  /// tonal_model Halftone: check the finished table on the 24 ColorChecker colours, halftoned
  /// and predicted (recorded as the profile's residuals).
  bool check_colorchecker = true;
  /// A measured calibration chart (measured_patches_io.h): fit the materials to it by inverse
  /// Monte Carlo (material_fit.h) instead of taking albedos from display colours.
  std::filesystem::path measured;
  /// The chart that was measured: its patches.csv; empty: the chart `calibration-chart
  /// --profile <base>` makes.
  std::filesystem::path chart;
  /// The material fit: patch block, paths (--fit-spp), sweeps (--fit-sweeps).
  MaterialFitOptions material_fit;
  /// Continue the material fit from its checkpoint (material_fit_checkpoint_dir), refused when
  /// there is none or it was started on other materials, measurements or settings.
  bool resume = false;
  std::uint64_t seed = 0;  ///< recorded; Eq. 4 calibration is deterministic and draws nothing
  /// Id of the new profile ([a-z0-9._-]); empty: the stem of `out`, or "<base id>-calibrated"
  /// when `out` is empty.
  std::string id;
  std::string name;     ///< its name; empty: the base's name + " (calibrated)"
  std::string command;  ///< command line to record; empty: rebuilt from these options
};

/// What a calibration produced.
struct CalibrationResult {
  std::filesystem::path profile_path;  ///< the child profile JSON written
  std::filesystem::path table_path;    ///< its table file (in "<stem>.data/" beside it)
  /// The traced R_mc ("<stem>.data/reflectance_mc.tsv"); empty unless traced here.
  std::filesystem::path curve_path;
  /// The printer gamut of the calibrated mixtures ("<stem>.data/gamut.tsv").
  std::filesystem::path gamut_path;
  GamutBoundary gamut;
  /// Display colour used and albedo found per mixing material, in Cmykw order.
  std::array<std::array<int, 3>, kMixingMaterials> display_srgb{};
  std::array<glm::dvec3, kMixingMaterials> albedo{};
  std::array<glm::dvec3, kMixingMaterials> sigma_t{};  ///< extinction per material [1/mm]
  CmykwTable table;
  double table_seconds = 0.0;  ///< time spent building the table
  /// tonal_model Halftone: the fit, the ColorChecker check of the finished table, and the file
  /// holding both ("<stem>.data/halftone_patches.tsv") beside the coverage's.
  HalftoneFit halftone_fit;
  std::vector<HalftonePatch> halftone_check;
  std::filesystem::path coverage_path, halftone_patches_path;
  /// measured: the material fit and its patches' file ("<stem>.data/material_fit.tsv").
  MaterialFit material_fit;
  std::filesystem::path material_fit_path;
};

/// Profile spelling of a tonal model ("linear", "halftone").
const char* tonal_model_name(TonalModel model);
/// Parses a profile spelling of a tonal model; throws Error for anything else.
TonalModel parse_tonal_model(const std::string& name);

/// Profile spelling of a reflectance model ("elek2017-eq4", "monte-carlo").
const char* reflectance_model_name(ReflectanceModel model);
/// Parses a profile spelling of a reflectance model; throws Error for anything else.
ReflectanceModel parse_reflectance_model(const std::string& name);

/// The curve the options ask for: Eq. 4, or the given R_mc table (Error when it is missing;
/// calibrate() traces one first when none is given).
ReflectanceCurve calibration_curve(const CalibrateOptions& options);

/// Albedo per channel whose thick-slab reflectance is the linearized display colour, each
/// linear value clamped to >= 0.001 first (so a 0 channel gets a finite albedo).
glm::dvec3 albedo_from_display(const ReflectanceCurve& curve, const std::array<int, 3>& srgb8);

/// Reads a patch CSV ("material,R,G,B"; '#' comments, blank lines and a header line allowed)
/// against the profile's mixing materials; throws InputError naming the file and line.
std::map<MaterialRole, std::array<int, 3>> read_patch_colors(const std::filesystem::path& csv,
                                                             const PrinterProfile& profile);

/// Calibrates and writes the child profile and its table (each written to a temporary file,
/// then renamed; the table in "<stem>.data/" beside the profile), then reloads the child for
/// printing to prove it valid. Throws ProfileError,
/// InputError, OutputError or CancelledError; logs progress lines to `log` when given.
CalibrationResult calibrate(const CalibrateOptions& options,
                            Interrupter& interrupter = null_interrupter(),
                            std::ostream* log = nullptr);

/// `unscatter calibrate`: calibrate() with a summary on `log`. Returns the exit status (0);
/// errors propagate as exceptions, for the host to report like those of any other command.
int calibrate_command(const CalibrateOptions& options, std::ostream& log,
                      Interrupter& interrupter = null_interrupter());

/// Where the material fit of a calibration writing `profile_path` keeps its checkpoint:
/// "<stem>.fit.partial/" beside it (settings.json, state.json), removed once the profile is
/// written.
std::filesystem::path material_fit_checkpoint_dir(const std::filesystem::path& profile_path);

/// Writes a profile document the way calibrate writes profiles (two-space JSON, number arrays
/// on one line), through a temporary and a rename; throws OutputError.
void write_profile_document(const std::filesystem::path& path, const nlohmann::ordered_json& doc);

}  // namespace unscatter
