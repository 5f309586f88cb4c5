// The `unscatter` command line: print jobs, profiles, calibration.
#include <tbb/global_control.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <thread>

#include "calibration/calibrate.h"
#include "core/common/error.h"
#include "core/common/thread_limit.h"
#include "core/job/job.h"
#include "core/predict/boundary.h"
#include "core/predict/material_grid.h"
#include "core/predict/preview.h"
#include "core/predict/slab_cli.h"
#include "core/predict/surface_prediction.h"
#include "driver/chart_command.h"
#include "driver/cli_progress.h"
#include "driver/demo_model.h"
#include "driver/driver_loader.h"
#include "driver/evaluate_command.h"
#include "driver/job_settings.h"
#include "driver/prediction_report.h"
#include "formats/mesh_io.h"
#include "formats/png_image.h"
#include "formats/profile_json.h"

namespace {

using namespace unscatter;

struct PrintArgs {
  std::string model;
  std::string profile = "j750";
  std::string out;
  std::string mode = "compensate";
  std::string units;
  std::string scale;
  int iterations = 6;
  uint64_t spp = 32;
  double ca = 4.0;
  double converged_de = 0.05;
  uint64_t report_spp = 128;
  bool report = false;
  bool resume = false;
  double size_mm = 0.0;
  std::string up = "y";
  uint64_t seed = 0;
  int threads = 0;
  bool force = false;
  bool allow_open = false;
  bool quiet = false;
  std::string format = "voxelprint";
};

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

// Host side of the progress callback: a new stage name starts a bar, 100 % ends it.
struct ProgressRelay {
  CliProgress* progress;
  std::string stage;
  bool open = false;
};

extern "C" void relay_progress(void* user, const char* stage, int percent) {
  auto* relay = static_cast<ProgressRelay*>(user);
  if (!relay->open || relay->stage != stage) {
    if (relay->open) relay->progress->end();
    relay->stage = stage;
    relay->progress->start(stage);
    relay->open = true;
  }
  if (percent >= 100) {
    relay->progress->end();
    relay->open = false;
  } else {
    relay->progress->wasInterrupted(percent);
  }
}

extern "C" void relay_message(void* user, const char* message) {
  static_cast<CliProgress*>(user)->clear_line();
  std::fprintf(stderr, "%s\n", message);
}

struct HostOptions {
  std::string driver;
  std::vector<std::string> driver_paths;
};

// Finds the drivers and returns the one asked for (or the only / the "j750" one).
std::vector<std::unique_ptr<LoadedDriver>> g_drivers;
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

// Turns a status into the host's exit code and one-line message.
int report_failure(unscatter_status status, const unscatter_driver_v1& driver, char* message,
                   CliProgress& progress) {
  progress.clear_line();
  const std::string text = message ? message : "unknown error";
  driver.free_string(message);
  if (status == UNSCATTER_ERROR_CANCELLED) {
    std::fprintf(stderr, "unscatter: cancelled: %s; nothing was written\n", text.c_str());
    return 130;
  }
  std::fprintf(stderr, "unscatter: error: %s\n", text.c_str());
  return status == UNSCATTER_ERROR_INTERNAL ? 2 : 1;
}

volatile int g_cancel = 0;
extern "C" void host_on_sigint(int) {
  g_cancel = 1;
}

int run_print(const PrintArgs& args, const HostOptions& host, const std::string& command_line) {
  const unscatter_driver_v1& driver = pick_driver(host);
  CliProgress progress(args.quiet);
  std::signal(SIGINT, host_on_sigint);

  unscatter_job_settings settings{};
  settings.struct_size = sizeof settings;
  settings.profile = args.profile.c_str();
  settings.mode = args.mode.c_str();
  if (!args.units.empty()) settings.unit_mm = unit_to_mm(args.units);
  if (!args.scale.empty()) {
    const glm::dvec3 scale = parse_scale(args.scale);
    settings.scale[0] = scale.x;
    settings.scale[1] = scale.y;
    settings.scale[2] = scale.z;
  }
  settings.size_mm = args.size_mm;
  settings.up = parse_up(args.up);
  settings.seed = args.seed;
  settings.iterations = args.iterations;
  settings.spp = uint32_t(args.spp);
  settings.ca = args.ca;
  settings.converged_de = args.converged_de > 0.0 ? args.converged_de : -1.0;
  settings.report_spp = uint32_t(args.report_spp);
  settings.report = args.report ? 1 : 0;
  settings.out_dir = args.out.c_str();
  settings.resume = args.resume ? 1 : 0;
  settings.force = args.force ? 1 : 0;
  settings.threads = args.threads;
  settings.allow_open = args.allow_open ? 1 : 0;
  settings.command_line = command_line.c_str();
  settings.on_message = relay_message;
  settings.message_user = &progress;

  if (std::filesystem::exists(args.out) && !args.force && !args.resume)
    throw OutputError(args.out + ": already exists (use --force to replace it)");
  ProgressRelay relay{&progress, "", false};
  char* error = nullptr;
  unscatter_job* job = nullptr;
  unscatter_status status =
      driver.job_create_from_file(&settings, args.model.c_str(), &job, &error);
  if (status != UNSCATTER_OK) return report_failure(status, driver, error, progress);
  status = driver.job_run(job, relay_progress, &relay, &g_cancel, &error);
  if (status == UNSCATTER_OK)
    status = driver.job_export(job, args.format.c_str(), args.out.c_str(), args.force ? 1 : 0,
                               relay_progress, &relay, &g_cancel, &error);
  if (status != UNSCATTER_OK) {
    driver.job_free(job);
    return report_failure(status, driver, error, progress);
  }
  char* manifest_text = nullptr;
  if (driver.job_manifest(job, &manifest_text, nullptr) == UNSCATTER_OK && !args.quiet) {
    const auto manifest = nlohmann::json::parse(manifest_text);
    progress.clear_line();
    std::fprintf(stderr, "wrote %s (%s): %d slices of %d x %d voxels\n", args.out.c_str(),
                 args.format.c_str(), manifest["slice_count"].get<int>(),
                 manifest["voxels"][0].get<int>(), manifest["voxels"][1].get<int>());
  }
  driver.free_string(manifest_text);
  driver.job_free(job);
  return 0;
}

// What `preview` and `predict` share: the model (or a job folder) and how it is placed.
struct ModelJobArgs {
  std::string input;    // a model file or a job folder
  std::string profile;  // empty: the job's profile, else j750
  std::string units;
  double size_mm = 0.0;
  std::string up = "y";
  bool allow_open = false;
  int threads = 0;
  bool quiet = false;
};

struct PreviewArgs {
  ModelJobArgs job;
  std::string out;
  PreviewOptions render;
};

struct PredictArgs {
  ModelJobArgs job;
  std::string out;
  SurfacePredictionOptions predict;
  bool force = false;
};

// A model job made ready for the predictor: the direct-mode job, its material grid and its
// coat boundary.
struct PredictableJob {
  std::filesystem::path model;
  PrinterProfile profile;
  JobState job;
  std::optional<MaterialGrid> medium;
  const Boundary* boundary = nullptr;  // owned by job
};

// The host's progress bar, cancelled by Ctrl-C.
class CancellableProgress : public Interrupter {
 public:
  explicit CancellableProgress(CliProgress& progress) : progress_(progress) {}
  void start(const char* stage) override { progress_.start(stage); }
  void end() override { progress_.end(); }
  bool wasInterrupted(int percent = -1) override {
    progress_.wasInterrupted(percent);
    return g_cancel != 0;
  }

 private:
  CliProgress& progress_;
};

// Redoes the job of a model (direct mode, as `print` would with the same placement options) or
// of a job folder (the model and longest object side its job.json records; --up and --units
// must then match the print's), and builds what the predictor walks through.
PredictableJob prepare_predictable_job(ModelJobArgs args, Interrupter& interrupter,
                                       Diagnostics& diagnostics) {
  std::filesystem::path model = args.input;
  std::optional<double> recorded_unit_mm;
  std::optional<glm::dvec3> recorded_scale;
  if (std::filesystem::is_directory(model)) {
    const std::filesystem::path manifest_path = model / "job.json";
    std::ifstream file(manifest_path);
    if (!file) throw InputError(manifest_path.string() + ": cannot read (not a job folder?)");
    nlohmann::json manifest;
    try {
      manifest = nlohmann::json::parse(file);
      // As `print` recorded it: relative to where it ran, else try beside the job folder.
      const std::filesystem::path recorded = manifest.at("model").get<std::string>();
      model = recorded;
      if (recorded.is_relative() && !std::filesystem::exists(recorded) &&
          std::filesystem::exists(std::filesystem::path(args.input).parent_path() / recorded))
        model = std::filesystem::path(args.input).parent_path() / recorded;
      if (!(args.size_mm > 0.0)) {
        const auto object = manifest.at("dimensions_mm").at("object");
        args.size_mm = std::max(
            {object.at(0).get<double>(), object.at(1).get<double>(), object.at(2).get<double>()});
      }
      if (args.profile.empty() && manifest.contains("profile"))
        args.profile = manifest["profile"].at("id").get<std::string>();
      // The placement the job was printed with, so the same object is rebuilt.
      if (manifest.contains("settings") && manifest["settings"].contains("placement")) {
        const auto& placement = manifest["settings"]["placement"];
        args.up = placement.at("up").get<std::string>();
        if (placement.at("unit_mm").is_number())
          recorded_unit_mm = placement["unit_mm"].get<double>();
        const auto& scale = placement.at("scale");
        recorded_scale = glm::dvec3(scale.at(0).get<double>(), scale.at(1).get<double>(),
                                    scale.at(2).get<double>());
      }
    } catch (const nlohmann::json::exception& e) {
      throw InputError(manifest_path.string() + ": " + e.what());
    }
    if (manifest.value("mode", std::string("direct")) != "direct")
      throw InputError(manifest_path.string() + ": a " + manifest.value("mode", std::string()) +
                       " job; predict and preview rebuild direct-mode jobs (its own report: " +
                       "report.html, or unscatter evaluate)");
  }
  if (args.profile.empty()) args.profile = "j750";
  const auto dirs = default_profile_dirs();
  const PrinterProfile profile = load_profile(find_profile(args.profile, dirs), dirs);

  // The settings as `print` would make them: one way for both (driver/job_settings.h).
  unscatter_job_settings abi{};
  abi.struct_size = sizeof abi;
  abi.mode = "direct";
  if (!args.units.empty()) abi.unit_mm = unit_to_mm(args.units);
  if (recorded_unit_mm) abi.unit_mm = *recorded_unit_mm;
  if (recorded_scale) {
    abi.scale[0] = recorded_scale->x;
    abi.scale[1] = recorded_scale->y;
    abi.scale[2] = recorded_scale->z;
  }
  abi.size_mm = args.size_mm;
  abi.up = parse_up(args.up);
  abi.allow_open = args.allow_open ? 1 : 0;
  const JobSettings settings = job_settings_from_abi(abi);

  PredictableJob out;
  out.model = model;
  out.profile = profile;
  Scene scene = load_mesh(model, diagnostics);
  out.job = prepare_job(std::move(scene), profile, settings, interrupter, diagnostics);
  const openvdb::Vec3SGrid::Ptr solution = job_solution_volume(out.job);
  out.medium.emplace(build_material_grid(out.job.grid, *solution, out.job.printer, out.job.halftone,
                                         profile, interrupter));
  out.boundary = &job_boundary(out.job, profile, interrupter);
  return out;
}

// The terminal side of a model-job command: the --threads cap, the progress bar (Ctrl-C
// cancels) and warnings on stderr, for as long as it lives.
struct ModelJobConsole {
  explicit ModelJobConsole(const ModelJobArgs& args)
      : limit(limit_threads(args.threads)),
        progress(args.quiet),
        interrupter(progress),
        diagnostics([this](const std::string& message) {
          progress.clear_line();
          std::fprintf(stderr, "warning: %s\n", message.c_str());
        }) {
    std::signal(SIGINT, host_on_sigint);
  }
  std::unique_ptr<tbb::global_control> limit;
  CliProgress progress;
  CancellableProgress interrupter;
  Diagnostics diagnostics;
};

// `unscatter preview`: renders a model job (core/predict/preview.h) to an sRGB PNG.
int run_preview(const PreviewArgs& args) {
  ModelJobConsole console(args.job);
  CliProgress& progress = console.progress;
  const PredictableJob p =
      prepare_predictable_job(args.job, console.interrupter, console.diagnostics);
  const PreviewImage image = render_preview(scene_bounds(p.job.scene), *p.medium, *p.boundary,
                                            p.profile, args.render, console.interrupter);

  RgbImage png;
  png.width = image.width;
  png.height = image.height;
  png.pixels.resize(size_t(png.width) * size_t(png.height) * 3);
  for (int y = 0; y < png.height; ++y)
    for (int x = 0; x < png.width; ++x) {
      const auto rgb = image.srgb8(x, y);
      std::copy(
          rgb.begin(), rgb.end(),
          png.pixels.begin() + std::ptrdiff_t((size_t(y) * size_t(png.width) + size_t(x)) * 3));
    }
  write_png(args.out, png);
  if (!args.job.quiet) {
    progress.clear_line();
    std::fprintf(stderr, "wrote %s: %d x %d px, %llu paths per pixel and channel, %.1f s\n",
                 args.out.c_str(), png.width, png.height,
                 static_cast<unsigned long long>(args.render.paths), image.seconds);
  }
  return 0;
}

// `unscatter predict`: predicts every surface sample of a model job and writes the report of
// driver/prediction_report.h.
int run_predict(const PredictArgs& args) {
  if (std::filesystem::exists(args.out) && !args.force)
    throw OutputError(args.out + ": already exists (use --force to replace it)");
  ModelJobConsole console(args.job);
  CliProgress& progress = console.progress;
  const PredictableJob p =
      prepare_predictable_job(args.job, console.interrupter, console.diagnostics);
  const SurfacePrediction prediction = predict_surface_samples(
      p.job.grid, *p.medium, *p.boundary, p.profile, args.predict, console.interrupter);
  const nlohmann::json job = {
      {"model", p.model.generic_string()},
      {"profile", p.profile.id},
      {"mode", "direct"},
      {"object_mm", {p.job.object_size_mm.x, p.job.object_size_mm.y, p.job.object_size_mm.z}}};
  const PredictionSummary s =
      write_prediction_report(args.out, p.job.grid, prediction, args.predict, job, args.force);
  if (!args.job.quiet) {
    progress.clear_line();
    std::fprintf(stderr,
                 "wrote %s: %zu surface samples, %llu paths per sample and channel, %.1f s; "
                 "CIEDE2000 target vs predicted: mean %.2f, 95%% %.2f, max %.2f\n",
                 args.out.c_str(), s.samples, static_cast<unsigned long long>(args.predict.spp),
                 prediction.seconds, s.mean_delta_e, s.p95_delta_e, s.max_delta_e);
  }
  return 0;
}

int run_drivers(const HostOptions& host) {
  std::vector<std::filesystem::path> extra(host.driver_paths.begin(), host.driver_paths.end());
  std::vector<std::string> problems;
  const auto folders = driver_search_path(extra);
  auto drivers = discover_drivers(folders, &problems);
  for (const auto& p : problems) std::fprintf(stderr, "warning: %s\n", p.c_str());
  for (const auto& d : drivers)
    std::printf("%-10s %-8s %s\n           %s\n", d->name().c_str(), d->table().version(),
                d->table().description(), d->path().string().c_str());
  if (drivers.empty()) {
    std::string searched;
    for (const auto& f : folders) searched += " " + f.string();
    std::fprintf(stderr, "unscatter: no drivers found in:%s\n", searched.c_str());
    return 1;
  }
  return 0;
}

int run_formats(const HostOptions& host) {
  const unscatter_driver_v1& driver = pick_driver(host);
  for (size_t i = 0; i < driver.format_count(); ++i) {
    const char *id = nullptr, *extension = nullptr, *description = nullptr;
    driver.format_info(i, &id, &extension, &description);
    std::printf("%-12s .%-6s %s\n", id, extension, description);
  }
  return 0;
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
                !p.error.empty() ? ("  (invalid: " + p.error + ")").c_str()
                : p.printable    ? ""
                                 : "  (base: not printable)");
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
  print
      ->add_option("--mode", print_args.mode,
                   "compensate (the refinement loop of the paper), planar (the same loop with "
                   "Elek et al. 2017's straight columns) or direct (texture in a 0.1 mm shell over "
                   "white, no compensation)")
      ->capture_default_str();
  print
      ->add_option("--iterations", print_args.iterations, "Most refinement iterations (compensate)")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  print
      ->add_option("--spp", print_args.spp,
                   "Paths per surface sample and channel in the last iterations (compensate; the "
                   "first use a quarter of them)")
      ->check(CLI::Range(uint64_t(2), uint64_t(1) << 20))
      ->capture_default_str();
  print
      ->add_option("--ca", print_args.ca,
                   "Algorithm 1's darkening scale c_a in (0, 100] (the paper uses 12)")
      ->check([](const std::string& text) {
        try {
          const double v = std::stod(text);
          return v > 0.0 && v <= 100.0 ? std::string() : std::string("must be in (0, 100]");
        } catch (...) {
          return std::string("must be a number in (0, 100]");
        }
      })
      ->capture_default_str();
  print
      ->add_option("--converged-de", print_args.converged_de,
                   "Stop the loop when its mean CIEDE2000 changes less than this (0: run every "
                   "iteration)")
      ->check(CLI::Range(0.0, 100.0))
      ->capture_default_str();
  print
      ->add_option("--report-spp", print_args.report_spp,
                   "Paths per sample and channel of the report's predictions")
      ->check(CLI::Range(uint64_t(2), uint64_t(1) << 20))
      ->capture_default_str();
  print->add_flag("--resume", print_args.resume,
                  "Continue a killed compensate job from its last finished iteration (the "
                  "checkpoint in OUT.partial/); refused when the model, profile or settings "
                  "differ");
  print->add_flag("--report", print_args.report,
                  "Predict and report also in direct mode (compensate always reports)");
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
  print->add_option("--format", print_args.format, "Output format (see `unscatter formats`)")
      ->capture_default_str();

  HostOptions host;
  for (CLI::App* sub : {print}) {
    sub->add_option("--driver", host.driver,
                    "Driver to use (default j750; see `unscatter drivers`)");
    sub->add_option("--driver-path", host.driver_paths, "Extra folder to search for drivers");
  }
  CLI::App* drivers_app = app.add_subcommand("drivers", "List the print drivers found");
  drivers_app->add_option("--driver-path", host.driver_paths, "Extra folder to search for drivers");
  CLI::App* formats_app = app.add_subcommand("formats", "List the output formats of the driver");
  formats_app->add_option("--driver", host.driver, "Driver to ask (default j750)");
  formats_app->add_option("--driver-path", host.driver_paths, "Extra folder to search for drivers");

  CLI::App* profiles_app =
      app.add_subcommand("profiles", "List, show or validate printer profiles");
  std::string show_name, validate_file;
  CLI::App* show_app = profiles_app->add_subcommand(
      "show", "Print a resolved profile and where each value came from");
  show_app->add_option("name", show_name, "Profile name or JSON path")->required();
  CLI::App* validate_app = profiles_app->add_subcommand("validate", "Check a profile file");
  validate_app->add_option("file", validate_file, "Profile JSON file")->required();

  CalibrateOptions calibrate_options;
  std::string reflectance = "elek2017-eq4";
  CLI::App* calibrate_app = app.add_subcommand(
      "calibrate", "Derive material albedos and the RGB -> CMYKW table; write a new profile");
  calibrate_app->add_option("--base", calibrate_options.base, "Profile to calibrate (name or path)")
      ->capture_default_str();
  calibrate_app->add_option("--out", calibrate_options.out,
                            "The calibrated profile (default: <user profile folder>/<id>.json)");
  calibrate_app->add_option("--table-size", calibrate_options.table_size, "Table nodes per axis")
      ->capture_default_str()
      ->check(CLI::Range(2, 65));
  calibrate_app
      ->add_option("--mixture-levels", calibrate_options.mixture_levels,
                   "C, M, Y, K levels of the mixture grid")
      ->capture_default_str()
      ->check(CLI::Range(2, 32));
  calibrate_app->add_option("--patches", calibrate_options.patches,
                            "Measured patch colours, CSV of material,R,G,B (8-bit sRGB)");
  calibrate_app->add_option("--reflectance", reflectance, "elek2017-eq4 or monte-carlo")
      ->capture_default_str();
  calibrate_app
      ->add_option("--curve-spp", calibrate_options.curve_spp,
                   "Paths per albedo when tracing the Monte Carlo curve R_mc")
      ->capture_default_str()
      ->check(CLI::Range(std::uint64_t(2), std::uint64_t(1) << 30));
  int calibrate_threads = 0;
  calibrate_app->add_option("--threads", calibrate_threads, "Worker threads (0: all cores)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  calibrate_app->add_option(
      "--id", calibrate_options.id,
      "Id of the new profile (default: stem of --out, else <base id>-calibrated)");
  calibrate_app->add_option("--name", calibrate_options.name, "Name of the new profile");
  calibrate_app->add_option("--seed", calibrate_options.seed, "Random seed")->capture_default_str();

  SlabCommandArgs slab_args;
  CLI::App* slab_app = app.add_subcommand(
      "slab",
      "Predict a laterally infinite slab (homogeneous or layered) with the Monte Carlo engine");
  slab_app->add_option("--albedo", slab_args.albedo, "Single-scattering albedo A or R,G,B");
  slab_app->add_option("--sigma-t", slab_args.sigma_t, "Extinction S or R,G,B [1/mm]");
  slab_app->add_option("--thickness-mm", slab_args.thickness_mm, "Slab thickness [mm]");
  slab_app->add_option("--layer", slab_args.layers,
                       "ALBEDO:SIGMA_T:THICKNESS_MM[:G], top first (repeat for layers)");
  slab_app->add_option("--g", slab_args.g, "Henyey-Greenstein anisotropy")->capture_default_str();
  slab_app->add_option("--ior", slab_args.ior, "Index of refraction")->capture_default_str();
  slab_app->add_option("--light", slab_args.light, "all (from all around) or top")
      ->capture_default_str();
  slab_app->add_option("--spp", slab_args.spp, "Paths per channel")->capture_default_str();
  slab_app->add_option("--seed", slab_args.seed, "Random seed")->capture_default_str();
  slab_app->add_option("--coat-mm", slab_args.coat_mm, "Clear coat on both faces [mm]")
      ->capture_default_str();
  slab_app->add_option("--threads", slab_args.threads, "Worker threads (0: all cores)")
      ->capture_default_str();
  slab_app->add_flag("--json", slab_args.json, "Print one JSON object");

  // The options of a model job, shared by `preview` and `predict`.
  const auto add_model_job_options = [](CLI::App* sub, ModelJobArgs& job) {
    sub->add_option("input", job.input,
                    "Model file (.glb, .gltf, .obj) or a job folder written by `print`")
        ->required();
    sub->add_option("--profile", job.profile,
                    "Printer profile name or JSON path (default: the job's, else j750)");
    sub->add_option("--units", job.units,
                    "Model units: mm, cm, m, in (default mm; glTF is metres unless given)");
    sub->add_option("--size-mm", job.size_mm,
                    "Scale uniformly: longest side in mm (default for a job folder: its object "
                    "size)");
    sub->add_option("--up", job.up, "Model axis that points up: x, y, z")->capture_default_str();
    sub->add_flag("--allow-open", job.allow_open, "Accept meshes that are not closed");
    sub->add_option("--threads", job.threads, "Worker threads (0: all cores)")
        ->capture_default_str()
        ->check(CLI::NonNegativeNumber);
    sub->add_flag("--quiet", job.quiet, "No progress output");
  };

  PreviewArgs preview_args;
  CLI::App* preview_app = app.add_subcommand(
      "preview", "Render the predicted print (direct mode) under white light to a PNG");
  add_model_job_options(preview_app, preview_args.job);
  preview_app->add_option("--out", preview_args.out, "PNG file to write")->required();
  preview_app->add_option("--width", preview_args.render.width, "Image width = height [px]")
      ->capture_default_str()
      ->check(CLI::Range(1, 16384));
  preview_app->add_option("--paths", preview_args.render.paths, "Paths per pixel and channel")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  preview_app->add_option("--seed", preview_args.render.seed, "Random seed")->capture_default_str();
  preview_app
      ->add_option("--azimuth", preview_args.render.azimuth_deg,
                   "Camera azimuth [deg] (0: from the model's front, + towards +x)")
      ->capture_default_str();
  preview_app
      ->add_option("--elevation", preview_args.render.elevation_deg,
                   "Camera elevation above the horizontal [deg]")
      ->capture_default_str();
  preview_app->add_option("--fov", preview_args.render.field_of_view_deg, "Field of view [deg]")
      ->capture_default_str();

  PredictArgs predict_args;
  CLI::App* predict_app = app.add_subcommand(
      "predict",
      "Predict every surface sample of the print (direct mode) under white light; write a report "
      "of predicted against target colours");
  add_model_job_options(predict_app, predict_args.job);
  predict_app->add_option("--out", predict_args.out, "Report folder to write")->required();
  predict_app->add_option("--spp", predict_args.predict.spp, "Paths per sample and channel")
      ->capture_default_str()
      ->check(CLI::Range(std::uint64_t(2), std::uint64_t(1) << 24));
  predict_app->add_option("--seed", predict_args.predict.seed, "Random seed")
      ->capture_default_str();
  predict_app->add_flag("--force", predict_args.force, "Replace an existing report folder");

  std::string demo_folder;
  CLI::App* demo = app.add_subcommand(
      "demo-model", "Write the built-in demo model (20 mm textured cube, OBJ, mm, z up)");
  demo->add_option("--out", demo_folder, "Folder to write demo.obj, demo.mtl, demo_texture.png")
      ->required();

  ChartArgs chart_args;
  CLI::App* chart_app = add_chart_command(app, chart_args);
  EvaluateArgs evaluate_args;
  CLI::App* evaluate_app = add_evaluate_command(app, evaluate_args);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (print->parsed()) return run_print(print_args, host, join_command_line(argc, argv));
    if (drivers_app->parsed()) return run_drivers(host);
    if (formats_app->parsed()) return run_formats(host);
    if (show_app->parsed()) {
      const auto dirs = default_profile_dirs();
      std::fputs(
          describe_resolved_profile(resolve_profile(find_profile(show_name, dirs), dirs)).c_str(),
          stdout);
      return 0;
    }
    if (validate_app->parsed()) {
      const ProfileCheck check = validate_profile(validate_file, default_profile_dirs());
      if (!check.ok) {
        std::fprintf(stderr, "unscatter: error: %s\n", check.message.c_str());
        return 1;
      }
      if (check.printable)
        std::printf("%s: ok, printable\n", validate_file.c_str());
      else
        std::printf("ok: %s\n", check.message.c_str());
      return 0;
    }
    if (profiles_app->parsed()) return run_profiles();
    if (calibrate_app->parsed()) {
      calibrate_options.reflectance_model = parse_reflectance_model(reflectance);
      const auto limit = limit_threads(calibrate_threads);
      CliProgress progress;
      CancellableProgress interrupter(progress);
      std::signal(SIGINT, host_on_sigint);
      return calibrate_command(calibrate_options, std::cerr, interrupter);
    }
    if (slab_app->parsed()) {
      const auto limit = limit_threads(slab_args.threads);
      return run_slab_command(slab_args, std::cout);
    }
    if (preview_app->parsed()) return run_preview(preview_args);
    if (predict_app->parsed()) return run_predict(predict_args);
    if (chart_app->parsed()) return run_chart(chart_args);
    if (evaluate_app->parsed()) return run_evaluate(evaluate_args);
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
