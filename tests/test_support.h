#pragma once
// Helpers shared by the tests.
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/common/interrupter.h"
#include "core/job/job.h"
#include "core/predict/material_grid.h"
#include "core/profile/printer_profile.h"

namespace unscatter::testing {

/// ../shared/data beside the source tree, or an empty path when it is absent.
std::filesystem::path find_shared_data();

/// The repository root (for shipped profiles).
std::filesystem::path source_dir();

/// A fresh empty temporary folder, removed by the caller's TempDir destructor.
struct TempDir {
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::filesystem::path path;
};

/// Runs the `unscatter` binary with the given arguments; returns its exit status and puts
/// its combined stdout+stderr in `output`. `wrapper` runs it under another command (`timeout`).
int run_unscatter(const std::string& args, std::string* output = nullptr,
                  const std::string& wrapper = "");

/// The slice PNGs of a Voxel Print job folder, bottom first.
std::vector<std::filesystem::path> slice_files(const std::filesystem::path& job);
/// Every file of a job folder's `slices/`, in name order, concatenated: two jobs printed the
/// same when these are equal.
std::string slice_bytes(const std::filesystem::path& job);

/// Prints `model` in direct mode into `out` (`print MODEL --out OUT --mode direct --quiet
/// OPTIONS`); expects success and more than 10 slices and returns their bytes in slice order.
/// For readers that must print what another format of the same model prints.
std::string direct_print_slices(const std::filesystem::path& model,
                                const std::filesystem::path& out, const std::string& options = "");

/// The whole file (empty when it cannot be read).
std::string read_file(const std::filesystem::path& path);
/// Writes `text` to `path`, creating its folder; a failure to write fails the test.
void write_file(const std::filesystem::path& path, const std::string& text);

/// Writes `bytes` to `file` and loads it as a model: it must load with every triangle index in
/// range, or end in a one-line InputError; any other exception fails the test (`what` names
/// the case). For readers fed broken files.
void expect_loads_or_input_error(const std::filesystem::path& file, const std::string& bytes,
                                 const std::string& what);

/// Loads `file` as a model and expects a one-line InputError that starts with the file's name
/// and contains `expected` (the element and the problem). For readers' bad-input cases.
void expect_model_error(const std::filesystem::path& file, const std::string& expected);

/// An interrupter that counts the stages started and asks to stop once more than `stop_after`
/// have (never when < 0): how a test stops a long job inside a chosen stage.
class StageCounter : public Interrupter {
 public:
  explicit StageCounter(int stop_after = -1) : stop_after_(stop_after) {}
  void start(const char*) override { ++started_; }
  bool wasInterrupted(int) override { return stop_after_ >= 0 && started_ > stop_after_; }
  int started() const { return started_; }

 private:
  int stop_after_, started_ = 0;
};

/// A shipped profile (e.g. "j750") as `print --profile` finds it, ready to print.
PrinterProfile shipped_profile(const std::string& name);

/// Job settings of the direct mode (what most engine tests predict: a known, fixed print).
JobSettings direct_settings();
/// The job's current solution halftoned into a MaterialGrid.
MaterialGrid job_material_grid(const JobState& job, const PrinterProfile& profile);
/// The speed benchmarks' print: a sphere of `diameter_mm` (icosphere, 6 subdivisions), white
/// with a 0.3 mm direct-mode shell of colour bands 2.5 mm wide (red, blue, yellow, black), so
/// the shell holds every mixing material.
JobState banded_sphere_job(double diameter_mm, const PrinterProfile& profile);

/// Sets (or, with nullopt, unsets) an environment variable for one scope: profile and driver
/// folders follow the environment, and the tests of one binary share one process.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, std::optional<std::string> value);
  ~ScopedEnv();
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  const char* name_;
  std::optional<std::string> old_;
};

}  // namespace unscatter::testing

/// Declares `var` as the shared data folder. When it is absent the test is skipped, or fails
/// with a clear message when the environment variable CI is set.
#define UNSCATTER_SHARED_DATA(var)                                                     \
  const std::filesystem::path var = ::unscatter::testing::find_shared_data();          \
  if (var.empty()) {                                                                   \
    if (std::getenv("CI") != nullptr)                                                  \
      FAIL() << "shared test data not found at ../shared/data beside the source tree " \
                "(CI is set, so this test cannot be skipped)";                         \
    else                                                                               \
      GTEST_SKIP() << "shared test data not found at ../shared/data; skipping";        \
  }
