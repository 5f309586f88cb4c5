// Tray jobs through the `unscatter` binary: three models of three formats from a job file each
// keep the voxels they have printed alone, at their place; overlaps, parts off the tray and bad
// job files are refused by name and leave nothing; Ctrl-C leaves nothing.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "formats/png_image.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {

namespace fs = std::filesystem;

nlohmann::json read_json(const fs::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
}

struct Model {
  fs::path path;
  double x_mm, y_mm;
};

// Three models, three readers (glTF, OBJ, 3MF), set at chosen places on the tray; the tray's
// slices hold each part's own slices at its voxel offset and nothing else.
TEST(TrayJob, ThreeFormatsFromAJobFileKeepTheVoxelsTheyPrintAlone) {
  UNSCATTER_SHARED_DATA(data);
  testing::TempDir dir;
  const std::vector<Model> models = {
      {data / "meshes/duck/Duck.glb", 20.0, 30.0},
      {data / "meshes/mug/mug.obj", 2.0, 2.0},
      {testing::source_dir() / "tests/data/3mf/sphere_logo.3mf", 40.5, 3.3}};
  nlohmann::json parts = nlohmann::json::array();
  for (const Model& m : models)
    parts.push_back({{"model", m.path.string()}, {"position_mm", {m.x_mm, m.y_mm}}});
  write_text(dir.path / "tray.json",
             nlohmann::json({{"format", "unscatter-tray/1"}, {"parts", parts}}).dump(2));
  const std::string common = " --mode direct --size-mm 8 --quiet";
  std::string log;
  ASSERT_EQ(testing::run_unscatter("print --job '" + (dir.path / "tray.json").string() +
                                       "' --out '" + (dir.path / "tray").string() + "'" + common,
                                   &log),
            0)
      << log;
  const nlohmann::json manifest = read_json(dir.path / "tray" / "job.json");
  ASSERT_EQ(manifest.at("parts").size(), 3u);
  EXPECT_EQ(manifest.at("part_count"), 3);
  const int tray_w = manifest["voxels"][0], tray_h = manifest["voxels"][1];
  const auto tray_slices = testing::slice_files(dir.path / "tray");
  ASSERT_EQ(tray_slices.size(), size_t(manifest["slice_count"].get<int>()));

  // Each part's window on the tray, from its own print.
  std::vector<uint8_t> covered(size_t(tray_w) * size_t(tray_h), 0);
  std::vector<std::vector<fs::path>> alone(models.size());
  std::vector<std::array<int, 2>> offsets(models.size());
  for (size_t i = 0; i < models.size(); ++i) {
    SCOPED_TRACE(models[i].path.filename().string());
    const fs::path out = dir.path / ("alone" + std::to_string(i));
    ASSERT_EQ(
        testing::run_unscatter(
            "print '" + models[i].path.string() + "' --out '" + out.string() + "'" + common, &log),
        0)
        << log;
    const nlohmann::json own = read_json(out / "job.json");
    const nlohmann::json& part = manifest["parts"][i];
    EXPECT_EQ(part.at("voxels"), own.at("voxels"));
    const nlohmann::json& copy = part.at("copies").at(0);
    offsets[i] = {copy["voxel_offset"][0].get<int>(), copy["voxel_offset"][1].get<int>()};
    // The position asked for, to the nearest voxel.
    EXPECT_NEAR(copy["position_mm"][0].get<double>(), models[i].x_mm, 0.0212);
    EXPECT_NEAR(copy["position_mm"][1].get<double>(), models[i].y_mm, 0.0424);
    // Its voxel counts are its own print's.
    EXPECT_EQ(part.at("materials"), own.at("materials"));
    alone[i] = testing::slice_files(out);
  }
  size_t material_pixels = 0;
  for (size_t k = 0; k < tray_slices.size(); ++k) {
    const RgbImage tray = read_png(tray_slices[k]);
    ASSERT_EQ(tray.width, tray_w);
    ASSERT_EQ(tray.height, tray_h);
    std::vector<uint8_t> want(tray.pixels.size(), 0);  // black: no material
    for (size_t i = 0; i < models.size(); ++i) {
      if (k >= alone[i].size()) continue;
      const RgbImage own = read_png(alone[i][k]);
      const int top = tray_h - (offsets[i][1] + own.height);
      for (int r = 0; r < own.height; ++r)
        std::copy_n(own.pixels.begin() + 3 * ptrdiff_t(r) * own.width, 3 * own.width,
                    want.begin() + 3 * (ptrdiff_t(top + r) * tray_w + offsets[i][0]));
    }
    ASSERT_EQ(tray.pixels, want) << tray_slices[k].filename();
    for (size_t p = 0; p < want.size(); p += 3)
      material_pixels += want[p] | want[p + 1] | want[p + 2];
  }
  EXPECT_GT(material_pixels, 0u);
  // Each part's reports and the tray's pHYs.
  EXPECT_TRUE(
      fs::is_directory(dir.path / "tray" / manifest["parts"][1]["folder"].get<std::string>()));
  const RgbImage first = read_png(tray_slices.front());
  EXPECT_EQ(first.pixels_per_metre_x, 23622u);  // 600 DPI
  EXPECT_EQ(first.pixels_per_metre_y, 11811u);  // 300 DPI
}

void expect_refused(const std::string& args, const fs::path& out, const std::string& needle) {
  std::string log;
  EXPECT_EQ(testing::run_unscatter(args + " --out '" + out.string() + "' --quiet", &log), 1) << log;
  EXPECT_NE(log.find(needle), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(fs::path(out.string() + ".partial")));
}

TEST(TrayJob, OverlapsPartsOffTheTrayAndBadJobFilesAreRefusedByName) {
  testing::TempDir dir;
  std::string log;
  ASSERT_EQ(testing::run_unscatter("demo-model --out '" + (dir.path / "m").string() + "'", &log), 0)
      << log;
  const std::string model = (dir.path / "m" / "demo.obj").string();
  auto job = [&](const std::string& name, const nlohmann::json& doc) {
    write_text(dir.path / name, doc.dump());
    return "print --job '" + (dir.path / name).string() + "' --mode direct --up z --size-mm 6";
  };
  const fs::path out = dir.path / "out";
  expect_refused(job("overlap.json", {{"parts",
                                       {{{"model", model}, {"position_mm", {10, 10}}},
                                        {{"model", model}, {"position_mm", {14, 12}}}}}}),
                 out, "demo.obj (part 2) overlaps demo.obj (part 1)");
  expect_refused(job("off.json", {{"parts", {{{"model", model}, {"position_mm", {488, 10}}}}}}),
                 out, "demo.obj (part 1): leaves the tray");
  expect_refused(job("key.json", {{"parts", {{{"model", model}, {"positon_mm", {1, 1}}}}}}), out,
                 "key.json: parts[0].positon_mm: unknown key");
  // A position that would wrap around when rounded to voxels, a zero scale, unknown units.
  expect_refused(job("far.json", {{"parts", {{{"model", model}, {"position_mm", {1.8e8, 1}}}}}}),
                 out, "demo.obj (part 1): position");
  expect_refused(job("zero.json", {{"parts", {{{"model", model}, {"scale", 0}}}}}), out,
                 "zero.json: parts[0].scale: must not be zero");
  expect_refused(job("units.json", {{"parts", {{{"model", model}, {"units", "ft"}}}}}), out,
                 "units.json: parts[0].units");
  expect_refused(job("unplaced.json", {{"parts", {{{"model", model}}}}}), out,
                 "parts[0]: no position_mm");
  expect_refused(job("count.json",
                     {{"parts", {{{"model", model}, {"count", 2}, {"positions_mm", {{1, 1}}}}}}}),
                 out, "parts[0].positions_mm: must hold one [x, y] per copy (2)");
  // Too many copies for the tray when arranged: the first that does not fit is named.
  expect_refused(
      job("many.json",
          {{"arrange", true}, {"parts", {{{"model", model}, {"size_mm", 20}, {"count", 500}}}}}),
      out, "does not fit on the tray");
}

// Several models on the command line are arranged; copies from a job file share one run.
TEST(TrayJob, ArrangedCopiesLieApartAndShareTheirVoxelCounts) {
  testing::TempDir dir;
  std::string log;
  ASSERT_EQ(testing::run_unscatter("demo-model --out '" + (dir.path / "m").string() + "'", &log), 0)
      << log;
  const std::string model = (dir.path / "m" / "demo.obj").string();
  write_text(dir.path / "copies.json",
             nlohmann::json({{"arrange", true},
                             {"gap_mm", 2.0},
                             {"parts", {{{"model", model}, {"count", 3}, {"rotation_deg", 90}}}}})
                 .dump());
  const fs::path out = dir.path / "copies";
  ASSERT_EQ(testing::run_unscatter("print --job '" + (dir.path / "copies.json").string() +
                                       "' --mode direct --up z --size-mm 6 --quiet --out '" +
                                       out.string() + "'",
                                   &log),
            0)
      << log;
  const nlohmann::json manifest = read_json(out / "job.json");
  ASSERT_EQ(manifest["parts"].size(), 1u);  // one job, three copies
  const nlohmann::json& copies = manifest["parts"][0]["copies"];
  ASSERT_EQ(copies.size(), 3u);
  const int nx = manifest["parts"][0]["voxels"][0];
  for (size_t c = 1; c < copies.size(); ++c)
    EXPECT_GE(copies[c]["voxel_offset"][0].get<int>() - copies[c - 1]["voxel_offset"][0].get<int>(),
              nx + int(2.0 / (25.4 / 600)));
  EXPECT_EQ(manifest["parts"][0]["settings"]["placement"]["rotation_deg"], 90.0);
  for (size_t m = 0; m < manifest["materials"].size(); ++m)
    EXPECT_EQ(manifest["materials"][m]["voxels"].get<uint64_t>(),
              3 * manifest["parts"][0]["materials"][m]["voxels"].get<uint64_t>());
}

// Ctrl-C during a tray (two 60 mm Ducks, one thread): exit 130, no folder of either name.
TEST(TrayJob, CtrlCLeavesNothing) {
  UNSCATTER_SHARED_DATA(data);
  testing::TempDir dir;
  const fs::path out = dir.path / "tray";
  const std::string duck = "'" + (data / "meshes/duck/Duck.glb").string() + "'";
  std::string log;
  const int rc = testing::run_unscatter("print " + duck + " " + duck +
                                            " --mode direct --size-mm 60 --threads 1 --out '" +
                                            out.string() + "'",
                                        &log, "timeout --preserve-status -s INT 3");
  EXPECT_EQ(rc, 130) << log;
  EXPECT_NE(log.find("cancelled"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(fs::path(out.string() + ".partial")));
}

}  // namespace
}  // namespace unscatter
