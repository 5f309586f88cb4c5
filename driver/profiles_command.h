#pragma once
// What the host can list and show without running a job: `unscatter drivers` (the print
// drivers found), `unscatter formats` (a driver's output formats) and `unscatter profiles`
// [show NAME | validate FILE] (the printer profiles). The host (driver/main.cpp) adds each
// subcommand with its add_*_command() and calls the run function of the one that was parsed.
#include <string>

#include "driver/command_common.h"

namespace CLI {
class App;
}  // namespace CLI

namespace unscatter {

/// The operands of `unscatter profiles show NAME` and `unscatter profiles validate FILE`.
struct ProfilesArgs {
  std::string show_name;
  std::string validate_file;
};

/// Adds the `drivers` subcommand (--driver-path) to `app`, bound to `host`; returns it.
CLI::App* add_drivers_command(CLI::App& app, HostOptions& host);

/// Adds the `formats` subcommand (--driver, --driver-path) to `app`, bound to `host`; returns
/// it.
CLI::App* add_formats_command(CLI::App& app, HostOptions& host);

/// Adds the `profiles` subcommand and its `show` and `validate` subcommands to `app`, bound to
/// `args`; returns `profiles` (pass it to run_profiles()).
CLI::App* add_profiles_command(CLI::App& app, ProfilesArgs& args);

/// Lists the drivers on the search path with their version, description and file on stdout;
/// returns 1 (saying where it looked) when there is none, else 0.
int run_drivers(const HostOptions& host);

/// Lists the output formats of the driver `host` picks on stdout; returns 0. Throws Error when
/// no driver fits.
int run_formats(const HostOptions& host);

/// Runs whichever of `profiles`, `profiles show` and `profiles validate` was parsed on
/// `profiles` (the subcommand add_profiles_command() returned); returns the exit status (1 for
/// no profiles found or a profile that does not validate).
int run_profiles(const ProfilesArgs& args, const CLI::App& profiles);

}  // namespace unscatter
