#include "driver/calibrate_command.h"

#include <CLI/CLI.hpp>
#include <cstdint>
#include <iostream>

#include "core/common/thread_limit.h"
#include "driver/cli_progress.h"
#include "driver/command_common.h"

namespace unscatter {

CLI::App* add_calibrate_command(CLI::App& app, CalibrateArgs& args) {
  CalibrateOptions& options = args.options;
  CLI::App* calibrate = app.add_subcommand(
      "calibrate", "Derive material albedos and the RGB -> CMYKW table; write a new profile");
  calibrate->add_option("--base", options.base, "Profile to calibrate (name or path)")
      ->capture_default_str();
  calibrate->add_option("--out", options.out,
                        "The calibrated profile (default: <user profile folder>/<id>.json)");
  calibrate->add_option("--table-size", options.table_size, "Table nodes per axis")
      ->capture_default_str()
      ->check(CLI::Range(2, 65));
  calibrate
      ->add_option("--mixture-levels", options.mixture_levels,
                   "C, M, Y, K levels of the mixture grid")
      ->capture_default_str()
      ->check(CLI::Range(2, 32));
  calibrate->add_option("--patches", options.patches,
                        "Measured patch colours, CSV of material,R,G,B (8-bit sRGB)");
  calibrate->add_option("--reflectance", args.reflectance, "elek2017-eq4 or monte-carlo")
      ->capture_default_str();
  calibrate
      ->add_option("--curve-spp", options.curve_spp,
                   "Paths per albedo when tracing the Monte Carlo curve R_mc")
      ->capture_default_str()
      ->check(CLI::Range(std::uint64_t(2), std::uint64_t(1) << 30));
  calibrate
      ->add_option("--tonal-model", args.tonal_model,
                   "linear, or halftone: fit each ink's effective fraction to thick patches "
                   "halftoned and predicted as printed (minutes; what the shipped j750 uses)")
      ->capture_default_str();
  calibrate
      ->add_option("--patch-spp", options.halftone.block.spp,
                   "Paths per sample and channel of the halftone patches")
      ->capture_default_str()
      ->check(CLI::Range(std::uint64_t(1), std::uint64_t(1) << 20));
  CLI::Option* measured = calibrate->add_option(
      "--measured", options.measured,
      "Measured calibration chart (CSV: SAMPLE_ID, SAMPLE_NAME, LAB_L/A/B D50 or RGB_R/G/B); "
      "fits the materials' scattering and absorption to it by inverse Monte Carlo");
  calibrate
      ->add_flag("--resume", options.resume,
                 "Continue a killed --measured fit from its last material step (the "
                 "checkpoint in <out stem>.fit.partial/); refused when the base, the "
                 "measurement or the fit's settings differ")
      ->needs(measured);
  calibrate->add_option("--chart", options.chart,
                        "The measured chart's patches.csv (default: the chart calibration-chart "
                        "makes for --base)");
  calibrate
      ->add_option("--fit-spp", options.material_fit.block.spp,
                   "Paths per sample and channel of the material fit's patches")
      ->capture_default_str()
      ->check(CLI::Range(std::uint64_t(1), std::uint64_t(1) << 20));
  calibrate
      ->add_option("--fit-sweeps", options.material_fit.sweeps,
                   "Rounds of the material fit over white, black, cyan, magenta, yellow")
      ->capture_default_str()
      ->check(CLI::Range(1, 50));
  calibrate->add_option("--threads", args.threads, "Worker threads (0: all cores)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  calibrate->add_option(
      "--id", options.id,
      "Id of the new profile (default: stem of --out, else <base id>-calibrated)");
  calibrate->add_option("--name", options.name, "Name of the new profile");
  calibrate->add_option("--seed", options.seed, "Random seed")->capture_default_str();
  return calibrate;
}

int run_calibrate(const CalibrateArgs& args) {
  CalibrateOptions options = args.options;
  options.reflectance_model = parse_reflectance_model(args.reflectance);
  options.tonal_model = parse_tonal_model(args.tonal_model);
  const auto limit = limit_threads(args.threads);
  CliProgress progress;
  CancellableProgress interrupter(progress);
  cancel_on_sigint();
  return calibrate_command(options, std::cerr, interrupter);
}

}  // namespace unscatter
