// The `unscatter` command line: print jobs, profiles, calibration.
#include <tbb/global_control.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>
#include <thread>

#include "calibration/calibrate.h"
#include "core/common/error.h"
#include "driver/cli_progress.h"
#include "driver/demo_model.h"
#include "driver/print_job.h"
#include "formats/profile_json.h"

namespace {

using namespace unscatter;

struct PrintArgs {
  std::string model;
  std::string profile = "j750";
  std::string out;
  std::string mode = "direct";
  std::string units;
  std::string scale;
  double size_mm = 0.0;
  std::string up = "y";
  uint64_t seed = 0;
  int threads = 0;
  bool force = false;
  bool allow_open = false;
  bool quiet = false;
};

double unit_to_mm(const std::string& unit) {
  if (unit == "mm") return 1.0;
  if (unit == "cm") return 10.0;
  if (unit == "m") return 1000.0;
  if (unit == "in") return 25.4;
  throw InputError("--units: '" + unit + "' is not one of mm, cm, m, in");
}

glm::dvec3 parse_scale(const std::string& text) {
  std::vector<double> values;
  std::stringstream stream(text);
  std::string item;
  while (std::getline(stream, item, ',')) {
    try {
      size_t used = 0;
      values.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw InputError("--scale: '" + text + "' is not SX,SY,SZ (numbers)");
    }
  }
  if (values.size() == 1) return glm::dvec3(values[0]);
  if (values.size() != 3) throw InputError("--scale: '" + text + "' needs 1 or 3 numbers");
  return {values[0], values[1], values[2]};
}

std::string join_command_line(int argc, char** argv) {
  std::string line;
  for (int i = 0; i < argc; ++i) {
    if (i) line += ' ';
    line += argv[i];
  }
  return line;
}

int run_print(const PrintArgs& args, const std::string& command_line) {
  CliProgress progress(args.quiet);
  CliProgress::install_signal_handler();
  Diagnostics diagnostics([&](const std::string& message) {
    progress.clear_line();
    std::fprintf(stderr, "%s\n", message.c_str());
  });
  std::unique_ptr<tbb::global_control> threads;
  if (args.threads > 0)
    threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                    size_t(args.threads));
  try {
    PrintJobRequest request;
    request.model = args.model;
    request.out = args.out;
    request.force = args.force;
    request.threads = args.threads;
    request.command_line = command_line;
    if (args.mode != "direct")
      throw InputError("--mode: '" + args.mode + "' is not available (modes: direct)");
    request.settings.mode = PrintMode::Direct;
    request.settings.seed = args.seed;
    request.settings.allow_open = args.allow_open;
    if (!args.units.empty()) request.settings.placement.unit_mm = unit_to_mm(args.units);
    if (!args.scale.empty()) request.settings.placement.scale = parse_scale(args.scale);
    if (args.size_mm != 0.0) request.settings.placement.size_mm = args.size_mm;
    if (args.up == "x") request.settings.placement.up = UpAxis::X;
    else if (args.up == "y") request.settings.placement.up = UpAxis::Y;
    else if (args.up == "z") request.settings.placement.up = UpAxis::Z;
    else throw InputError("--up: '" + args.up + "' is not one of x, y, z");

    const PrinterProfile profile =
        load_profile(find_profile(args.profile, default_profile_dirs()), default_profile_dirs());
    const PrintJobResult result = run_print_job(request, profile, progress, diagnostics);
    progress.clear_line();
    if (!args.quiet)
      std::fprintf(stderr, "wrote %s: %d slices of %d x %d voxels in %.1f s\n",
                   result.out.string().c_str(), result.slices, result.voxels[0], result.voxels[1],
                   result.seconds);
    return 0;
  } catch (const CancelledError&) {
    progress.clear_line();
    std::fprintf(stderr, "unscatter: cancelled during stage '%s'; nothing was written\n",
                 progress.stage().c_str());
    return 130;
  }
}

int run_profiles() {
  const auto dirs = default_profile_dirs();
  const auto listing = list_profiles(dirs);
  if (listing.empty()) {
    std::printf("no profiles found\n");
    return 1;
  }
  for (const auto& p : listing)
    std::printf("%-16s %-40s %s%s\n", p.id.c_str(), p.name.c_str(), p.path.string().c_str(),
                p.printable ? "" : "  (base: not printable)");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"unscatter: scattering-compensating print driver for full-colour PolyJet printers"};
  app.set_version_flag("--version", std::string("unscatter ") + UNSCATTER_VERSION);
  app.require_subcommand(1);

  PrintArgs print_args;
  CLI::App* print = app.add_subcommand("print", "Turn a textured mesh into a printer slice stack");
  print->add_option("model", print_args.model, "Model file (.glb, .gltf, .obj)")->required();
  print->add_option("--profile", print_args.profile, "Printer profile name or JSON path")
      ->capture_default_str();
  print->add_option("--out", print_args.out, "Job folder to write")->required();
  print->add_option("--mode", print_args.mode, "direct (texture in a 0.1 mm shell)")
      ->capture_default_str();
  print->add_option("--units", print_args.units,
                    "Model units: mm, cm, m, in (default mm; glTF is metres unless given)");
  print->add_option("--scale", print_args.scale, "Scale per model axis SX,SY,SZ (or one factor)");
  print->add_option("--size-mm", print_args.size_mm, "Scale uniformly: longest side in mm");
  print->add_option("--up", print_args.up, "Model axis that points up: x, y, z")
      ->capture_default_str();
  print->add_option("--seed", print_args.seed, "Random seed")->capture_default_str();
  print->add_option("--threads", print_args.threads, "Worker threads (0: all cores)")
      ->capture_default_str();
  print->add_flag("--force", print_args.force, "Replace an existing job folder");
  print->add_flag("--allow-open", print_args.allow_open, "Print meshes that are not closed");
  print->add_flag("--quiet", print_args.quiet, "No progress output");

  app.add_subcommand("profiles", "List the printer profiles found");

  CalibrateOptions calibrate_options;
  std::string reflectance = "elek2017-eq4";
  CLI::App* calibrate_app = app.add_subcommand(
      "calibrate", "Derive material albedos and the RGB -> CMYKW table; write a new profile");
  calibrate_app->add_option("--base", calibrate_options.base, "Profile to calibrate (name or path)")
      ->capture_default_str();
  calibrate_app->add_option("--out", calibrate_options.out, "The calibrated profile (PROFILE.json)")
      ->required();
  calibrate_app->add_option("--table-size", calibrate_options.table_size, "Table nodes per axis")
      ->capture_default_str()
      ->check(CLI::Range(2, 65));
  calibrate_app->add_option("--mixture-levels", calibrate_options.mixture_levels,
                            "C, M, Y, K levels of the mixture grid")
      ->capture_default_str()
      ->check(CLI::Range(2, 32));
  calibrate_app->add_option("--patches", calibrate_options.patches,
                            "Measured patch colours, CSV of material,R,G,B (8-bit sRGB)");
  calibrate_app->add_option("--reflectance", reflectance, "elek2017-eq4 or monte-carlo")
      ->capture_default_str();
  calibrate_app->add_option("--id", calibrate_options.id, "Id of the new profile (default: file stem)");
  calibrate_app->add_option("--name", calibrate_options.name, "Name of the new profile");
  calibrate_app->add_option("--seed", calibrate_options.seed, "Random seed")->capture_default_str();

  std::string demo_folder;
  CLI::App* demo = app.add_subcommand(
      "demo-model", "Write the built-in demo model (20 mm textured cube, OBJ, mm, z up)");
  demo->add_option("--out", demo_folder, "Folder to write demo.obj, demo.mtl, demo_texture.png")
      ->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (print->parsed()) return run_print(print_args, join_command_line(argc, argv));
    if (app.got_subcommand("profiles")) return run_profiles();
    if (calibrate_app->parsed()) {
      calibrate_options.reflectance_model = parse_reflectance_model(reflectance);
      return calibrate_command(calibrate_options, std::cerr);
    }
    if (demo->parsed()) {
      std::printf("%s\n", write_demo_model(demo_folder).string().c_str());
      return 0;
    }
  } catch (const Error& e) {
    std::fprintf(stderr, "unscatter: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "unscatter: internal error: %s\n", e.what());
    return 2;
  }
  return 0;
}
