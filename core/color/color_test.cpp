#include "core/color/color.h"

#include <array>
#include <cmath>

#include <gtest/gtest.h>

namespace unscatter {
namespace {

TEST(Srgb, RoundTripsEveryEightBitValue) {
  for (int i = 0; i <= 255; ++i) {
    const double encoded = i / 255.0;
    EXPECT_NEAR(linear_to_srgb(srgb_to_linear(encoded)), encoded, 1e-12) << i;
  }
  for (int i = 0; i <= 1000; ++i) {
    const double linear = i / 1000.0;
    EXPECT_NEAR(srgb_to_linear(linear_to_srgb(linear)), linear, 1e-12) << i;
  }
}

TEST(Srgb, MatchesTheStandardsBreakpointsAndEnds) {
  EXPECT_DOUBLE_EQ(srgb_to_linear(0.0), 0.0);
  EXPECT_DOUBLE_EQ(srgb_to_linear(1.0), 1.0);
  EXPECT_NEAR(srgb_to_linear(0.04045), 0.04045 / 12.92, 1e-15);
  EXPECT_NEAR(linear_to_srgb(0.0031308), 12.92 * 0.0031308, 1e-15);
  // Both segments of IEC 61966-2-1 meet at the breakpoint to within the standard's rounding.
  EXPECT_NEAR(std::pow((0.04045 + 0.055) / 1.055, 2.4), 0.04045 / 12.92, 1e-7);
  // 8-bit mid grey.
  EXPECT_NEAR(srgb8_to_linear(128, 128, 128).x, 0.2158605, 1e-6);
  const glm::dvec3 v = linear_to_srgb(srgb_to_linear(glm::dvec3(0.1, 0.5, 0.9)));
  EXPECT_NEAR(v.x, 0.1, 1e-12);
  EXPECT_NEAR(v.y, 0.5, 1e-12);
  EXPECT_NEAR(v.z, 0.9, 1e-12);
}

TEST(Lab, WhiteIsHundredNeutral) {
  const glm::dvec3 lab = linear_rgb_to_lab(glm::dvec3(1.0));
  EXPECT_NEAR(lab.x, 100.0, 1e-5);
  EXPECT_NEAR(lab.y, 0.0, 1e-5);
  EXPECT_NEAR(lab.z, 0.0, 1e-5);
  const glm::dvec3 black = linear_rgb_to_lab(glm::dvec3(0.0));
  EXPECT_NEAR(black.x, 0.0, 1e-12);
  EXPECT_NEAR(black.y, 0.0, 1e-12);
  EXPECT_NEAR(black.z, 0.0, 1e-12);
}

TEST(Lab, GreysAreNeutralAndPrimariesAreWhereTheyShouldBe) {
  for (double v : {0.001, 0.01, 0.2, 0.5, 0.9}) {
    const glm::dvec3 lab = linear_rgb_to_lab(glm::dvec3(v));
    EXPECT_NEAR(lab.y, 0.0, 1e-4) << v;
    EXPECT_NEAR(lab.z, 0.0, 1e-4) << v;
  }
  // Y of the sRGB red primary is 0.2126729 (7 digits), so L* = 116 cbrt(Y) - 16.
  const glm::dvec3 red = linear_rgb_to_lab(glm::dvec3(1.0, 0.0, 0.0));
  EXPECT_NEAR(red.x, 116.0 * std::cbrt(0.2126729) - 16.0, 1e-4);
  EXPECT_NEAR(red.x, 53.24, 0.01);
  EXPECT_NEAR(red.y, 80.09, 0.01);
  EXPECT_NEAR(red.z, 67.20, 0.01);
}

TEST(Xyz, MatchesTheSevenDigitSrgbMatrix) {
  const double expected[3][3] = {{0.4124564, 0.3575761, 0.1804375},
                                 {0.2126729, 0.7151522, 0.0721750},
                                 {0.0193339, 0.1191920, 0.9503041}};
  for (int column = 0; column < 3; ++column) {
    glm::dvec3 rgb(0.0);
    rgb[column] = 1.0;
    const glm::dvec3 xyz = linear_rgb_to_xyz(rgb);
    for (int row = 0; row < 3; ++row)
      EXPECT_NEAR(xyz[row], expected[row][column], 1e-6) << row << "," << column;
  }
  const glm::dvec3 white = linear_rgb_to_xyz(glm::dvec3(1.0));
  EXPECT_NEAR(white.x, 0.95047, 1e-12);
  EXPECT_NEAR(white.y, 1.0, 1e-12);
  EXPECT_NEAR(white.z, 1.08883, 1e-12);
}

struct Ciede2000Pair {
  glm::dvec3 lab1;
  glm::dvec3 lab2;
  double delta_e;
};

// The 34 pairs of Sharma, Wu & Dalal, "The CIEDE2000 color-difference formula: implementation
// notes, supplementary test data, and mathematical observations", Color Res. Appl. 30 (2005),
// Table 1, with their CIEDE2000 differences to four decimals.
constexpr std::array<Ciede2000Pair, 34> kSharmaPairs{{
    {{50.0000, 2.6772, -79.7751}, {50.0000, 0.0000, -82.7485}, 2.0425},
    {{50.0000, 3.1571, -77.2803}, {50.0000, 0.0000, -82.7485}, 2.8615},
    {{50.0000, 2.8361, -74.0200}, {50.0000, 0.0000, -82.7485}, 3.4412},
    {{50.0000, -1.3802, -84.2814}, {50.0000, 0.0000, -82.7485}, 1.0000},
    {{50.0000, -1.1848, -84.8006}, {50.0000, 0.0000, -82.7485}, 1.0000},
    {{50.0000, -0.9009, -85.5211}, {50.0000, 0.0000, -82.7485}, 1.0000},
    {{50.0000, 0.0000, 0.0000}, {50.0000, -1.0000, 2.0000}, 2.3669},
    {{50.0000, -1.0000, 2.0000}, {50.0000, 0.0000, 0.0000}, 2.3669},
    {{50.0000, 2.4900, -0.0010}, {50.0000, -2.4900, 0.0009}, 7.1792},
    {{50.0000, 2.4900, -0.0010}, {50.0000, -2.4900, 0.0010}, 7.1792},
    {{50.0000, 2.4900, -0.0010}, {50.0000, -2.4900, 0.0011}, 7.2195},
    {{50.0000, 2.4900, -0.0010}, {50.0000, -2.4900, 0.0012}, 7.2195},
    {{50.0000, -0.0010, 2.4900}, {50.0000, 0.0009, -2.4900}, 4.8045},
    {{50.0000, -0.0010, 2.4900}, {50.0000, 0.0010, -2.4900}, 4.8045},
    {{50.0000, -0.0010, 2.4900}, {50.0000, 0.0011, -2.4900}, 4.7461},
    {{50.0000, 2.5000, 0.0000}, {50.0000, 0.0000, -2.5000}, 4.3065},
    {{50.0000, 2.5000, 0.0000}, {73.0000, 25.0000, -18.0000}, 27.1492},
    {{50.0000, 2.5000, 0.0000}, {61.0000, -5.0000, 29.0000}, 22.8977},
    {{50.0000, 2.5000, 0.0000}, {56.0000, -27.0000, -3.0000}, 31.9030},
    {{50.0000, 2.5000, 0.0000}, {58.0000, 24.0000, 15.0000}, 19.4535},
    {{50.0000, 2.5000, 0.0000}, {50.0000, 3.1736, 0.5854}, 1.0000},
    {{50.0000, 2.5000, 0.0000}, {50.0000, 3.2972, 0.0000}, 1.0000},
    {{50.0000, 2.5000, 0.0000}, {50.0000, 1.8634, 0.5757}, 1.0000},
    {{50.0000, 2.5000, 0.0000}, {50.0000, 3.2592, 0.3350}, 1.0000},
    {{60.2574, -34.0099, 36.2677}, {60.4626, -34.1751, 39.4387}, 1.2644},
    {{63.0109, -31.0961, -5.8663}, {62.8187, -29.7946, -4.0864}, 1.2630},
    {{61.2901, 3.7196, -5.3901}, {61.4292, 2.2480, -4.9620}, 1.8731},
    {{35.0831, -44.1164, 3.7933}, {35.0232, -40.0716, 1.5901}, 1.8645},
    {{22.7233, 20.0904, -46.6940}, {23.0331, 14.9730, -42.5619}, 2.0373},
    {{36.4612, 47.8580, 18.3852}, {36.2715, 50.5065, 21.2231}, 1.4146},
    {{90.8027, -2.0831, 1.4410}, {91.1528, -1.6435, 0.0447}, 1.4441},
    {{90.9257, -0.5406, -0.9208}, {88.6381, -0.8985, -0.7239}, 1.5381},
    {{6.7747, -0.2908, -2.4247}, {5.8714, -0.0985, -2.2286}, 0.6377},
    {{2.0776, 0.0795, -1.1350}, {0.9033, -0.0636, -0.5514}, 0.9082},
}};

// sRGB primaries in CIELAB D50 with Bradford adaptation, as Lindbloom's calculator and ICC
// sRGB profiles give them; 0.3 allows for the matrices' rounding between sources.
TEST(LabD50, SrgbPrimariesAndWhiteAreWhereIccPutsThem) {
  struct Case {
    glm::dvec3 rgb, lab;
  };
  const Case cases[] = {{{1, 1, 1}, {100.0, 0.0, 0.0}},
                        {{1, 0, 0}, {54.29, 80.80, 69.89}},
                        {{0, 1, 0}, {87.82, -79.29, 80.99}},
                        {{0, 0, 1}, {29.57, 68.29, -112.03}}};
  for (const Case& c : cases) {
    const glm::dvec3 lab = linear_rgb_to_lab_d50(c.rgb);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(lab[i], c.lab[i], 0.3) << c.rgb[0] << c.rgb[1] << i;
  }
  for (const glm::dvec3 rgb : {glm::dvec3(0.2, 0.5, 0.05), glm::dvec3(0.9, 0.01, 0.4)}) {
    const glm::dvec3 back = lab_d50_to_linear_rgb(linear_rgb_to_lab_d50(rgb));
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(back[i], rgb[i], 1e-9);
  }
}

TEST(Ciede2000, MatchesSharmaWuDalalTestData) {
  for (size_t i = 0; i < kSharmaPairs.size(); ++i) {
    const Ciede2000Pair& p = kSharmaPairs[i];
    EXPECT_NEAR(ciede2000(p.lab1, p.lab2), p.delta_e, 1e-4) << "pair " << i + 1;
    // The formula is symmetric in its arguments.
    EXPECT_NEAR(ciede2000(p.lab2, p.lab1), p.delta_e, 1e-4) << "pair " << i + 1 << " swapped";
  }
}

TEST(Ciede2000, IsZeroForEqualColours) {
  EXPECT_DOUBLE_EQ(ciede2000({50, 10, -20}, {50, 10, -20}), 0.0);
  EXPECT_DOUBLE_EQ(ciede2000({0, 0, 0}, {0, 0, 0}), 0.0);
}

TEST(Ciede2000, OfLinearRgbClampsReflectancesToTheUnitRange) {
  // Linear grey 0.18 is L* 49.496 (CIE 1976: 116 * 0.18^(1/3) - 16); black is L* 0. A neutral
  // pair differs in lightness only, and CIEDE2000's S_L = 1 + 0.015 (L - 50)^2 / sqrt(20 +
  // (L - 50)^2) at the mean lightness 24.748: 1.3730, so 49.496 / 1.3730 = 36.05.
  EXPECT_NEAR(ciede2000_linear_rgb(glm::dvec3(0.18), glm::dvec3(0.0)), 36.05, 0.01);
  // Out of range (a noisy Monte Carlo estimate) reads as the nearest reflectance.
  EXPECT_DOUBLE_EQ(ciede2000_linear_rgb(glm::dvec3(1.02, 0.5, -0.01), glm::dvec3(1.0, 0.5, 0.0)),
                   0.0);
  EXPECT_DOUBLE_EQ(ciede2000_linear_rgb(glm::dvec3(0.3, 0.2, 0.1), glm::dvec3(0.1, 0.2, 0.3)),
                   ciede2000(linear_rgb_to_lab(glm::dvec3(0.3, 0.2, 0.1)),
                             linear_rgb_to_lab(glm::dvec3(0.1, 0.2, 0.3))));
}

TEST(Cie94, GraphicArtsWeights) {
  // Lightness differences are unweighted.
  EXPECT_NEAR(cie94({50, 0, 0}, {45, 0, 0}), 5.0, 1e-12);
  // A pure chroma difference is divided by 1 + 0.045 C of the reference.
  EXPECT_NEAR(cie94({50, 20, 0}, {50, 10, 0}), 10.0 / (1.0 + 0.045 * 20.0), 1e-12);
  // A pure hue difference at equal chroma is divided by 1 + 0.015 C of the reference.
  const double dH = std::hypot(20.0 - 0.0, 0.0 - 20.0);
  EXPECT_NEAR(cie94({50, 20, 0}, {50, 0, 20}), dH / (1.0 + 0.015 * 20.0), 1e-12);
  // Not symmetric: the reference's chroma sets the weights.
  EXPECT_GT(std::abs(cie94({50, 20, 0}, {50, 10, 0}) - cie94({50, 10, 0}, {50, 20, 0})), 0.1);
  EXPECT_DOUBLE_EQ(cie94({30, -5, 7}, {30, -5, 7}), 0.0);
}

}  // namespace
}  // namespace unscatter
