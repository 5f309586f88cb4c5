#include "driver/predict_command.h"

#include <tbb/global_control.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "core/common/error.h"
#include "core/common/thread_limit.h"
#include "core/job/job.h"
#include "core/predict/boundary.h"
#include "core/predict/material_grid.h"
#include "core/predict/sample_ranks.h"
#include "driver/cli_progress.h"
#include "driver/command_common.h"
#include "driver/job_settings.h"
#include "driver/prediction_report.h"
#include "formats/mesh_io.h"
#include "formats/png_image.h"
#include "formats/profile_json.h"

namespace unscatter {
namespace {

// The options of a model job, the same on `preview` and `predict`.
void add_model_job_options(CLI::App* sub, ModelJobArgs& job) {
  sub->add_option(
         "input", job.input,
         "Model file (.glb, .gltf, .obj, .ply, .3mf, .wrl) or a job folder written by `print`")
      ->required();
  sub->add_option("--profile", job.profile,
                  "Printer profile name or JSON path (default: the job's, else j750)");
  sub->add_option("--units", job.units,
                  "Model units: mm, cm, m, in (default mm; glTF is metres unless given)");
  sub->add_option("--size-mm", job.size_mm,
                  "Scale uniformly: longest side in mm (default for a job folder: its object "
                  "size)");
  sub->add_option("--up", job.up, "Model axis that points up: x, y, z")->capture_default_str();
  sub->add_flag("--allow-open", job.allow_open, "Close holes however wide");
  sub->add_option("--sheet-mm", job.sheet_mm,
                  "Thickness open sheets print at (0: leave them out; default for a job folder: "
                  "its own)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 50.0));
  add_model_limit_options(sub, job.limits);
  sub->add_option("--threads", job.threads, "Worker threads (0: all cores)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  sub->add_flag("--quiet", job.quiet, "No progress output");
}

// A model job made ready for the predictor: the direct-mode job, its material grid and its
// coat boundary.
struct PredictableJob {
  std::filesystem::path model;
  PrinterProfile profile;
  JobState job;
  std::optional<MaterialGrid> medium;
  const Boundary* boundary = nullptr;  // owned by job
};

// Redoes the job of a model (direct mode, as `print` would with the same placement options) or
// of a job folder (the model and longest object side its job.json records; --up and --units
// must then match the print's), and builds what the predictor walks through.
PredictableJob prepare_predictable_job(ModelJobArgs args, Interrupter& interrupter,
                                       Diagnostics& diagnostics) {
  std::filesystem::path model = args.input;
  std::optional<double> recorded_unit_mm;
  std::optional<glm::dvec3> recorded_scale;
  double recorded_rotation_deg = 0.0;
  if (std::filesystem::is_directory(model)) {
    const std::filesystem::path manifest_path = model / "job.json";
    std::ifstream file(manifest_path);
    if (!file) throw InputError(manifest_path.string() + ": cannot read (not a job folder?)");
    nlohmann::json manifest;
    try {
      manifest = nlohmann::json::parse(file);
      if (manifest.contains("parts"))
        throw InputError(manifest_path.string() + ": a tray of " +
                         std::to_string(manifest["parts"].size()) +
                         " parts; predict or preview one part's model (its settings are in the "
                         "manifest's parts)");
      // As `print` recorded it: relative to where it ran, else try beside the job folder.
      const std::filesystem::path recorded = manifest.at("model").get<std::string>();
      model = recorded;
      if (recorded.is_relative() && !std::filesystem::exists(recorded) &&
          std::filesystem::exists(std::filesystem::path(args.input).parent_path() / recorded))
        model = std::filesystem::path(args.input).parent_path() / recorded;
      const bool size_from_manifest = !(args.size_mm > 0.0);
      if (size_from_manifest) {
        const auto object = manifest.at("dimensions_mm").at("object");
        args.size_mm = std::max(
            {object.at(0).get<double>(), object.at(1).get<double>(), object.at(2).get<double>()});
      }
      if (args.profile.empty() && manifest.contains("profile"))
        args.profile = manifest["profile"].at("id").get<std::string>();
      // The limits it was read with, unless given again.
      if (manifest.contains("settings") && manifest["settings"].contains("model_limits")) {
        const auto& limits_json = manifest["settings"]["model_limits"];
        const ModelLimits defaults;
        if (args.limits.max_triangles == defaults.max_triangles)
          args.limits.max_triangles = limits_json.at("max_triangles").get<std::uint64_t>();
        if (args.limits.max_texture_pixels == defaults.max_texture_pixels)
          args.limits.max_texture_pixels =
              limits_json.at("max_texture_pixels").get<std::uint64_t>();
        if (!args.limits.allow_missing_textures)
          args.limits.allow_missing_textures = limits_json.value("allow_missing_textures", false);
      }
      // Its sheet thickness, unless given again; the recorded object size includes the sheets'
      // growth, which the model's own size does not.
      if (manifest.contains("settings") && manifest["settings"].contains("sheet_mm") &&
          args.sheet_mm == kDefaultSheetMm)
        args.sheet_mm = manifest["settings"]["sheet_mm"].get<double>();
      if (manifest.contains("repair") && manifest["repair"].value("sheet_triangles", 0) > 0 &&
          manifest["repair"].value("sheet_mm", 0.0) > 0.0 && size_from_manifest)
        args.size_mm -= manifest["repair"]["sheet_mm"].get<double>();
      // The placement the job was printed with, so the same object is rebuilt.
      if (manifest.contains("settings") && manifest["settings"].contains("placement")) {
        const auto& placement = manifest["settings"]["placement"];
        args.up = placement.at("up").get<std::string>();
        if (placement.at("unit_mm").is_number())
          recorded_unit_mm = placement["unit_mm"].get<double>();
        const auto& scale = placement.at("scale");
        recorded_scale = glm::dvec3(scale.at(0).get<double>(), scale.at(1).get<double>(),
                                    scale.at(2).get<double>());
        recorded_rotation_deg = placement.value("rotation_deg", 0.0);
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
  abi.rotation_deg = recorded_rotation_deg;
  abi.allow_open = args.allow_open ? 1 : 0;
  abi.sheet_mm = args.sheet_mm > 0.0 ? args.sheet_mm : -1.0;
  abi.allow_missing_textures = args.limits.allow_missing_textures ? 1 : 0;
  abi.max_triangles = args.limits.max_triangles;
  abi.max_texture_pixels = args.limits.max_texture_pixels;
  const JobSettings settings = job_settings_from_abi(abi);

  PredictableJob out;
  out.model = model;
  out.profile = profile;
  Scene scene = load_mesh(model, diagnostics, settings.model_limits);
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
    cancel_on_sigint();
  }
  std::unique_ptr<tbb::global_control> limit;
  CliProgress progress;
  CancellableProgress interrupter;
  Diagnostics diagnostics;
};

}  // namespace

CLI::App* add_preview_command(CLI::App& app, PreviewArgs& args) {
  CLI::App* preview = app.add_subcommand(
      "preview", "Render the predicted print (direct mode) under white light to a PNG");
  add_model_job_options(preview, args.job);
  preview->add_option("--out", args.out, "PNG file to write")->required();
  preview->add_option("--width", args.render.width, "Image width = height [px]")
      ->capture_default_str()
      ->check(CLI::Range(1, 16384));
  preview->add_option("--paths", args.render.paths, "Paths per pixel and channel")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  preview->add_option("--seed", args.render.seed, "Random seed")->capture_default_str();
  preview
      ->add_option("--azimuth", args.render.azimuth_deg,
                   "Camera azimuth [deg] (0: from the model's front, + towards +x)")
      ->capture_default_str();
  preview
      ->add_option("--elevation", args.render.elevation_deg,
                   "Camera elevation above the horizontal [deg]")
      ->capture_default_str();
  preview->add_option("--fov", args.render.field_of_view_deg, "Field of view [deg]")
      ->capture_default_str();
  return preview;
}

CLI::App* add_predict_command(CLI::App& app, PredictArgs& args) {
  CLI::App* predict = app.add_subcommand(
      "predict",
      "Predict every surface sample of the print (direct mode) under white light; write a report "
      "of predicted against target colours");
  add_model_job_options(predict, args.job);
  predict->add_option("--out", args.out, "Report folder to write")->required();
  predict->add_option("--spp", args.predict.spp, "Paths per sample and channel")
      ->capture_default_str()
      ->check(CLI::Range(std::uint64_t(2), std::uint64_t(1) << 24));
  predict->add_option("--seed", args.predict.seed, "Random seed")->capture_default_str();
  predict
      ->add_option("--walk", args.walk,
                   "fast: the engine; baseline: big steps without the fast walk's speed-ups; "
                   "plain: every collision walked (the reference). Same answers, other costs")
      ->capture_default_str()
      ->check(CLI::IsMember({"fast", "baseline", "plain"}));
  predict->add_flag("--force", args.force, "Replace an existing report folder");
  return predict;
}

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

int run_predict(const PredictArgs& args) {
  if (std::filesystem::exists(args.out) && !args.force)
    throw OutputError(args.out + ": already exists (use --force to replace it)");
  ModelJobConsole console(args.job);
  CliProgress& progress = console.progress;
  const PredictableJob p =
      prepare_predictable_job(args.job, console.interrupter, console.diagnostics);
  SurfacePredictionOptions options = args.predict;
  options.shell_tracing = args.walk != "plain";
  options.fast_walk = args.walk == "fast";
  const SurfacePrediction prediction = predict_surface_samples(
      p.job.grid, *p.medium, *p.boundary, p.profile, options, console.interrupter);
  // With scale-out every rank holds the whole prediction; rank 0 writes it.
  if (!is_output_rank()) return 0;
  const nlohmann::json job = {
      {"model", p.model.generic_string()},
      {"profile", p.profile.id},
      {"mode", "direct"},
      {"object_mm", {p.job.object_size_mm.x, p.job.object_size_mm.y, p.job.object_size_mm.z}}};
  const PredictionSummary s =
      write_prediction_report(args.out, p.job.grid, prediction, options, job, args.force);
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

}  // namespace unscatter
