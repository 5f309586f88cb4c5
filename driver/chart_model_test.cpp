// Test charts: written as GLB, read back by the project's own glTF reader, and checked for
// size, closedness, texture content at the features the json names, and the json itself.
#include "driver/chart_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <set>
#include <sstream>
#include <string>

#include "core/color/color.h"
#include "core/common/error.h"
#include "core/scene/mesh_topology.h"
#include "formats/chart_json.h"
#include "formats/gltf_writer.h"
#include "formats/mesh_io.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::read_file;
using testing::TempDir;

/// A chart as written and read back.
struct WrittenChart {
  ChartModel model;
  Scene scene;
  json description;
  std::vector<std::string> warnings;
};

WrittenChart write_and_load(const fs::path& glb, const std::string& kind, double extent_mm,
                            double thickness_mm = 5.0) {
  WrittenChart chart;
  chart.model = build_chart(chart_spec(kind, extent_mm, thickness_mm));
  write_chart(chart.model, glb);
  Diagnostics diagnostics;
  chart.scene = load_mesh(glb, diagnostics);
  chart.warnings = diagnostics.warnings();
  chart.description = json::parse(read_file(chart_json_path(glb)));
  return chart;
}

/// Millimetres per scene unit (glTF: 1000).
double unit_mm(const Scene& scene) {
  return scene.native_unit_mm.value_or(1.0);
}

/// The linear colour of the upward-facing (`downward`: downward-facing) surface above chart
/// point (x, z) [mm], or nothing when no such triangle lies there.
std::optional<glm::vec3> top_colour(const Scene& scene, double x_mm, double z_mm,
                                    bool downward = false) {
  const glm::dvec2 q(x_mm / unit_mm(scene), z_mm / unit_mm(scene));
  const auto cross2 = [](glm::dvec2 a, glm::dvec2 b) { return a.x * b.y - a.y * b.x; };
  for (size_t t = 0; t < scene.triangles.size(); ++t) {
    const glm::uvec3& tri = scene.triangles[t];
    const glm::dvec3 p0(scene.positions[tri.x]), p1(scene.positions[tri.y]),
        p2(scene.positions[tri.z]);
    const glm::dvec3 n = glm::cross(p1 - p0, p2 - p0);
    if (!((downward ? -n.y : n.y) > 0.1 * glm::length(n))) continue;
    const glm::dvec2 a(p0.x, p0.z), v0 = glm::dvec2(p1.x, p1.z) - a,
                                    v1 = glm::dvec2(p2.x, p2.z) - a, v2 = q - a;
    const double d = cross2(v0, v1);
    if (d == 0.0) continue;
    const double beta = cross2(v2, v1) / d, gamma = cross2(v0, v2) / d;
    const double alpha = 1.0 - beta - gamma;
    if (alpha < -1e-9 || beta < -1e-9 || gamma < -1e-9) continue;
    return surface_color(scene, t, glm::vec3(float(alpha), float(beta), float(gamma)));
  }
  return std::nullopt;
}

void expect_colour(const Scene& scene, double x_mm, double z_mm, const glm::dvec3& expected,
                   const std::string& what, bool downward = false) {
  const std::optional<glm::vec3> c = top_colour(scene, x_mm, z_mm, downward);
  ASSERT_TRUE(c.has_value()) << what << ": no upward surface at (" << x_mm << ", " << z_mm << ")";
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR((*c)[k], expected[k], 1e-3)
        << what << " at (" << x_mm << ", " << z_mm << "), channel " << k;
}

const glm::dvec3 kBlackLinear(0.0), kWhiteLinear(1.0);

/// The json's feature with `id`, or null.
const json* find_feature(const json& description, const std::string& id) {
  for (const json& f : description.at("features"))
    if (f.at("id") == id) return &f;
  return nullptr;
}

std::array<double, 4> rect_of(const json& feature) {
  const json& r = feature.at("rect_mm");
  return {r.at(0).get<double>(), r.at(1).get<double>(), r.at(2).get<double>(),
          r.at(3).get<double>()};
}

bool rect_inside(const std::array<double, 4>& r, double half) {
  return r[0] >= -half - 1e-9 && r[1] >= -half - 1e-9 && r[2] <= half + 1e-9 && r[3] <= half + 1e-9;
}

void expect_closed(const Scene& scene, const std::string& what) {
  const WeldedMesh welded = weld_mesh(scene);
  EXPECT_EQ(welded.open_edges, 0u) << what;
  EXPECT_EQ(welded.nonmanifold_edges, 0u) << what;
  EXPECT_EQ(welded.degenerate, 0u) << what;
  EXPECT_GT(welded.signed_volume, 0.0) << what << ": triangles must wind outwards";
}

void expect_bounds_mm(const Scene& scene, glm::dvec3 lo, glm::dvec3 hi, double tolerance) {
  const Bounds b = scene_bounds(scene);
  const double mm = unit_mm(scene);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(b.min[k] * mm, lo[k], tolerance) << "axis " << k;
    EXPECT_NEAR(b.max[k] * mm, hi[k], tolerance) << "axis " << k;
  }
}

/// Checks the colours of the central features, which every chart keeps.
void expect_central_features(const Scene& scene) {
  // line_pairs_0p5mm: black lines of 0.25 mm from x = -3, white between.
  expect_colour(scene, -2.875, 0.0, kBlackLinear, "first black line of the 0.5 mm pairs");
  expect_colour(scene, -2.625, 0.0, kWhiteLinear, "first white line of the 0.5 mm pairs");
  expect_colour(scene, -0.375, 2.0, kBlackLinear, "last black line of the 0.5 mm pairs");
  expect_colour(scene, -0.125, -2.0, kWhiteLinear, "last white line of the 0.5 mm pairs");
  // edge: black where z < 0.
  expect_colour(scene, 1.75, -1.0, kBlackLinear, "dark side of the edge");
  expect_colour(scene, 1.75, 1.0, kWhiteLinear, "light side of the edge");
  expect_colour(scene, 0.25, 0.0, kWhiteLinear, "background between lines and edge");
}

// ---- the ColorChecker values ---------------------------------------------------------------

TEST(ChartModel, ColorCheckerMatchesSharedTsv) {
  UNSCATTER_SHARED_DATA(data);
  std::ifstream tsv(data / "reference" / "colorchecker_srgb.tsv");
  ASSERT_TRUE(tsv) << "colorchecker_srgb.tsv not found under " << data;
  const auto& patches = colorchecker_patches();
  std::string line;
  size_t rows = 0;
  while (std::getline(tsv, line)) {
    if (line.empty() || line[0] == '#') continue;  // "# patch<TAB>name<TAB>srgb_hex"
    std::istringstream fields(line);
    std::string index, name, hex;
    ASSERT_TRUE(std::getline(fields, index, '\t') && std::getline(fields, name, '\t') &&
                std::getline(fields, hex, '\t'))
        << line;
    ASSERT_LT(rows, patches.size()) << "more than 24 patches in the TSV";
    const ColorCheckerPatch& p = patches[rows];
    EXPECT_EQ(std::stoi(index), p.index) << line;
    EXPECT_EQ(name, p.name) << line;
    ASSERT_EQ(hex.size(), 7u) << line;
    ASSERT_EQ(hex[0], '#') << line;
    for (int c = 0; c < 3; ++c)
      EXPECT_EQ(std::stoi(hex.substr(size_t(1 + 2 * c), 2), nullptr, 16), int(p.srgb[size_t(c)]))
          << p.name << " channel " << c;
    ++rows;
  }
  EXPECT_EQ(rows, patches.size());
}

// ---- the layout ----------------------------------------------------------------------------

TEST(ChartModel, LayoutPutsTheReducedFeaturesInTheCentre) {
  const std::vector<ChartFeature> layout = chart_layout();
  std::set<std::string> ids;
  size_t patches = 0;
  for (size_t i = 0; i < layout.size(); ++i) {
    const ChartFeature& f = layout[i];
    const auto& r = f.rect_mm;
    EXPECT_TRUE(ids.insert(f.id).second) << "duplicate id " << f.id;
    EXPECT_LT(r[0], r[2]) << f.id;
    EXPECT_LT(r[1], r[3]) << f.id;
    // Inside the chart with a margin, so that no feature touches the slab's side faces.
    EXPECT_TRUE(rect_inside(r, kChartSizeMm / 2 - 0.5)) << f.id;
    // On the texel grid.
    for (const double v : r)
      EXPECT_NEAR(v * kChartTexelsPerMm, std::round(v * kChartTexelsPerMm), 1e-9) << f.id;
    const bool central = f.id == "line_pairs_0p5mm" || f.id == "edge";
    const bool in_centre = rect_inside(r, 3.0);
    // Outside the centre means not overlapping the open central square at all.
    const bool clear_of_centre = r[2] <= -3 || r[0] >= 3 || r[3] <= -3 || r[1] >= 3;
    if (central)
      EXPECT_TRUE(in_centre) << f.id;
    else
      EXPECT_TRUE(clear_of_centre) << f.id << " must lie outside the central 6 x 6 mm";
    if (f.kind == ChartFeatureKind::LinePairs) {
      const double length = f.orientation == 'x' ? r[2] - r[0] : r[3] - r[1];
      EXPECT_NEAR(length / f.period_mm, std::round(length / f.period_mm), 1e-9)
          << f.id << ": whole periods";
      EXPECT_GE(length / f.period_mm, 4.0) << f.id;
    }
    if (f.kind == ChartFeatureKind::Patch) {
      ++patches;
      EXPECT_GE(r[2] - r[0], 2.0 - 1e-9) << f.id;
      EXPECT_GE(r[3] - r[1], 2.0 - 1e-9) << f.id;
    }
    for (size_t j = 0; j < i; ++j) {
      const auto& s = layout[j].rect_mm;
      const bool apart = r[2] <= s[0] || s[2] <= r[0] || r[3] <= s[1] || s[3] <= r[1];
      EXPECT_TRUE(apart) << f.id << " overlaps " << layout[j].id;
    }
  }
  EXPECT_EQ(patches, 24u);
  for (const char* id : {"line_pairs_0p25mm", "line_pairs_0p5mm", "line_pairs_1mm", "edge"})
    EXPECT_EQ(ids.count(id), 1u) << id;
  // The 0.5 mm pairs cover at least 3 x 6 mm.
  for (const ChartFeature& f : layout)
    if (f.id == "line_pairs_0p5mm") {
      const double w = f.rect_mm[2] - f.rect_mm[0], h = f.rect_mm[3] - f.rect_mm[1];
      EXPECT_GE(std::min(w, h), 3.0 - 1e-9);
      EXPECT_GE(std::max(w, h), 6.0 - 1e-9);
      EXPECT_DOUBLE_EQ(f.period_mm, 0.5);
    }
}

// ---- the slab ------------------------------------------------------------------------------

TEST(ChartModel, SlabReadsBackWithItsSizeTextureAndFeatures) {
  TempDir dir;
  const WrittenChart chart = write_and_load(dir.path / "slab.glb", "slab", 20.0, 5.0);
  const Scene& s = chart.scene;
  EXPECT_TRUE(chart.warnings.empty()) << chart.warnings.front();
  ASSERT_GT(s.triangles.size(), 0u);
  EXPECT_EQ(s.triangles.size(), 12u);
  ASSERT_TRUE(s.native_unit_mm.has_value());
  EXPECT_EQ(*s.native_unit_mm, 1000.0);
  expect_bounds_mm(s, {-10, 0, -10}, {10, 5, 10}, 1e-4);
  expect_closed(s, "slab");
  ASSERT_EQ(s.textures.size(), 1u);
  EXPECT_EQ(s.textures[0].width, 800);
  EXPECT_EQ(s.textures[0].height, 808);
  // No .partial file is left behind.
  for (const auto& entry : fs::directory_iterator(dir.path))
    EXPECT_EQ(entry.path().string().find(".partial"), std::string::npos) << entry.path();

  expect_central_features(s);
  expect_colour(s, -7.5 + 0.0625, 0.0, kBlackLinear, "first black line of the 0.25 mm pairs");
  expect_colour(s, -7.5 + 0.1875, 0.0, kWhiteLinear, "first white line of the 0.25 mm pairs");
  expect_colour(s, 3.75, 0.0, kBlackLinear, "first black line of the 1 mm pairs");
  expect_colour(s, 4.25, 0.0, kWhiteLinear, "first white line of the 1 mm pairs");
  expect_colour(s, -8.0, -9.5 + 0.0625, kBlackLinear, "first black line of the 0.25 mm z pairs");
  expect_colour(s, -8.0, -9.5 + 0.1875, kWhiteLinear, "first white line of the 0.25 mm z pairs");
  expect_colour(s, 7.0, 6.5, kBlackLinear, "dark side of edge_x");
  expect_colour(s, 9.0, 6.5, kWhiteLinear, "light side of edge_x");
  expect_colour(s, 9.75, 9.75, kWhiteLinear, "background corner");

  // Every patch the json lists shows its colour at its centre.
  const json& d = chart.description;
  size_t patches = 0;
  for (const json& f : d.at("features")) {
    if (f.at("kind") != "patch") continue;
    ++patches;
    const auto r = rect_of(f);
    const json& c = f.at("srgb");
    const ColorCheckerPatch& p = colorchecker_patches()[size_t(f.at("index").get<int>() - 1)];
    EXPECT_EQ(f.at("name"), p.name);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(c.at(size_t(k)).get<int>(), int(p.srgb[size_t(k)]));
    expect_colour(s, (r[0] + r[2]) / 2, (r[1] + r[3]) / 2,
                  srgb8_to_linear(p.srgb[0], p.srgb[1], p.srgb[2]), f.at("id").get<std::string>());
  }
  EXPECT_EQ(patches, 24u);
  ASSERT_NE(find_feature(d, "colorchecker_01_dark_skin"), nullptr);
  ASSERT_NE(find_feature(d, "colorchecker_19_white_9p5"), nullptr);
  ASSERT_NE(find_feature(d, "colorchecker_24_black_2"), nullptr);

  // The faces without the chart are white.
  for (size_t t = 0; t < s.triangles.size(); ++t) {
    const glm::vec3 n = surface_normal(s, t, glm::vec3(1.0f / 3.0f));
    if (n.y > 0.5f) continue;
    const glm::vec3 c = surface_color(s, t, glm::vec3(1.0f / 3.0f));
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(c[k], 1.0f, 1e-6f) << "triangle " << t;
  }

  EXPECT_EQ(d.at("format"), "unscatter-chart/1");
  EXPECT_EQ(d.at("chart"), "slab");
  EXPECT_EQ(d.at("units"), "mm");
  EXPECT_EQ(d.at("model_file"), "slab.glb");
  EXPECT_EQ(d.at("projection"), "top");
  EXPECT_EQ(d.at("size_mm"), json({20.0, 5.0, 20.0}));
  EXPECT_DOUBLE_EQ(d.at("extent_mm").get<double>(), 20.0);
  EXPECT_DOUBLE_EQ(d.at("thickness_mm").get<double>(), 5.0);
  EXPECT_DOUBLE_EQ(d.at("top_y_mm").get<double>(), 5.0);
  EXPECT_EQ(d.at("features").size(), chart_layout().size());
  const json* lines = find_feature(d, "line_pairs_0p5mm");
  ASSERT_NE(lines, nullptr);
  EXPECT_EQ(lines->at("kind"), "line_pairs");
  EXPECT_DOUBLE_EQ(lines->at("period_mm").get<double>(), 0.5);
  EXPECT_EQ(lines->at("orientation"), "x");
  EXPECT_EQ(rect_of(*lines), (std::array<double, 4>{-3, -3, 0, 3}));
  const json* edge = find_feature(d, "edge");
  ASSERT_NE(edge, nullptr);
  EXPECT_EQ(edge->at("kind"), "edge");
  EXPECT_EQ(edge->at("orientation"), "z");
  EXPECT_DOUBLE_EQ(edge->at("edge_mm").get<double>(), 0.0);
  EXPECT_EQ(edge->at("dark_side"), "z<0");
}

/// The linear colour the back image (chart_back_layout()) asks for at chart point (x, z) [mm].
glm::dvec3 back_colour(double x, double z) {
  for (const ChartFeature& f : chart_back_layout())
    if (x > f.rect_mm[0] && x < f.rect_mm[2] && z > f.rect_mm[1] && z < f.rect_mm[3]) {
      const ColorCheckerPatch& p = colorchecker_patches()[size_t(f.patch - 1)];
      return srgb8_to_linear(p.srgb[0], p.srgb[1], p.srgb[2]);
    }
  ADD_FAILURE() << "no back cell at " << x << ", " << z;
  return glm::dvec3(-1.0);
}

/// The colour of the surface facing `normal` at `point_mm` (on one of its triangles), or nothing.
std::optional<glm::vec3> face_colour(const Scene& scene, const glm::dvec3& point_mm,
                                     const glm::dvec3& normal) {
  const glm::dvec3 q = point_mm / unit_mm(scene);
  for (size_t t = 0; t < scene.triangles.size(); ++t) {
    const glm::uvec3& tri = scene.triangles[t];
    const glm::dvec3 p0(scene.positions[tri.x]), p1(scene.positions[tri.y]),
        p2(scene.positions[tri.z]);
    const glm::dvec3 n = glm::cross(p1 - p0, p2 - p0);
    const double area2 = glm::dot(n, n);
    if (!(glm::dot(n, normal) > 0.99 * glm::length(n)) || area2 == 0.0) continue;
    if (std::abs(glm::dot(q - p0, n)) > 1e-9 * glm::length(n)) continue;  // not in its plane
    const double beta = glm::dot(glm::cross(q - p0, p2 - p0), n) / area2;
    const double gamma = glm::dot(glm::cross(p1 - p0, q - p0), n) / area2;
    const double alpha = 1.0 - beta - gamma;
    if (alpha < -1e-9 || beta < -1e-9 || gamma < -1e-9) continue;
    return surface_color(scene, t, glm::vec3(float(alpha), float(beta), float(gamma)));
  }
  return std::nullopt;
}

TEST(ChartModel, HollowBoxShowsTheChartOutsideAndTheBackImageInside) {
  TempDir dir;
  const WrittenChart chart = write_and_load(dir.path / "hollow.glb", "hollow", 20.0, 1.0);
  const Scene& s = chart.scene;
  EXPECT_TRUE(chart.warnings.empty()) << chart.warnings.front();
  expect_bounds_mm(s, {-15, 0, -15}, {15, 30, 15}, 1e-4);
  expect_closed(s, "hollow box");
  const double wall = 1.0;
  // Outside the +z face, read from outside (x to the right, the chart's -z edge up, its centre
  // at mid height): the 0.5 mm line pairs start black at chart x = -3.
  auto expect_at = [&](const glm::dvec3& p, const glm::dvec3& n, const glm::dvec3& expected,
                       const std::string& what) {
    const auto c = face_colour(s, p, n);
    ASSERT_TRUE(c.has_value()) << what;
    for (int k = 0; k < 3; ++k) EXPECT_NEAR((*c)[k], expected[k], 1e-3) << what;
  };
  expect_at({-2.875, 15.0, 15.0}, {0, 0, 1}, kBlackLinear, "outer line pairs, first black");
  expect_at({-2.625, 15.0, 15.0}, {0, 0, 1}, kWhiteLinear, "outer line pairs, first white");
  // The same on the -x face, whose right is +z.
  expect_at({-15.0, 15.0, -2.875}, {-1, 0, 0}, kBlackLinear, "-x face line pairs");
  // Inside the +z wall, read from inside (its right is -x, its centre at (wall + 30) / 2): the
  // back image's mosaic, chart point (s, z) at x = -s, y = centre - z.
  const double centre = (wall + 30.0) / 2.0;
  for (const glm::dvec2 chart_point : {glm::dvec2(1.0, 2.875), glm::dvec2(-4.0, -6.0)})
    expect_at({-chart_point.x, centre - chart_point.y, 15.0 - wall}, {0, 0, -1},
              back_colour(chart_point.x, chart_point.y), "inner mosaic");
  // Floor and rim white.
  expect_at({0.0, wall, 0.0}, {0, 1, 0}, kWhiteLinear, "floor");
  expect_at({0.0, 30.0, 15.0 - wall / 2}, {0, 1, 0}, kWhiteLinear, "rim");
  const json& d = chart.description;
  EXPECT_EQ(d.at("chart"), "hollow");
  EXPECT_DOUBLE_EQ(d.at("wall_mm").get<double>(), wall);
  EXPECT_TRUE(d.at("features").empty());
  EXPECT_THROW(chart_spec("hollow", 20.0, 4.5), InputError);
}

TEST(ChartModel, TwoSidedSlabCarriesTheBackImageOnItsBottom) {
  // Paper Fig. 12: a thin wall with a different image on each face.
  TempDir dir;
  const WrittenChart chart = write_and_load(dir.path / "wall.glb", "two-sided", 20.0, 0.5);
  const Scene& s = chart.scene;
  EXPECT_TRUE(chart.warnings.empty()) << chart.warnings.front();
  EXPECT_EQ(s.triangles.size(), 12u);
  expect_bounds_mm(s, {-10, 0, -10}, {10, 0.5, 10}, 1e-4);
  expect_closed(s, "two-sided slab");
  ASSERT_EQ(s.textures.size(), 1u);
  EXPECT_EQ(s.textures[0].height, 808 + 800);
  // The top is the chart, as on the plain slab.
  expect_central_features(s);
  // The bottom is the ColorChecker mosaic: 2.5 mm cells from (-11.25, -11.25), clipped to the
  // chart; cell (4, 3) holds (1, -2) and shows patch (12 + 21) mod 24 + 1 = 10 (purple), where
  // the top has the edge's black side.
  const ColorCheckerPatch& purple = colorchecker_patches()[9];
  EXPECT_EQ(purple.index, 10);
  expect_colour(s, 1.0, -2.0, srgb8_to_linear(purple.srgb[0], purple.srgb[1], purple.srgb[2]),
                "back cell (4, 3)", true);
  expect_colour(s, 1.0, -2.0, kBlackLinear, "front at the same place", false);
  const json& d = chart.description;
  EXPECT_EQ(d.at("chart"), "two-sided");
  EXPECT_DOUBLE_EQ(d.at("thickness_mm").get<double>(), 0.5);
  EXPECT_EQ(d.at("features").size(), chart_layout().size() + 81);
  size_t bottom = 0;
  for (const json& f : d.at("features")) {
    if (!f.contains("face")) continue;
    EXPECT_EQ(f.at("face"), "bottom");
    EXPECT_EQ(f.at("id").get<std::string>().rfind("back_", 0), 0u) << f.at("id");
    ++bottom;
    if (f.at("kind") != "patch") continue;
    const auto r = rect_of(f);
    const ColorCheckerPatch& p = colorchecker_patches()[size_t(f.at("index").get<int>() - 1)];
    expect_colour(s, (r[0] + r[2]) / 2, (r[1] + r[3]) / 2,
                  srgb8_to_linear(p.srgb[0], p.srgb[1], p.srgb[2]), f.at("id").get<std::string>(),
                  true);
  }
  EXPECT_EQ(bottom, 81u);  // 9 x 9 cells, the outer ones 1.25 mm wide
  // The imprint measure needs the back's borders away from the front's (chart_back_layout()).
  double closest_mm = 1e9;
  for (const ChartFeature& back : chart_back_layout())
    for (const ChartFeature& front : chart_layout())
      for (int k = 0; k < 4; ++k)
        if (std::abs(back.rect_mm[size_t(k)]) < 10.0)  // not the chart's own border
          for (int m = k % 2; m < 4; m += 2)
            closest_mm =
                std::min(closest_mm, std::abs(back.rect_mm[size_t(k)] - front.rect_mm[size_t(m)]));
  EXPECT_GE(closest_mm, 0.25 - 1e-12);
  // Neighbouring cells differ.
  for (double x = -8.75; x < 9.0; x += 2.5)
    for (double z = -8.75; z < 9.0; z += 2.5) {
      EXPECT_NE(back_colour(x - 0.1, z + 0.1), back_colour(x + 0.1, z + 0.1)) << x << " " << z;
      EXPECT_NE(back_colour(x + 0.1, z - 0.1), back_colour(x + 0.1, z + 0.1)) << x << " " << z;
    }
}

TEST(ChartModel, SlabCroppedToSixMillimetresKeepsTheCentralFeatures) {
  TempDir dir;
  const WrittenChart chart = write_and_load(dir.path / "small.glb", "slab", 6.0, 2.0);
  const Scene& s = chart.scene;
  expect_bounds_mm(s, {-3, 0, -3}, {3, 2, 3}, 1e-4);
  expect_closed(s, "6 mm slab");
  // Cropped, not scaled: the lines keep their places.
  expect_central_features(s);
  const json& d = chart.description;
  EXPECT_DOUBLE_EQ(d.at("extent_mm").get<double>(), 6.0);
  EXPECT_DOUBLE_EQ(d.at("thickness_mm").get<double>(), 2.0);
  EXPECT_EQ(d.at("size_mm"), json({6.0, 2.0, 6.0}));
  std::set<std::string> ids;
  for (const json& f : d.at("features")) {
    ids.insert(f.at("id").get<std::string>());
    EXPECT_TRUE(rect_inside(rect_of(f), 3.0)) << f.at("id");
  }
  EXPECT_EQ(ids, (std::set<std::string>{"line_pairs_0p5mm", "edge"}));
}

TEST(ChartModel, SlabCropThatCutsFeaturesDropsThemFromTheJson) {
  TempDir dir;
  const WrittenChart chart = write_and_load(dir.path / "cut.glb", "slab", 10.0);
  expect_bounds_mm(chart.scene, {-5, 0, -5}, {5, 5, 5}, 1e-4);
  expect_closed(chart.scene, "10 mm slab");
  for (const json& f : chart.description.at("features"))
    EXPECT_TRUE(rect_inside(rect_of(f), 5.0)) << f.at("id");
  // The 0.25 mm pairs reach x = -7.5: cut by the crop, so not listed.
  EXPECT_EQ(find_feature(chart.description, "line_pairs_0p25mm"), nullptr);
  EXPECT_NE(find_feature(chart.description, "edge"), nullptr);
}

// ---- the sphere ----------------------------------------------------------------------------

TEST(ChartModel, SphereIsClosedRoundAndCarriesTheChartFromAbove) {
  TempDir dir;
  const WrittenChart chart = write_and_load(dir.path / "sphere.glb", "sphere", 20.0);
  const Scene& s = chart.scene;
  EXPECT_TRUE(chart.warnings.empty()) << chart.warnings.front();
  ASSERT_GT(s.triangles.size(), 0u);
  expect_bounds_mm(s, {-10, 0, -10}, {10, 20, 10}, 1e-4);
  expect_closed(s, "sphere");
  const WeldedMesh welded = weld_mesh(s);
  const double mm = unit_mm(s);
  const double volume_mm3 = welded.signed_volume * mm * mm * mm;
  EXPECT_NEAR(volume_mm3, 4.0 / 3.0 * std::numbers::pi * 1000.0, 0.001 * 4188.8);
  // Faceting error: how far each facet's plane comes inside the 10 mm sphere.
  const glm::dvec3 centre(0.0, 10.0, 0.0);
  double worst = 0.0;
  for (const glm::uvec3& t : s.triangles) {
    const glm::dvec3 a = glm::dvec3(s.positions[t.x]) * mm, b = glm::dvec3(s.positions[t.y]) * mm,
                     c = glm::dvec3(s.positions[t.z]) * mm;
    const glm::dvec3 n = glm::normalize(glm::cross(b - a, c - a));
    worst = std::max(worst, 10.0 - std::abs(glm::dot(n, a - centre)));
  }
  EXPECT_LT(worst, 0.01);

  expect_central_features(s);
  const json& d = chart.description;
  EXPECT_EQ(d.at("chart"), "sphere");
  EXPECT_DOUBLE_EQ(d.at("diameter_mm").get<double>(), 20.0);
  EXPECT_DOUBLE_EQ(d.at("top_y_mm").get<double>(), 20.0);
  EXPECT_TRUE(d.at("thickness_mm").is_null());
  size_t patches = 0;
  for (const json& f : d.at("features")) {
    const auto r = rect_of(f);
    // Listed features lie wholly over the sphere seen from above.
    for (const double x : {r[0], r[2]})
      for (const double z : {r[1], r[3]}) EXPECT_LE(x * x + z * z, 100.0 + 1e-9) << f.at("id");
    if (f.at("kind") == "patch") {
      ++patches;
      const ColorCheckerPatch& p = colorchecker_patches()[size_t(f.at("index").get<int>() - 1)];
      expect_colour(s, (r[0] + r[2]) / 2, (r[1] + r[3]) / 2,
                    srgb8_to_linear(p.srgb[0], p.srgb[1], p.srgb[2]),
                    f.at("id").get<std::string>());
    }
  }
  EXPECT_EQ(patches, 24u);
  EXPECT_NE(find_feature(d, "line_pairs_0p5mm"), nullptr);
  EXPECT_NE(find_feature(d, "edge"), nullptr);
  EXPECT_NE(find_feature(d, "line_pairs_0p25mm"), nullptr);
  EXPECT_NE(find_feature(d, "line_pairs_1mm"), nullptr);
  // The corners of the square chart lie beyond the sphere's outline.
  EXPECT_EQ(find_feature(d, "line_pairs_0p25mm_z"), nullptr);
}

TEST(ChartModel, SphereWithExtentCropsOnlyTheTexture) {
  TempDir dir;
  const WrittenChart chart = write_and_load(dir.path / "sphere6.glb", "sphere", 6.0);
  expect_bounds_mm(chart.scene, {-10, 0, -10}, {10, 20, 10}, 1e-4);
  expect_central_features(chart.scene);
  // Patch 1's place is outside the crop: white now.
  expect_colour(chart.scene, -5.0, -6.5, kWhiteLinear, "cropped-away patch 1");
  std::set<std::string> ids;
  for (const json& f : chart.description.at("features")) ids.insert(f.at("id").get<std::string>());
  EXPECT_EQ(ids, (std::set<std::string>{"line_pairs_0p5mm", "edge"}));
}

// ---- the GLB container ---------------------------------------------------------------------

uint32_t u32_at(const std::string& bytes, size_t offset) {
  uint32_t v = 0;
  std::memcpy(&v, bytes.data() + offset, 4);
  return v;
}

TEST(GltfWriter, WritesAnAlignedGlbWithFloatMetresAndUint32Indices) {
  TempDir dir;
  const ChartModel model = build_chart(chart_spec("slab", 20.0, 5.0));
  const fs::path path = dir.path / "c.glb";
  write_glb(path, model.mesh);
  const std::string bytes = read_file(path);
  ASSERT_GE(bytes.size(), 28u);
  EXPECT_EQ(bytes.substr(0, 4), "glTF");
  EXPECT_EQ(u32_at(bytes, 4), 2u);
  EXPECT_EQ(u32_at(bytes, 8), bytes.size());
  const uint32_t json_length = u32_at(bytes, 12);
  EXPECT_EQ(u32_at(bytes, 16), 0x4E4F534Au);
  EXPECT_EQ(json_length % 4, 0u);
  ASSERT_LE(20u + json_length + 8u, bytes.size());
  const uint32_t bin_length = u32_at(bytes, 20 + json_length);
  EXPECT_EQ(u32_at(bytes, 24 + json_length), 0x004E4942u);
  EXPECT_EQ(bin_length % 4, 0u);
  EXPECT_EQ(28u + json_length + bin_length, bytes.size());
  const json gltf = json::parse(bytes.substr(20, json_length));
  EXPECT_EQ(gltf.at("asset").at("version"), "2.0");
  EXPECT_EQ(gltf.at("meshes").size(), 1u);
  EXPECT_EQ(gltf.at("materials").size(), 1u);
  const json& accessors = gltf.at("accessors");
  EXPECT_EQ(accessors.at(0).at("componentType"), 5126);
  EXPECT_EQ(accessors.at(3).at("componentType"), 5125);
  // POSITION min/max in metres.
  EXPECT_NEAR(accessors.at(0).at("max").at(1).get<double>(), 0.005, 1e-9);
  EXPECT_NEAR(accessors.at(0).at("min").at(0).get<double>(), -0.010, 1e-9);
  EXPECT_EQ(gltf.at("images").at(0).at("mimeType"), "image/png");
  EXPECT_EQ(gltf.at("buffers").at(0).at("byteLength"), bin_length);
  for (const json& view : gltf.at("bufferViews"))
    EXPECT_EQ(view.at("byteOffset").get<size_t>() % 4, 0u);
}

TEST(GltfWriter, FailureNamesTheFileAndLeavesNothing) {
  TempDir dir;
  const ChartModel model = build_chart(chart_spec("slab", 6.0, 1.0));
  const fs::path path = dir.path / "no such folder" / "c.glb";
  try {
    write_glb(path, model.mesh);
    FAIL() << "expected an OutputError";
  } catch (const OutputError& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir.path / "no such folder"));

  GlbMesh broken = model.mesh;
  broken.normals.pop_back();
  EXPECT_THROW(write_glb(dir.path / "broken.glb", broken), OutputError);
  EXPECT_FALSE(fs::exists(dir.path / "broken.glb"));
}

// ---- arguments -----------------------------------------------------------------------------

TEST(ChartModel, RejectsBadArguments) {
  EXPECT_THROW(chart_spec("cube", 20, 5), InputError);
  EXPECT_THROW(chart_spec("", 20, 5), InputError);
  EXPECT_THROW(chart_spec("slab", 0, 5), InputError);
  EXPECT_THROW(chart_spec("slab", -1, 5), InputError);
  EXPECT_THROW(chart_spec("slab", 20.5, 5), InputError);
  EXPECT_THROW(chart_spec("slab", std::nan(""), 5), InputError);
  EXPECT_THROW(chart_spec("slab", 20, 0), InputError);
  EXPECT_THROW(chart_spec("slab", 20, -2), InputError);
  EXPECT_THROW(chart_spec("slab", 20, std::nan("")), InputError);
  EXPECT_THROW(chart_spec("sphere", 25, 5), InputError);
  EXPECT_NO_THROW(chart_spec("slab", 20, 5));
  EXPECT_NO_THROW(chart_spec("sphere", 0.5, 5));
  try {
    chart_spec("slab", 30, 5);
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--extent-mm"), std::string::npos) << e.what();
  }
  EXPECT_THROW(chart_json_path("chart.gltf"), InputError);
  EXPECT_THROW(chart_json_path("chart"), InputError);
  EXPECT_THROW(chart_json_path(".glb"), InputError);
  EXPECT_EQ(chart_json_path("out/chart.glb"), fs::path("out/chart.chart.json"));
}

// ---- the command (needs `chart` wired into driver/main.cpp) --------------------------------

TEST(ChartCommand, WritesTheModelAndItsDescription) {
  TempDir dir;
  const fs::path glb = dir.path / "nested" / "slab6.glb";
  std::string output;
  ASSERT_EQ(testing::run_unscatter(
                "chart slab --out '" + glb.string() + "' --extent-mm 6 --thickness-mm 2", &output),
            0)
      << output;
  EXPECT_NE(output.find("wrote"), std::string::npos) << output;
  EXPECT_NE(output.find("slab6.chart.json"), std::string::npos) << output;
  EXPECT_TRUE(fs::exists(glb));
  EXPECT_TRUE(fs::exists(dir.path / "nested" / "slab6.chart.json"));

  EXPECT_EQ(
      testing::run_unscatter("chart cube --out '" + (dir.path / "x.glb").string() + "'", &output),
      1)
      << output;
  EXPECT_NE(output.find("not a chart"), std::string::npos) << output;
  EXPECT_EQ(
      testing::run_unscatter("chart slab --out '" + (dir.path / "x.gltf").string() + "'", &output),
      1)
      << output;
  EXPECT_NE(output.find(".glb"), std::string::npos) << output;
  EXPECT_EQ(testing::run_unscatter(
                "chart slab --extent-mm 21 --out '" + (dir.path / "y.glb").string() + "'", &output),
            1)
      << output;
  EXPECT_FALSE(fs::exists(dir.path / "x.glb"));
  EXPECT_FALSE(fs::exists(dir.path / "y.glb"));
}

}  // namespace
}  // namespace unscatter
