// Thin walls end to end (paper Fig. 12): the two-sided chart (the chart on top, a ColorChecker
// mosaic underneath) at 0.5 and 2.5 mm, printed in compensate mode with and without the
// content-aware gamut mapping, reduced (6 mm, 4 iterations of 32 paths). What holds at this
// size and is asserted: the report carries each face's imprint and error against the original;
// the content-aware mapping lowers the 0.5 mm wall's imprint on both faces (front 0.431 ->
// 0.267 measured); the imprint falls with thickness (-0.044 at 2.5 mm); less smoothing before
// the pairing lowers it further; with multi-connections as well (the configuration)
// the front's imprint is 40 % lower and its error against the original lower (28.97 -> 27.72).
// The back's error against the original rises instead (17.98 -> 22.80): the mapping moves the
// mosaic's colours towards the front's, which the acceptance does not allow
// (BENCHMARKS.md, "Thin walls").
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/test_support.h"

namespace unscatter {
namespace {

namespace fs = std::filesystem;
using testing::read_file;
using testing::run_unscatter;
using testing::TempDir;

nlohmann::json print_two_sided(const TempDir& dir, double thickness, const std::string& flags,
                               const std::string& job_name) {
  const std::string name = "wall_" + std::to_string(int(thickness * 10));
  const fs::path glb = dir.path / (name + ".glb");
  std::string out;
  EXPECT_EQ(run_unscatter("chart two-sided --out '" + glb.string() +
                              "' --extent-mm 6 --thickness-mm " + std::to_string(thickness),
                          &out),
            0)
      << out;
  const fs::path job = dir.path / (name + "_" + job_name);
  EXPECT_EQ(run_unscatter("print '" + glb.string() + "' --out '" + job.string() +
                              "' --iterations 4 --spp 32 --report-spp 64 --quiet " + flags,
                          &out),
            0)
      << out;
  return nlohmann::json::parse(read_file(job / "report.json"));
}

TEST(ThinWall, ContentAwareMappingLowersTheImprintAndCrossTalkFallsWithThickness) {
  TempDir dir;
  const nlohmann::json mapped = print_two_sided(dir, 0.5, "", "mapped");
  const nlohmann::json plain = print_two_sided(dir, 0.5, "--no-content-aware", "plain");
  const nlohmann::json sharp = print_two_sided(dir, 0.5, "--content-aware-sigma-mm 0.1", "sharp");
  const nlohmann::json thick = print_two_sided(dir, 2.5, "", "mapped");
  const nlohmann::json multi = print_two_sided(dir, 0.5, "--multi-connections", "multi");
  for (const auto* run : {&plain, &mapped, &sharp, &multi})
    std::printf(
        "0.5 mm: imprint %.3f / %.3f, dE00 against the original %.2f / %.2f (front / back)\n",
        run->at("imprint_front").get<double>(), run->at("imprint_back").get<double>(),
        run->at("mean_de2000_front_original").get<double>(),
        run->at("mean_de2000_back_original").get<double>());
  for (const char* key : {"imprint_front", "imprint_back", "mean_de2000_front_original",
                          "mean_de2000_back_original", "direct_imprint_front"})
    ASSERT_TRUE(mapped.at(key).is_number()) << key;
  const double a = mapped.at("imprint_front"), b = plain.at("imprint_front");
  const double t = thick.at("imprint_front");
  std::printf("imprint on the front: 0.5 mm %.3f (conventional mapping %.3f), 2.5 mm %.3f\n", a, b,
              t);
  EXPECT_GT(mapped.at("content_aware_moved").get<int>(), 1000);
  EXPECT_EQ(plain.at("content_aware_moved").get<int>(), 0);
  EXPECT_EQ(mapped.at("multi_connected_voxels").get<int>(), 0);  // off by default
  EXPECT_LT(a, b);
  EXPECT_LT(mapped.at("imprint_back").get<double>(), plain.at("imprint_back").get<double>());
  EXPECT_LT(std::abs(t), 0.75 * b);

  // Multi-connections and the content-aware mapping together, against neither.
  EXPECT_GT(multi.at("multi_connected_voxels").get<int>(), 1000);
  EXPECT_LT(multi.at("imprint_front").get<double>(), 0.7 * b);
  EXPECT_LT(multi.at("mean_de2000_front_original").get<double>(),
            plain.at("mean_de2000_front_original").get<double>());

  // Less smoothing before the pairing: more pairs move, and the imprint falls further (0.267
  // -> 0.237 front, 0.183 -> 0.163 back measured); the sigma is recorded with the job.
  EXPECT_EQ(mapped.at("settings").at("content_aware_sigma_mm").get<double>(), 0.3);
  EXPECT_EQ(sharp.at("settings").at("content_aware_sigma_mm").get<double>(), 0.1);
  EXPECT_GT(sharp.at("content_aware_moved").get<int>(),
            mapped.at("content_aware_moved").get<int>());
  EXPECT_LT(sharp.at("imprint_front").get<double>(), a);
  EXPECT_LT(sharp.at("imprint_back").get<double>(), mapped.at("imprint_back").get<double>());
}

// The secondary Lighten passes with multi-connections, the paper's (the whole leftover residual
// into the other side's voxels) against the default (a voxel d from the other side's sample
// takes exp(-d / 0.65 mm) of it). On the 1 mm wall a face's leftover lightening mostly comes
// from what the other side cannot change; given in full, it bleaches the back: measured, the
// back's error against its original 18.43 -> 17.62, its imprint 0.100 -> 0.085, the front's
// error 26.16 -> 26.15.
TEST(ThinWall, SecondaryLighteningFollowsWhatTheOtherSideCanSee) {
  TempDir dir;
  const nlohmann::json weighted = print_two_sided(dir, 1.0, "--multi-connections", "weighted");
  const nlohmann::json paper =
      print_two_sided(dir, 1.0, "--multi-connections --negotiation-length-mm 0", "paper");
  EXPECT_EQ(weighted.at("settings").at("refine").at("negotiation_length_mm").get<double>(), 0.65);
  EXPECT_EQ(paper.at("settings").at("refine").at("negotiation_length_mm").get<double>(), 0.0);
  EXPECT_GT(weighted.at("multi_connected_voxels").get<int>(), 1000);
  EXPECT_LT(weighted.at("mean_de2000_back_original").get<double>(),
            paper.at("mean_de2000_back_original").get<double>() - 0.4);
  EXPECT_LT(weighted.at("imprint_back").get<double>(), paper.at("imprint_back").get<double>());
  EXPECT_LT(weighted.at("mean_de2000_front_original").get<double>(),
            paper.at("mean_de2000_front_original").get<double>() + 0.1);
}

}  // namespace
}  // namespace unscatter
