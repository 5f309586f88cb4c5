#pragma once
// `unscatter volume-study --out DIR [options]`: the command-line binding of
// calibration/volume_study.h (which documents the cases and what is written). The host
// (driver/main.cpp) adds the subcommand with add_volume_study_command() and, when it was parsed,
// calls run_volume_study_command().
#include <string>

#include "calibration/volume_study.h"

namespace CLI {
class App;
}  // namespace CLI

namespace unscatter {

/// The options of `unscatter volume-study` as the command line gives them.
struct VolumeStudyArgs {
  VolumeStudyOptions options;
  std::string profile = "j750";  ///< --profile
  std::string start = "white";   ///< --start, parsed when the command runs
  std::string cases;             ///< --cases, comma-separated (empty: all)
  bool reduced = false;          ///< --reduced: the small version the test suite runs
  int threads = 0;
  bool quiet = false;
};

/// Adds the `volume-study` subcommand to `app`, bound to `args`; returns it.
CLI::App* add_volume_study_command(CLI::App& app, VolumeStudyArgs& args);

/// Runs the study with progress on stderr (Ctrl-C stops it, and --resume continues); returns
/// the exit status (130 when cancelled). Throws Error on bad options.
int run_volume_study_command(const VolumeStudyArgs& args);

}  // namespace unscatter
