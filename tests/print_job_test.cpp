// End-to-end direct-mode jobs through the `unscatter` binary, checked against the mesh itself.
#include <gtest/gtest.h>
#include <openvdb/tools/Interpolation.h>

#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "core/color/color.h"
#include "core/common/error.h"
#include "core/correspond/nearest_sample.h"
#include "core/job/job.h"
#include "formats/mesh_io.h"
#include "formats/png_image.h"
#include "formats/profile_json.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {

namespace fs = std::filesystem;

std::vector<fs::path> slice_files(const fs::path& job) {
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(job / "slices")) files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

PrinterProfile j750() {
  return testing::shipped_profile("j750");
}

// Runs a 30 mm direct job and checks every acceptance point of the foundation issue on it:
// slice count and size from the mesh's own bounds, label colours only, pHYs, and the material
// fractions of the outer 0.1 mm under regions of nearly uniform texture colour.
void check_direct_print(const fs::path& model, const std::string& extra_args) {
  testing::TempDir dir;
  const fs::path out = dir.path / "job";
  std::string log;
  const int rc = testing::run_unscatter("print '" + model.string() +
                                            "' --mode direct --size-mm 30 --profile j750 --out '" +
                                            out.string() + "' --quiet " + extra_args,
                                        &log);
  ASSERT_EQ(rc, 0) << log;
  ASSERT_TRUE(fs::exists(out / "job.json"));
  ASSERT_FALSE(fs::exists(fs::path(out.string() + ".partial")));
  const PrinterProfile profile = j750();

  // Independent expectation of the size: the model's bounds, scaled to 30 mm, up = y.
  Diagnostics diagnostics;
  Scene scene = load_mesh(model, diagnostics);
  const Bounds b = scene_bounds(scene);
  const glm::dvec3 size = b.size() * (30.0 / std::max({b.size().x, b.size().y, b.size().z}));
  const double footprint_x = size.x + 0.24, footprint_y = size.z + 0.24, height = size.y + 0.24;

  const auto files = slice_files(out);
  const int expected_slices = std::max(30, int(std::ceil(height / 0.027)));
  EXPECT_NEAR(double(files.size()), expected_slices, 1.0);
  const RgbImage first = read_png(files.front());
  EXPECT_NEAR(first.width * 25.4 / 600.0, footprint_x, 25.4 / 600.0);
  EXPECT_NEAR(first.height * 25.4 / 300.0, footprint_y, 25.4 / 300.0);
  EXPECT_EQ(first.pixels_per_metre_x, 23622u);
  EXPECT_EQ(first.pixels_per_metre_y, 11811u);

  const nlohmann::json manifest = nlohmann::json::parse(std::ifstream(out / "job.json"));
  EXPECT_EQ(manifest["slice_count"].get<int>(), int(files.size()));

  // Re-run the same stages in-process for the distances and nearest samples (same inputs:
  // the same grid) to know which printer voxels lie in the outer 0.1 mm and under which sample.
  JobSettings settings = testing::direct_settings();
  settings.placement.size_mm = 30.0;
  JobState job = prepare_job(std::move(scene), profile, settings, null_interrupter(), diagnostics);
  ASSERT_EQ(job.printer.nz, int(files.size()));

  // Samples whose texture is nearly uniform around them (all samples within 4 voxels differ by
  // less than 0.03 in sRGB), grouped by colour.
  const auto& samples = job.grid.samples;
  openvdb::Int32Grid surface_index(-1);
  for (size_t s = 0; s < samples.size(); ++s)
    surface_index.tree().setValue(samples[s].voxel, int(s));
  openvdb::Int32Grid::ConstAccessor surface_at(surface_index.tree());
  std::vector<int> group(samples.size(), -1);
  std::map<std::tuple<int, int, int>, int> group_of_colour;
  for (size_t s = 0; s < samples.size(); ++s) {
    const glm::dvec3 c = linear_to_srgb(glm::dvec3(samples[s].target));
    bool uniform = true;
    const auto v = samples[s].voxel;
    for (int dz = -4; dz <= 4 && uniform; ++dz)
      for (int dy = -4; dy <= 4 && uniform; ++dy)
        for (int dx = -4; dx <= 4 && uniform; ++dx) {
          const int other = surface_at.getValue(v.offsetBy(dx, dy, dz));
          if (other < 0) continue;
          const glm::dvec3 d = linear_to_srgb(glm::dvec3(samples[size_t(other)].target)) - c;
          uniform = std::max({std::abs(d.x), std::abs(d.y), std::abs(d.z)}) < 0.03;
        }
    if (!uniform) continue;
    const auto key = std::make_tuple(int(c.x * 10), int(c.y * 10), int(c.z * 10));
    auto [it, inserted] = group_of_colour.emplace(key, int(group_of_colour.size()));
    group[s] = it->second;
  }

  std::map<std::array<uint8_t, 3>, int> material_of_label;
  for (size_t m = 0; m < profile.materials.size(); ++m)
    material_of_label[profile.materials[m].label] = int(m);
  struct Tally {
    std::array<double, kMixingMaterials> measured{}, expected{};
    size_t voxels = 0;
  };
  std::vector<Tally> tallies(group_of_colour.size());
  std::set<std::array<uint8_t, 3>> colours_seen;
  openvdb::FloatGrid::ConstAccessor sdf(job.grid.sdf->tree());
  const openvdb::Int32Grid::Ptr nearest_grid = compute_nearest_samples(job.grid, 0.3, 0.15);
  openvdb::Int32Grid::ConstAccessor nearest(nearest_grid->tree());
  const double h = job.grid.voxel_mm;
  int mixing_index[kMixingMaterials];
  for (int m = 0; m < kMixingMaterials; ++m)
    mixing_index[m] = profile.material_index(MaterialRole(m));
  for (size_t k = 0; k < files.size(); ++k) {
    const RgbImage slice = read_png(files[k]);
    ASSERT_EQ(slice.width, first.width);
    ASSERT_EQ(slice.height, first.height);
    for (int row = 0; row < slice.height; ++row)
      for (int col = 0; col < slice.width; ++col) {
        const uint8_t* p = &slice.pixels[(size_t(row) * size_t(slice.width) + size_t(col)) * 3];
        const std::array<uint8_t, 3> rgb{p[0], p[1], p[2]};
        if (rgb == std::array<uint8_t, 3>{0, 0, 0}) continue;
        colours_seen.insert(rgb);
        auto label = material_of_label.find(rgb);
        ASSERT_NE(label, material_of_label.end()) << "colour not a label in " << files[k];
        const openvdb::Vec3R at((col + 0.5) * job.printer.pitch_x_mm / h,
                                (slice.height - 1 - row + 0.5) * job.printer.pitch_y_mm / h,
                                (double(k) + 0.5) * job.printer.layer_mm / h);
        // Deep voxels have no nearest sample: skip them before the costlier distance lookup.
        const int s = nearest.getValue(openvdb::Coord::round(at));
        if (s < 0 || group[size_t(s)] < 0) continue;
        const double d = openvdb::tools::BoxSampler::sample(sdf, at);
        if (d > 0.0 || d < -0.1) continue;
        Tally& t = tallies[size_t(group[size_t(s)])];
        const Cmykw mix = profile.cmykw.lookup(glm::dvec3(samples[size_t(s)].target));
        for (int m = 0; m < kMixingMaterials; ++m) {
          t.expected[size_t(m)] += mix[size_t(m)];
          if (label->second == mixing_index[m]) t.measured[size_t(m)] += 1.0;
        }
        ++t.voxels;
      }
  }
  EXPECT_GE(colours_seen.size(), 3u);
  int regions_checked = 0;
  for (const Tally& t : tallies) {
    if (t.voxels < 5000) continue;
    ++regions_checked;
    for (int m = 0; m < kMixingMaterials; ++m)
      EXPECT_NEAR(t.measured[size_t(m)] / double(t.voxels),
                  t.expected[size_t(m)] / double(t.voxels), 0.05)
          << "material " << m << " over " << t.voxels << " shell voxels";
  }
  EXPECT_GE(regions_checked, 1);
  std::printf("checked %d uniform regions of the outer 0.1 mm\n", regions_checked);
}

TEST(DirectPrint, Duck) {
  UNSCATTER_SHARED_DATA(data);
  check_direct_print(data / "meshes/duck/Duck.glb", "");
}

TEST(DirectPrint, Spot) {
  UNSCATTER_SHARED_DATA(data);
  check_direct_print(data / "meshes/spot/spot.obj", "");
}

// One-line error, non-zero exit, and no output folder (not even a partial one).
void expect_refused(const std::string& args, const fs::path& out, const std::string& needle) {
  std::string log;
  const int rc = testing::run_unscatter(args + " --out '" + out.string() + "' --quiet", &log);
  EXPECT_NE(rc, 0) << log;
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 1) << log;
  EXPECT_NE(log.find(needle), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(fs::path(out.string() + ".partial")));
}

TEST(DirectPrint, TruncatedGlbIsRefused) {
  UNSCATTER_SHARED_DATA(data);
  testing::TempDir dir;
  std::ifstream in(data / "meshes/duck/Duck.glb", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), {});
  const fs::path cut = dir.path / "cut.glb";
  std::ofstream(cut, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size() / 3));
  expect_refused("print '" + cut.string() + "' --size-mm 30", dir.path / "out", "cut.glb");
}

TEST(DirectPrint, OpenMeshIsRefusedWithTheNumberOfOpenEdges) {
  testing::TempDir dir;
  const fs::path obj = dir.path / "open.obj";
  std::ofstream(obj)
      << "v 0 0 0\nv 10 0 0\nv 10 10 0\nv 0 10 0\nv 0 0 10\nv 10 0 10\nv 10 10 10\nv 0 10 10\n"
         "f 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\nf 2 3 7\nf 2 7 6\n"
         "f 3 4 8\nf 3 8 7\n";  // the -x side is missing
  expect_refused("print '" + obj.string() + "' --up z", dir.path / "out", "4 open edges");
}

TEST(DirectPrint, ObjectLargerThanTheTrayIsRefused) {
  UNSCATTER_SHARED_DATA(data);
  testing::TempDir dir;
  expect_refused("print '" + (data / "meshes/duck/Duck.glb").string() + "' --size-mm 600",
                 dir.path / "out", "larger than the tray");
}

TEST(DirectPrint, MissingTextureWarnsAndPrintsTheFallbackColour) {
  testing::TempDir dir;
  const fs::path obj = dir.path / "cube.obj";
  std::ofstream(dir.path / "cube.mtl") << "newmtl red\nKd 0.8 0.05 0.05\nmap_Kd gone.png\n";
  std::ofstream(obj) << "mtllib cube.mtl\nusemtl red\n"
                        "v 0 0 0\nv 4 0 0\nv 4 4 0\nv 0 4 0\nv 0 0 4\nv 4 0 4\nv 4 4 4\nv 0 4 4\n"
                        "f 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\nf 2 3 7\nf 2 7 6\n"
                        "f 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\n";
  std::string log;
  const fs::path out = dir.path / "out";
  ASSERT_EQ(testing::run_unscatter("print '" + obj.string() + "' --up z --mode direct --out '" +
                                       out.string() + "' --quiet",
                                   &log),
            0)
      << log;
  EXPECT_NE(log.find("gone.png"), std::string::npos) << log;
  // The outer layers must carry the red Kd: magenta and yellow, hardly any cyan.
  const PrinterProfile profile = j750();
  const auto files = slice_files(out);
  const RgbImage mid = read_png(files[files.size() / 2 > 80 ? 80 : files.size() / 2]);
  std::map<std::array<uint8_t, 3>, int> counts;
  for (size_t p = 0; p < mid.pixels.size(); p += 3)
    ++counts[{mid.pixels[p], mid.pixels[p + 1], mid.pixels[p + 2]}];
  const auto label = [&](MaterialRole r) { return profile.material(r).label; };
  EXPECT_GT(counts[label(MaterialRole::Magenta)], 100);
  EXPECT_GT(counts[label(MaterialRole::Magenta)], 5 * counts[label(MaterialRole::Cyan)]);
}

TEST(DirectPrint, ExistingOutputNeedsForce) {
  testing::TempDir dir;
  const fs::path out = dir.path / "out";
  fs::create_directories(out);
  std::string log;
  EXPECT_NE(testing::run_unscatter("print nothing.obj --out '" + out.string() + "'", &log), 0);
  EXPECT_NE(log.find("already exists"), std::string::npos) << log;
}

}  // namespace
}  // namespace unscatter

namespace unscatter {
namespace {

TEST(DirectPrint, SameBytesWithOneAndTwoThreadsAndDemoModelPrints) {
  testing::TempDir dir;
  std::string log;
  ASSERT_EQ(
      testing::run_unscatter("demo-model --out '" + (dir.path / "model").string() + "'", &log), 0)
      << log;
  const std::string model = (dir.path / "model" / "demo.obj").string();
  for (int threads : {1, 2}) {
    const std::string out = (dir.path / ("t" + std::to_string(threads))).string();
    ASSERT_EQ(testing::run_unscatter("print '" + model +
                                         "' --up z --size-mm 8 --mode direct --quiet --threads " +
                                         std::to_string(threads) + " --out '" + out + "'",
                                     &log),
              0)
        << log;
  }
  const auto a = slice_files(dir.path / "t1"), b = slice_files(dir.path / "t2");
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GE(a.size(), 30u);
  for (size_t i = 0; i < a.size(); ++i) {
    std::ifstream fa(a[i], std::ios::binary), fb(b[i], std::ios::binary);
    const std::string sa((std::istreambuf_iterator<char>(fa)), {}),
        sb((std::istreambuf_iterator<char>(fb)), {});
    ASSERT_EQ(sa, sb) << a[i].filename();
  }
}

}  // namespace
}  // namespace unscatter
