#include "calibration/halftone_calibration.h"

#include <gtest/gtest.h>

#include <cstdio>

#include "core/color/color.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {

PrinterProfile j750() {
  return testing::shipped_profile("j750");
}

ReflectanceCurve j750_curve(const PrinterProfile& profile) {
  return ReflectanceCurve::from_table(profile.reflectance_curve);
}

// The acceptance of the halftone-aware model: the shipped j750's table promises, for each
// ColorChecker colour, a mixture and what it shows (the tonal model's material); halftoned and
// walked by the whole-print engine in the calibration's block (14 x 14 x 5 mm, 3 mm of
// sensors), the mixture must show that. Issue #13 asks for mean CIEDE2000 <= 0.7 and max <= 2
// over the 24 (the linear model the j750 had before: 1.99 and 5.49 here, BENCHMARKS.md; the
// halftone model on plain error diffusion: 0.66 and 2.27, white 9.5, whose 0.1 % yellow never
// started in a 14 mm slice). With threshold-modulated diffusion: 0.41 and 1.31 (dark skin), the
// calibration's own block and paths; BENCHMARKS.md has the figures on a smaller block.
TEST(HalftoneCalibration, ShippedTableKeepsItsPromiseOnTheColorChecker) {
  const PrinterProfile profile = j750();
  ASSERT_FALSE(profile.coverage.empty()) << "j750 should be calibrated --tonal-model halftone";
  const PatchPredictionOptions block;
  const PatchPredictor predictor(profile, block);
  std::vector<std::string> names;
  const std::vector<glm::dvec3> targets = colorchecker_targets(&names);
  const std::vector<HalftonePatch> patches =
      check_tonal_model(profile, j750_curve(profile), predictor, targets, names);
  ASSERT_EQ(patches.size(), 24u);
  for (const HalftonePatch& p : patches)
    std::printf("[ info ] %-28s voxels %.4f %.4f %.4f  promised %.4f %.4f %.4f  dE00 %.2f\n",
                p.name.c_str(), p.voxels.x, p.voxels.y, p.voxels.z, p.homogeneous.x,
                p.homogeneous.y, p.homogeneous.z, p.delta_e00);
  const DeltaESummary s = summarize_delta_e(patches);
  std::printf("[ info ] mean %.3f, max %.3f (%s)\n", s.mean, s.max, s.worst.c_str());
  EXPECT_LE(s.mean, 0.7);
  EXPECT_LE(s.max, 2.0) << s.worst;
}

// A reduced fit: two knots per ink on a small block. Where an ink absorbs strongly, its
// sparse voxels shield themselves, so the effective fraction falls below the fraction (black
// in every channel, yellow in blue), most in blue where a voxel is optically largest; where an
// ink hardly differs from white it stays near the fraction. The curves never fall, and the
// homogeneous block walked last matches the voxels.
TEST(HalftoneCalibration, ReducedFitFindsSelfShielding) {
  const PrinterProfile profile = j750();
  HalftoneFitOptions options;
  options.block.width_mm = 8.0;
  options.block.thickness_mm = 3.0;
  options.block.sensor_mm = 1.5;
  options.block.spp = 32;
  options.knots = {1.0 / 16, 0.25};
  options.pairs = {};
  const HalftoneFit fit = fit_halftone_coverage(profile, j750_curve(profile), options);
  ASSERT_EQ(fit.patches.size(), 8u);
  ASSERT_EQ(fit.coverage.knots, options.knots);
  for (int i = 0; i < 4; ++i) {
    const auto& e = fit.coverage.effective[size_t(i)];
    ASSERT_EQ(e.size(), 2u);
    for (int c = 0; c < 3; ++c) {
      EXPECT_GE(e[1][c], e[0][c]) << "ink " << i << " channel " << c;
      EXPECT_GE(e[0][c], 0.0);
      EXPECT_LE(e[1][c], 1.0);
    }
  }
  const auto& black = fit.coverage.effective[3];
  const auto& yellow = fit.coverage.effective[2];
  std::printf("[ info ] black e(1/16) %.4f %.4f %.4f, yellow e(1/16) %.4f %.4f %.4f\n", black[0].x,
              black[0].y, black[0].z, yellow[0].x, yellow[0].y, yellow[0].z);
  for (int c = 0; c < 3; ++c) EXPECT_LT(black[0][c], 0.0625 * 0.97) << c;
  EXPECT_LT(black[0].z, black[0].x);
  EXPECT_LT(yellow[0].z, 0.0625 * 0.8);
  // Cyan in blue: albedo 0.974 against white's 0.9998, little to shield.
  EXPECT_GT(fit.coverage.effective[0][0].z, 0.0625 * 0.8);
  // Two secant steps at 32 paths on the small block: within 1 CIEDE2000 (the full-size fit:
  // mean 0.18).
  for (const HalftonePatch& p : fit.patches) EXPECT_LT(p.delta_e00, 1.0) << p.name;
}

}  // namespace
}  // namespace unscatter
