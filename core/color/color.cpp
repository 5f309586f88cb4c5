#include "core/color/color.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>
#include <glm/vec2.hpp>

namespace unscatter {

namespace {

constexpr double kDegree = std::numbers::pi / 180.0;

// D65 white of the sRGB primaries, Y = 1 (the row sums of the matrix below).
constexpr double kWhiteX = 0.95047;
constexpr double kWhiteY = 1.0;
constexpr double kWhiteZ = 1.08883;

// CIELAB's cube-root function with its linear segment near black (CIE 15:2004).
double lab_f(double t) {
  constexpr double delta = 6.0 / 29.0;
  if (t > delta * delta * delta) return std::cbrt(t);
  return t / (3.0 * delta * delta) + 4.0 / 29.0;
}

// Hue angle in degrees in [0, 360); 0 for a neutral colour, as Sharma et al. prescribe.
double hue_degrees(double b, double a) {
  if (a == 0.0 && b == 0.0) return 0.0;
  double h = std::atan2(b, a) / kDegree;
  return h < 0.0 ? h + 360.0 : h;
}

double pow7(double x) {
  const double x2 = x * x;
  return x2 * x2 * x2 * x;
}

}  // namespace

double srgb_to_linear(double encoded) {
  if (encoded <= 0.04045) return encoded / 12.92;
  return std::pow((encoded + 0.055) / 1.055, 2.4);
}

double linear_to_srgb(double linear) {
  if (linear <= 0.0031308) return 12.92 * linear;
  return 1.055 * std::pow(linear, 1.0 / 2.4) - 0.055;
}

glm::dvec3 srgb_to_linear(const glm::dvec3& encoded) {
  return {srgb_to_linear(encoded.x), srgb_to_linear(encoded.y), srgb_to_linear(encoded.z)};
}

glm::dvec3 linear_to_srgb(const glm::dvec3& linear) {
  return {linear_to_srgb(linear.x), linear_to_srgb(linear.y), linear_to_srgb(linear.z)};
}

glm::dvec3 srgb8_to_linear(int r, int g, int b) {
  return srgb_to_linear(glm::dvec3(r, g, b) / 255.0);
}

glm::dvec3 linear_rgb_to_xyz(const glm::dvec3& rgb) {
  // The IEC 61966-2-1 primaries scaled so that RGB white lands exactly on the D65 white that
  // xyz_to_lab divides by (the standard's 4-digit matrix misses it by 1e-4, which would tint
  // white by a* = 0.005); to 7 digits this is the usual 0.4124564, 0.3575761, ... matrix.
  static const glm::dmat3 rgb_to_xyz = [] {
    const glm::dvec2 primaries[3] = {{0.64, 0.33}, {0.30, 0.60}, {0.15, 0.06}};
    glm::dmat3 xyz_of_primaries;
    for (int i = 0; i < 3; ++i) {
      const glm::dvec2 xy = primaries[i];
      xyz_of_primaries[i] = glm::dvec3(xy.x / xy.y, 1.0, (1.0 - xy.x - xy.y) / xy.y);
    }
    const glm::dvec3 scale = glm::inverse(xyz_of_primaries) * glm::dvec3(kWhiteX, kWhiteY, kWhiteZ);
    for (int i = 0; i < 3; ++i) xyz_of_primaries[i] *= scale[i];
    return xyz_of_primaries;
  }();
  return rgb_to_xyz * rgb;
}

glm::dvec3 xyz_to_lab(const glm::dvec3& xyz) {
  const double fx = lab_f(xyz.x / kWhiteX);
  const double fy = lab_f(xyz.y / kWhiteY);
  const double fz = lab_f(xyz.z / kWhiteZ);
  return {116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)};
}

glm::dvec3 linear_rgb_to_lab(const glm::dvec3& rgb) {
  return xyz_to_lab(linear_rgb_to_xyz(rgb));
}

glm::dvec3 lab_to_xyz(const glm::dvec3& lab) {
  // Inverse of lab_f: cube above the knee, the linear segment below it.
  auto f_inverse = [](double f) {
    constexpr double delta = 6.0 / 29.0;
    return f > delta ? f * f * f : 3.0 * delta * delta * (f - 4.0 / 29.0);
  };
  const double fy = (lab.x + 16.0) / 116.0;
  return {kWhiteX * f_inverse(fy + lab.y / 500.0), kWhiteY * f_inverse(fy),
          kWhiteZ * f_inverse(fy - lab.z / 200.0)};
}

namespace {

glm::dvec3 xyz_to_linear_rgb(const glm::dvec3& xyz) {
  static const glm::dmat3 xyz_to_rgb = glm::inverse([] {
    glm::dmat3 m;
    for (int i = 0; i < 3; ++i) {
      glm::dvec3 e(0.0);
      e[i] = 1.0;
      m[i] = linear_rgb_to_xyz(e);
    }
    return m;
  }());
  return xyz_to_rgb * xyz;
}

// The D50 white (ICC PCS) and Bradford's chromatic adaptation between D50 and D65
// (Lindbloom's matrices; glm is column-major, so each constructor lists columns).
const glm::dvec3 kWhiteD50(0.96422, 1.0, 0.82521);
const glm::dmat3 kBradfordD50ToD65(0.9555766, -0.0282895, 0.0122982, -0.0230393, 1.0099416,
                                   -0.0204830, 0.0631636, 0.0210077, 1.3299098);

}  // namespace

glm::dvec3 lab_to_linear_rgb(const glm::dvec3& lab) {
  return xyz_to_linear_rgb(lab_to_xyz(lab));
}

glm::dvec3 lab_d50_to_linear_rgb(const glm::dvec3& lab_d50) {
  // lab_to_xyz is relative to D65's white: rescale to D50's, then adapt.
  const glm::dvec3 xyz_d50 =
      lab_to_xyz(lab_d50) / glm::dvec3(kWhiteX, kWhiteY, kWhiteZ) * kWhiteD50;
  return xyz_to_linear_rgb(kBradfordD50ToD65 * xyz_d50);
}

glm::dvec3 linear_rgb_to_lab_d50(const glm::dvec3& rgb) {
  static const glm::dmat3 d65_to_d50 = glm::inverse(kBradfordD50ToD65);
  const glm::dvec3 xyz_d50 = d65_to_d50 * linear_rgb_to_xyz(rgb);
  return xyz_to_lab(xyz_d50 / kWhiteD50 * glm::dvec3(kWhiteX, kWhiteY, kWhiteZ));
}

double ciede2000(const glm::dvec3& lab1, const glm::dvec3& lab2) {
  // Variable names follow Sharma, Wu & Dalal (2005), Eqs. 2-22.
  const double L1 = lab1.x, a1 = lab1.y, b1 = lab1.z;
  const double L2 = lab2.x, a2 = lab2.y, b2 = lab2.z;

  const double C1 = std::hypot(a1, b1);
  const double C2 = std::hypot(a2, b2);
  const double C_mean7 = pow7(0.5 * (C1 + C2));
  const double G = 0.5 * (1.0 - std::sqrt(C_mean7 / (C_mean7 + pow7(25.0))));
  const double a1p = (1.0 + G) * a1;
  const double a2p = (1.0 + G) * a2;
  const double C1p = std::hypot(a1p, b1);
  const double C2p = std::hypot(a2p, b2);
  const double h1p = hue_degrees(b1, a1p);
  const double h2p = hue_degrees(b2, a2p);

  const double dLp = L2 - L1;
  const double dCp = C2p - C1p;
  const double chroma_product = C1p * C2p;
  double dhp = 0.0;
  if (chroma_product != 0.0) {
    dhp = h2p - h1p;
    if (dhp > 180.0)
      dhp -= 360.0;
    else if (dhp < -180.0)
      dhp += 360.0;
  }
  const double dHp = 2.0 * std::sqrt(chroma_product) * std::sin(0.5 * dhp * kDegree);

  const double Lp_mean = 0.5 * (L1 + L2);
  const double Cp_mean = 0.5 * (C1p + C2p);
  double hp_mean = h1p + h2p;
  if (chroma_product != 0.0) {
    if (std::abs(h1p - h2p) <= 180.0)
      hp_mean *= 0.5;
    else if (h1p + h2p < 360.0)
      hp_mean = 0.5 * (hp_mean + 360.0);
    else
      hp_mean = 0.5 * (hp_mean - 360.0);
  }

  const double T = 1.0 - 0.17 * std::cos((hp_mean - 30.0) * kDegree) +
                   0.24 * std::cos(2.0 * hp_mean * kDegree) +
                   0.32 * std::cos((3.0 * hp_mean + 6.0) * kDegree) -
                   0.20 * std::cos((4.0 * hp_mean - 63.0) * kDegree);
  const double d_theta = 30.0 * std::exp(-std::pow((hp_mean - 275.0) / 25.0, 2.0));
  const double Cp_mean7 = pow7(Cp_mean);
  const double R_C = 2.0 * std::sqrt(Cp_mean7 / (Cp_mean7 + pow7(25.0)));
  const double L50 = (Lp_mean - 50.0) * (Lp_mean - 50.0);
  const double S_L = 1.0 + 0.015 * L50 / std::sqrt(20.0 + L50);
  const double S_C = 1.0 + 0.045 * Cp_mean;
  const double S_H = 1.0 + 0.015 * Cp_mean * T;
  const double R_T = -std::sin(2.0 * d_theta * kDegree) * R_C;

  const double l = dLp / S_L;
  const double c = dCp / S_C;
  const double h = dHp / S_H;
  return std::sqrt(std::max(0.0, l * l + c * c + h * h + R_T * c * h));
}

double ciede2000_linear_rgb(const glm::dvec3& rgb1, const glm::dvec3& rgb2) {
  return ciede2000(linear_rgb_to_lab(glm::clamp(rgb1, 0.0, 1.0)),
                   linear_rgb_to_lab(glm::clamp(rgb2, 0.0, 1.0)));
}

double cie94(const glm::dvec3& lab_reference, const glm::dvec3& lab_sample) {
  // Graphic-arts weights: kL = 1, K1 = 0.045, K2 = 0.015; S_C and S_H use the reference chroma,
  // which is why the difference is not symmetric.
  const double dL = lab_reference.x - lab_sample.x;
  const double C1 = std::hypot(lab_reference.y, lab_reference.z);
  const double C2 = std::hypot(lab_sample.y, lab_sample.z);
  const double dC = C1 - C2;
  const double da = lab_reference.y - lab_sample.y;
  const double db = lab_reference.z - lab_sample.z;
  // Rounding can make the hue term slightly negative for colours of equal hue.
  const double dH2 = std::max(0.0, da * da + db * db - dC * dC);
  const double S_C = 1.0 + 0.045 * C1;
  const double S_H = 1.0 + 0.015 * C1;
  return std::sqrt(dL * dL + (dC / S_C) * (dC / S_C) + dH2 / (S_H * S_H));
}

}  // namespace unscatter
