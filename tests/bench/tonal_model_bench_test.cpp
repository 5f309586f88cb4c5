// Benchmark (disabled in the suite): how far a profile's RGB -> CMYKW table is from what its
// mixtures show when halftoned and walked as printed, over the 24 ColorChecker colours, at
// the calibration's full size (a 14 x 14 x 5 mm block, the 3 mm centre as sensors). Run as
//   UNSCATTER_BENCH_PROFILE=driver/profiles/j750.json UNSCATTER_BENCH_SPP=256
//     build/tests/tonal_model_bench_test --gtest_also_run_disabled_tests
// (default: the shipped j750 at 256 paths). For a profile from before the halftone-aware
// model, check out its files into a folder beside polyjet-base.json and point at it.
// UNSCATTER_BENCH_REBUILD=1 first rebuilds the table (33^3, the profile's mixture levels) on the
// profile's coverage, e.g. after editing its halftone_coverage.tsv by hand.
// UNSCATTER_BENCH_BLOCK="W T S" checks on another block: side W, thickness T, sensor square S
// [mm] (default "14 5 3", the calibration's).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "calibration/halftone_calibration.h"
#include "formats/profile_json.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {

TEST(TonalModelBench, DISABLED_ColorCheckerAsPrinted) {
  const char* path = std::getenv("UNSCATTER_BENCH_PROFILE");
  const std::filesystem::path shipped = testing::source_dir() / "driver" / "profiles";
  PrinterProfile profile =
      path ? load_profile(path, {shipped}, ProfileUse::Print) : testing::shipped_profile("j750");
  const ReflectanceCurve curve = ReflectanceCurve::from_table(profile.reflectance_curve);
  if (std::getenv("UNSCATTER_BENCH_REBUILD"))
    profile.cmykw = build_cmykw_table(profile, curve, profile.mixture_levels, 33);
  PatchPredictionOptions block;
  if (const char* size = std::getenv("UNSCATTER_BENCH_BLOCK")) {
    ASSERT_EQ(
        std::sscanf(size, "%lf %lf %lf", &block.width_mm, &block.thickness_mm, &block.sensor_mm), 3)
        << "UNSCATTER_BENCH_BLOCK: \"width thickness sensor\" in mm";
  }
  if (const char* spp = std::getenv("UNSCATTER_BENCH_SPP"))
    block.spp = std::strtoull(spp, nullptr, 10);
  else
    block.spp = 256;
  const PatchPredictor predictor(profile, block);
  std::vector<std::string> names;
  const std::vector<glm::dvec3> targets = colorchecker_targets(&names);
  const std::vector<HalftonePatch> patches = check_tonal_model(
      profile, curve, predictor, targets, names, 1000, null_interrupter(), nullptr);
  for (const HalftonePatch& p : patches)
    std::printf(
        "%-30s C %.3f M %.3f Y %.3f K %.3f  voxels %.4f %.4f %.4f  promised %.4f %.4f "
        "%.4f  dE00 %.2f\n",
        p.name.c_str(), p.mixture[0], p.mixture[1], p.mixture[2], p.mixture[3], p.voxels.x,
        p.voxels.y, p.voxels.z, p.homogeneous.x, p.homogeneous.y, p.homogeneous.z, p.delta_e00);
  const DeltaESummary s = summarize_delta_e(patches);
  std::printf("%s (%s): %zu sensors, %llu paths: dE00 mean %.2f, max %.2f (%s)\n",
              profile.id.c_str(), profile.coverage.empty() ? "linear tonal model" : "halftone",
              predictor.sensor_samples(), static_cast<unsigned long long>(block.spp), s.mean, s.max,
              s.worst.c_str());
}

}  // namespace
}  // namespace unscatter
