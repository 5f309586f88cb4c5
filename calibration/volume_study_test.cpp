#include "calibration/volume_study.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/common/error.h"
#include "formats/atomic_output.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {
namespace fs = std::filesystem;
using testing::StageCounter;

// The reduced study the suite runs (and whose report is committed in calibration/data/).
VolumeStudyOptions reduced(const fs::path& out) {
  VolumeStudyOptions o;
  o.out = out;
  o.roi = 8;
  o.layers = 8;
  o.spp = 256;
  o.final_spp = 1024;
  o.iterations = 15;
  o.heuristic_iterations = 15;
  return o;
}

const VolumeStudyResult& find(const std::vector<VolumeStudyResult>& results,
                              const std::string& name) {
  for (const VolumeStudyResult& r : results)
    if (r.name == name) return r;
  throw Error("no case " + name);
}

TEST(VolumeStudy, ReducedStudyShowsThePapersFindings) {
  const fs::path out = fs::path(::testing::TempDir()) / "volume_study_reduced";
  fs::remove_all(out);
  VolumeStudyOptions options = reduced(out);
  options.cases = {"one-sided-10mm", "one-sided-10mm-lab", "two-sided-0.5mm-rgb",
                   "two-sided-1mm-rgb", "two-sided-2.5mm-rgb"};
  std::ostringstream log;
  const std::vector<VolumeStudyResult> results =
      run_volume_study(testing::shipped_profile("j750"), options, log);
  std::printf("%s", log.str().c_str());
  const VolumeStudyResult& one = find(results, "one-sided-10mm");
  // Paper §3.2: the optimizer's error below the heuristic's (0.120 against 0.152 there).
  EXPECT_LT(one.rms_optimizer, one.rms_heuristic);
  // Paper §3.1 finding 2: absorbers nearer the surface than deeper.
  EXPECT_GT(one.near_surface_absorption, 0.6);
  // And in CIE76 (finding 3: the metric changes the solution, not the trend).
  const VolumeStudyResult& lab = find(results, "one-sided-10mm-lab");
  EXPECT_LT(lab.rms_optimizer, lab.rms_heuristic);
  EXPECT_GT(lab.near_surface_absorption, 0.6);
  const VolumeStudyResult& thin = find(results, "two-sided-0.5mm-rgb");
  const VolumeStudyResult& mid = find(results, "two-sided-1mm-rgb");
  const VolumeStudyResult& thick = find(results, "two-sided-2.5mm-rgb");
  // The back shows through a thin wall (finding 1), less as the wall thickens.
  EXPECT_GT(thin.imprint_optimizer, 0.0);
  EXPECT_LT(mid.imprint_optimizer, thin.imprint_optimizer);
  EXPECT_LT(thick.imprint_optimizer, thin.imprint_optimizer);
  // With a notion of the opposite face the optimizer beats the independent halves.
  EXPECT_LT(thin.rms_optimizer, thin.rms_planar);

  // The report: study.json in the shape the issue gives, the images it names.
  std::ifstream in(out / "study.json");
  const nlohmann::json study = nlohmann::json::parse(in);
  ASSERT_EQ(study.at("cases").size(), 5u);
  for (const auto& c : study.at("cases"))
    for (const char* key : {"name", "rms_optimizer", "rms_heuristic", "iterations", "seconds"})
      EXPECT_TRUE(c.contains(key)) << key;
  for (const char* file : {"optimizer_front.png", "optimizer_back.png", "optimizer_layers.png",
                           "heuristic_layers.png", "target_back.png"})
    EXPECT_TRUE(fs::exists(out / "two-sided-0.5mm-rgb" / file)) << file;
  EXPECT_TRUE(fs::exists(out / "report.html"));
  EXPECT_FALSE(fs::exists(partial_path(out)));
}

TEST(VolumeStudy, StopsCleanlyAndResumesWithTheNextCase) {
  const PrinterProfile profile = testing::shipped_profile("j750");
  const fs::path out = fs::path(::testing::TempDir()) / "volume_study_resume";
  fs::remove_all(out);
  fs::remove_all(partial_path(out));
  VolumeStudyOptions options = reduced(out);
  options.roi = 4;
  options.layers = 4;
  options.spp = 32;
  options.final_spp = 64;
  options.iterations = 3;
  options.heuristic_iterations = 2;
  options.cases = {"two-sided-0.5mm-rgb"};
  std::ostringstream log;
  StageCounter one_case;
  const VolumeStudyResult first = run_volume_study(profile, options, log, one_case).at(0);
  fs::remove_all(out);

  // Stopped inside the second case: the first is kept, nothing is in OUT.
  options.cases = {"two-sided-0.5mm-rgb", "two-sided-1mm-rgb"};
  StageCounter stop(one_case.started() + 2);
  EXPECT_THROW(run_volume_study(profile, options, log, stop), CancelledError);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_TRUE(fs::exists(partial_path(out) / "two-sided-0.5mm-rgb" / "case.json"));
  EXPECT_FALSE(fs::exists(partial_path(out) / "two-sided-1mm-rgb" / "case.json"));

  // Other settings may not resume it.
  VolumeStudyOptions other = options;
  other.resume = true;
  other.spp = 48;
  EXPECT_THROW(run_volume_study(profile, other, log), Error);

  options.resume = true;
  std::ostringstream resumed_log;
  const std::vector<VolumeStudyResult> resumed = run_volume_study(profile, options, resumed_log);
  EXPECT_NE(resumed_log.str().find("two-sided-0.5mm-rgb: done before, kept"), std::string::npos)
      << resumed_log.str();
  ASSERT_EQ(resumed.size(), 2u);
  EXPECT_EQ(resumed[0].rms_optimizer, first.rms_optimizer);
  EXPECT_EQ(resumed[0].rms_heuristic, first.rms_heuristic);
  EXPECT_TRUE(fs::exists(out / "study.json"));
  EXPECT_FALSE(fs::exists(partial_path(out)));
}

TEST(VolumeStudy, BadOptionsAreRefusedBeforeAnythingIsWritten) {
  const PrinterProfile profile = testing::shipped_profile("j750");
  const fs::path out = fs::path(::testing::TempDir()) / "volume_study_bad";
  fs::remove_all(out);
  VolumeStudyOptions options = reduced(out);
  options.cases = {"one-sided-3mm"};
  std::ostringstream log;
  try {
    run_volume_study(profile, options, log);
    FAIL() << "an unknown case was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("one-sided-3mm"), std::string::npos) << e.what();
  }
  options.cases.clear();
  options.layers = 1;
  EXPECT_THROW(run_volume_study(profile, options, log), Error);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(partial_path(out)));
}

}  // namespace
}  // namespace unscatter
