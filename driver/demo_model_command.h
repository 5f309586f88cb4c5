#pragma once
// `unscatter demo-model --out DIR`: writes the built-in demo model (driver/demo_model.h). The
// host (driver/main.cpp) adds the subcommand with add_demo_model_command() and, when it was
// parsed, calls run_demo_model().
#include <string>

namespace CLI {
class App;
}  // namespace CLI

namespace unscatter {

/// The options of `unscatter demo-model`.
struct DemoModelArgs {
  std::string out;  ///< --out: the folder to write into
};

/// Adds the `demo-model` subcommand to `app`, bound to `args`; returns it (check parsed()).
CLI::App* add_demo_model_command(CLI::App& app, DemoModelArgs& args);

/// Writes the model and prints the path of its demo.obj on stdout; returns the exit status 0.
int run_demo_model(const DemoModelArgs& args);

}  // namespace unscatter
