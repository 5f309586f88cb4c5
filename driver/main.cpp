// The `unscatter` command line: print jobs, profiles, calibration. Each subcommand lives in its
// driver/*_command.h; this file only registers them and runs the one that was parsed.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <string>

#include "core/common/error.h"
#include "driver/calibrate_command.h"
#include "driver/calibration_chart_command.h"
#include "driver/chart_command.h"
#include "driver/command_common.h"
#include "driver/demo_model_command.h"
#include "driver/evaluate_command.h"
#include "driver/pair_gamut_command.h"
#include "driver/predict_command.h"
#include "driver/print_command.h"
#include "driver/profiles_command.h"
#include "driver/scale_out.h"
#include "driver/slab_command.h"
#include "driver/volume_study_command.h"

namespace {

// " (rank 3)" for errors of the ranks other than 0, whose output is otherwise silenced.
std::string rank_label(const unscatter::ScaleOut& scale_out) {
  return scale_out.rank() == 0 ? "" : " (rank " + std::to_string(scale_out.rank()) + ")";
}

int run_command(int argc, char** argv, const unscatter::ScaleOut& scale_out) {
  using namespace unscatter;
  CLI::App app{"unscatter: scattering-compensating print driver for full-colour PolyJet printers"};
  app.set_version_flag("--version", std::string("unscatter ") + UNSCATTER_VERSION);
  app.require_subcommand(1);

  // In the order `unscatter --help` lists them.
  PrintArgs print_args;
  CLI::App* print = add_print_command(app, print_args);
  HostOptions drivers_args;
  CLI::App* drivers = add_drivers_command(app, drivers_args);
  HostOptions formats_args;
  CLI::App* formats = add_formats_command(app, formats_args);
  ProfilesArgs profiles_args;
  CLI::App* profiles = add_profiles_command(app, profiles_args);
  CalibrateArgs calibrate_args;
  CLI::App* calibrate = add_calibrate_command(app, calibrate_args);
  SlabCommandArgs slab_args;
  CLI::App* slab = add_slab_command(app, slab_args);
  PreviewArgs preview_args;
  CLI::App* preview = add_preview_command(app, preview_args);
  PredictArgs predict_args;
  CLI::App* predict = add_predict_command(app, predict_args);
  DemoModelArgs demo_args;
  CLI::App* demo = add_demo_model_command(app, demo_args);
  CalibrationChartArgs calibration_chart_args;
  CLI::App* calibration_chart = add_calibration_chart_command(app, calibration_chart_args);
  ChartArgs chart_args;
  CLI::App* chart = add_chart_command(app, chart_args);
  EvaluateArgs evaluate_args;
  CLI::App* evaluate = add_evaluate_command(app, evaluate_args);
  VolumeStudyArgs volume_study_args;
  CLI::App* volume_study = add_volume_study_command(app, volume_study_args);
  PairGamutArgs pair_gamut_args;
  CLI::App* pair_gamut = add_pair_gamut_command(app, pair_gamut_args);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version arrive as parse "errors" that succeed; anything else is bad usage,
    // reported and counted as every other bad input is (exit status 1).
    if (e.get_exit_code() == 0) return app.exit(e);
    // CLI11 reports a misspelt command as a missing one.
    std::string message = e.what();
    if (app.get_subcommands().empty() && argc > 1 && argv[1][0] != '-')
      message = std::string("no command '") + argv[1] + "'";
    std::fprintf(scale_out.error_stream(),
                 "unscatter%s: error: %s\nRun with --help for more information.\n",
                 rank_label(scale_out).c_str(), message.c_str());
    return 1;
  }
  try {
    // Only predictions are shared between ranks; commands without them run as one process.
    if (scale_out.size() > 1 && !print->parsed() && !predict->parsed())
      throw Error("under mpirun only `predict` and `print` share their work; run `unscatter " +
                  std::string(app.get_subcommands().front()->get_name()) + "` as one process");
    if (print->parsed()) return run_print(print_args, join_command_line(argc, argv));
    if (drivers->parsed()) return run_drivers(drivers_args);
    if (formats->parsed()) return run_formats(formats_args);
    if (profiles->parsed()) return run_profiles(profiles_args, *profiles);
    if (calibrate->parsed()) return run_calibrate(calibrate_args);
    if (slab->parsed()) return run_slab(slab_args);
    if (preview->parsed()) return run_preview(preview_args);
    if (predict->parsed()) return run_predict(predict_args);
    if (demo->parsed()) return run_demo_model(demo_args);
    if (chart->parsed()) return run_chart(chart_args);
    if (calibration_chart->parsed()) return run_calibration_chart(calibration_chart_args);
    if (evaluate->parsed()) return run_evaluate(evaluate_args);
    if (volume_study->parsed()) return run_volume_study_command(volume_study_args);
    if (pair_gamut->parsed()) return run_pair_gamut_command(pair_gamut_args);
  } catch (const CancelledError& e) {
    // Most messages say it themselves ("cancelled while predicting", "material fit cancelled").
    const std::string what = e.what();
    std::fprintf(scale_out.error_stream(), "unscatter%s: %s%s\n", rank_label(scale_out).c_str(),
                 what.find("cancel") != std::string::npos ? "" : "cancelled: ", what.c_str());
    return 130;
  } catch (const Error& e) {
    std::fprintf(scale_out.error_stream(), "unscatter%s: error: %s\n",
                 rank_label(scale_out).c_str(), e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(scale_out.error_stream(), "unscatter%s: internal error: %s\n",
                 rank_label(scale_out).c_str(), e.what());
    return 2;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace unscatter;
  ScaleOut scale_out;
  try {
    scale_out.join(&argc, &argv);
  } catch (const Error& e) {
    std::fprintf(stderr, "unscatter: error: %s\n", e.what());
    return 1;
  }
  const int status = run_command(argc, argv, scale_out);
  scale_out.leave(status);
  return status;
}
