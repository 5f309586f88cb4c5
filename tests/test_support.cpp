#include "tests/test_support.h"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>

#include "core/common/error.h"
#include "formats/mesh_io.h"
#include "formats/profile_json.h"
#include "tests/test_meshes.h"

namespace unscatter::testing {

std::filesystem::path source_dir() {
  return UNSCATTER_SOURCE_DIR;
}

std::filesystem::path find_shared_data() {
  std::filesystem::path data = source_dir() / ".." / "shared" / "data";
  if (std::filesystem::is_directory(data / "meshes")) return std::filesystem::canonical(data);
  return {};
}

TempDir::TempDir() {
  std::random_device rd;
  auto base = std::filesystem::temp_directory_path();
  for (;;) {
    path = base / ("unscatter_test_" + std::to_string(rd()));
    if (std::filesystem::create_directory(path)) break;
  }
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path, ec);
}

int run_unscatter(const std::string& args, std::string* output, const std::string& wrapper) {
  std::string command =
      (wrapper.empty() ? "" : wrapper + " ") + "'" + UNSCATTER_BINARY + "' " + args + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return -1;
  std::string text;
  std::array<char, 4096> buffer;
  size_t n;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0) text.append(buffer.data(), n);
  int status = pclose(pipe);
  if (output) *output = text;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::vector<std::filesystem::path> slice_files(const std::filesystem::path& job) {
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(job / "slices"))
    files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

std::string slice_bytes(const std::filesystem::path& job) {
  std::string all;
  for (const auto& f : slice_files(job)) all += read_file(f);
  return all;
}

std::string direct_print_slices(const std::filesystem::path& model,
                                const std::filesystem::path& out, const std::string& options) {
  std::string log;
  EXPECT_EQ(run_unscatter("print '" + model.string() + "' --out '" + out.string() +
                              "' --mode direct --quiet " + options,
                          &log),
            0)
      << model.filename().string() << ": " << log;
  std::vector<std::filesystem::path> files;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(out / "slices", ec))
    files.push_back(e.path());
  std::sort(files.begin(), files.end());
  EXPECT_GT(files.size(), 10u) << model.filename().string();
  std::string all;
  for (const auto& f : files) all += read_file(f);
  return all;
}

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void write_file(const std::filesystem::path& path, const std::string& text) {
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.flush();
  if (!out) ADD_FAILURE() << "cannot write " << path;
}

PrinterProfile shipped_profile(const std::string& name) {
  return load_profile(find_profile(name, default_profile_dirs()), default_profile_dirs());
}

ScopedEnv::ScopedEnv(const char* name, std::optional<std::string> value) : name_(name) {
  if (const char* old = std::getenv(name)) old_ = old;
  if (value)
    setenv(name, value->c_str(), 1);
  else
    unsetenv(name);
}

ScopedEnv::~ScopedEnv() {
  if (old_)
    setenv(name_, old_->c_str(), 1);
  else
    unsetenv(name_);
}

JobSettings direct_settings() {
  JobSettings settings;
  settings.mode = PrintMode::Direct;
  return settings;
}

JobState banded_sphere_job(double diameter_mm, const PrinterProfile& profile) {
  const double radius_mm = 0.5 * diameter_mm;
  Scene sphere = make_icosphere(radius_mm, {0, 0, 0}, 6);
  for (const glm::vec3& p : sphere.positions) {
    const int band = int(std::floor((p.z + float(radius_mm)) / 2.5f)) % 4;
    const glm::vec3 colours[4] = {
        {0.8f, 0.1f, 0.1f}, {0.1f, 0.5f, 0.8f}, {0.9f, 0.8f, 0.1f}, {0.05f, 0.05f, 0.05f}};
    sphere.colors.push_back(colours[band]);
  }
  Diagnostics diagnostics;
  JobSettings settings = direct_settings();
  settings.direct_shell_mm = 0.3;
  return prepare_job(std::move(sphere), profile, settings, null_interrupter(), diagnostics);
}

void expect_model_error(const std::filesystem::path& file, const std::string& expected) {
  const std::string name = file.filename().string();
  Diagnostics diagnostics;
  try {
    load_mesh(file, diagnostics);
    ADD_FAILURE() << name << " loaded";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(name + ": ", 0), 0u) << what;
    EXPECT_NE(what.find(expected), std::string::npos) << name << ": " << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

void expect_loads_or_input_error(const std::filesystem::path& file, const std::string& bytes,
                                 const std::string& what) {
  write_file(file, bytes);
  Diagnostics diagnostics;
  try {
    const Scene s = load_mesh(file, diagnostics);
    for (const glm::uvec3& t : s.triangles)
      ASSERT_TRUE(t.x < s.positions.size() && t.y < s.positions.size() && t.z < s.positions.size())
          << what;
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << what;
  } catch (const std::exception& e) {
    ADD_FAILURE() << what << ": " << e.what();
  }
}

MaterialGrid job_material_grid(const JobState& job, const PrinterProfile& profile) {
  const openvdb::Vec3SGrid::Ptr solution = job_solution_volume(job);
  return build_material_grid(job.grid, *solution, job.printer, job.halftone, profile);
}

}  // namespace unscatter::testing
