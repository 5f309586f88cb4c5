#include "driver/volume_study_command.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "core/common/error.h"
#include "core/common/thread_limit.h"
#include "driver/cli_progress.h"
#include "driver/command_common.h"
#include "formats/atomic_output.h"
#include "formats/profile_bundle.h"
#include "formats/profile_json.h"

namespace unscatter {

CLI::App* add_volume_study_command(CLI::App& app, VolumeStudyArgs& args) {
  VolumeStudyOptions& o = args.options;
  CLI::App* study = app.add_subcommand(
      "volume-study",
      "Full-volume optimization on slab test beds against the heuristics (paper section 3)");
  study->add_option("--out", o.out, "Report folder")->required();
  study->add_option("--profile", args.profile, "Printer profile name or JSON path")
      ->capture_default_str();
  study->add_option("--cases", args.cases,
                    "Comma-separated case names (default: all; see study.json for the names)");
  study->add_option("--roi", o.roi, "Region of interest, pixels per side")
      ->capture_default_str()
      ->check(CLI::Range(4, 64));
  study->add_option("--layers", o.layers, "Depth layers (the paper: 8, 16 or 32)")
      ->capture_default_str()
      ->check(CLI::Range(2, 64));
  study->add_option("--spp", o.spp, "Paths per sensor and channel of each evaluation")
      ->capture_default_str()
      ->check(CLI::Range(std::uint64_t(2), std::uint64_t(1) << 20));
  study->add_option("--final-spp", o.final_spp, "Paths of the independent final predictions")
      ->capture_default_str()
      ->check(CLI::Range(std::uint64_t(2), std::uint64_t(1) << 22));
  study->add_option("--iterations", o.iterations, "Optimizer iterations (a cap)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  study->add_option("--heuristic-iterations", o.heuristic_iterations, "Heuristic updates")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000));
  study->add_option("--start", args.start, "white, random or extruded-target")
      ->capture_default_str();
  study->add_option("--seed", o.seed, "Random seed")->capture_default_str();
  study->add_flag("--reduced", args.reduced,
                  "The small version: 8 x 8 x 8, 256 paths, 15 iterations (what the tests run)");
  study->add_flag("--resume", o.resume, "Continue a stopped study from its finished cases");
  study->add_flag("--force", o.force, "Replace an existing report folder");
  study->add_option("--threads", args.threads, "Worker threads (0: all cores)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  study->add_flag("--quiet", args.quiet, "No progress bar");
  return study;
}

int run_volume_study_command(const VolumeStudyArgs& args) {
  VolumeStudyOptions options = args.options;
  if (args.start == "white")
    options.start = VolumeStart::White;
  else if (args.start == "random")
    options.start = VolumeStart::Random;
  else if (args.start == "extruded-target")
    options.start = VolumeStart::ExtrudedTarget;
  else
    throw Error("--start must be white, random or extruded-target, not '" + args.start + "'");
  if (args.reduced) {
    options.roi = 8;
    options.layers = 8;
    options.spp = 256;
    options.final_spp = 1024;
    options.iterations = 15;
    options.heuristic_iterations = 15;
  }
  std::stringstream names(args.cases);
  for (std::string name; std::getline(names, name, ',');)
    if (!name.empty()) options.cases.push_back(name);
  const auto dirs = default_profile_dirs();
  const PrinterProfile profile = load_profile(find_profile(args.profile, dirs), dirs);
  const auto limit = limit_threads(args.threads);
  CliProgress progress(args.quiet);
  CancellableProgress interrupter(progress);
  cancel_on_sigint();
  // Progress lines and the bar share stderr: each line clears the bar first.
  struct LineLog : std::stringbuf {
    CliProgress& bar;
    explicit LineLog(CliProgress& b) : bar(b) {}
    int sync() override {
      bar.clear_line();
      std::cerr << str() << std::flush;
      str("");
      return 0;
    }
  } buffer(progress);
  std::ostream log(&buffer);
  log << std::unitbuf;
  try {
    const std::vector<VolumeStudyResult> results =
        run_volume_study(profile, options, log, interrupter);
    log.flush();
    std::cerr << "volume study: " << results.size() << " cases; report "
              << (options.out / "report.html").string() << "\n";
  } catch (const CancelledError&) {
    log.flush();
    progress.clear_line();
    std::fprintf(stderr,
                 "unscatter: cancelled: finished cases are kept in %s; run again with --resume\n",
                 partial_path(options.out).string().c_str());
    return 130;
  }
  return 0;
}

}  // namespace unscatter
