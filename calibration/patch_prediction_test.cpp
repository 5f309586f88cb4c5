#include "calibration/patch_prediction.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstdio>

#include "core/common/error.h"
#include "core/halftone/cmykw_mixture.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {

// A small block: the properties below hold at any size.
PatchPredictionOptions small_block(std::uint64_t spp = 16) {
  PatchPredictionOptions options;
  options.width_mm = 8.0;
  options.thickness_mm = 3.0;
  options.sensor_mm = 1.5;
  options.spp = spp;
  options.seed = 5;
  return options;
}

glm::dvec3 white_sigma_t(const PrinterProfile& profile) {
  return profile.material(MaterialRole::White).sigma_t;
}

// A patch of one material is no halftone: its voxels are the homogeneous block of that
// material, label for label, and the same random numbers must give the same bytes.
TEST(PatchPrediction, OneMaterialIsItsHomogeneousBlock) {
  const PrinterProfile profile = testing::shipped_profile("j750");
  const PatchPredictor predictor(profile, small_block());
  ASSERT_GT(predictor.sensor_samples(), 100u);
  for (MaterialRole role : {MaterialRole::White, MaterialRole::Cyan}) {
    Cmykw pure{};
    pure[size_t(role)] = 1.0f;
    const Material& m = profile.material(role);
    const PatchPrediction voxels = predictor.predict(pure, 3);
    const PatchPrediction homogeneous = predictor.predict_homogeneous(m.sigma_t, m.albedo, 3);
    for (int c = 0; c < 3; ++c)
      EXPECT_EQ(voxels.linear_rgb[c], homogeneous.linear_rgb[c]) << role_name(role) << " " << c;
  }
}

TEST(PatchPrediction, SameBytesWithOneAndTwoThreads) {
  const PrinterProfile profile = testing::shipped_profile("j750");
  const Cmykw mixture{0.1f, 0.05f, 0.0f, 0.05f, 0.8f};
  PatchPrediction one, two;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = PatchPredictor(profile, small_block()).predict(mixture, 7);
  }
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    two = PatchPredictor(profile, small_block()).predict(mixture, 7);
  }
  for (int c = 0; c < 3; ++c) EXPECT_EQ(one.linear_rgb[c], two.linear_rgb[c]);
}

// Self-shielding, the effect the halftone-aware model exists for: black at 1/16 in white
// is a voxel in 16 that absorbs nearly all light entering it (sigma_a 15.6/mm in blue, a
// voxel 0.027-0.085 mm across), so light that misses it keeps walking: the halftoned patch is
// brighter than the homogeneous mixture of the same fractions (the linear model), most in
// blue, where voxels are optically largest. The margin of 0.01 is 5 standard errors (0.002
// here) and far below the 0.057 the full-size block shows. The shipped profile's halftone
// coverage, fitted on the full-size block, must take most of it away here too.
TEST(PatchPrediction, SparseAbsorbingVoxelsShieldThemselves) {
  const PrinterProfile profile = testing::shipped_profile("j750");
  const ReflectanceCurve curve = ReflectanceCurve::from_table(profile.reflectance_curve);
  PrinterProfile linear_profile = profile;
  linear_profile.coverage = HalftoneCoverage{};
  const CmykwMixture linear(linear_profile, curve);
  const CmykwMixture corrected(profile, curve);
  PatchPredictionOptions options = small_block(128);
  // Lined, so the small block's sides and bottom do not feed the sensors light that never met
  // the patch's top millimetres.
  options.liner_mm = 1.0;
  const PatchPredictor predictor(profile, options);
  const Cmykw mixture{0.0f, 0.0f, 0.0f, 0.0625f, 0.9375f};
  const PatchPrediction voxels = predictor.predict(mixture, 11);
  const PatchPrediction homogeneous = predictor.predict_homogeneous(
      white_sigma_t(profile), linear.albedo({0, 0, 0, 0.0625, 0.9375}), 11);
  const PatchPrediction model = predictor.predict_homogeneous(
      white_sigma_t(profile), corrected.albedo({0, 0, 0, 0.0625, 0.9375}), 11);
  const glm::dvec3 shielding = voxels.linear_rgb - homogeneous.linear_rgb;
  const glm::dvec3 left = voxels.linear_rgb - model.linear_rgb;
  EXPECT_LT(voxels.stderr_of_mean.z, 0.0025);
  std::printf("[ info ] shielding %.4f %.4f %.4f (se %.4f), left by the coverage %.4f %.4f %.4f\n",
              shielding.x, shielding.y, shielding.z, voxels.stderr_of_mean.z, left.x, left.y,
              left.z);
  EXPECT_GT(shielding.z, 0.01);
  EXPECT_GT(shielding.z, shielding.x);
  EXPECT_LT(std::abs(left.z), 0.3 * shielding.z);
}

TEST(PatchPrediction, RefusesASensorSquareWiderThanTheBlock) {
  const PrinterProfile profile = testing::shipped_profile("j750");
  PatchPredictionOptions options = small_block();
  options.sensor_mm = 9.0;
  EXPECT_THROW(PatchPredictor predictor(profile, options), Error);
  options = small_block();
  options.liner_mm = 3.5;
  EXPECT_THROW(PatchPredictor predictor(profile, options), Error);
}

}  // namespace
}  // namespace unscatter
