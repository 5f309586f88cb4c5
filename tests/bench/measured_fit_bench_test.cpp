// Benchmark (disabled in the suite): the round trip of `calibrate --measured` at full size. A
// synthetic printer (the shipped j750 with each material's sigma_t and the smaller of albedo and
// 1 - albedo changed per channel by 5-20 %) prints the whole calibration chart, is "measured"
// through the engine with an error of dE00 0.3 per patch, and the materials are fitted back.
// Run as
//   UNSCATTER_BENCH_SPP=64 UNSCATTER_BENCH_TRUTH_SPP=256 UNSCATTER_BENCH_SEED=11
//     build/tests/measured_fit_bench_test --gtest_also_run_disabled_tests
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <iostream>

#include "calibration/material_fit.h"
#include "core/color/color.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {

std::uint64_t env_or(const char* name, std::uint64_t fallback) {
  const char* v = std::getenv(name);
  return v ? std::strtoull(v, nullptr, 10) : fallback;
}

TEST(MeasuredFitBench, DISABLED_SyntheticPrinterRoundTrip) {
  const PrinterProfile profile = testing::shipped_profile("j750");
  const CalibrationChart chart = make_calibration_chart(profile);
  const std::uint64_t seed = env_or("UNSCATTER_BENCH_SEED", 11);
  const PrinterProfile printer = synthetic_printer(profile, 0.05, 0.20, seed);
  const std::vector<glm::dvec3> truth = predict_chart_patches(
      profile, chart.patches,
      chart_patch_block(chart.options, env_or("UNSCATTER_BENCH_TRUTH_SPP", 256), seed + 100),
      &printer);
  const std::vector<MeasuredPatch> measured =
      measure_with_noise(chart.patches, truth, 0.3, seed + 200);
  MaterialFitOptions options;
  options.block = chart_patch_block(chart.options, env_or("UNSCATTER_BENCH_SPP", 64), seed);
  options.sweeps = int(env_or("UNSCATTER_BENCH_SWEEPS", std::uint64_t(options.sweeps)));
  const MaterialFit fit = fit_materials(
      profile, match_chart_measurements(chart.patches, measured, "synthetic", "chart"), options,
      null_interrupter(), &std::cerr);
  std::printf("material   ch  sigma_t err (start, sd)        albedo-side err (start, sd)\n");
  for (MaterialRole role : {MaterialRole::White, MaterialRole::Black, MaterialRole::Cyan,
                            MaterialRole::Magenta, MaterialRole::Yellow}) {
    const Material& t = printer.material(role);
    const Material& f = fit.materials[size_t(profile.material_index(role))];
    const MaterialUncertainty& u = fit.uncertainty[size_t(role)];
    for (int c = 0; c < 3; ++c) {
      const MaterialParameterError e = material_parameter_error(f, t, c);
      const MaterialParameterError e0 = material_parameter_error(profile.material(role), t, c);
      std::printf("%-9s  %c   %6.3f (%5.3f, %6.3f)        %6.3f (%5.3f, %6.3f)\n", role_name(role),
                  "RGB"[c], e.sigma_t, e0.sigma_t, u.sigma_t[c], e.albedo, e0.albedo, u.albedo[c]);
    }
  }
  double before = 0, after = 0, truth_de = 0, worst = 0;
  for (size_t p = 0; p < fit.patches.size(); ++p) {
    const MaterialFitPatch& r = fit.patches[p];
    before += r.de00_before, after += r.de00_after, worst = std::max(worst, r.de00_after);
    truth_de += ciede2000(linear_rgb_to_lab(r.after), linear_rgb_to_lab(truth[p]));
  }
  const double n = double(fit.patches.size());
  std::printf(
      "%zu patches: dE00 against measured: before %.3f, after %.3f (max %.3f); after against "
      "the noiseless truth %.3f; fit %.0f s\n",
      fit.patches.size(), before / n, after / n, worst, truth_de / n, fit.seconds);
}

}  // namespace
}  // namespace unscatter
