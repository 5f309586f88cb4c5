#pragma once
// `unscatter slab ...`: the command-line binding of driver/slab_report.h (which documents the
// options and the output). The host (driver/main.cpp) adds the subcommand with
// add_slab_command() and, when it was parsed, calls run_slab().
#include "driver/slab_report.h"

namespace CLI {
class App;
}  // namespace CLI

namespace unscatter {

/// Adds the `slab` subcommand to `app`, bound to `args`; returns it (check parsed()).
CLI::App* add_slab_command(CLI::App& app, SlabCommandArgs& args);

/// Runs run_slab_command() on stdout under the --threads cap; returns the exit status 0.
/// Throws Error on bad arguments.
int run_slab(const SlabCommandArgs& args);

}  // namespace unscatter
