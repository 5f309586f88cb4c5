#pragma once
// `unscatter preview` and `unscatter predict`: both rebuild the direct-mode job of a model (or
// of a job folder written by `print`) and run the core's predictor through it, `preview` to
// render a PNG (core/predict/preview.h), `predict` to predict every surface sample and write
// the report of driver/prediction_report.h. The host (driver/main.cpp) adds the subcommands
// with add_preview_command() and add_predict_command() and calls the run function of the one
// that was parsed.
#include <string>

#include "core/predict/preview.h"
#include "core/predict/surface_prediction.h"
#include "core/scene/scene.h"

namespace CLI {
class App;
}  // namespace CLI

namespace unscatter {

/// What `preview` and `predict` share: the model (or a job folder) and how it is placed.
struct ModelJobArgs {
  std::string input;    ///< a model file or a job folder
  std::string profile;  ///< empty: the job's profile, else j750
  std::string units;
  double size_mm = 0.0;
  std::string up = "y";
  bool allow_open = false;
  double sheet_mm = kDefaultSheetMm;
  ModelLimits limits;
  int threads = 0;
  bool quiet = false;
};

/// The options of `unscatter preview`.
struct PreviewArgs {
  ModelJobArgs job;
  std::string out;
  PreviewOptions render;
};

/// The options of `unscatter predict`.
struct PredictArgs {
  ModelJobArgs job;
  std::string out;
  SurfacePredictionOptions predict;
  /// --walk: "fast" (the engine), "baseline" (big steps without the fast walk's speed-ups) or
  /// "plain" (every collision walked, the reference); sets predict's shell_tracing, fast_walk.
  std::string walk = "fast";
  bool force = false;
};

/// Adds the `preview` subcommand to `app`, bound to `args`; returns it (check parsed()).
CLI::App* add_preview_command(CLI::App& app, PreviewArgs& args);

/// Adds the `predict` subcommand to `app`, bound to `args`; returns it (check parsed()).
CLI::App* add_predict_command(CLI::App& app, PredictArgs& args);

/// Renders the model job to an sRGB PNG; returns the exit status 0. Throws InputError for bad
/// input, CancelledError on Ctrl-C.
int run_preview(const PreviewArgs& args);

/// Predicts every surface sample of the model job and writes the report folder; returns the
/// exit status 0. Throws OutputError when --out exists without --force, InputError for bad
/// input, CancelledError on Ctrl-C.
int run_predict(const PredictArgs& args);

}  // namespace unscatter
