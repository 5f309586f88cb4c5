#include "calibration/material_fit.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <sstream>
#include <string>

#include "core/color/color.h"
#include "core/common/error.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {

// The chart's pure-material patches and a few mixtures, on blocks small enough for CI.
std::vector<CalibrationPatch> reduced_chart(const PrinterProfile& profile) {
  std::vector<CalibrationPatch> keep;
  for (const CalibrationPatch& p : make_calibration_chart(profile).patches) {
    const bool mixture_kept = p.name == "cyan 25%" || p.name.rfind("colorchecker 02", 0) == 0;
    const bool layer_kept =
        p.layer && (p.layer_mm < 0.1 || p.layer_mm == 0.25 || p.layer_mm == 1.0);
    const bool pure = !p.layer && (p.name == "white" || p.name.find("100%") != std::string::npos);
    if (mixture_kept || layer_kept || pure) keep.push_back(p);
  }
  return keep;
}

// The round trip of calibrate --measured, reduced (27 of the chart's pure patches and 2
// mixtures, 6 x 3 mm blocks, 16 paths): a synthetic printer 5-20 % off j750 in every fitted
// parameter prints and measures the chart with an error of dE00 0.3 per patch; the fit must
// bring the chart's appearance back (mean dE00 against the measurement 3.0 -> 0.5 here, where
// the noise alone is 0.3) and every parameter the chart determines to better than 1.5 %
// within 3 % plus two of its standard deviations. What the chart cannot see at this noise
// (white's absorption, an ink's scattering in the channel it absorbs) the prior keeps within
// the synthetic printer's reach of the base. The full-size figures are the bench's
// (tests/bench/measured_fit_bench_test.cpp, BENCHMARKS.md).
TEST(MaterialFit, SyntheticPrinterRoundTripReduced) {
  const PrinterProfile profile = testing::shipped_profile("j750");
  const std::vector<CalibrationPatch> chart = reduced_chart(profile);
  const PrinterProfile printer = synthetic_printer(profile, 0.05, 0.20, 11);
  CalibrationChartOptions small;
  small.patch_mm = 6.0;
  small.height_mm = 3.0;
  const std::vector<glm::dvec3> truth =
      predict_chart_patches(profile, chart, chart_patch_block(small, 32, 101), &printer);
  const std::vector<MeasuredPatch> measured = measure_with_noise(chart, truth, 0.3, 5);
  for (size_t p = 0; p < chart.size(); ++p)
    EXPECT_NEAR(ciede2000(linear_rgb_to_lab_d50(truth[p]), measured[p].lab_d50), 0.3, 1e-6);
  const auto matched = match_chart_measurements(chart, measured, "synthetic", "reduced chart");
  MaterialFitOptions options;
  options.block = chart_patch_block(small, 16, 7);
  const MaterialFit fit = fit_materials(profile, matched, options);
  int determined = 0;
  for (MaterialRole role : {MaterialRole::White, MaterialRole::Black, MaterialRole::Cyan,
                            MaterialRole::Magenta, MaterialRole::Yellow}) {
    const Material& truth_m = printer.material(role);
    const Material& fitted = fit.materials[size_t(profile.material_index(role))];
    const MaterialUncertainty& u = fit.uncertainty[size_t(role)];
    for (int c = 0; c < 3; ++c) {
      const MaterialParameterError e = material_parameter_error(fitted, truth_m, c);
      const std::string where = std::string(role_name(role)) + " channel " + std::to_string(c);
      std::printf("%-8s %c  sigma_t off %.3f (sd %.3f)  albedo side off %.3f (sd %.3f)\n",
                  role_name(role), "RGB"[c], e.sigma_t, u.sigma_t[c], e.albedo, u.albedo[c]);
      if (u.sigma_t[c] < 0.015) {
        ++determined;
        EXPECT_LT(e.sigma_t, 0.03 + 2.0 * u.sigma_t[c]) << where << " sigma_t";
      }
      if (u.albedo[c] < 0.015) {
        ++determined;
        EXPECT_LT(e.albedo, 0.03 + 2.0 * u.albedo[c]) << where << " albedo";
      }
      EXPECT_LT(e.sigma_t, 0.35) << where;
      EXPECT_LT(e.albedo, 0.35) << where;
    }
  }
  EXPECT_GE(determined, 8);
  const MaterialFitSummary summary = summarize_material_fit(fit);
  EXPECT_GT(summary.mean_before, 2.0);
  EXPECT_LT(summary.mean_after, 0.6);
}

// The fit keeps the voxels and changes only materials: with the base's own materials as the
// "measurement", nothing moves beyond noise and the residual is the walk's noise.
TEST(MaterialFit, WalkWithOtherMaterialsKeepsTheVoxels) {
  const PrinterProfile profile = testing::shipped_profile("j750");
  CalibrationChartOptions small;
  small.patch_mm = 6.0;
  small.height_mm = 2.0;
  const PatchPredictor predictor(profile, chart_patch_block(small, 8, 3));
  const MaterialGrid voxels = predictor.print_layer(MaterialRole::Cyan, 0.25, MaterialRole::Black);
  const uint8_t cyan = uint8_t(profile.material_index(MaterialRole::Cyan));
  const uint8_t black = uint8_t(profile.material_index(MaterialRole::Black));
  // Per column: 0.25 mm of cyan (9 printer layers) over black, the coat above.
  const PrinterGrid& g = voxels.printer();
  int columns = 0;
  for (int j = 0; j < g.ny; j += 7)
    for (int i = 0; i < g.nx; i += 7) {
      int cyan_layers = 0, top_cyan = -1, top_black = -1;
      for (int k = 0; k < g.nz; ++k) {
        const uint8_t l = voxels.label(i, j, k);
        if (l == cyan) ++cyan_layers, top_cyan = k;
        if (l == black) top_black = k;
      }
      if (top_cyan < 0) continue;
      ++columns;
      EXPECT_EQ(cyan_layers, 9);
      EXPECT_EQ(top_black, top_cyan - 9);
    }
  EXPECT_GT(columns, 100);
  // The same voxels walked with other materials: same labels, other light; same materials
  // again: the same bytes.
  const PrinterProfile other = synthetic_printer(profile, 0.1, 0.2, 1);
  const PatchPrediction a = predictor.walk(voxels, 5);
  const PatchPrediction b = predictor.walk(voxels, 5, &other);
  const PatchPrediction c = predictor.walk(voxels, 5, &profile);
  for (int ch = 0; ch < 3; ++ch) {
    EXPECT_EQ(a.linear_rgb[ch], c.linear_rgb[ch]);
    EXPECT_NE(a.linear_rgb[ch], b.linear_rgb[ch]);
  }
}

// A fit stopped after any material step and resumed from its state (through the JSON of the
// checkpoint) ends with the same materials, to the bit, as the fit never stopped: one patch per
// material and a layer of cyan, 6 x 2 mm blocks, 4 paths, 2 sweeps.
TEST(MaterialFit, ResumedFitEndsAsTheFitNeverStopped) {
  const PrinterProfile profile = testing::shipped_profile("j750");
  std::vector<CalibrationPatch> chart;
  for (const CalibrationPatch& p : make_calibration_chart(profile).patches)
    if ((!p.layer && (p.name == "white" || p.name.find("100%") != std::string::npos)) ||
        (p.layer && p.layer_material == MaterialRole::Cyan && p.layer_mm == 0.25))
      chart.push_back(p);
  ASSERT_EQ(chart.size(), 7u);
  CalibrationChartOptions small;
  small.patch_mm = 6.0;
  small.height_mm = 2.0;
  const PrinterProfile printer = synthetic_printer(profile, 0.05, 0.20, 3);
  const std::vector<glm::dvec3> truth =
      predict_chart_patches(profile, chart, chart_patch_block(small, 8, 101), &printer);
  const auto measured = match_chart_measurements(chart, measure_with_noise(chart, truth, 0.3, 5),
                                                 "synthetic", "small chart");
  MaterialFitOptions options;
  options.block = chart_patch_block(small, 4, 7);
  options.sweeps = 2;
  std::vector<std::string> states;
  options.on_step = [&](const MaterialFitState& s) {
    states.push_back(material_fit_state_json(s).dump());
  };
  const MaterialFit whole = fit_materials(profile, measured, options);
  ASSERT_EQ(states.size(), 10u);  // 5 materials x 2 sweeps
  options.on_step = nullptr;
  for (size_t stop : {size_t(1), size_t(4), size_t(5), size_t(9)}) {
    options.resume = material_fit_state_from_json(nlohmann::json::parse(states[stop]), "test");
    EXPECT_EQ(options.resume->sweeps_done, int(stop / 5));
    EXPECT_EQ(options.resume->steps_done, int(stop % 5) + 1);
    const MaterialFit resumed = fit_materials(profile, measured, options);
    ASSERT_EQ(resumed.materials.size(), whole.materials.size());
    for (size_t m = 0; m < whole.materials.size(); ++m)
      for (int c = 0; c < 3; ++c) {
        EXPECT_EQ(resumed.materials[m].sigma_t[c], whole.materials[m].sigma_t[c])
            << "stopped after step " << stop + 1 << ", " << whole.materials[m].name;
        EXPECT_EQ(resumed.materials[m].albedo[c], whole.materials[m].albedo[c])
            << "stopped after step " << stop + 1 << ", " << whole.materials[m].name;
      }
    EXPECT_EQ(resumed.mean_de00, whole.mean_de00) << "stopped after step " << stop + 1;
    for (size_t m = 0; m < whole.uncertainty.size(); ++m) {
      EXPECT_EQ(resumed.uncertainty[m].sigma_t, whole.uncertainty[m].sigma_t) << "material " << m;
      EXPECT_EQ(resumed.uncertainty[m].albedo, whole.uncertainty[m].albedo) << "material " << m;
    }
    for (size_t p = 0; p < whole.patches.size(); ++p)
      EXPECT_EQ(resumed.patches[p].after, whole.patches[p].after) << "patch " << p;
  }
  // A state of another fit is refused, naming what does not fit.
  MaterialFitState wrong = *options.resume;
  wrong.current.pop_back();
  options.resume = wrong;
  try {
    fit_materials(profile, measured, options);
    ADD_FAILURE() << "a state of 6 patches was resumed on 7";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not one of this fit's"), std::string::npos) << e.what();
  }
  EXPECT_THROW(material_fit_state_from_json(nlohmann::json::parse(R"({"sweeps_done": 1})"), "x"),
               InputError);
}

TEST(MaterialFit, SyntheticPrinterChangesEveryFittedParameterWithinItsRange) {
  const PrinterProfile profile = testing::shipped_profile("j750");
  const PrinterProfile printer = synthetic_printer(profile, 0.05, 0.20, 2);
  for (MaterialRole role : {MaterialRole::White, MaterialRole::Black, MaterialRole::Cyan,
                            MaterialRole::Magenta, MaterialRole::Yellow})
    for (int c = 0; c < 3; ++c) {
      const MaterialParameterError e =
          material_parameter_error(profile.material(role), printer.material(role), c);
      // |base / changed - 1| for a change by a factor 1 +- (0.05..0.2).
      EXPECT_GE(e.sigma_t, 0.05 / 1.2 - 1e-9);
      EXPECT_LE(e.sigma_t, 0.2 / 0.8 + 1e-9);
      EXPECT_GE(e.albedo, 0.05 / 1.2 - 1e-9);
      EXPECT_LE(e.albedo, 0.2 / 0.8 + 1e-9);
    }
  EXPECT_EQ(printer.material(MaterialRole::Clear).sigma_t,
            profile.material(MaterialRole::Clear).sigma_t);
}

TEST(ChartCsv, ReadsBackWhatTheChartWrites) {
  const PrinterProfile profile = testing::shipped_profile("j750");
  const CalibrationChart chart = make_calibration_chart(profile);
  testing::TempDir tmp;
  testing::write_file(tmp.path / "patches.csv", calibration_chart_csv(chart, profile));
  const std::vector<CalibrationPatch> back =
      read_calibration_chart_csv(tmp.path / "patches.csv", profile);
  ASSERT_EQ(back.size(), chart.patches.size());
  for (size_t i = 0; i < back.size(); ++i) {
    const CalibrationPatch &a = chart.patches[i], &b = back[i];
    EXPECT_EQ(a.id, b.id);
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.layer, b.layer);
    EXPECT_NEAR(a.x_mm, b.x_mm, 1e-3);
    if (a.layer) {
      EXPECT_EQ(a.layer_material, b.layer_material);
      EXPECT_EQ(a.base, b.base);
      EXPECT_NEAR(a.layer_mm, b.layer_mm, 1e-3);
    } else {
      for (size_t m = 0; m < a.mixture.size(); ++m) EXPECT_NEAR(a.mixture[m], b.mixture[m], 3e-6);
    }
  }
  testing::write_file(tmp.path / "bad.csv", "id,kind,name\n");
  try {
    read_calibration_chart_csv(tmp.path / "bad.csv", profile);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.csv:1: not a calibration chart's patch list"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace unscatter
