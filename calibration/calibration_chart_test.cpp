// The calibration chart: patches large enough to measure, apart and on the tray; every patch's
// voxels are what its CSV row says (mixture fractions, layer thickness over its base, the coat
// on top); numbers are set into the base; the slices do not depend on the thread count.
#include "calibration/calibration_chart.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>

#include "core/common/error.h"
#include "core/common/thread_limit.h"
#include "formats/png_image.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {

// What the tests read of the slices, gathered as they come (the whole stack would be 0.7 GB).
struct Probe {
  std::vector<std::vector<uint8_t>> centre;  // per patch, per slice: the patch centre's label
  std::vector<std::array<double, kMixingMaterials>> fractions;  // per patch: its body's mixture
  std::vector<double> body_voxels;                              // per patch
  std::vector<uint8_t> corner;                                  // per slice: voxel (1, 1)
  std::vector<size_t> black;                                    // per slice: black voxels
  std::vector<size_t> hash;                                     // per slice: of its labels
};

Probe probe(const CalibrationChart& chart, const PrinterProfile& profile) {
  const PrinterGrid& g = chart.printer;
  const CalibrationChartOptions& o = chart.options;
  Probe out;
  out.centre.assign(chart.patches.size(), std::vector<uint8_t>(size_t(g.nz), 0));
  out.fractions.assign(chart.patches.size(), {});
  out.body_voxels.assign(chart.patches.size(), 0.0);
  out.corner.assign(size_t(g.nz), 0);
  out.black.assign(size_t(g.nz), 0);
  out.hash.assign(size_t(g.nz), 0);
  const int k0 = int(std::ceil(o.base_mm / g.layer_mm)) + 1;
  const int k1 = int(std::floor((o.base_mm + o.height_mm) / g.layer_mm)) - 1;
  std::mutex mutex;
  halftone_calibration_chart(chart, profile, [&](const MaterialSlice& s) {
    auto at = [&](int i, int j) {
      return s.labels[size_t(g.ny - 1 - j) * size_t(g.nx) + size_t(i)];
    };
    const size_t k = size_t(s.index);
    std::lock_guard<std::mutex> lock(mutex);
    out.hash[k] = std::hash<std::string>()(std::string(s.labels.begin(), s.labels.end()));
    out.corner[k] = at(1, 1);
    for (uint8_t label : s.labels)
      out.black[k] += label == profile.material_index(MaterialRole::Black);
    for (size_t n = 0; n < chart.patches.size(); ++n) {
      const CalibrationPatch& p = chart.patches[n];
      // The patch's inner region, 1 mm in from its edges.
      const int i0 = int((p.x_mm + 1.0) / g.pitch_x_mm);
      const int i1 = int((p.x_mm + o.patch_mm - 1.0) / g.pitch_x_mm);
      const int j0 = int((p.y_mm + 1.0) / g.pitch_y_mm);
      const int j1 = int((p.y_mm + o.patch_mm - 1.0) / g.pitch_y_mm);
      out.centre[n][k] = at((i0 + i1) / 2, (j0 + j1) / 2);
      if (p.layer || s.index < k0 || s.index >= k1) continue;
      for (int j = j0; j < j1; ++j)
        for (int i = i0; i < i1; ++i) {
          const uint8_t label = at(i, j);
          for (int m = 0; m < kMixingMaterials; ++m)
            out.fractions[n][size_t(m)] += label == profile.material_index(MaterialRole(m));
          out.body_voxels[n] += 1.0;
        }
    }
  });
  for (size_t n = 0; n < chart.patches.size(); ++n)
    for (double& f : out.fractions[n]) f /= std::max(1.0, out.body_voxels[n]);
  return out;
}

TEST(CalibrationChart, PatchesAreMeasurableApartAndOnTheTray) {
  const PrinterProfile profile = testing::shipped_profile("j750");
  const CalibrationChart chart = make_calibration_chart(profile);
  ASSERT_EQ(chart.patches.size(), 85u);  // 1 + 16 + 24 mixtures, 20 + 20 + 4 layers
  int layers_on_black = 0, colorchecker = 0;
  for (size_t a = 0; a < chart.patches.size(); ++a) {
    const CalibrationPatch& p = chart.patches[a];
    EXPECT_EQ(p.id, int(a) + 1);
    EXPECT_GE(chart.options.patch_mm, 6.0);
    EXPECT_LE(p.x_mm + chart.options.patch_mm, chart.plate_x_mm);
    EXPECT_GE(p.y_mm - chart.options.label_mm, 0.0);
    for (size_t b = 0; b < a; ++b) {
      const CalibrationPatch& q = chart.patches[b];
      const bool apart =
          p.x_mm + chart.options.patch_mm <= q.x_mm || q.x_mm + chart.options.patch_mm <= p.x_mm ||
          p.y_mm + chart.options.patch_mm <= q.y_mm || q.y_mm + chart.options.patch_mm <= p.y_mm;
      EXPECT_TRUE(apart) << p.name << " overlaps " << q.name;
    }
    if (!p.layer) {
      float sum = 0.0f;
      for (float f : p.mixture) sum += f;
      EXPECT_NEAR(sum, 1.0f, 1e-5f) << p.name;
      EXPECT_TRUE(std::isfinite(p.model_linear_rgb[0])) << p.name;
    }
    layers_on_black += p.layer && p.base == MaterialRole::Black;
    colorchecker += p.name.rfind("colorchecker", 0) == 0;
  }
  EXPECT_EQ(layers_on_black, 20);  // C, M, Y, clear, white x 4
  EXPECT_EQ(colorchecker, 24);
  EXPECT_LE(chart.plate_x_mm, profile.tray_mm[0]);
  EXPECT_LE(chart.plate_y_mm, profile.tray_mm[1]);
  // The CSV: a header and one row per patch.
  const std::string csv = calibration_chart_csv(chart, profile);
  EXPECT_EQ(size_t(std::count(csv.begin(), csv.end(), '\n')), chart.patches.size() + 1);
  EXPECT_NE(csv.find("\"cyan 0.25 mm on black\""), std::string::npos);
  CalibrationChartOptions small;
  small.patch_mm = 5.0;
  EXPECT_THROW(make_calibration_chart(profile, small), InputError);
}

TEST(CalibrationChart, VoxelsAreWhatThePatchesSay) {
  const PrinterProfile profile = testing::shipped_profile("j750");
  const CalibrationChart chart = make_calibration_chart(profile);
  const PrinterGrid& g = chart.printer;
  const CalibrationChartOptions& o = chart.options;
  const Probe got = probe(chart, profile);
  auto index = [&](MaterialRole r) { return uint8_t(profile.material_index(r)); };
  const int top = int(std::floor((o.base_mm + o.height_mm) / g.layer_mm));  // first coat slice
  for (size_t n = 0; n < chart.patches.size(); ++n) {
    const CalibrationPatch& p = chart.patches[n];
    SCOPED_TRACE(p.name);
    const std::vector<uint8_t>& column = got.centre[n];
    EXPECT_EQ(column[size_t(top + 1)], index(MaterialRole::Clear));
    EXPECT_EQ(column.back(), index(MaterialRole::Clear));  // the coat reaches the last slice
    EXPECT_EQ(column[0], index(MaterialRole::White));      // the plate
    if (p.layer) {
      // The layer's slices at the centre, counted down from the coat: its thickness to a layer.
      int layer_slices = 0;
      for (int k = top - 1; k >= 0 && column[size_t(k)] == index(p.layer_material); --k)
        ++layer_slices;
      EXPECT_NEAR(layer_slices * g.layer_mm, p.layer_mm, g.layer_mm);
      EXPECT_EQ(column[size_t(top - layer_slices - 2)], index(p.base));
      continue;
    }
    // The body's mean mixture: error diffusion keeps it within 0.02 of the patch's (the body
    // holds ~1 M voxels; 0.02 is below the chart's smallest step, 12.5 % to 25 %).
    for (int m = 0; m < kMixingMaterials; ++m)
      EXPECT_NEAR(got.fractions[n][size_t(m)], p.mixture[size_t(m)], 0.02) << "material " << m;
  }
  // Numbers set into the base's top: black there, none lower in the plate; nothing above the
  // base between the patches.
  const int base_top = int(std::floor(o.base_mm / g.layer_mm)) - 1;
  EXPECT_GT(got.black[size_t(base_top)], 1000u);
  EXPECT_EQ(got.black[0], 0u);
  EXPECT_EQ(got.corner[0], index(MaterialRole::White));
  EXPECT_EQ(got.corner[size_t(base_top + 3)], kEmptyVoxel);
}

TEST(CalibrationChart, SameSlicesWithOneThread) {
  const PrinterProfile profile = testing::shipped_profile("j750");
  CalibrationChartOptions options;
  options.height_mm = 1.0;
  const CalibrationChart chart = make_calibration_chart(profile, options);
  const Probe two = probe(chart, profile);
  auto limit = limit_threads(1);
  const Probe one = probe(chart, profile);
  EXPECT_EQ(one.hash, two.hash);
}

// The command: a job folder whose slices open as PNGs at the printer's pitch, its CSV, and its
// manifest; a patch under 6 mm is refused and nothing is written.
TEST(CalibrationChart, CommandWritesAPrintableJobFolder) {
  testing::TempDir dir;
  const std::filesystem::path out = dir.path / "chart";
  std::string log;
  ASSERT_EQ(testing::run_unscatter(
                "calibration-chart --profile j750 --quiet --out '" + out.string() + "'", &log),
            0)
      << log;
  std::ifstream manifest_file(out / "job.json");
  const nlohmann::json manifest = nlohmann::json::parse(manifest_file);
  EXPECT_EQ(manifest["calibration_chart"]["patches"], 85);
  const auto slices = testing::slice_files(out);
  ASSERT_EQ(slices.size(), size_t(manifest["slice_count"].get<int>()));
  const RgbImage first = read_png(slices.front());
  EXPECT_EQ(first.width, manifest["voxels"][0].get<int>());
  EXPECT_EQ(first.height, manifest["voxels"][1].get<int>());
  EXPECT_EQ(first.pixels_per_metre_x, 23622u);
  EXPECT_EQ(first.pixels_per_metre_y, 11811u);
  std::ifstream csv(out / "patches.csv");
  std::string line;
  int rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, 86);
  const std::filesystem::path bad = dir.path / "bad";
  EXPECT_NE(
      testing::run_unscatter("calibration-chart --patch-mm 5 --out '" + bad.string() + "'", &log),
      0);
  EXPECT_FALSE(std::filesystem::exists(bad));
}

}  // namespace
}  // namespace unscatter
