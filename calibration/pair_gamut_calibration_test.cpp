#include "calibration/pair_gamut_calibration.h"

#include <filesystem>
#include <sstream>

#include <gtest/gtest.h>

#include "calibration/volume_study.h"
#include "core/common/error.h"
#include "core/optimize/volume_optimizer.h"
#include "formats/pair_gamut_io.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {
namespace fs = std::filesystem;
using testing::StageCounter;

PairGamutOptions reduced() {
  PairGamutOptions o;
  o.thickness_mm = {0.25, 3.0};
  o.pair_limit = 27;  // black against every other colour, white included
  o.layers = 8;
  o.spp = 128;
  o.iterations = 6;
  return o;
}

TEST(PairGamut, PairsAreEveryTwoDistinctColours) {
  const auto pairs = pair_gamut_pairs({0.0, 0.5, 1.0});
  EXPECT_EQ(pairs.size(), 351u);
  for (const auto& [a, b] : pairs) EXPECT_NE(a, b);
}

TEST(PairGamut, ReducedHullsShrinkAsTheWallThins) {
  const fs::path out = fs::path(::testing::TempDir()) / "pair_gamut_reduced.tsv";
  fs::remove(out);
  std::ostringstream log;
  const PairGamut gamut =
      compute_pair_gamut(testing::shipped_profile("j750"), reduced(), out, "test", log);
  ASSERT_EQ(gamut.thickness_mm.size(), 2u);
  for (int c = 0; c < 3; ++c)
    EXPECT_LT(gamut.max_difference(0, c), gamut.max_difference(1, c)) << "channel " << c;
  const PairGamut stored = read_pair_gamut_tsv(out);
  EXPECT_EQ(stored.hulls[1][2], gamut.hulls[1][2]);
  EXPECT_FALSE(fs::exists(checkpoint_folder(out)));
}

TEST(PairGamut, ShippedProfileHullsShrinkAsTheWallThins) {
  // The reference profile's table (driver/profiles/j750.data/pair_gamut.tsv), made by the
  // command its calibration records: a 0.25 mm wall holds less difference than a 3 mm one in
  // every channel.
  const PrinterProfile profile = testing::shipped_profile("j750");
  const PairGamut& gamut = profile.pair_gamut;
  ASSERT_EQ(gamut.thickness_mm.size(), 10u);
  EXPECT_EQ(gamut.thickness_mm.front(), 0.25);
  EXPECT_EQ(gamut.thickness_mm.back(), 3.0);
  for (int c = 0; c < 3; ++c)
    EXPECT_LT(gamut.max_difference(0, c), gamut.max_difference(9, c)) << "channel " << c;
  const std::string json =
      testing::read_file(testing::source_dir() / "driver" / "profiles" / "j750.json");
  EXPECT_NE(json.find("\"pair_gamut\": \"j750.data/pair_gamut.tsv\""), std::string::npos);
  EXPECT_NE(json.find("unscatter pair-gamut --profile j750"), std::string::npos);
  EXPECT_NE(json.find("\"pair_gamut_seed\": 0"), std::string::npos);
}

TEST(PairGamut, StopsAndResumesPerThickness) {
  const PrinterProfile profile = testing::shipped_profile("j750");
  const fs::path out = fs::path(::testing::TempDir()) / "pair_gamut_resume.tsv";
  fs::remove(out);
  fs::remove_all(checkpoint_folder(out));
  PairGamutOptions options = reduced();
  options.pair_limit = 3;
  options.spp = 32;
  options.iterations = 2;
  std::ostringstream log;
  const PairGamut whole = compute_pair_gamut(profile, options, out, "", log);
  fs::remove(out);
  StageCounter stop(1);  // stops in the second thickness
  EXPECT_THROW(compute_pair_gamut(profile, options, out, "", log, stop), CancelledError);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_TRUE(fs::exists(checkpoint_folder(out) / "thickness_0.tsv"));
  PairGamutOptions other = options;
  other.resume = true;
  other.spp = 40;
  EXPECT_THROW(compute_pair_gamut(profile, other, out, "", log), Error);
  options.resume = true;
  std::ostringstream resumed;
  const PairGamut again = compute_pair_gamut(profile, options, out, "", resumed);
  EXPECT_NE(resumed.str().find("0.25 mm: done before, kept"), std::string::npos) << resumed.str();
  for (size_t t = 0; t < 2; ++t)
    for (int c = 0; c < 3; ++c) EXPECT_EQ(again.hulls[t][size_t(c)], whole.hulls[t][size_t(c)]);
}

TEST(PairGamut, DepthProfileAgreesWithTheFullVolume) {
  // The pair gamut optimizes depth profiles (one column: a laterally uniform wall). Measured on
  // a 1 mm wall, front white, back (0.5, 0, 0.5):
  //  - the profile's optimum does not depend on the start (white, random, extruded target all
  //    end at 0.1906): the hull points are the profile's optimum, not an accident of the start;
  //  - a 4 x 4 periodic bed (a laterally infinite wall free to take any lateral structure of
  //    that period) started from the profile finds nothing better: 0.1946, within the final
  //    predictions' noise. So the optimum is laterally uniform, as DESIGN section 4 assumes;
  //  - with edge padding instead, the 4 x 4 bed improves to 0.157: its region of interest is a
  //    finite patch, and the optimizer uses the padding beside it. That is the finite bed's
  //    artefact, not a better wall, so the check runs periodic.
  // Asserted: starts within 0.005, the periodic full volume within 0.01 of the profile, and
  // its faces within 0.02 (several standard errors of the final 512-path sensors' mean).
  const PrinterProfile profile = testing::shipped_profile("j750");
  const ReflectanceCurve curve = study_curve(profile);
  const VolumeStudyCase wall{"pair", TestBedSides::TwoSided, 1.0, VolumeMetric::LinearRgb};
  auto bed_of = [&](int roi) {
    SlabTestBed bed = study_test_bed(profile, wall, 4, 8);
    bed.roi = roi;
    bed.front_target.assign(size_t(roi * roi), glm::dvec3(1.0));
    bed.back_target.assign(size_t(roi * roi), glm::dvec3(0.5, 0.0, 0.5));
    return bed;
  };
  VolumeOptimizerOptions o = pair_gamut_optimizer_options(PairGamutOptions{}, curve);
  o.max_iterations = 40;
  o.prediction.spp = 2048;
  o.final_spp = 8192;
  const SlabTestBed column = bed_of(1);
  std::vector<VolumeOptimization> runs;
  for (VolumeStart start : {VolumeStart::ExtrudedTarget, VolumeStart::White, VolumeStart::Random})
    runs.push_back(optimize_volume(column, initial_volume(column, start, curve, 3), o));
  for (const VolumeOptimization& run : runs) EXPECT_NEAR(run.rms, runs[0].rms, 0.005);

  o.prediction.spp = 128;  // the same paths per face
  o.final_spp = 512;
  SlabTestBed block = bed_of(4);
  block.edges = TestBedEdges::Periodic;
  AlbedoVolume start(size_t(block.voxels()));
  for (size_t v = 0; v < start.size(); ++v) start[v] = runs[0].volume[v / 16];  // its layer
  const VolumeOptimization full = optimize_volume(block, start, o);
  std::printf("depth profile %.4f, periodic full volume from it %.4f\n", runs[0].rms, full.rms);
  EXPECT_NEAR(full.rms, runs[0].rms, 0.01);
  for (int side = 0; side < 2; ++side) {
    glm::dvec3 face(0.0);
    for (size_t s = 0; s < 16; ++s)
      face += full.prediction.appearance[size_t(side) * 16 + s] / 16.0;
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(face[c], runs[0].prediction.appearance[size_t(side)][c], 0.02)
          << "side " << side << " channel " << c;
  }
}

}  // namespace
}  // namespace unscatter
