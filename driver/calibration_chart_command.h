#pragma once
// `unscatter calibration-chart --profile P --out DIR [--format F] [--force] [--quiet]`: writes
// the calibration chart (calibration/calibration_chart.h) as a printable job folder in the
// printer's format, with DIR/patches.csv saying what each patch is and DIR/job.json. The host
// (driver/main.cpp) adds the subcommand with add_calibration_chart_command() and, when it was
// parsed, calls run_calibration_chart().
#include <string>

namespace CLI {
class App;
}  // namespace CLI

namespace unscatter {

/// The options of `unscatter calibration-chart`.
struct CalibrationChartArgs {
  std::string profile = "j750";
  std::string out;
  std::string format = "voxelprint";
  double patch_mm = 8.0;
  bool force = false;
  bool quiet = false;
};

/// Adds the `calibration-chart` subcommand to `app`, bound to `args`; returns it.
CLI::App* add_calibration_chart_command(CLI::App& app, CalibrationChartArgs& args);

/// Writes the chart's job folder atomically (DIR.partial, renamed at the end); returns 0, or
/// 130 when Ctrl-C cancelled it (nothing left). Throws InputError, ProfileError, OutputError.
int run_calibration_chart(const CalibrationChartArgs& args);

}  // namespace unscatter
