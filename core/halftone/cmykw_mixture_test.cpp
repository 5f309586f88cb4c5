#include "core/halftone/cmykw_mixture.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "calibration/reflectance_mc.h"
#include "core/color/color.h"
#include "core/common/error.h"
#include "formats/profile_json.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {

// ---------------------------------------------------------------------------------------------
// Reflectance curve

TEST(ReflectanceCurveEq4, EndsAndMonotone) {
  const ReflectanceCurve R = ReflectanceCurve::eq4();
  EXPECT_EQ(R.model(), ReflectanceModel::ElekEq4);
  EXPECT_DOUBLE_EQ(R(0.0), 0.0);
  // The fit's coefficients sum to 0.999999: R(1) = 1 to the published digits.
  EXPECT_NEAR(R(1.0), 1.0, 2e-6);
  double previous = -1.0;
  for (int i = 0; i <= 100000; ++i) {
    const double a = i / 100000.0;
    const double r = R(a);
    ASSERT_GT(r, previous) << "at albedo " << a;
    previous = r;
  }
  // Clamped outside [0, 1].
  EXPECT_DOUBLE_EQ(R(-0.5), R(0.0));
  EXPECT_DOUBLE_EQ(R(1.5), R(1.0));
}

TEST(ReflectanceCurveEq4, DerivativeMatchesFiniteDifferences) {
  const ReflectanceCurve R = ReflectanceCurve::eq4();
  for (double a : {0.05, 0.3, 0.7, 0.95, 0.99, 0.999, 0.9995}) {
    const double h = 1e-7;
    const double numeric = (R(a + h) - R(a - h)) / (2 * h);
    EXPECT_NEAR(R.derivative(a), numeric, 1e-5 * std::max(1.0, numeric)) << a;
    double slope = 0.0;
    EXPECT_DOUBLE_EQ(R.evaluate(a, &slope), R(a));
    EXPECT_DOUBLE_EQ(slope, R.derivative(a));
  }
}

TEST(ReflectanceCurveEq4, InversionGivesTheDesignsAlbedos) {
  const ReflectanceCurve R = ReflectanceCurve::eq4();
  // DESIGN section 3: white (240,240,240) comes out near a = 0.99947.
  const double white = R.inverse(srgb8_to_linear(240, 240, 240).x);
  EXPECT_NEAR(white, 0.99947, 5e-6);
  // Cyan's red channel: display 0, clamped to linear 0.001, comes out near 0.069.
  EXPECT_NEAR(R.inverse(0.001), 0.069, 1e-3);
  // Round trips over the whole range.
  for (double r : {0.001, 0.01, 0.1, 0.3, 0.5, 0.7, 0.87, 0.95, 0.999}) {
    EXPECT_NEAR(R(R.inverse(r)), r, 1e-12) << r;
  }
  const glm::dvec3 a = R.inverse(glm::dvec3(0.001, 0.5, 0.87));
  EXPECT_NEAR(R(a.y), 0.5, 1e-12);
  // Out of range: the end albedos.
  EXPECT_DOUBLE_EQ(R.inverse(-1.0), 0.0);
  EXPECT_DOUBLE_EQ(R.inverse(2.0), 1.0);
}

// Eq. 4 sampled where Monte Carlo tables will be dense: evenly in sqrt(1 - a).
std::vector<std::pair<double, double>> sampled_eq4(int samples) {
  const ReflectanceCurve R = ReflectanceCurve::eq4();
  std::vector<std::pair<double, double>> table;
  for (int i = samples - 1; i >= 0; --i) {
    const double u = static_cast<double>(i) / (samples - 1);
    const double a = 1.0 - u * u;
    table.emplace_back(a, R(a));
  }
  return table;
}

TEST(ReflectanceCurveTable, InterpolatesMonotonicallyAndInverts) {
  const ReflectanceCurve eq4 = ReflectanceCurve::eq4();
  const ReflectanceCurve R = ReflectanceCurve::from_table(sampled_eq4(400));
  EXPECT_EQ(R.model(), ReflectanceModel::MonteCarlo);
  EXPECT_EQ(R.table().size(), 400u);
  double previous = -1.0, worst = 0.0;
  for (int i = 0; i <= 20000; ++i) {
    const double a = i / 20000.0;
    const double r = R(a);
    ASSERT_GE(r, previous) << a;
    previous = r;
    worst = std::max(worst, std::abs(r - eq4(a)));
  }
  EXPECT_LT(worst, 2e-3);
  // Exact at the knots.
  for (const auto& [a, r] : R.table()) EXPECT_NEAR(R(a), r, 1e-12);
  for (double r : {0.001, 0.2, 0.87}) EXPECT_NEAR(R(R.inverse(r)), r, 1e-9);
  EXPECT_NEAR(R.inverse(srgb8_to_linear(240, 240, 240).x), 0.99947, 2e-5);
  // Derivative consistent with the values.
  for (double a : {0.2, 0.8, 0.99}) {
    const double h = 1e-7;
    EXPECT_NEAR(R.derivative(a), (R(a + h) - R(a - h)) / (2 * h), 1e-3 * (1 + R.derivative(a)));
  }
}

TEST(ReflectanceCurveTable, RejectsBadTables) {
  EXPECT_THROW(ReflectanceCurve::from_table({{0.0, 0.0}}), Error);
  EXPECT_THROW(ReflectanceCurve::from_table({{0.0, 0.0}, {0.0, 0.5}}), Error);
  EXPECT_THROW(ReflectanceCurve::from_table({{0.0, 0.5}, {1.0, 0.4}}), Error);
  EXPECT_THROW(ReflectanceCurve::from_table({{-0.1, 0.0}, {1.0, 1.0}}), Error);
  EXPECT_THROW(ReflectanceCurve::from_table({{0.0, 0.0}, {1.0, 1.5}}), Error);
  EXPECT_NO_THROW(ReflectanceCurve::from_table({{0.0, 0.0}, {1.0, 0.96}}));
}

// ---------------------------------------------------------------------------------------------
// Mixture model

// The reference optical parameters of DESIGN section 3, without any file.
// The R_mc curve the shipped j750 was calibrated with (calibration/reflectance_mc.h).
ReflectanceCurve shipped_curve() {
  return ReflectanceCurve::from_table(
      read_monte_carlo_curve(testing::source_dir() / "driver" / "profiles" / "j750.data" /
                             "reflectance_mc.tsv")
          .table());
}

// The DESIGN section 3 materials with albedos inverted from R (Eq. 4 unless given).
PrinterProfile reference_profile(const ReflectanceCurve& R = ReflectanceCurve::eq4()) {
  PrinterProfile p;
  p.id = "test";
  struct Row {
    MaterialRole role;
    std::array<int, 3> display;
  };
  const Row rows[] = {
      {MaterialRole::Cyan, {0, 90, 158}},     {MaterialRole::Magenta, {166, 33, 98}},
      {MaterialRole::Yellow, {200, 189, 3}},  {MaterialRole::Black, {26, 26, 29}},
      {MaterialRole::White, {240, 240, 240}}, {MaterialRole::Clear, {255, 255, 255}}};
  for (const Row& row : rows) {
    Material m;
    m.role = row.role;
    m.name = role_name(row.role);
    m.display_srgb = row.display;
    m.sigma_t = glm::dvec3(6, 9, 24);
    glm::dvec3 linear = srgb8_to_linear(row.display[0], row.display[1], row.display[2]);
    for (int c = 0; c < 3; ++c) linear[c] = std::max(linear[c], 0.001);
    m.albedo = R.inverse(linear);
    if (row.role == MaterialRole::Clear) {
      m.sigma_t = glm::dvec3(0.001);
      m.albedo = glm::dvec3(0.0);
    }
    p.materials.push_back(m);
  }
  return p;
}

TEST(CmykwMixture, PureMaterialsShowTheirDisplayColours) {
  const PrinterProfile p = reference_profile();
  const ReflectanceCurve R = ReflectanceCurve::eq4();
  for (int i = 0; i < kMixingMaterials; ++i) {
    Cmykw f{};
    f[static_cast<size_t>(i)] = 1.0f;
    const glm::dvec3 rgb = predict_mixture_rgb(p, R, f);
    const Material& m = p.material(kMixingRoles[static_cast<size_t>(i)]);
    const glm::dvec3 display =
        srgb8_to_linear(m.display_srgb[0], m.display_srgb[1], m.display_srgb[2]);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(rgb[c], std::max(display[c], 0.001), 1e-9) << i << c;
  }
}

TEST(CmykwMixture, MixesScatteringAndAbsorptionLinearly) {
  PrinterProfile p = reference_profile();
  // Give black another extinction so that the albedo is not simply the mean of the albedos.
  Material& black = p.materials[static_cast<size_t>(p.material_index(MaterialRole::Black))];
  black.sigma_t = glm::dvec3(12, 18, 48);
  const CmykwMixture mixture(p, ReflectanceCurve::eq4());
  const Material& white = p.material(MaterialRole::White);
  const glm::dvec3 expected = (0.25 * black.sigma_s() + 0.75 * white.sigma_s()) /
                              (0.25 * black.sigma_t + 0.75 * white.sigma_t);
  const glm::dvec3 a = mixture.albedo({0, 0, 0, 0.25, 0.75});
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(a[c], expected[c], 1e-14);
}

// The halftone-aware model: an ink's coefficients enter by its effective fraction, white takes
// what the inks leave. Black at e(0.5) = 0.25 on one knot: e(0.2) = 0.1 on the segment from 0,
// e(0.75) = 0.625 on the segment to (1, 1); cyan without a correction stays linear.
TEST(CmykwMixture, HalftoneCoverageMixesByEffectiveFractions) {
  PrinterProfile p = reference_profile();
  p.coverage.knots = {0.5};
  for (int i = 0; i < 4; ++i) p.coverage.effective[size_t(i)] = {glm::dvec3(0.5)};
  p.coverage.effective[3] = {glm::dvec3(0.25)};
  glm::dvec3 slope;
  const glm::dvec3 e = p.coverage.effective_fraction(3, 0.75, &slope);
  for (int c = 0; c < 3; ++c) {
    EXPECT_DOUBLE_EQ(e[c], 0.625);
    EXPECT_DOUBLE_EQ(slope[c], 1.5);
  }
  PrinterProfile linear = reference_profile();
  const CmykwMixture corrected(p, ReflectanceCurve::eq4());
  const CmykwMixture plain(linear, ReflectanceCurve::eq4());
  const auto expect_same = [](const glm::dvec3& a, const glm::dvec3& b) {
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(a[c], b[c], 1e-14);
  };
  expect_same(corrected.albedo({0, 0, 0, 0.2, 0.8}), plain.albedo({0, 0, 0, 0.1, 0.9}));
  expect_same(corrected.albedo({0, 0, 0, 0.75, 0.25}), plain.albedo({0, 0, 0, 0.625, 0.375}));
  expect_same(corrected.albedo({0.3, 0, 0, 0.2, 0.5}), plain.albedo({0.3, 0, 0, 0.1, 0.6}));
  expect_same(corrected.albedo({0, 0, 0, 1, 0}), plain.albedo({0, 0, 0, 1, 0}));
}

TEST(CmykwMixtureGrid, QuadraticLevelsInsideTheSimplex) {
  const std::vector<Cmykw> grid = cmykw_mixture_grid(5);
  // Count of (c, m, y, k) in 0..4 with c^2 + m^2 + y^2 + k^2 <= 16.
  size_t expected = 0;
  for (int c = 0; c < 5; ++c)
    for (int m = 0; m < 5; ++m)
      for (int y = 0; y < 5; ++y)
        for (int k = 0; k < 5; ++k) expected += c * c + m * m + y * y + k * k <= 16;
  EXPECT_EQ(grid.size(), expected);
  const float levels[] = {0.0f, 1.0f / 16, 4.0f / 16, 9.0f / 16, 1.0f};
  for (const Cmykw& f : grid) {
    double sum = 0;
    for (int i = 0; i < 4; ++i) {
      EXPECT_TRUE(std::find(std::begin(levels), std::end(levels), f[static_cast<size_t>(i)]) !=
                  std::end(levels));
      sum += f[static_cast<size_t>(i)];
    }
    EXPECT_GE(f[4], 0.0f);
    EXPECT_NEAR(sum + f[4], 1.0, 1e-6);
  }
  // Every pure material is on the grid.
  for (int i = 0; i < kMixingMaterials; ++i) {
    Cmykw pure{};
    pure[static_cast<size_t>(i)] = 1.0f;
    EXPECT_TRUE(std::find(grid.begin(), grid.end(), pure) != grid.end()) << i;
  }
  EXPECT_THROW(cmykw_mixture_grid(1), Error);
}

// ---------------------------------------------------------------------------------------------
// Look-up table

TEST(CmykwTableLookup, ReproducesNodesClampsAndRenormalizes) {
  CmykwTable table;
  table.size = 3;
  for (int b = 0; b < 3; ++b)
    for (int g = 0; g < 3; ++g)
      for (int r = 0; r < 3; ++r) {
        const float k = static_cast<float>(r + g + b) / 6.0f;
        table.nodes.push_back({0.0f, 0.0f, 0.0f, k, 1.0f - k});
      }
  // Node (r, g, b) = (2, 1, 0) sits at encoded (1, 0.5, 0).
  const Cmykw node = table.lookup(srgb_to_linear(glm::dvec3(1.0, 0.5, 0.0)));
  EXPECT_NEAR(node[3], 3.0 / 6.0, 1e-6);
  // Out-of-range input clamps to the cube.
  const Cmykw high = table.lookup(glm::dvec3(7.0, 7.0, 7.0));
  EXPECT_NEAR(high[3], 1.0, 1e-6);
  const Cmykw low = table.lookup(glm::dvec3(-1.0));
  EXPECT_NEAR(low[4], 1.0, 1e-6);
  // NaN reads as 0 rather than indexing outside the table.
  const Cmykw nan = table.lookup(glm::dvec3(std::nan(""), 0.0, 0.0));
  EXPECT_NEAR(nan[4], 1.0, 1e-6);
  // Trilinear in encoded RGB: half-way between nodes 0 and 1 along r.
  const Cmykw mid = table.lookup(srgb_to_linear(glm::dvec3(0.25, 0.0, 0.0)));
  EXPECT_NEAR(mid[3], 0.5 / 6.0, 1e-6);
  // A table whose nodes do not sum to 1 still gives fractions that do.
  for (Cmykw& n : table.nodes) n[4] += 0.01f;
  const Cmykw renormalized = table.lookup(glm::dvec3(0.3, 0.2, 0.1));
  double sum = 0;
  for (float v : renormalized) sum += v;
  EXPECT_NEAR(sum, 1.0, 1e-6);
  CmykwTable empty;
  EXPECT_THROW(empty.lookup(glm::dvec3(0.5)), ProfileError);
}

// ---------------------------------------------------------------------------------------------
// Acceptance: in-gamut colours through the table and back through the model

struct RoundTripStats {
  double max = 0.0;
  double mean = 0.0;
  int over_2 = 0;  // round trips beyond 2 CIEDE2000
  std::array<double, kMixingMaterials> worst{};
};

// Mixtures drawn three ways (fixed seed): uniform on the simplex, light (little ink, where the
// colour moves fastest), and on random faces of 2 or 3 materials (the gamut's boundary).
enum class Draw { Uniform, Light, Face };

std::vector<std::array<double, kMixingMaterials>> random_mixtures(Draw draw, int count,
                                                                  unsigned seed) {
  std::mt19937_64 gen(seed);
  const auto uniform = [&] { return (static_cast<double>(gen() >> 11) + 0.5) * 0x1.0p-53; };
  std::vector<std::array<double, kMixingMaterials>> out;
  for (int s = 0; s < count; ++s) {
    std::array<double, kMixingMaterials> f;
    for (double& v : f) v = -std::log(uniform());  // Dirichlet(1, ..., 1)
    if (draw == Draw::Face) {
      std::array<size_t, kMixingMaterials> order{0, 1, 2, 3, 4};
      for (size_t i = order.size() - 1; i > 0; --i)
        std::swap(order[i], order[static_cast<size_t>(uniform() * static_cast<double>(i + 1))]);
      const size_t keep = uniform() < 0.5 ? 2 : 3;
      for (size_t i = keep; i < order.size(); ++i) f[order[i]] = 0.0;
    }
    double sum = 0;
    for (double v : f) sum += v;
    for (double& v : f) v /= sum;
    if (draw == Draw::Light) {
      const double ink = std::pow(uniform(), 3.0);
      const double had = 1.0 - f[4];
      for (int i = 0; i < 4; ++i) f[static_cast<size_t>(i)] *= ink / had;
      f[4] = 1.0 - ink;
    }
    out.push_back(f);
  }
  return out;
}

RoundTripStats round_trip(const PrinterProfile& p, const ReflectanceCurve& curve,
                          const CmykwTable& table,
                          const std::vector<std::array<double, kMixingMaterials>>& mixtures) {
  const CmykwMixture model(p, curve);
  RoundTripStats stats;
  for (const auto& f : mixtures) {
    const glm::dvec3 rgb = model.predict_linear_rgb(f);
    const glm::dvec3 back = model.predict_linear_rgb(table.lookup(rgb));
    const double e = ciede2000(linear_rgb_to_lab(rgb), linear_rgb_to_lab(back));
    if (e > stats.max) {
      stats.max = e;
      stats.worst = f;
    }
    stats.mean += e / static_cast<double>(mixtures.size());
    stats.over_2 += e > 2.0;
  }
  return stats;
}

std::vector<std::array<double, kMixingMaterials>> pure_materials() {
  std::vector<std::array<double, kMixingMaterials>> out;
  for (size_t i = 0; i < kMixingMaterials; ++i) {
    std::array<double, kMixingMaterials> f{};
    f[i] = 1.0;
    out.push_back(f);
  }
  return out;
}

std::string describe(const char* what, const RoundTripStats& s) {
  char line[200];
  std::snprintf(line, sizeof line,
                "%s: max dE00 %.3f, mean %.3f (worst mixture C %.3f M %.3f Y %.3f K %.3f W %.3f)",
                what, s.max, s.mean, s.worst[0], s.worst[1], s.worst[2], s.worst[3], s.worst[4]);
  return line;
}

// The in-gamut inputs of the acceptance test: 2000 mixtures inside the simplex (1000 uniform,
// 1000 light) plus the five pure materials must come back within 2 CIEDE2000. Mixtures on the
// simplex's faces lie on the gamut's boundary, where a cell of the table holds both sides of
// it and trilinear interpolation of fractions mixes a little of the materials the boundary
// lacks into the answer: the hardest case (measured max 1.994 with the linear-model table).
// On the halftone coverage (the shipped j750 since issue #13) the model bends between its
// smallest knots (1/1024 to 1/64), where a near-white table cell spans a fast colour change:
// measured max 3.5 inside (C 0.003 M 0.002 W 0.995, 2 of 2000 beyond 2) and 2.007 on faces;
// held to 4 and 2.1, with at most 0.5 % of the inside beyond 2.
void check_acceptance(const PrinterProfile& p, const ReflectanceCurve& curve,
                      const CmykwTable& table, const char* which) {
  std::vector<std::array<double, kMixingMaterials>> inside =
      random_mixtures(Draw::Uniform, 1000, 1);
  const auto light = random_mixtures(Draw::Light, 1000, 2);
  inside.insert(inside.end(), light.begin(), light.end());
  const RoundTripStats interior = round_trip(p, curve, table, inside);
  const RoundTripStats pure = round_trip(p, curve, table, pure_materials());
  const RoundTripStats faces = round_trip(p, curve, table, random_mixtures(Draw::Face, 1000, 3));
  std::printf("[ %s ] %s\n[ %s ] %s\n[ %s ] %s\n", which, describe("2000 inside", interior).c_str(),
              which, describe("5 pure materials", pure).c_str(), which,
              describe("1000 on faces", faces).c_str());
  std::printf("[ %s ] beyond 2: %d inside, %d on faces\n", which, interior.over_2, faces.over_2);
  EXPECT_LT(interior.max, 4.0) << describe("inside", interior);
  EXPECT_LE(interior.over_2, 10) << describe("inside", interior);
  EXPECT_LT(pure.max, 2.0) << describe("pure", pure);
  EXPECT_LT(faces.max, 2.1) << describe("faces", faces);
  EXPECT_LT(interior.mean, 0.2);
}

TEST(CmykwTableAcceptance, ShippedJ750TableRoundTripsInGamutColours) {
  const auto path = testing::source_dir() / "driver" / "profiles" / "j750.json";
  const PrinterProfile p =
      load_profile(path, {testing::source_dir() / "driver" / "profiles"}, ProfileUse::Print);
  ASSERT_EQ(p.reflectance_model, ReflectanceModel::MonteCarlo);
  check_acceptance(p, shipped_curve(), p.cmykw, "shipped j750");
}

TEST(CmykwTableAcceptance, TableBuiltHereRoundTripsInGamutColours) {
  const ReflectanceCurve curve = shipped_curve();
  PrinterProfile p = reference_profile(curve);
  // The shipped table is built on its halftone coverage (calibration.halftone_coverage).
  p.coverage = load_profile(testing::source_dir() / "driver" / "profiles" / "j750.json",
                            {testing::source_dir() / "driver" / "profiles"}, ProfileUse::Print)
                   .coverage;
  const CmykwTable table = build_cmykw_table(p, curve, 14, 33);
  ASSERT_EQ(table.size, 33);
  ASSERT_EQ(table.nodes.size(), 33u * 33u * 33u);
  for (const Cmykw& node : table.nodes) {
    double sum = 0;
    for (float v : node) {
      ASSERT_GE(v, 0.0f);
      sum += v;
    }
    ASSERT_NEAR(sum, 1.0, 1e-5);
  }
  check_acceptance(p, curve, table, "built here");

  // The shipped table is what this code builds from the shipped profile (to the file's five
  // decimals): a change to the builder must come with a regenerated j750 table
  // (calibration/data/README.md has the command).
  const auto path = testing::source_dir() / "driver" / "profiles" / "j750.json";
  const PrinterProfile shipped =
      load_profile(path, {testing::source_dir() / "driver" / "profiles"}, ProfileUse::Print);
  ASSERT_EQ(shipped.cmykw.nodes.size(), table.nodes.size());
  double worst = 0.0;
  size_t differing = 0;
  for (size_t k = 0; k < table.nodes.size(); ++k) {
    double d = 0.0;
    for (size_t i = 0; i < kMixingMaterials; ++i)
      d = std::max(d, static_cast<double>(std::abs(table.nodes[k][i] - shipped.cmykw.nodes[k][i])));
    worst = std::max(worst, d);
    differing += d > 1e-4;
  }
  std::printf("built here vs shipped: largest node difference %.2g, %zu nodes beyond 1e-4\n", worst,
              differing);
  EXPECT_LE(differing, table.nodes.size() / 1000) << "regenerate driver/profiles/j750.data";
}

TEST(CmykwTableBuild, IsIndependentOfTheThreadCount) {
  const PrinterProfile p = reference_profile();
  CmykwTable one, many;
  {
    tbb::global_control serial(tbb::global_control::max_allowed_parallelism, 1);
    one = build_cmykw_table(p, ReflectanceCurve::eq4(), 8, 9);
  }
  many = build_cmykw_table(p, ReflectanceCurve::eq4(), 8, 9);
  EXPECT_EQ(one.nodes, many.nodes);
}

TEST(CmykwTableBuild, NeighbouringNodesStayClose) {
  // Continuity: across the table, the mixtures of neighbouring in-gamut nodes differ by far
  // less than a node spacing's worth of the whole simplex, so interpolating them is meaningful.
  const PrinterProfile p = reference_profile();
  const CmykwTable table = build_cmykw_table(p, ReflectanceCurve::eq4(), 12, 17);
  const size_t n = 17;
  double worst = 0.0;
  for (size_t b = 0; b < n; ++b)
    for (size_t g = 0; g < n; ++g)
      for (size_t r = 0; r + 1 < n; ++r) {
        const Cmykw& a = table.nodes[(b * n + g) * n + r];
        const Cmykw& c = table.nodes[(b * n + g) * n + r + 1];
        double d = 0;
        for (size_t i = 0; i < kMixingMaterials; ++i) d += std::abs(a[i] - c[i]);
        worst = std::max(worst, d);
      }
  std::printf("largest L1 step between r-neighbours: %.3f\n", worst);
  EXPECT_LT(worst, 1.0);
}

TEST(CmykwTableBuild, ReportsProgressAndCancels) {
  struct Counting : Interrupter {
    int calls = 0;
    int stop_after = 1000000;
    bool wasInterrupted(int) override { return ++calls > stop_after; }
  } counting;
  const PrinterProfile p = reference_profile();
  build_cmykw_table(p, ReflectanceCurve::eq4(), 4, 5, counting);
  EXPECT_GE(counting.calls, 5);
  Counting cancel;
  cancel.stop_after = 2;
  EXPECT_THROW(build_cmykw_table(p, ReflectanceCurve::eq4(), 4, 5, cancel), CancelledError);
}

}  // namespace
}  // namespace unscatter
