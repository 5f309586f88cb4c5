#include "driver/calibration_chart_command.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "calibration/calibration_chart.h"
#include "core/common/error.h"
#include "driver/cli_progress.h"
#include "driver/command_common.h"
#include "driver/print_job.h"
#include "formats/atomic_output.h"
#include "formats/output_format.h"
#include "formats/profile_bundle.h"
#include "formats/profile_json.h"

namespace unscatter {

CLI::App* add_calibration_chart_command(CLI::App& app, CalibrationChartArgs& args) {
  CLI::App* chart = app.add_subcommand(
      "calibration-chart",
      "Write a printable calibration chart (thick patches of known mixtures, layers of each "
      "material at known thicknesses over white and black) with a CSV of its patches");
  chart->add_option("--profile", args.profile, "Printer profile name or JSON path")
      ->capture_default_str();
  chart->add_option("--out", args.out, "Job folder to write")->required();
  chart->add_option("--format", args.format, "Output format (see `unscatter formats`)")
      ->capture_default_str();
  chart->add_option("--patch-mm", args.patch_mm, "Side of each patch (at least 6 mm)")
      ->check(CLI::Range(6.0, 50.0))
      ->capture_default_str();
  chart->add_flag("--force", args.force, "Replace an existing job folder");
  chart->add_flag("--quiet", args.quiet, "No progress output");
  return chart;
}

int run_calibration_chart(const CalibrationChartArgs& args) {
  const auto dirs = default_profile_dirs();
  const PrinterProfile profile = load_profile(find_profile(args.profile, dirs), dirs);
  CalibrationChartOptions options;
  options.patch_mm = args.patch_mm;
  const CalibrationChart chart = make_calibration_chart(profile, options);
  const OutputFormat& format = find_output_format(args.format);

  CliProgress progress(args.quiet);
  CancellableProgress interrupter(progress);
  cancel_on_sigint();
  const std::filesystem::path out = std::filesystem::path(args.out).lexically_normal();
  const std::filesystem::path partial = start_partial_folder(out, args.force, false);
  PartialFolderGuard guard(partial);
  const OutputTarget target{partial, "calibration_chart", &profile, chart.printer,
                            PngCompression::Runs};
  std::unique_ptr<SliceWriter> writer = format.create(target);
  SliceMaterialCounts counts(chart.printer.nz, profile.materials.size());
  try {
    halftone_calibration_chart(
        chart, profile,
        [&](const MaterialSlice& slice) {
          counts.add(slice);
          writer->write(slice);
        },
        interrupter);
  } catch (const CancelledError&) {
    progress.clear_line();
    std::fprintf(stderr, "unscatter: cancelled: nothing was written\n");
    return 130;
  }
  const std::vector<uint64_t> voxels = counts.totals();
  writer->finish(voxels);

  const std::string csv = calibration_chart_csv(chart, profile);
  {
    std::ofstream file(partial / "patches.csv", std::ios::binary);
    file << csv;
    if (!file) throw OutputError((partial / "patches.csv").string() + ": cannot write");
  }
  nlohmann::json manifest;
  manifest["format"] = "unscatter-job/1";
  manifest["calibration_chart"] = {{"patches", chart.patches.size()},
                                   {"patch_mm", chart.options.patch_mm},
                                   {"height_mm", chart.options.height_mm},
                                   {"base_mm", chart.options.base_mm},
                                   {"plate_mm", {chart.plate_x_mm, chart.plate_y_mm}},
                                   {"csv", "patches.csv"}};
  manifest["profile"] = profile_manifest_json(profile);
  set_printer_grid_json(manifest, chart.printer);
  manifest["output"] = writer->describe();
  manifest["materials"] = materials_manifest_json(profile, voxels);
  write_manifest_file(partial, manifest);
  commit_partial_folder(partial, out);
  guard.commit();
  progress.clear_line();
  if (!args.quiet)
    std::fprintf(stderr, "wrote %s (%s): %zu patches on a %.1f x %.1f mm plate, %d slices\n",
                 out.string().c_str(), args.format.c_str(), chart.patches.size(), chart.plate_x_mm,
                 chart.plate_y_mm, chart.printer.nz);
  return 0;
}

}  // namespace unscatter
