#pragma once
// `unscatter print MODEL... --out DIR [options]` and `unscatter print --job tray.json --out DIR`:
// the host side of a print job. It loads a driver
// (driver/driver_loader.h), hands it the settings through the C ABI, relays its progress and
// messages to the terminal and maps its status to the exit code. The host (driver/main.cpp)
// adds the subcommand with add_print_command() and, when it was parsed, calls run_print().
#include <cstdint>
#include <string>
#include <vector>

#include "driver/command_common.h"

namespace CLI {
class App;
}  // namespace CLI

namespace unscatter {

/// The options of `unscatter print` as the command line gives them.
struct PrintArgs {
  std::vector<std::string> models;  ///< one model, or several parts of one tray
  std::string job_file;             ///< --job: a tray job file (driver/tray_file.h)
  bool arrange = false;             ///< --arrange: place the parts automatically
  double gap_mm = 5.0;              ///< --gap-mm: between arranged parts
  double rotate_deg = 0.0;          ///< --rotate-deg: about printer z
  std::string profile = "j750";
  std::string out;
  std::string mode = "compensate";
  std::string units;
  std::string scale;
  int iterations = 6;
  uint64_t spp = 32;
  double ca = 4.0;
  double converged_de = 0.05;
  double noise_threshold = 1.5;
  uint64_t report_spp = 128;
  bool report = false;
  bool multi_connections = false;  ///< --multi-connections / --no-multi-connections
  bool no_content_aware = false;   ///< --no-content-aware
  double content_aware_sigma_mm = 0.3;
  double negotiation_length_mm = 0.65;  ///< --negotiation-length-mm (0: the paper's passes)
  bool resume = false;
  double size_mm = 0.0;
  std::string up = "y";
  uint64_t seed = 0;
  int threads = 0;
  bool force = false;
  bool allow_open = false;
  bool reference_export = false;
  double sheet_mm = kDefaultSheetMm;
  ModelLimits limits;
  bool quiet = false;
  std::string format = "voxelprint";
  HostOptions host;  ///< --driver, --driver-path
};

/// Adds the `print` subcommand to `app`, bound to `args`; returns it (check parsed()).
CLI::App* add_print_command(CLI::App& app, PrintArgs& args);

/// The command line as one string, recorded in the job's manifest.
std::string join_command_line(int argc, char** argv);

/// Runs the job through the driver and writes the job folder; returns the exit status (0, 1 for
/// the driver's errors, 2 for its internal errors, 130 when Ctrl-C cancelled it). Throws Error
/// for bad arguments and when no driver fits, OutputError when --out exists without --force or
/// --resume.
int run_print(const PrintArgs& args, const std::string& command_line);

}  // namespace unscatter
