#pragma once
// What several `unscatter` subcommands share: finding the print driver, the placement options
// that `print`, `predict` and `preview` read the same way, and Ctrl-C, which cancels instead of
// killing so that a command can clean up and say what it stopped.
#include <string>
#include <vector>

#include "core/common/interrupter.h"
#include "core/scene/scene.h"
#include "driver/cli_progress.h"
#include "unscatter/driver_abi.h"

namespace CLI {
class App;
}  // namespace CLI

namespace unscatter {

/// Which driver a command asks for (--driver) and where else to look for drivers
/// (--driver-path).
struct HostOptions {
  std::string driver;
  std::vector<std::string> driver_paths;
};

/// Finds the drivers and returns the one asked for (or the only / the "j750" one); warnings
/// about libraries that fail to load go to stderr. The drivers stay loaded until the program
/// ends. Throws Error when no driver fits.
const unscatter_driver_v1& pick_driver(const HostOptions& host);

/// The driver ABI's up axis for --up x|y|z; throws InputError otherwise.
unscatter_up_axis parse_up(const std::string& up);

/// Millimetres per model unit for --units mm|cm|m|in; throws InputError otherwise.
double unit_to_mm(const std::string& unit);

/// Adds --max-triangles, --max-texture-pixels and --allow-missing-textures (the readers'
/// ModelLimits) to `command`.
void add_model_limit_options(CLI::App* command, ModelLimits& limits);

/// From now on Ctrl-C raises the cancel flag instead of ending the process.
void cancel_on_sigint();

/// The flag Ctrl-C raises, in the form the driver ABI's run and export calls poll.
const volatile int* cancel_flag();

/// The host's progress bar, cancelled by Ctrl-C (after cancel_on_sigint()).
class CancellableProgress : public Interrupter {
 public:
  explicit CancellableProgress(CliProgress& progress) : progress_(progress) {}
  void start(const char* stage) override { progress_.start(stage); }
  void end() override { progress_.end(); }
  bool wasInterrupted(int percent = -1) override;

 private:
  CliProgress& progress_;
};

}  // namespace unscatter
