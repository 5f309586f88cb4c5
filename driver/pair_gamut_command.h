#pragma once
// `unscatter pair-gamut --profile P --out FILE.tsv [options]`: the command-line binding of
// calibration/pair_gamut_calibration.h (which documents the computation and what is written).
#include <string>

#include "calibration/pair_gamut_calibration.h"

namespace CLI {
class App;
}  // namespace CLI

namespace unscatter {

/// The options of `unscatter pair-gamut` as the command line gives them.
struct PairGamutArgs {
  PairGamutOptions options;
  std::string profile = "j750";
  std::string out;
  std::string thickness;    ///< --thickness-mm, comma-separated (empty: the default ten)
  std::string register_in;  ///< --register: the profile JSON that is to name the table
  bool reduced = false;
  int threads = 0;
  bool quiet = false;
};

/// Adds the `pair-gamut` subcommand to `app`, bound to `args`; returns it.
CLI::App* add_pair_gamut_command(CLI::App& app, PairGamutArgs& args);

/// Computes the pair gamut with progress on stderr (Ctrl-C stops it, --resume continues);
/// returns the exit status (130 when cancelled). Throws Error on bad options.
int run_pair_gamut_command(const PairGamutArgs& args);

}  // namespace unscatter
