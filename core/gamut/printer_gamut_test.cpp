// The printer gamut and its hue-preserving minimum-difference clip (§5.1): colours the printer
// can show stay as they are, colours it cannot show move inside along their own hue, and the
// result is a colour some mixture really shows.
#include "core/gamut/printer_gamut.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "core/color/color.h"
#include "core/job/job.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {

double hue_deg(const glm::dvec3& lab) {
  double h = std::atan2(lab.z, lab.y) * 180.0 / std::numbers::pi;
  return h < 0.0 ? h + 360.0 : h;
}

class Gamut : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    profile_ = new PrinterProfile(testing::shipped_profile("j750"));
    ASSERT_FALSE(profile_->reflectance_curve.empty()) << "j750 should carry its R_mc curve";
    gamut_ = new PrinterGamut(profile_gamut(*profile_));
    curve_ = new ReflectanceCurve(ReflectanceCurve::from_table(profile_->reflectance_curve));
  }
  static void TearDownTestSuite() {
    delete profile_;
    delete gamut_;
    delete curve_;
  }
  static inline PrinterProfile* profile_ = nullptr;
  static inline PrinterGamut* gamut_ = nullptr;
  static inline ReflectanceCurve* curve_ = nullptr;
};

// The job uses the gamut calibration stored; it must be the one the profile's own mixtures
// and curve give (floats as written; the curve read back from its TSV).
TEST_F(Gamut, StoredGamutIsTheOneTheMixturesGive) {
  ASSERT_FALSE(profile_->gamut.empty()) << "j750 should store its gamut (calibration.gamut)";
  const GamutBoundary computed = PrinterGamut::from_profile(*profile_, *curve_).boundary();
  const GamutBoundary& stored = profile_->gamut;
  ASSERT_EQ(stored.max_chroma.size(), computed.max_chroma.size());
  EXPECT_NEAR(stored.min_lightness, computed.min_lightness, 1e-6);
  EXPECT_NEAR(stored.max_lightness, computed.max_lightness, 1e-6);
  double worst = 0.0;
  for (size_t i = 0; i < stored.max_chroma.size(); ++i) {
    ASSERT_EQ(stored.max_chroma[i] < 0.0f, computed.max_chroma[i] < 0.0f) << "cell " << i;
    worst = std::max(worst, double(std::abs(stored.max_chroma[i] - computed.max_chroma[i])));
  }
  EXPECT_LT(worst, 1e-4) << "chroma";
}

TEST_F(Gamut, MixtureColoursAreInsideAndStayPut) {
  // Random mixtures off the grid the gamut was sampled on: the descriptor's 1-unit lightness
  // steps and 3-degree sectors may clip them by about one CIELAB unit, no more.
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (int n = 0; n < 300; ++n) {
    Cmykw m{};
    float rest = 1.0f;
    for (int c = 0; c < 4; ++c) {
      m[size_t(c)] = rest * u(rng) * u(rng);
      rest -= m[size_t(c)];
    }
    m[4] = rest;
    const glm::dvec3 lab = linear_rgb_to_lab(predict_mixture_rgb(*profile_, *curve_, m));
    EXPECT_LT(ciede2000(lab, gamut_->map_lab(lab)), 1.5) << "mixture " << n;
  }
}

TEST_F(Gamut, OutOfGamutColoursKeepTheirHueAndLandOnAMixture) {
  // The shipped white (0.871 linear) is the lightest patch, so pure white is outside.
  const glm::dvec3 white = gamut_->map_linear_rgb(glm::dvec3(1.0));
  EXPECT_LT(white.y, 0.95);
  EXPECT_GT(white.y, 0.8);

  std::vector<glm::dvec3> mixtures;
  for (const Cmykw& m : cmykw_mixture_grid(24))
    mixtures.push_back(linear_rgb_to_lab(predict_mixture_rgb(*profile_, *curve_, m)));
  for (const glm::dvec3 rgb : {glm::dvec3(0, 0, 1), glm::dvec3(1, 0, 0), glm::dvec3(0, 1, 0),
                               glm::dvec3(1, 0, 1), glm::dvec3(0, 1, 1), glm::dvec3(1, 1, 0)}) {
    const glm::dvec3 lab = linear_rgb_to_lab(rgb);
    const glm::dvec3 mapped = gamut_->map_lab(lab);
    EXPECT_FALSE(gamut_->contains_lab(lab)) << rgb.x << rgb.y << rgb.z;
    EXPECT_LT(ciede2000(lab, mapped), ciede2000(lab, glm::dvec3(50, 0, 0)));
    double dh = std::abs(hue_deg(mapped) - hue_deg(lab));
    dh = std::min(dh, 360.0 - dh);
    EXPECT_LT(dh, 0.5) << "hue moved for " << rgb.x << rgb.y << rgb.z;
    // On the boundary: some mixture is within a few units (the descriptor's resolution).
    double nearest = std::numeric_limits<double>::max();
    for (const glm::dvec3& m : mixtures) nearest = std::min(nearest, ciede2000(mapped, m));
    EXPECT_LT(nearest, 3.0) << rgb.x << rgb.y << rgb.z;
    // Mapping twice changes nothing more.
    EXPECT_LT(ciede2000(mapped, gamut_->map_lab(mapped)), 0.5);
  }
}

}  // namespace
}  // namespace unscatter
