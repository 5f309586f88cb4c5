// Scale-out (DESIGN section 1): `mpirun -n 2 unscatter predict|print` shares the predictions
// between two processes and writes the bytes one process writes with the same seed. Runs as
// root in CI, hence --allow-run-as-root; --oversubscribe lets two ranks share fewer cores.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tests/test_support.h"

namespace unscatter {
namespace {

namespace fs = std::filesystem;
using testing::read_file;
using testing::run_unscatter;
using testing::slice_bytes;
using testing::TempDir;

// Containers often forbid the cross-process reads of OpenMPI's single-copy transfers: the
// tests copy through shared memory instead, which works everywhere.
const std::string kMpiOptions =
    "--allow-run-as-root --oversubscribe --mca btl_vader_single_copy_mechanism none";
const std::string kMpirun = "mpirun " + kMpiOptions + " -n 2";

class ScaleOut : public ::testing::Test {
 protected:
  void SetUp() override {
#ifndef UNSCATTER_MPI_PLUGIN
    GTEST_SKIP() << "built without OpenMPI (no libunscatter-mpi.so): nothing to scale out";
#endif
    ASSERT_EQ(std::system("command -v mpirun > /dev/null"), 0)
        << "mpirun is missing: packaging/install-deps.sh installs openmpi-bin";
    std::string log;
    ASSERT_EQ(
        run_unscatter(
            "chart slab --out '" + glb.string() + "' --extent-mm 3 " + "--thickness-mm 1.5", &log),
        0)
        << log;
  }
  TempDir dir;
  const fs::path glb = dir.path / "chart.glb";
};

TEST_F(ScaleOut, PredictOnTwoRanksWritesTheOneProcessPrediction) {
  const std::string predict =
      "predict '" + glb.string() + "' --spp 4 --seed 5 --quiet --threads 1 --out ";
  std::string log;
  ASSERT_EQ(run_unscatter(predict + "'" + (dir.path / "one").string() + "'", &log), 0) << log;
  ASSERT_EQ(run_unscatter(predict + "'" + (dir.path / "two").string() + "'", &log, kMpirun), 0)
      << log;
  const std::string one = read_file(dir.path / "one" / "prediction.tsv");
  ASSERT_GT(one.size(), 1000u);
  EXPECT_EQ(one, read_file(dir.path / "two" / "prediction.tsv"));
  const auto report = nlohmann::json::parse(read_file(dir.path / "two" / "report.json"));
  const auto busy = report["prediction"]["rank_busy_seconds"];
  ASSERT_EQ(busy.size(), 2u) << report.dump(2);
  EXPECT_GT(busy[0].get<double>(), 0.0);
  EXPECT_GT(busy[1].get<double>(), 0.0);
  EXPECT_EQ(
      report["prediction"]["counters"],
      nlohmann::json::parse(read_file(dir.path / "one" / "report.json"))["prediction"]["counters"]);
  // Only rank 0 wrote: one folder, no leftovers beside it.
  for (const auto& e : fs::directory_iterator(dir.path))
    EXPECT_EQ(e.path().string().find(".partial"), std::string::npos) << e.path();
}

TEST_F(ScaleOut, CompensatePrintOnTwoRanksWritesTheOneProcessSlicesAndReport) {
  const std::string print = "print '" + glb.string() +
                            "' --iterations 2 --spp 4 --report-spp 4 --quiet --threads 1 --out ";
  std::string log;
  ASSERT_EQ(run_unscatter(print + "'" + (dir.path / "one").string() + "'", &log), 0) << log;
  ASSERT_EQ(run_unscatter(print + "'" + (dir.path / "two").string() + "'", &log, kMpirun), 0)
      << log;
  const std::string one = slice_bytes(dir.path / "one");
  ASSERT_GT(one.size(), 1000u);
  EXPECT_EQ(one, slice_bytes(dir.path / "two")) << "two ranks print other slices";
  const auto report_one = nlohmann::json::parse(read_file(dir.path / "one" / "report.json"));
  const auto report_two = nlohmann::json::parse(read_file(dir.path / "two" / "report.json"));
  EXPECT_EQ(report_one["mean_de2000"], report_two["mean_de2000"]);
  EXPECT_EQ(report_one["iteration_mean_de2000"], report_two["iteration_mean_de2000"]);
  EXPECT_FALSE(fs::exists(dir.path / "two.partial"));
}

TEST_F(ScaleOut, CommandsThatPredictNothingAreRefusedOnSeveralRanks) {
  std::string log;
  EXPECT_NE(run_unscatter("profiles", &log, kMpirun), 0);
  EXPECT_NE(log.find("only `predict` and `print`"), std::string::npos) << log;
  // One rank is one process: allowed.
  EXPECT_EQ(run_unscatter("profiles", &log, "mpirun " + kMpiOptions + " -n 1"), 0) << log;
}

}  // namespace
}  // namespace unscatter
