// The compensate mode end to end through the `unscatter` host: it beats the direct mode on the
// project's slab chart, keeps absorbers nearer the surface than the planar baseline, resumes a
// killed job to the same bytes, gives the same bytes on any thread count, and refuses bad input
// without leaving an output folder. Small charts and few paths keep it fast; the full-size figures
// are in BENCHMARKS.md.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tests/browser_check.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {

namespace fs = std::filesystem;
using testing::read_file;
using testing::run_unscatter;
using testing::slice_bytes;
using testing::TempDir;

nlohmann::json read_json(const fs::path& path) {
  return nlohmann::json::parse(read_file(path));
}

// A small slab chart: the 0.5 mm line pairs and the edge of the chart's centre.
fs::path make_chart(const TempDir& dir, const std::string& name, double extent, double thickness) {
  const fs::path glb = dir.path / (name + ".glb");
  std::string out;
  const int rc =
      run_unscatter("chart slab --out '" + glb.string() + "' --extent-mm " +
                        std::to_string(extent) + " --thickness-mm " + std::to_string(thickness),
                    &out);
  EXPECT_EQ(rc, 0) << out;
  return glb;
}

TEST(Compensate, SlabChartBeatsDirect) {
  TempDir dir;
  const fs::path glb = make_chart(dir, "slab", 6.0, 3.0);
  const fs::path job = dir.path / "job";
  std::string out;
  ASSERT_EQ(run_unscatter("print '" + glb.string() + "' --out '" + job.string() +
                              "' --iterations 4 --spp 16 --report-spp 32 --quiet",
                          &out),
            0)
      << out;
  const nlohmann::json report = read_json(job / "report.json");
  const double mean = report.at("mean_de2000"), direct = report.at("direct_mean_de2000");
  const double contrast = report.at("contrast_0p5mm");
  const double direct_contrast = report.at("direct_contrast_0p5mm");
  std::printf("mean dE00 %.3f (direct %.3f), contrast 0.5 mm %.3f (direct %.3f)\n", mean, direct,
              contrast, direct_contrast);
  // The report's predictions use other random numbers than the loop's, so this is not the loop
  // grading its own noise; at 32 paths the mean of ~20 k samples moves by about 0.1.
  EXPECT_LT(mean, direct);
  EXPECT_GE(contrast, 1.5 * direct_contrast);
  EXPECT_TRUE(fs::exists(job / "slab.chart.json"));
  for (const char* image : {"target", "direct", "compensate", "error_direct", "error_compensate",
                            "section_direct", "section_compensate"})
    EXPECT_TRUE(fs::exists(job / "previews" / (std::string(image) + ".png"))) << image;

  // The page in a real browser: every image loads and the figures are on it.
  if (!testing::chromium_available()) {
    if (std::getenv("CI")) FAIL() << "chromium is missing (packaging/install-deps.sh installs it)";
    GTEST_SKIP() << "chromium not installed";
  }
  const testing::BrowserPage page = testing::load_in_chromium(job / "report.html");
  ASSERT_TRUE(page.ran) << page.error;
  EXPECT_EQ(page.images_loaded, "7/7");
  char figure[32];
  std::snprintf(figure, sizeof figure, "%.2f", mean);
  EXPECT_NE(page.dom.find(figure), std::string::npos) << "mean CIEDE2000 not on the page";
  std::snprintf(figure, sizeof figure, "%.2f", direct);
  EXPECT_NE(page.dom.find(figure), std::string::npos) << "direct CIEDE2000 not on the page";
  EXPECT_FALSE(fs::exists(dir.path / "job.partial"));
  EXPECT_EQ(read_json(job / "job.json").at("mode"), "compensate");
}

// Paper Fig. 9: Algorithm 1 lightens the deepest absorbers first where planar lightens a whole
// column, so it keeps absorbing material nearer the surface. The two updates part only where a
// sample with absorbers deep below it comes out too dark; on this chart that happens under the
// whole chart's top (on its 8 and 12 mm crops the shares come out equal), so this runs the
// 20 mm chart at few paths. The margin is small, but it has the same sign at another seed and
// at the default settings (BENCHMARKS.md "Fig. 9 on the whole slab chart").
TEST(Compensate, AbsorbersStayNearerTheSurfaceThanPlanar) {
  TempDir dir;
  const fs::path glb = make_chart(dir, "slab", 20.0, 5.0);
  double share[2] = {0.0, 0.0};
  const char* modes[2] = {"compensate", "planar"};
  for (int m = 0; m < 2; ++m) {
    const fs::path job = dir.path / modes[m];
    std::string out;
    ASSERT_EQ(run_unscatter("print '" + glb.string() + "' --out '" + job.string() + "' --mode " +
                                modes[m] + " --iterations 4 --spp 16 --report-spp 8 --quiet",
                            &out),
              0)
        << out;
    share[m] = read_json(job / "report.json").at("absorbing_share_0p5mm");
  }
  std::printf("absorbing voxels within 0.5 mm: compensate %.6f, planar %.6f\n", share[0], share[1]);
  EXPECT_GT(share[0], share[1]);
}

TEST(Compensate, KilledJobResumesToTheSameBytesOnAnyThreadCount) {
  TempDir dir;
  const fs::path glb = make_chart(dir, "tiny", 3.0, 1.5);
  const std::string common = " --iterations 3 --spp 8 --report-spp 4 --quiet";
  std::string out;
  const fs::path whole = dir.path / "whole";
  ASSERT_EQ(run_unscatter("print '" + glb.string() + "' --out '" + whole.string() + "'" + common +
                              " --threads 2",
                          &out),
            0)
      << out;
  const fs::path one = dir.path / "one";
  ASSERT_EQ(run_unscatter("print '" + glb.string() + "' --out '" + one.string() + "'" + common +
                              " --threads 1",
                          &out),
            0)
      << out;
  EXPECT_EQ(slice_bytes(whole), slice_bytes(one)) << "1 and 2 threads give different slices";

  // Kill (SIGKILL: nothing runs on the way out) once the first checkpoint is on disk.
  const fs::path killed = dir.path / "killed";
  const fs::path checkpoint = dir.path / "killed.partial" / "checkpoint" / "loop.ckpt";
  const fs::path script = dir.path / "kill.sh";
  testing::write_file(script, "'" + std::string(UNSCATTER_BINARY) + "' print '" + glb.string() +
                                  "' --out '" + killed.string() + "'" + common +
                                  " > /dev/null 2>&1 &\npid=$!\nfor i in $(seq 1200); do\n"
                                  "  [ -f '" +
                                  checkpoint.string() +
                                  "' ] && break\n  sleep 0.05\ndone\nkill -9 $pid\n"
                                  "wait $pid\nexit 0\n");
  ASSERT_EQ(std::system(("bash '" + script.string() + "'").c_str()), 0);
  ASSERT_TRUE(fs::exists(checkpoint)) << "the job never wrote a checkpoint";
  ASSERT_FALSE(fs::exists(killed)) << "the job finished before it could be killed";

  // Its checkpoint belongs to this model, profile and settings: any other is refused, and the
  // unfinished job is left as it was for the right command.
  const fs::path other_model = make_chart(dir, "other", 3.0, 1.0);
  const fs::path other_profile = dir.path / "j750-copy.json";
  testing::write_file(other_profile,
                      R"({"id": "j750-copy", "name": "J750 copy", "inherits": "j750"})");
  const struct {
    std::string command, differs;
  } foreign[] = {
      {"print '" + glb.string() + "' --out '" + killed.string() + "'" + common + " --ca 2 --resume",
       "settings differs"},
      {"print '" + glb.string() + "' --out '" + killed.string() + "'" + common + " --profile '" +
           other_profile.string() + "' --resume",
       "profile differs"},
      {"print '" + other_model.string() + "' --out '" + killed.string() + "'" + common +
           " --resume",
       "model differs"},
  };
  for (const auto& f : foreign) {
    EXPECT_NE(run_unscatter(f.command, &out), 0) << f.command;
    EXPECT_NE(out.find(f.differs), std::string::npos) << f.command << ": " << out;
    EXPECT_TRUE(fs::exists(checkpoint)) << f.command;
    EXPECT_FALSE(fs::exists(killed)) << f.command;
  }
  ASSERT_EQ(run_unscatter("print '" + glb.string() + "' --out '" + killed.string() + "'" + common +
                              " --resume",
                          &out),
            0)
      << out;
  EXPECT_EQ(slice_bytes(whole), slice_bytes(killed)) << "a resumed job gives other slices";
  EXPECT_FALSE(fs::exists(dir.path / "killed.partial"));
}

TEST(Compensate, BadInputGivesAClearErrorAndNoOutput) {
  TempDir dir;
  const fs::path glb = make_chart(dir, "tiny", 3.0, 1.5);
  const fs::path job = dir.path / "job";
  const std::string print = "print '" + glb.string() + "' --out '" + job.string() + "' --quiet ";
  struct Case {
    std::string args, message;
  };
  const std::vector<Case> cases = {{"--iterations 0", "--iterations"},
                                   {"--iterations -2", "--iterations"},
                                   {"--spp 0", "--spp"},
                                   {"--ca 0", "--ca"},
                                   {"--ca 101", "--ca"},
                                   {"--noise-threshold 11", "--noise-threshold"},
                                   {"--noise-threshold -1", "--noise-threshold"},
                                   {"--content-aware-sigma-mm 4", "--content-aware-sigma-mm"},
                                   {"--content-aware-sigma-mm -0.1", "--content-aware-sigma-mm"},
                                   {"--negotiation-length-mm 11", "--negotiation-length-mm"},
                                   {"--negotiation-length-mm -1", "--negotiation-length-mm"},
                                   {"--resume", "no unfinished job"}};
  for (const Case& c : cases) {
    std::string out;
    // Bad values of options are reported like any other bad input: status 1, one prefix.
    EXPECT_EQ(run_unscatter(print + c.args, &out), 1) << c.args;
    EXPECT_EQ(out.rfind("unscatter: error: ", 0), 0u) << c.args << ": " << out;
    EXPECT_NE(out.find(c.message), std::string::npos) << c.args << ": " << out;
    EXPECT_FALSE(fs::exists(job)) << c.args;
    EXPECT_FALSE(fs::exists(dir.path / "job.partial")) << c.args;
  }

  // An output format the driver does not write: refused before the model is even read, not
  // after the job has run.
  std::string out;
  EXPECT_NE(run_unscatter("print '" + (dir.path / "missing.glb").string() + "' --out '" +
                              job.string() + "' --quiet --format bogus",
                          &out),
            0);
  EXPECT_NE(out.find("unknown output format 'bogus'"), std::string::npos) << out;
  EXPECT_NE(out.find("voxelprint"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(job));

  // A folder that is not this job's: refused, and left as it was.
  fs::create_directories(dir.path / "job.partial" / "checkpoint");
  testing::write_file(dir.path / "job.partial" / "checkpoint" / "loop.ckpt", "something else");
  EXPECT_NE(run_unscatter(print + "--resume", &out), 0);
  EXPECT_NE(out.find("not an unscatter checkpoint"), std::string::npos) << out;
  EXPECT_TRUE(fs::exists(dir.path / "job.partial" / "checkpoint" / "loop.ckpt"));
  EXPECT_FALSE(fs::exists(job));

  // A chart description that does not parse.
  testing::write_file(dir.path / "tiny.chart.json", "{ not json");
  EXPECT_NE(run_unscatter(print + "--force", &out), 0);
  EXPECT_NE(out.find("tiny.chart.json"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(job));
}

}  // namespace
}  // namespace unscatter
