#include "driver/demo_model_command.h"

#include <CLI/CLI.hpp>
#include <cstdio>

#include "driver/demo_model.h"

namespace unscatter {

CLI::App* add_demo_model_command(CLI::App& app, DemoModelArgs& args) {
  CLI::App* demo = app.add_subcommand(
      "demo-model", "Write the built-in demo model (20 mm textured cube, OBJ, mm, z up)");
  demo->add_option("--out", args.out, "Folder to write demo.obj, demo.mtl, demo_texture.png")
      ->required();
  return demo;
}

int run_demo_model(const DemoModelArgs& args) {
  std::printf("%s\n", write_demo_model(args.out).string().c_str());
  return 0;
}

}  // namespace unscatter
