#pragma once
// `unscatter evaluate DIR [--json]`: the quality figures of a finished job folder (its
// report.json: the prediction of the printed solution and of the direct mode against the mapped
// targets, the chart measurements when the model was a test chart).
#include <string>

namespace CLI {
class App;
}

namespace unscatter {

/// What `evaluate` was asked.
struct EvaluateArgs {
  std::string job;
  bool json = false;
};

/// Declares the subcommand on `app`.
CLI::App* add_evaluate_command(CLI::App& app, EvaluateArgs& args);

/// Prints the figures (a table, or the report's JSON with --json); InputError for a folder that
/// is not a finished job or has no report.
int run_evaluate(const EvaluateArgs& args);

}  // namespace unscatter
