#pragma once
// Colour conversions: sRGB <-> linear RGB, linear RGB <-> CIELAB (D65, and D50 for measuring
// devices), colour differences.
#include <glm/vec3.hpp>

namespace unscatter {

/// sRGB transfer function: encoded value in [0,1] to linear.
double srgb_to_linear(double encoded);
/// Inverse sRGB transfer function: linear value in [0,1] to encoded.
double linear_to_srgb(double linear);
glm::dvec3 srgb_to_linear(const glm::dvec3& encoded);
glm::dvec3 linear_to_srgb(const glm::dvec3& linear);
/// 8-bit sRGB (0..255 per channel) to linear RGB.
glm::dvec3 srgb8_to_linear(int r, int g, int b);

/// Linear sRGB primaries to CIE XYZ (D65, Y of white = 1).
glm::dvec3 linear_rgb_to_xyz(const glm::dvec3& rgb);
/// CIE XYZ to CIELAB relative to the D65 white.
glm::dvec3 xyz_to_lab(const glm::dvec3& xyz);
/// Linear RGB to CIELAB (D65).
glm::dvec3 linear_rgb_to_lab(const glm::dvec3& rgb);
/// CIELAB (D65) to CIE XYZ, the inverse of xyz_to_lab.
glm::dvec3 lab_to_xyz(const glm::dvec3& lab);
/// CIELAB (D65) to linear RGB (not clamped: colours outside the sRGB gamut leave [0, 1]).
glm::dvec3 lab_to_linear_rgb(const glm::dvec3& lab);

/// CIELAB relative to D50 (the ICC connection space spectrophotometers report) to linear sRGB
/// (D65), through Bradford's chromatic adaptation; not clamped.
glm::dvec3 lab_d50_to_linear_rgb(const glm::dvec3& lab_d50);
/// Linear sRGB to CIELAB D50, the inverse of lab_d50_to_linear_rgb.
glm::dvec3 linear_rgb_to_lab_d50(const glm::dvec3& rgb);

/// CIEDE2000 colour difference between two CIELAB colours (kL = kC = kH = 1).
double ciede2000(const glm::dvec3& lab1, const glm::dvec3& lab2);
/// CIEDE2000 between two reflectances in linear RGB, each clamped to [0, 1] first: a Monte Carlo
/// estimate can leave the range by its noise, and the cube root of CIELAB is not defined below 0.
double ciede2000_linear_rgb(const glm::dvec3& rgb1, const glm::dvec3& rgb2);
/// CIE94 colour difference (graphic arts weights), reference colour first.
double cie94(const glm::dvec3& lab_reference, const glm::dvec3& lab_sample);

}  // namespace unscatter
