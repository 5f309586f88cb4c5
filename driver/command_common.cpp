#include "driver/command_common.h"

#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "core/common/error.h"
#include "driver/driver_loader.h"

namespace unscatter {
namespace {

// The table pick_driver() returns points into its library, so the libraries live as long as
// the program.
std::vector<std::unique_ptr<LoadedDriver>> g_drivers;

volatile int g_cancel = 0;
extern "C" void host_on_sigint(int) {
  g_cancel = 1;
}

}  // namespace

const unscatter_driver_v1& pick_driver(const HostOptions& host) {
  std::vector<std::filesystem::path> extra(host.driver_paths.begin(), host.driver_paths.end());
  std::vector<std::string> problems;
  g_drivers = discover_drivers(driver_search_path(extra), &problems);
  for (const auto& p : problems) std::fprintf(stderr, "warning: %s\n", p.c_str());
  const std::string wanted = host.driver.empty() ? "j750" : host.driver;
  for (const auto& d : g_drivers)
    if (d->name() == wanted) return d->table();
  if (host.driver.empty() && g_drivers.size() == 1) return g_drivers.front()->table();
  throw Error("no driver named '" + wanted + "' found (see `unscatter drivers`)");
}

unscatter_up_axis parse_up(const std::string& up) {
  if (up == "x") return UNSCATTER_UP_X;
  if (up == "y") return UNSCATTER_UP_Y;
  if (up == "z") return UNSCATTER_UP_Z;
  throw InputError("--up: '" + up + "' is not one of x, y, z");
}

double unit_to_mm(const std::string& unit) {
  if (unit == "mm") return 1.0;
  if (unit == "cm") return 10.0;
  if (unit == "m") return 1000.0;
  if (unit == "in") return 25.4;
  throw InputError("--units: '" + unit + "' is not one of mm, cm, m, in");
}

void cancel_on_sigint() {
  std::signal(SIGINT, host_on_sigint);
}

const volatile int* cancel_flag() {
  return &g_cancel;
}

bool CancellableProgress::wasInterrupted(int percent) {
  progress_.wasInterrupted(percent);
  return g_cancel != 0;
}

void add_model_limit_options(CLI::App* command, ModelLimits& limits) {
  command
      ->add_option("--max-triangles", limits.max_triangles,
                   "Refuse a model with more triangles (polygons split, instances counted)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  command
      ->add_option("--max-texture-pixels", limits.max_texture_pixels,
                   "Refuse a texture with more pixels (width x height), before decoding it")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  command->add_flag("--allow-missing-textures", limits.allow_missing_textures,
                    "Print a model whose texture is missing or cannot be decoded, in its "
                    "material's colour, instead of refusing it");
}

}  // namespace unscatter
