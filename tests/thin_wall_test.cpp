// Thin walls end to end (paper Fig. 12): the two-sided chart at 0.5 and 2.5 mm, printed in
// compensate mode with and without the content-aware gamut mapping, reduced (6 mm, 4 iterations
// of 32 paths). What holds at this size and is asserted: the report carries each face's
// imprint and error against the original; the content-aware mapping lowers the 0.5 mm wall's
// imprint (0.430 -> 0.378 measured); the imprint falls with thickness (0.378 -> 0.214 on this
// 6 mm crop, whose side faces are close; 0.27 -> ~0 on the 12 mm one of BENCHMARKS.md); less
// smoothing before the pairing lowers it further. The 30 % reduction together with a
// lower error against the original is not reached (BENCHMARKS.md, "Thin walls").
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

  // Less smoothing before the pairing: more pairs move, and the imprint falls further (0.378
  // -> 0.313 front, 0.389 -> 0.345 back measured); the sigma is recorded with the job.
  EXPECT_EQ(mapped.at("settings").at("content_aware_sigma_mm").get<double>(), 0.3);
  EXPECT_EQ(sharp.at("settings").at("content_aware_sigma_mm").get<double>(), 0.1);
  EXPECT_GT(sharp.at("content_aware_moved").get<int>(),
            mapped.at("content_aware_moved").get<int>());
  EXPECT_LT(sharp.at("imprint_front").get<double>(), a);
  EXPECT_LT(sharp.at("imprint_back").get<double>(), mapped.at("imprint_back").get<double>());
}

}  // namespace
}  // namespace unscatter
