#include "calibration/reflectance_mc.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "core/color/color.h"
#include "core/common/error.h"
#include "core/halftone/cmykw_mixture.h"
#include "core/predict/slab.h"
#include "formats/profile_json.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {

namespace fs = std::filesystem;

fs::path shipped_dir() {
  return testing::source_dir() / "driver" / "profiles";
}

MonteCarloCurve shipped_curve() {
  return read_monte_carlo_curve(shipped_dir() / "j750.data" / "reflectance_mc.tsv");
}

TEST(MonteCarloCurve, ShippedCurveIsExactAtItsEndsMonotoneAndPrecise) {
  const MonteCarloCurve curve = shipped_curve();
  ASSERT_EQ(curve.albedo, monte_carlo_curve_albedos());
  EXPECT_EQ(curve.albedo.front(), 0.0);
  EXPECT_EQ(curve.reflectance.front(), 0.0);
  EXPECT_EQ(curve.albedo.back(), 1.0);
  EXPECT_DOUBLE_EQ(curve.reflectance.back(), 0.96);  // Fresnel transmittance at n = 1.5
  for (size_t i = 1; i < curve.albedo.size(); ++i) {
    EXPECT_GT(curve.reflectance[i], curve.reflectance[i - 1]) << "node " << i;
    // 2^18 paths: the standard error of 0.001 at every node.
    EXPECT_LE(curve.reflectance_stderr[i], 0.001) << "node " << i;
  }
}

// The semi-infinite rows (optical thickness 1000) of the independent adding-doubling table,
// R_uniform = the sensor under light from all around, against the shipped curve interpolated
// in sqrt(1 - a). Tolerance: the 0.003 (node standard errors are <= 0.00073, and the
// monotone cubic between nodes 0.005-0.1 apart in u adds less than 0.001 here).
TEST(MonteCarloCurve, AgreesWithAddingDoublingOnSemiInfiniteSlabs) {
  UNSCATTER_SHARED_DATA(data);
  std::ifstream in(data / "reference" / "slab_reflectance_adding_doubling.tsv");
  ASSERT_TRUE(in) << "adding-doubling table missing";
  const ReflectanceCurve R = ReflectanceCurve::from_table(shipped_curve().table());
  int rows = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream f(line);
    double albedo, thickness, g, n, ur1, ut1, r_diffuse, r_uniform;
    ASSERT_TRUE(f >> albedo >> thickness >> g >> n >> ur1 >> ut1 >> r_diffuse >> r_uniform) << line;
    if (thickness < 1000.0 || g != 0.4 || n != 1.5) continue;
    ++rows;
    EXPECT_NEAR(R(albedo), r_uniform, 0.003) << "albedo " << albedo;
    std::printf("[ info ] albedo %.5f: R_mc %.5f, adding-doubling %.5f\n", albedo, R(albedo),
                r_uniform);
  }
  EXPECT_GE(rows, 6);
}

// Profile, mapping and predictor agree: a thick slab of each calibrated material of the shipped
// j750 (its own sigma_t, albedo and g, through predict_slab) predicts the material's display
// colour, the value its albedo was inverted from. 150 000 paths per channel: standard error
// <= 0.001; tolerance max(3 standard errors, 0.003) as for the reference tables.
TEST(MonteCarloCurve, CalibratedMaterialsPredictTheirDisplayColours) {
  const PrinterProfile profile =
      load_profile(shipped_dir() / "j750.json", {shipped_dir()}, ProfileUse::Print);
  ASSERT_EQ(profile.reflectance_model, ReflectanceModel::MonteCarlo);
  SlabSpec spec;
  SlabLayer layer;
  layer.thickness_mm = 1000.0;  // >= 6000 mean free paths: semi-infinite
  std::vector<double> expected;
  for (MaterialRole role : kMixingRoles) {
    const Material& m = profile.material(role);
    const glm::dvec3 display =
        srgb8_to_linear(m.display_srgb[0], m.display_srgb[1], m.display_srgb[2]);
    for (int c = 0; c < 3; ++c) {
      layer.albedo.push_back(m.albedo[c]);
      layer.sigma_t.push_back(m.sigma_t[c]);
      layer.g.push_back(m.g[c]);
      expected.push_back(std::max(display[c], 0.001));  // calibrate's clamp
    }
  }
  spec.layers = {layer};
  spec.index_of_refraction = profile.index_of_refraction;
  SlabOptions options;
  options.spp = 150000;
  options.seed = 11;  // not the curve's seed: independent paths
  const SlabResult result = predict_slab(spec, options);
  for (size_t i = 0; i < expected.size(); ++i) {
    const std::string what =
        std::string(role_name(kMixingRoles[i / 3])) + " channel " + std::to_string(i % 3);
    EXPECT_LE(result.reflectance_stderr[i], 0.001) << what;
    EXPECT_NEAR(result.reflectance[i], expected[i],
                std::max(3.0 * result.reflectance_stderr[i], 0.003))
        << what;
  }
}

TEST(MonteCarloCurve, SameBytesWithOneAndTwoThreads) {
  MonteCarloCurveOptions options;
  options.spp = 1 << 10;
  MonteCarloCurve one;
  {
    tbb::global_control serial(tbb::global_control::max_allowed_parallelism, 1);
    one = monte_carlo_reflectance_curve(options);
  }
  const MonteCarloCurve two = monte_carlo_reflectance_curve(options);
  EXPECT_EQ(one.reflectance, two.reflectance);
  EXPECT_EQ(one.reflectance_stderr, two.reflectance_stderr);
}

TEST(MonteCarloCurve, FileRoundTripsAndBadFilesNameTheLine) {
  testing::TempDir tmp;
  const MonteCarloCurve shipped = shipped_curve();
  const fs::path path = tmp.path / "curve.tsv";
  write_monte_carlo_curve(shipped, path, "a comment\nover two lines");
  const MonteCarloCurve back = read_monte_carlo_curve(path);
  EXPECT_EQ(back.albedo, shipped.albedo);
  EXPECT_EQ(back.reflectance, shipped.reflectance);

  const auto expect_input_error = [&](const std::string& text, const std::string& needle) {
    std::ofstream(path, std::ios::binary) << text;
    try {
      read_monte_carlo_curve(path);
      ADD_FAILURE() << "no error for: " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
    }
  };
  expect_input_error("0 0 0\n", ":1: expected the header");
  expect_input_error("# c\nalbedo\treflectance\tstderr\n0\t0\t0\n0.5\tx\t0\n",
                     ":4: expected three");
  expect_input_error("albedo\treflectance\tstderr\n0\t0\t0\n", "at least two rows");
  EXPECT_THROW(read_monte_carlo_curve(tmp.path / "missing.tsv"), InputError);
}

}  // namespace
}  // namespace unscatter
