#include "driver/print_command.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "core/common/error.h"
#include "driver/cli_progress.h"
#include "driver/scale_out.h"
#include "driver/tray_file.h"

namespace unscatter {
namespace {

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

// Host side of the progress callback: a new stage name starts a bar, 100 % ends it.
struct ProgressRelay {
  CliProgress* progress;
  std::string stage;
  bool open = false;
  std::string prefix;  ///< names the part of a tray ("part 2/3 Duck.glb: ")
};

extern "C" void relay_progress(void* user, const char* stage, int percent) {
  auto* relay = static_cast<ProgressRelay*>(user);
  const std::string named = relay->prefix + stage;
  // A stage's end comes twice (its last percent, then end()): the second starts nothing.
  if (!relay->open && relay->stage == named && percent >= 100) return;
  if (!relay->open || relay->stage != named) {
    if (relay->open) relay->progress->end();
    relay->stage = named;
    relay->progress->start(named.c_str());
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
  // The driver's messages are warnings without a prefix; the host adds the one prefix.
  std::fprintf(stderr, "warning: %s\n", message);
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

}  // namespace

CLI::App* add_print_command(CLI::App& app, PrintArgs& args) {
  CLI::App* print = app.add_subcommand("print", "Turn a textured mesh into a printer slice stack");
  print->add_option("model", args.models,
                    "Model file (.glb, .gltf, .obj, .ply, .3mf, .wrl); several are parts of one "
                    "tray, arranged on it");
  print->add_option("--job", args.job_file,
                    "Tray job file (JSON): the parts, each with its model, units, scale or size, "
                    "up axis, rotation, mode, position on the tray and count");
  print->add_flag("--arrange", args.arrange,
                  "Place the parts on the tray automatically (shelves along x, deepest first)");
  print->add_option("--gap-mm", args.gap_mm, "Gap between arranged parts and to the tray's edges")
      ->check(CLI::Range(0.0, 100.0))
      ->capture_default_str();
  print
      ->add_option("--rotate-deg", args.rotate_deg,
                   "Turn the model about the printer's z axis (degrees, counter-clockwise seen "
                   "from above)")
      ->capture_default_str();
  print->add_option("--profile", args.profile, "Printer profile name or JSON path")
      ->capture_default_str();
  print->add_option("--out", args.out, "Job folder to write")->required();
  print
      ->add_option("--mode", args.mode,
                   "compensate (the refinement loop of the paper), planar (the same loop with "
                   "Elek et al. 2017's straight columns) or direct (texture in a 0.1 mm shell over "
                   "white, no compensation)")
      ->capture_default_str();
  print->add_option("--iterations", args.iterations, "Most refinement iterations (compensate)")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  print
      ->add_option("--spp", args.spp,
                   "Paths per surface sample and channel in the last iterations (compensate; the "
                   "first use a quarter of them)")
      ->check(CLI::Range(uint64_t(2), uint64_t(1) << 20))
      ->capture_default_str();
  print
      ->add_option("--ca", args.ca,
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
      ->add_option("--converged-de", args.converged_de,
                   "Stop the loop when its mean CIEDE2000 changes less than this (0: run every "
                   "iteration)")
      ->check(CLI::Range(0.0, 100.0))
      ->capture_default_str();
  print
      ->add_option("--noise-threshold", args.noise_threshold,
                   "Soft threshold on the loop's residual, in standard errors of the prediction "
                   "(0: none, noise goes into the update)")
      ->check(CLI::Range(0.0, 10.0))
      ->capture_default_str();
  print
      ->add_option("--report-spp", args.report_spp,
                   "Paths per sample and channel of the report's predictions")
      ->check(CLI::Range(uint64_t(2), uint64_t(1) << 20))
      ->capture_default_str();
  print->add_flag("--reference-export", args.reference_export,
                  "Export as before the fast export (every voxel sampled, level-6 PNGs): the "
                  "same slice pixels, slower; the baseline of the export benchmark");
  print->add_flag(
      "--resume", args.resume,
      "Continue a killed compensate or planar job from its last finished iteration (the "
      "checkpoint in OUT.partial/); refused when the model, profile or settings differ");
  print->add_flag("--multi-connections,!--no-multi-connections", args.multi_connections,
                  "Thin parts: further correspondences to the other sides and Algorithm 1's "
                  "secondary lightening passes over them (paper 5.2); off by default: on the "
                  "two-sided charts they raised the cross-talk (BENCHMARKS.md)");
  print->add_flag("--no-content-aware", args.no_content_aware,
                  "Thin parts: no content-aware gamut mapping of the pairs of opposite colours "
                  "(paper 6.2), the conventional mapping only");
  print
      ->add_option("--content-aware-sigma-mm", args.content_aware_sigma_mm,
                   "Thin parts: Gaussian sigma of the surface colours before the content-aware "
                   "mapping pairs them (0: none); smaller moves more pairs: less imprint of the "
                   "other side, colours further from the texture")
      ->check(CLI::Range(0.0, 3.0))
      ->capture_default_str();
  print
      ->add_option("--negotiation-length-mm", args.negotiation_length_mm,
                   "Thin parts with --multi-connections: a voxel takes exp(-d / length) of the "
                   "other side's leftover lightening, d its distance to that side's sample, so "
                   "a face lightens only what it can see through the wall (0: all of it, as the "
                   "paper's Algorithm 1)")
      ->check(CLI::Range(0.0, 10.0))
      ->capture_default_str();
  print->add_flag("--report", args.report,
                  "Predict and report also in direct mode (compensate and planar always report)");
  print->add_option("--units", args.units,
                    "Model units: mm, cm, m, in (default mm; glTF is metres unless given)");
  print->add_option("--scale", args.scale, "Scale per model axis SX,SY,SZ (or one factor)");
  print->add_option("--size-mm", args.size_mm, "Scale uniformly: longest side in mm");
  print->add_option("--up", args.up, "Model axis that points up: x, y, z")->capture_default_str();
  print->add_option("--seed", args.seed, "Random seed")->capture_default_str();
  print->add_option("--threads", args.threads, "Worker threads (0: all cores)")
      ->capture_default_str();
  print->add_flag("--force", args.force, "Replace an existing job folder");
  print->add_flag("--allow-open", args.allow_open,
                  "Close holes however wide (meshes that are not closed are repaired; holes wider "
                  "than half the model are refused without this)");
  print
      ->add_option("--sheet-mm", args.sheet_mm,
                   "Thickness open sheets of zero thickness print at, texture on both faces "
                   "(0: leave them out)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 50.0));
  add_model_limit_options(print, args.limits);
  print->add_flag("--quiet", args.quiet, "No progress output");
  print->add_option("--format", args.format, "Output format (see `unscatter formats`)")
      ->capture_default_str();
  print->add_option("--driver", args.host.driver,
                    "Driver to use (default j750; see `unscatter drivers`)");
  print->add_option("--driver-path", args.host.driver_paths, "Extra folder to search for drivers");
  return print;
}

std::string join_command_line(int argc, char** argv) {
  std::string line;
  for (int i = 0; i < argc; ++i) {
    if (i) line += ' ';
    line += argv[i];
  }
  return line;
}

namespace {

// The ABI settings of one job from the command line, with a tray file's part overriding what
// it gives. The strings the ABI settings point into live beside them.
struct PartSettings {
  unscatter_job_settings abi{};
  std::string profile, mode, out;
};

// The command line's 0 turns a setting off; the ABI's 0 keeps its default and -1 turns it off.
double zero_means_off(double value) {
  return value > 0.0 ? value : -1.0;
}

void fill_settings(const PrintArgs& args, const TrayFilePart* part, const std::string& profile,
                   bool checkpoints, const std::string& command_line, CliProgress& progress,
                   PartSettings& s) {
  unscatter_job_settings& settings = s.abi;
  settings = {};
  settings.struct_size = sizeof settings;
  s.profile = profile;
  s.mode = part && part->mode ? *part->mode : args.mode;
  s.out = args.out;
  settings.profile = s.profile.c_str();
  settings.mode = s.mode.c_str();
  const std::string units = part && part->units ? *part->units : args.units;
  if (!units.empty()) settings.unit_mm = unit_to_mm(units);
  glm::dvec3 scale(0.0);
  if (!args.scale.empty()) scale = parse_scale(args.scale);
  if (part && part->scale) scale = *part->scale;
  settings.scale[0] = scale.x;
  settings.scale[1] = scale.y;
  settings.scale[2] = scale.z;
  // A part's own scale is its size: the command line's --size-mm does not refit it.
  settings.size_mm = part && part->size_mm ? *part->size_mm
                     : part && part->scale ? 0.0
                                           : args.size_mm;
  settings.up = parse_up(part && part->up ? *part->up : args.up);
  settings.rotation_deg = part && part->rotation_deg ? *part->rotation_deg : args.rotate_deg;
  settings.seed = args.seed;
  settings.iterations = args.iterations;
  settings.spp = uint32_t(args.spp);
  settings.ca = args.ca;
  settings.converged_de = zero_means_off(args.converged_de);
  settings.noise_threshold = zero_means_off(args.noise_threshold);
  settings.report_spp = uint32_t(args.report_spp);
  settings.report = args.report ? 1 : 0;
  settings.multi_connections = args.multi_connections ? 1 : 0;
  settings.no_content_aware = args.no_content_aware ? 1 : 0;
  settings.content_aware_sigma_mm = zero_means_off(args.content_aware_sigma_mm);
  settings.negotiation_length_mm = zero_means_off(args.negotiation_length_mm);
  // Only a job of its own checkpoints into its folder; a tray's parts share one folder.
  settings.out_dir = checkpoints ? s.out.c_str() : nullptr;
  settings.resume = checkpoints && args.resume ? 1 : 0;
  settings.force = args.force ? 1 : 0;
  settings.threads = args.threads;
  settings.allow_open = args.allow_open ? 1 : 0;
  settings.reference_export = args.reference_export ? 1 : 0;
  settings.sheet_mm = zero_means_off(args.sheet_mm);
  settings.allow_missing_textures = args.limits.allow_missing_textures ? 1 : 0;
  settings.max_triangles = args.limits.max_triangles;
  settings.max_texture_pixels = args.limits.max_texture_pixels;
  settings.command_line = command_line.c_str();
  settings.on_message = relay_message;
  settings.message_user = &progress;
}

void print_summary(const unscatter_driver_v1& driver, char* manifest_text, const PrintArgs& args,
                   CliProgress& progress) {
  if (manifest_text && !args.quiet) {
    const auto manifest = nlohmann::json::parse(manifest_text);
    progress.clear_line();
    std::string parts;
    if (manifest.contains("part_count"))
      parts = ", " + std::to_string(manifest["part_count"].get<int>()) + " parts";
    std::fprintf(stderr, "wrote %s (%s): %d slices of %d x %d voxels%s\n", args.out.c_str(),
                 args.format.c_str(), manifest["slice_count"].get<int>(),
                 manifest["voxels"][0].get<int>(), manifest["voxels"][1].get<int>(), parts.c_str());
  }
  driver.free_string(manifest_text);
}

// Refuses an output format the driver does not write before any work, with the message its
// export would give only once the job has run.
void check_output_format(const unscatter_driver_v1& driver, const std::string& format) {
  std::string known;
  for (size_t i = 0; i < driver.format_count(); ++i) {
    const char* id = nullptr;
    if (driver.format_info(i, &id, nullptr, nullptr) != UNSCATTER_OK || !id) continue;
    if (format == id) return;
    known += (known.empty() ? "" : ", ") + std::string(id);
  }
  throw InputError("--format: unknown output format '" + format + "' (formats of driver " +
                   driver.name() + ": " + known + ")");
}

// Under mpirun, lends the driver this process's group so that the jobs' predictions are
// shared; a driver older than revision 3 cannot, and running it on every rank would only
// repeat the work.
void lend_process_group(const unscatter_driver_v1& driver) {
  const unscatter_process_group* group = joined_process_group();
  if (!group || group->size <= 1) return;
  if (!UNSCATTER_DRIVER_HAS(&driver, set_process_group))
    throw Error(std::string("driver ") + driver.name() +
                " predates scale-out (ABI revision 3): run it without mpirun");
  char* error = nullptr;
  if (driver.set_process_group(group, &error) != UNSCATTER_OK) {
    const std::string message = error ? error : "set_process_group failed";
    driver.free_string(error);
    throw Error(message);
  }
}

// Several parts on one tray: each part's job is created and run in turn (its progress named
// after it), then the tray places them and writes one job folder.
int run_tray(const unscatter_driver_v1& driver, const PrintArgs& args,
             const std::string& command_line, CliProgress& progress) {
  if (!UNSCATTER_DRIVER_HAS(&driver, tray_free))
    throw Error("driver " + std::string(driver.name()) +
                " prints one model per job (its ABI revision has no trays)");
  if (args.resume) throw InputError("--resume: tray jobs do not checkpoint; run them again");
  TrayFile file;
  if (!args.job_file.empty()) {
    if (!args.models.empty())
      throw InputError("--job: give the models in the job file, not on the command line");
    file = read_tray_file(args.job_file);
  } else {
    for (const std::string& model : args.models) {
      TrayFilePart part;
      part.model = model;
      file.parts.push_back(part);
    }
    file.arrange = true;  // several models on the command line have no positions of their own
  }
  const bool arrange = args.arrange || file.arrange;
  for (const TrayFilePart& part : file.parts)
    if (arrange && !part.positions_mm.empty()) {
      relay_message(&progress, (args.job_file + ": the parts are arranged; their positions are "
                                                "ignored")
                                   .c_str());
      break;
    }
  if (!arrange)
    for (size_t i = 0; i < file.parts.size(); ++i)
      if (file.parts[i].positions_mm.empty())
        throw InputError(args.job_file + ": parts[" + std::to_string(i) +
                         "]: no position_mm (give one, or arrange: --arrange or \"arrange\": "
                         "true)");
  const std::string profile = file.profile.value_or(args.profile);

  struct JobGuard {
    const unscatter_driver_v1& driver;
    std::vector<unscatter_job*> jobs;
    unscatter_tray* tray = nullptr;
    ~JobGuard() {
      if (tray) driver.tray_free(tray);
      for (unscatter_job* job : jobs) driver.job_free(job);
    }
  } owned{driver, {}, nullptr};
  ProgressRelay relay{&progress, "", false, ""};
  char* error = nullptr;
  for (size_t i = 0; i < file.parts.size(); ++i) {
    const TrayFilePart& part = file.parts[i];
    PartSettings settings;
    fill_settings(args, &part, profile, false, command_line, progress, settings);
    unscatter_job* job = nullptr;
    unscatter_status status =
        driver.job_create_from_file(&settings.abi, part.model.string().c_str(), &job, &error);
    if (status != UNSCATTER_OK) return report_failure(status, driver, error, progress);
    owned.jobs.push_back(job);
    relay.prefix = "part " + std::to_string(i + 1) + "/" + std::to_string(file.parts.size()) + " " +
                   part.model.filename().string() + ": ";
    status = driver.job_run(job, relay_progress, &relay, cancel_flag(), &error);
    if (status != UNSCATTER_OK) return report_failure(status, driver, error, progress);
  }
  relay.prefix = "tray: ";
  // The jobs' predictions were shared; the tray's slices are rank 0's to write.
  if (!is_output_rank()) return 0;

  unscatter_tray_settings tray_settings{};
  tray_settings.struct_size = sizeof tray_settings;
  tray_settings.threads = args.threads;
  tray_settings.command_line = command_line.c_str();
  tray_settings.on_message = relay_message;
  tray_settings.message_user = &progress;
  unscatter_status status = driver.tray_create(&tray_settings, &owned.tray, &error);
  for (size_t i = 0; status == UNSCATTER_OK && i < file.parts.size(); ++i)
    for (int c = 0; status == UNSCATTER_OK && c < file.parts[i].count; ++c) {
      const double* at = arrange || file.parts[i].positions_mm.empty()
                             ? nullptr
                             : file.parts[i].positions_mm[size_t(c)].data();
      status = driver.tray_add_part(owned.tray, owned.jobs[i], at, &error);
    }
  if (status == UNSCATTER_OK && arrange)
    status = driver.tray_arrange(owned.tray, file.gap_mm.value_or(args.gap_mm), &error);
  if (status == UNSCATTER_OK)
    status = driver.tray_export(owned.tray, args.format.c_str(), args.out.c_str(),
                                args.force ? 1 : 0, relay_progress, &relay, cancel_flag(), &error);
  if (status != UNSCATTER_OK) return report_failure(status, driver, error, progress);
  char* manifest_text = nullptr;
  driver.tray_manifest(owned.tray, &manifest_text, nullptr);
  print_summary(driver, manifest_text, args, progress);
  return 0;
}

}  // namespace

int run_print(const PrintArgs& args, const std::string& command_line) {
  const unscatter_driver_v1& driver = pick_driver(args.host);
  check_output_format(driver, args.format);
  lend_process_group(driver);
  CliProgress progress(args.quiet);
  cancel_on_sigint();
  if (args.models.empty() && args.job_file.empty())
    throw InputError("print: give a model file (or several, or --job FILE)");
  if (std::filesystem::exists(args.out) && !args.force && !args.resume)
    throw OutputError(args.out + ": already exists (use --force to replace it)");
  if (!args.job_file.empty() || args.models.size() > 1 || args.arrange)
    return run_tray(driver, args, command_line, progress);

  PartSettings part_settings;
  fill_settings(args, nullptr, args.profile, true, command_line, progress, part_settings);
  const unscatter_job_settings& settings = part_settings.abi;
  ProgressRelay relay{&progress, "", false, ""};
  char* error = nullptr;
  unscatter_job* job = nullptr;
  unscatter_status status =
      driver.job_create_from_file(&settings, args.models.front().c_str(), &job, &error);
  if (status != UNSCATTER_OK) return report_failure(status, driver, error, progress);
  status = driver.job_run(job, relay_progress, &relay, cancel_flag(), &error);
  // Export predicts nothing: with scale-out the other ranks are done once the job has run.
  if (status == UNSCATTER_OK && !is_output_rank()) {
    driver.job_free(job);
    return 0;
  }
  if (status == UNSCATTER_OK)
    status = driver.job_export(job, args.format.c_str(), args.out.c_str(), args.force ? 1 : 0,
                               relay_progress, &relay, cancel_flag(), &error);
  if (status != UNSCATTER_OK) {
    driver.job_free(job);
    return report_failure(status, driver, error, progress);
  }
  char* manifest_text = nullptr;
  driver.job_manifest(job, &manifest_text, nullptr);
  print_summary(driver, manifest_text, args, progress);
  driver.job_free(job);
  return 0;
}

}  // namespace unscatter
