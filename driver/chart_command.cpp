#include "driver/chart_command.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "driver/chart_model.h"

namespace unscatter {

CLI::App* add_chart_command(CLI::App& app, ChartArgs& args) {
  CLI::App* chart = app.add_subcommand(
      "chart",
      "Write a test chart (line pairs, edges, ColorChecker) as FILE.glb plus FILE.chart.json "
      "describing where each feature is");
  chart
      ->add_option("kind", args.kind,
                   "slab (a box, the chart on top), sphere (20 mm), two-sided (a slab with "
                   "another image on its bottom face) or hollow (an open 30 mm box with thin "
                   "walls, the chart outside, another image inside)")
      ->required();
  chart->add_option("--out", args.out, "The .glb to write (FILE.chart.json goes beside it)")
      ->required();
  chart
      ->add_option("--extent-mm", args.extent_mm,
                   "Keep the central E x E mm of the 20 mm chart (cropped, never scaled; the "
                   "slab becomes E x E, the sphere stays 20 mm)")
      ->capture_default_str();
  chart
      ->add_option("--thickness-mm", args.thickness_mm,
                   "Slab thickness, or the hollow chart's walls (0: 5 mm slabs, 1 mm walls)")
      ->capture_default_str();
  return chart;
}

int run_chart(const ChartArgs& args) {
  // Everything is checked before anything is written.
  const double thickness = args.thickness_mm != 0.0 ? args.thickness_mm
                           : args.kind == "hollow"  ? kChartHollowWallMm
                                                    : 5.0;
  const ChartSpec spec = chart_spec(args.kind, args.extent_mm, thickness);
  const std::filesystem::path glb = args.out;
  const std::filesystem::path json = chart_json_path(glb);
  const ChartModel model = build_chart(spec);
  write_chart(model, glb);
  std::ostringstream what;
  if (spec.kind == ChartKind::Hollow)
    what << "hollow " << kChartHollowSideMm << " mm, walls " << spec.thickness_mm << " mm";
  else if (spec.kind != ChartKind::Sphere)
    what << chart_kind_name(spec.kind) << " " << spec.extent_mm << " x " << spec.extent_mm << " x "
         << spec.thickness_mm << " mm";
  else
    what << "sphere " << kChartSphereDiameterMm << " mm, chart extent " << spec.extent_mm << " mm";
  what << ", " << model.mesh.indices.size() / 3 << " triangles, " << model.features.size()
       << " features";
  std::fprintf(stderr, "wrote %s and %s (%s)\n", glb.string().c_str(), json.string().c_str(),
               what.str().c_str());
  return 0;
}

}  // namespace unscatter
