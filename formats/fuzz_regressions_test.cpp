// Every input the fuzz targets found a problem with (tests/data/fuzz_regressions/, see its
// README) goes through the reader of its folder again: it must load or end in one of the
// project's errors, as in the fuzz target, now within the normal suite's sanitizer-free build.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "core/common/error.h"
#include "formats/chart_json.h"
#include "formats/measured_patches_io.h"
#include "formats/mesh_io.h"
#include "formats/profile_json.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {

namespace fs = std::filesystem;

// Runs the reader of `kind` on `file`; returns the error text, empty when it loaded.
std::string read_as(const std::string& kind, const fs::path& file) {
  try {
    Diagnostics diagnostics;
    if (kind == "texture") {
      load_texture_image(file);
    } else if (kind == "profile_json") {
      load_profile(file, {}, ProfileUse::Base);
    } else if (kind == "chart_json") {
      read_chart_description(file);
    } else if (kind == "measured_patches") {
      for (const MeasuredPatch& p : read_measured_patches(file))
        if (!std::isfinite(p.linear_rgb.x + p.linear_rgb.y + p.linear_rgb.z))
          ADD_FAILURE() << "patch " << p.id << " has a colour that is not finite";
    } else {
      load_mesh(file, diagnostics);
    }
  } catch (const Error& e) {
    return e.what();
  }
  return {};
}

TEST(FuzzRegressions, EveryFindingLoadsOrEndsInAProjectError) {
  const fs::path root = testing::source_dir() / "tests/data/fuzz_regressions";
  size_t files = 0;
  for (const auto& folder : fs::directory_iterator(root)) {
    if (!folder.is_directory()) continue;
    for (const auto& entry : fs::directory_iterator(folder.path())) {
      SCOPED_TRACE(entry.path().string());
      const std::string kind = folder.path().filename().string();
      EXPECT_NO_THROW(read_as(kind, entry.path()));
      ++files;
    }
  }
  EXPECT_GE(files, 1u);
}

// The package whose texture entry claimed 1.5 GB: refused by the size check before lib3mf
// reads it, naming the entry.
TEST(FuzzRegressions, ImplausibleZipEntrySizeIsRefusedBeforeAllocating) {
  const fs::path file =
      testing::source_dir() / "tests/data/fuzz_regressions/3mf/entry_claims_1p5gb.3mf";
  const std::string what = read_as("3mf", file);
  EXPECT_EQ(
      what.rfind("entry_claims_1p5gb.3mf: entry '3D/Textures/t.png' claims 1579946065 bytes", 0),
      0u)
      << what;
}

// A number past a double's range in a profile: a ProfileError naming the file.
TEST(FuzzRegressions, ProfileNumberOverflowIsAProfileError) {
  const fs::path file =
      testing::source_dir() / "tests/data/fuzz_regressions/profile_json/number_overflow.json";
  const std::string what = read_as("profile_json", file);
  EXPECT_NE(what.find("number_overflow.json"), std::string::npos) << what;
  EXPECT_NE(what.find("not valid JSON: number overflow"), std::string::npos) << what;
}

}  // namespace
}  // namespace unscatter
