// `unscatter predict` end to end: the report of a model job, its determinism, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "tests/test_support.h"

namespace unscatter {
namespace {

namespace fs = std::filesystem;

class PredictCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string log;
    ASSERT_EQ(
        testing::run_unscatter("demo-model --out '" + (dir.path / "model").string() + "'", &log), 0)
        << log;
    model = dir.path / "model" / "demo.obj";
  }
  // Runs predict on the demo cube at 5 mm; returns the exit status.
  int predict(const fs::path& out, const std::string& extra, std::string* log) {
    return testing::run_unscatter("predict '" + model.string() +
                                      "' --up z --size-mm 5 --spp 4 --out '" + out.string() +
                                      "' --quiet " + extra,
                                  log);
  }
  testing::TempDir dir;
  fs::path model;
};

TEST_F(PredictCommand, WritesAReportThatIsTheSameWithOneAndTwoThreads) {
  std::string log;
  ASSERT_EQ(predict(dir.path / "one", "--threads 1", &log), 0) << log;
  ASSERT_EQ(predict(dir.path / "two", "--threads 2", &log), 0) << log;
  EXPECT_FALSE(fs::exists(dir.path / "one.partial"));
  const std::string tsv = testing::read_file(dir.path / "one" / "prediction.tsv");
  EXPECT_EQ(tsv, testing::read_file(dir.path / "two" / "prediction.tsv"));

  const nlohmann::json report =
      nlohmann::json::parse(testing::read_file(dir.path / "one" / "report.json"));
  const nlohmann::json& p = report.at("prediction");
  EXPECT_EQ(report.at("profile"), "j750");
  EXPECT_EQ(p.at("spp"), 4);
  // One row per surface sample, after the comment and the header.
  size_t rows = 0;
  std::istringstream lines(tsv);
  for (std::string line; std::getline(lines, line);)
    if (!line.empty() && line[0] != '#' && line.rfind("sample\t", 0) != 0) ++rows;
  EXPECT_EQ(rows, p.at("samples").get<size_t>());
  EXPECT_GT(rows, 1000u);
  EXPECT_EQ(p.at("counters").at("paths").get<size_t>(), rows * 3 * 4);
  EXPECT_EQ(p.at("counters").at("truncated"), 0);
  // An uncompensated print washes its colours out: clearly off target, but the same kind of
  // colour (each predicted channel mean within 0.25 of the target's, linear).
  const double mean_de = p.at("delta_e00").at("mean");
  EXPECT_GT(mean_de, 1.0);
  EXPECT_LT(mean_de, 40.0);
  EXPECT_LE(p.at("delta_e00").at("median").get<double>(),
            p.at("delta_e00").at("p95").get<double>());
  EXPECT_LE(p.at("delta_e00").at("p95").get<double>(), p.at("delta_e00").at("max").get<double>());
  for (int c = 0; c < 3; ++c)
    EXPECT_NEAR(p.at("mean_linear_rgb").at("predicted").at(c).get<double>(),
                p.at("mean_linear_rgb").at("target").at(c).get<double>(), 0.25)
        << "channel " << c;
}

TEST_F(PredictCommand, BadInputLeavesNothingBehind) {
  std::string log;
  const fs::path out = dir.path / "report";
  EXPECT_NE(testing::run_unscatter("predict '" + (dir.path / "missing.obj").string() + "' --out '" +
                                       out.string() + "' --quiet",
                                   &log),
            0);
  EXPECT_NE(log.find("missing.obj"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(dir.path / "report.partial"));

  fs::create_directories(out);
  EXPECT_NE(predict(out, "", &log), 0);
  EXPECT_NE(log.find("already exists"), std::string::npos) << log;
  EXPECT_TRUE(fs::is_empty(out));
  EXPECT_NE(predict(out, "--spp 1", &log), 0);  // at least 2 paths: a standard error needs them
  EXPECT_NE(predict(out, "--walk fastest", &log), 0);
  EXPECT_NE(log.find("--walk"), std::string::npos) << log;
  EXPECT_TRUE(fs::is_empty(out));
}

// --walk picks the walk, and the report says which: the baseline keeps big steps without the
// fast walk's speed-ups, plain walks every collision.
TEST_F(PredictCommand, ReportSaysWhichWalkPredicted) {
  std::string log;
  for (const std::string walk : {"fast", "baseline", "plain"}) {
    const fs::path out = dir.path / walk;
    ASSERT_EQ(predict(out, "--walk " + walk, &log), 0) << log;
    const nlohmann::json p =
        nlohmann::json::parse(testing::read_file(out / "report.json")).at("prediction");
    EXPECT_EQ(p.at("fast_walk"), walk == "fast") << walk;
    EXPECT_EQ(p.at("big_steps"), walk != "plain") << walk;
  }
}

// Ctrl-C during the prediction (the cube at 20 mm and 4096 paths, one thread: minutes of
// work): exit 130 with a "cancelled" line, as print's, and no report folder.
TEST_F(PredictCommand, CtrlCExitsWith130AndLeavesNothing) {
  const fs::path out = dir.path / "cancelled";
  std::string log;
  const int rc = testing::run_unscatter("predict '" + model.string() +
                                            "' --up z --size-mm 20 --spp 4096 --threads 1 --out '" +
                                            out.string() + "'",
                                        &log, "timeout --preserve-status -s INT 4");
  EXPECT_EQ(rc, 130) << log;
  EXPECT_NE(log.find("unscatter: cancelled"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(fs::path(out.string() + ".partial")));
}

}  // namespace
}  // namespace unscatter
