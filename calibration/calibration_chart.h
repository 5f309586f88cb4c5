#pragma once
// The calibration chart (a printable plate of thick patches, each a known mixture, or a layer
// of one pure material at a known thickness over white or over black), halftoned straight into
// printer slices: what a print shop prints and measures to fit the printer's materials.
//
// Plate: a white base BASE mm thick; on it, patches of PATCH x PATCH mm, HEIGHT mm tall, in
// rows of `columns`, each with its number in black digits set into the top of the base just
// below it (-y), and the profile's clear coat on its top face (the patches are measured as
// prints look). Layer patches: the base material below, the layer material in the top
// `layer_mm` of the patch.
#include <array>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "core/common/interrupter.h"
#include "core/halftone/printer_slices.h"
#include "core/profile/printer_profile.h"

namespace unscatter {

/// One patch of the chart.
struct CalibrationPatch {
  int id = 0;          ///< 1-based, printed beside the patch and in the CSV
  bool layer = false;  ///< false: a uniform mixture; true: a layer over a base
  std::string name;    ///< e.g. "cyan 25%", "colorchecker 02 light skin", "cyan 0.5 mm on black"
  Cmykw mixture{};     ///< mixture patches: C, M, Y, K, W fractions (sum 1)
  MaterialRole layer_material = MaterialRole::White;  ///< layer patches
  double layer_mm = 0.0;                              ///< layer patches
  MaterialRole base = MaterialRole::White;            ///< layer patches: under the layer
  double x_mm = 0.0, y_mm = 0.0;                      ///< the patch's minimum corner
  /// What the tonal model promises for a mixture patch (linear RGB); NaN for layer patches.
  std::array<double, 3> model_linear_rgb{std::numeric_limits<double>::quiet_NaN(),
                                         std::numeric_limits<double>::quiet_NaN(),
                                         std::numeric_limits<double>::quiet_NaN()};
};

/// Sizes of the chart [mm].
struct CalibrationChartOptions {
  double patch_mm = 8.0;   ///< side of a patch: >= 6 mm for common spectrophotometer apertures
  double height_mm = 5.0;  ///< patch height above the base: optically thick for the resins
  double base_mm = 2.0;    ///< the white plate under everything
  double gap_mm = 2.0;     ///< between patches along x
  double label_mm = 3.0;   ///< the strip below each patch that holds its number
  double margin_mm = 2.0;  ///< around the patches
  int columns = 9;
};

/// A laid-out chart and its printer grid.
struct CalibrationChart {
  CalibrationChartOptions options;
  std::vector<CalibrationPatch> patches;
  double plate_x_mm = 0.0, plate_y_mm = 0.0;
  PrinterGrid printer;
};

/// The chart for `profile`: white; cyan, magenta, yellow and black pure and at 50, 25 and 12.5%
/// in white; the 24 ColorChecker colours as the profile's RGB -> CMYKW table mixes them; and
/// cyan, magenta, yellow, black and clear at 0.25, 0.5, 1 and 2 mm over white and over black
/// (black over black left out), white at those thicknesses over black, and two printer layers
/// of each ink over white: 85 patches.
/// Throws InputError when the options are out of range or the plate does not fit the tray.
CalibrationChart make_calibration_chart(const PrinterProfile& profile,
                                        const CalibrationChartOptions& options = {});

/// Halftones every slice of the chart (mixtures by error diffusion within each patch, as the
/// print's shell is) and hands it to `sink`, from worker threads, in no particular order.
void halftone_calibration_chart(const CalibrationChart& chart, const PrinterProfile& profile,
                                const SliceSink& sink,
                                Interrupter& interrupter = null_interrupter());

/// The patches as CSV: a header line, then one row per patch (documented in the README).
std::string calibration_chart_csv(const CalibrationChart& chart, const PrinterProfile& profile);

/// Reads a chart's patch list (calibration_chart_csv) back: ids, names, places, mixtures and
/// layers, materials by `profile`'s names or roles. Throws InputError naming the file and line
/// for another file, a repeated id, an unknown material or kind, or fractions not summing to 1.
/// `patch_mm`, when given, receives the patches' side (the size_mm column; all alike).
std::vector<CalibrationPatch> read_calibration_chart_csv(const std::filesystem::path& csv,
                                                         const PrinterProfile& profile,
                                                         double* patch_mm = nullptr);

}  // namespace unscatter
