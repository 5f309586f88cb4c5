#pragma once
// `unscatter chart slab|sphere --out FILE.glb [--extent-mm E] [--thickness-mm T]`: writes a
// test chart (see chart_model.h for the geometry, the layout and FILE.chart.json). The host
// (driver/main.cpp) adds the subcommand with add_chart_command() and, when it was parsed,
// calls run_chart().
#include <string>

namespace CLI {
class App;
}  // namespace CLI

namespace unscatter {

/// The options of `unscatter chart` as the command line gives them.
struct ChartArgs {
  std::string kind;       ///< "slab", "sphere", "two-sided" or "hollow"
  std::string out;        ///< FILE.glb; FILE.chart.json is written beside it
  double extent_mm = 20;  ///< --extent-mm: side of the central square kept, (0, 20]
  double thickness_mm =
      0;  ///< --thickness-mm: slab thickness or hollow wall; 0: the kind's default
};

/// Adds the `chart` subcommand to `app`, bound to `args`; returns it (check parsed()).
CLI::App* add_chart_command(CLI::App& app, ChartArgs& args);

/// Validates `args`, writes FILE.glb and FILE.chart.json and prints one line saying so on
/// stderr; returns the exit status 0. Throws InputError for bad arguments (unknown kind,
/// extent outside (0, 20], thickness not above 0, --out not ending in .glb), OutputError when
/// writing fails.
int run_chart(const ChartArgs& args);

}  // namespace unscatter
