#include "driver/evaluate_command.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/common/error.h"
#include "formats/json_text.h"

namespace unscatter {

namespace fs = std::filesystem;

CLI::App* add_evaluate_command(CLI::App& app, EvaluateArgs& args) {
  CLI::App* evaluate =
      app.add_subcommand("evaluate",
                         "Quality figures of a finished job: CIEDE2000 against the mapped targets, "
                         "the direct mode's, and the chart's line-pair contrast");
  evaluate->add_option("job", args.job, "Job folder written by `unscatter print`")->required();
  evaluate->add_flag("--json", args.json, "Print the report as JSON");
  return evaluate;
}

int run_evaluate(const EvaluateArgs& args) {
  const fs::path dir = args.job;
  if (!fs::is_regular_file(dir / "job.json"))
    throw InputError(dir.string() + ": not a finished job folder (no job.json)");
  const fs::path path = dir / "report.json";
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw InputError(dir.string() +
                     ": the job has no quality report (compensate and planar jobs always "
                     "write one; print a direct job with --report)");
  nlohmann::json report;
  try {
    report = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path.string() + ": not valid JSON (" + std::string(e.what()) + ")");
  }
  if (args.json) {
    std::printf("%s\n", json_text(report, 2).c_str());
    return 0;
  }
  auto number = [&](const char* key) {
    return report.contains(key) && report[key].is_number() ? report[key].get<double>() : -1.0;
  };
  std::printf("%s (%s, %s): %zu surface samples, report at %d paths\n",
              report.value("model", "?").c_str(), report.value("mode", "?").c_str(),
              report.value("profile", "?").c_str(), report.value("surface_samples", size_t(0)),
              int(number("report_spp")));
  std::printf("  CIEDE2000 against the mapped targets: mean %.2f, 95%% %.2f\n",
              number("mean_de2000"), number("p95_de2000"));
  std::printf("  direct mode:                         mean %.2f, 95%% %.2f\n",
              number("direct_mean_de2000"), number("direct_p95_de2000"));
  if (number("direct_mean_de2000") > 0.0)
    std::printf("  ratio of the means: %.3f\n",
                number("mean_de2000") / number("direct_mean_de2000"));
  if (number("contrast_0p5mm") >= 0.0)
    std::printf("  Michelson contrast of the 0.5 mm line pairs: %.3f (direct %.3f, ratio %.2f)\n",
                number("contrast_0p5mm"), number("direct_contrast_0p5mm"),
                number("direct_contrast_0p5mm") > 0.0
                    ? number("contrast_0p5mm") / number("direct_contrast_0p5mm")
                    : 0.0);
  if (number("absorbing_share_0p5mm") >= 0.0)
    std::printf("  absorbing voxels within 0.5 mm of the surface: %.3f (direct %.3f)\n",
                number("absorbing_share_0p5mm"), number("direct_absorbing_share_0p5mm"));
  if (number("thin_samples") > 0.0) {
    std::printf(
        "  thin parts: %d surface samples, %d voxels with further correspondences, %d "
        "targets moved by the content-aware mapping\n",
        int(number("thin_samples")), int(number("multi_connected_voxels")),
        int(number("content_aware_moved")));
    for (const char* face : {"front", "back"}) {
      const std::string f(face);
      if (number(("mean_de2000_" + f + "_original").c_str()) < 0.0) continue;
      std::printf(
          "  %s face: imprint of the other side %.3f (direct %.3f), CIEDE2000 against "
          "the original %.2f (direct %.2f)\n",
          face, number(("imprint_" + f).c_str()), number(("direct_imprint_" + f).c_str()),
          number(("mean_de2000_" + f + "_original").c_str()),
          number(("direct_mean_de2000_" + f + "_original").c_str()));
    }
  }
  std::printf("  iterations %d, %.1f s; page: %s\n", int(number("iterations")), number("seconds"),
              (dir / "report.html").c_str());
  return 0;
}

}  // namespace unscatter
