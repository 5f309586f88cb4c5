#include "driver/pair_gamut_command.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "core/common/error.h"
#include "core/common/thread_limit.h"
#include "driver/cli_progress.h"
#include "driver/command_common.h"
#include "formats/profile_bundle.h"
#include "formats/profile_json.h"

namespace unscatter {

CLI::App* add_pair_gamut_command(CLI::App& app, PairGamutArgs& args) {
  PairGamutOptions& o = args.options;
  CLI::App* command = app.add_subcommand(
      "pair-gamut",
      "Which colour pairs thin two-sided walls can show (paper section 6.1), as a profile's "
      "calibration data");
  command->add_option("--profile", args.profile, "Printer profile name or JSON path")
      ->capture_default_str();
  command->add_option("--out", args.out, "The pair gamut TSV to write")->required();
  command->add_option("--thickness-mm", args.thickness,
                      "Comma-separated wall thicknesses (default: 10 from 0.25 to 3 mm)");
  command->add_option("--pairs", o.pair_limit, "Only the first N colour pairs (0: all 351)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  command->add_option("--layers", o.layers, "Depth layers of each wall")
      ->capture_default_str()
      ->check(CLI::Range(2, 64));
  command->add_option("--spp", o.spp, "Paths per face and channel of each evaluation")
      ->capture_default_str()
      ->check(CLI::Range(std::uint64_t(2), std::uint64_t(1) << 22));
  command->add_option("--iterations", o.iterations, "Optimizer iterations per pair (a cap)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  command->add_option("--seed", o.seed, "Random seed")->capture_default_str();
  command->add_flag("--reduced", args.reduced,
                    "The small version the tests run: 0.25, 1 and 3 mm, 27 pairs, 128 paths");
  command->add_option("--register", args.register_in,
                      "Name the written table in this profile JSON (calibration.pair_gamut), "
                      "with the command and seed");
  command->add_flag("--resume", o.resume, "Continue a stopped run from its finished thicknesses");
  command->add_option("--threads", args.threads, "Worker threads (0: all cores)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  command->add_flag("--quiet", args.quiet, "No progress bar");
  return command;
}

int run_pair_gamut_command(const PairGamutArgs& args) {
  PairGamutOptions options = args.options;
  if (args.reduced) {
    options.thickness_mm = {0.25, 1.0, 3.0};
    options.pair_limit = 27;
    options.spp = 128;
    options.iterations = 6;
    options.layers = 8;
  }
  if (!args.thickness.empty()) {
    options.thickness_mm.clear();
    std::stringstream list(args.thickness);
    for (std::string item; std::getline(list, item, ',');) {
      try {
        size_t used = 0;
        options.thickness_mm.push_back(std::stod(item, &used));
        if (used != item.size()) throw std::invalid_argument(item);
      } catch (const std::exception&) {
        throw Error("--thickness-mm: '" + item + "' is not a number");
      }
    }
  }
  const auto dirs = default_profile_dirs();
  const PrinterProfile profile = load_profile(find_profile(args.profile, dirs), dirs);
  std::ostringstream comment;
  comment << "pair gamut of profile " << profile.id << ", made by\n"
          << "unscatter pair-gamut --profile " << args.profile << " --out " << args.out;
  comment << " --thickness-mm ";
  for (size_t i = 0; i < options.thickness_mm.size(); ++i)
    comment << (i ? "," : "") << options.thickness_mm[i];
  comment << " --pairs " << options.pair_limit << " --layers " << options.layers << " --spp "
          << options.spp << " --iterations " << options.iterations << " --seed " << options.seed;
  if (!args.register_in.empty()) comment << " --register " << args.register_in;
  const auto limit = limit_threads(args.threads);
  CliProgress progress(args.quiet);
  CancellableProgress interrupter(progress);
  cancel_on_sigint();
  try {
    const PairGamut gamut =
        compute_pair_gamut(profile, options, args.out, comment.str(), std::cerr, interrupter);
    progress.clear_line();
    std::cerr << "pair gamut: " << gamut.thickness_mm.size() << " thicknesses written to "
              << args.out << "\n";
    if (!args.register_in.empty()) {
      std::string command = comment.str();
      command = command.substr(command.find('\n') + 1);
      register_pair_gamut(args.register_in, args.out, command, options.seed);
      std::cerr << "pair gamut: named in " << args.register_in << "\n";
    }
  } catch (const CancelledError&) {
    progress.clear_line();
    std::fprintf(stderr,
                 "unscatter: cancelled: finished thicknesses are kept in %s; run again with "
                 "--resume\n",
                 checkpoint_folder(args.out).c_str());
    return 130;
  }
  return 0;
}

}  // namespace unscatter
