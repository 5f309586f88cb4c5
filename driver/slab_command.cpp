#include "driver/slab_command.h"

#include <CLI/CLI.hpp>
#include <iostream>

#include "core/common/thread_limit.h"

namespace unscatter {

CLI::App* add_slab_command(CLI::App& app, SlabCommandArgs& args) {
  CLI::App* slab = app.add_subcommand(
      "slab",
      "Predict a laterally infinite slab (homogeneous or layered) with the Monte Carlo engine");
  slab->add_option("--albedo", args.albedo, "Single-scattering albedo A or R,G,B");
  slab->add_option("--sigma-t", args.sigma_t, "Extinction S or R,G,B [1/mm]");
  slab->add_option("--thickness-mm", args.thickness_mm, "Slab thickness [mm]");
  slab->add_option("--layer", args.layers,
                   "ALBEDO:SIGMA_T:THICKNESS_MM[:G], top first (repeat for layers)");
  slab->add_option("--g", args.g, "Henyey-Greenstein anisotropy")->capture_default_str();
  slab->add_option("--ior", args.ior, "Index of refraction")->capture_default_str();
  slab->add_option("--light", args.light, "all (from all around) or top")->capture_default_str();
  slab->add_option("--spp", args.spp, "Paths per channel")->capture_default_str();
  slab->add_option("--seed", args.seed, "Random seed")->capture_default_str();
  slab->add_option("--coat-mm", args.coat_mm, "Clear coat on both faces [mm]")
      ->capture_default_str();
  slab->add_option("--threads", args.threads, "Worker threads (0: all cores)")
      ->capture_default_str();
  slab->add_flag("--json", args.json, "Print one JSON object");
  return slab;
}

int run_slab(const SlabCommandArgs& args) {
  const auto limit = limit_threads(args.threads);
  return run_slab_command(args, std::cout);
}

}  // namespace unscatter
