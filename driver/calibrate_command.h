#pragma once
// `unscatter calibrate [options]`: the command-line binding of calibration/calibrate.h (which
// documents the options and what is written). The host (driver/main.cpp) adds the subcommand
// with add_calibrate_command() and, when it was parsed, calls run_calibrate().
#include <string>

#include "calibration/calibrate.h"

namespace CLI {
class App;
}  // namespace CLI

namespace unscatter {

/// The options of `unscatter calibrate` as the command line gives them.
struct CalibrateArgs {
  CalibrateOptions options;
  std::string reflectance = "elek2017-eq4";  ///< --reflectance, parsed when the command runs
  std::string tonal_model = "linear";        ///< --tonal-model, parsed when the command runs
  int threads = 0;                           ///< --threads (0: all cores)
};

/// Adds the `calibrate` subcommand to `app`, bound to `args`; returns it (check parsed()).
CLI::App* add_calibrate_command(CLI::App& app, CalibrateArgs& args);

/// Calibrates with progress on the terminal and the summary on stderr (Ctrl-C cancels);
/// returns the exit status 0. Errors propagate as calibrate_command()'s do.
int run_calibrate(const CalibrateArgs& args);

}  // namespace unscatter
