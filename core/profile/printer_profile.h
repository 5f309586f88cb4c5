#pragma once
// The printer profile as the core sees it: resolution, tray, materials with optical parameters,
// and the RGB -> CMYKW mapping. Read from JSON by formats/profile_json.h.
#include <array>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <glm/vec3.hpp>

#include "core/gamut/pair_gamut.h"

namespace unscatter {

/// What a material is for in the colour mixture.
enum class MaterialRole { Cyan, Magenta, Yellow, Black, White, Clear };

/// The five mixing materials in the order of every CMYKW vector.
constexpr int kMixingMaterials = 5;  // C, M, Y, K, W
using Cmykw = std::array<float, kMixingMaterials>;

/// One printing material.
struct Material {
  std::string name;  ///< e.g. "VeroCyan-V"
  MaterialRole role = MaterialRole::White;
  std::array<unsigned char, 3> label{255, 255, 255};  ///< its colour in the slice PNGs
  glm::dvec3 sigma_t{6.0, 9.0, 24.0};                 ///< extinction per R,G,B [1/mm]
  glm::dvec3 albedo{1.0};                             ///< single-scattering albedo per R,G,B
  glm::dvec3 g{0.4};                                  ///< Henyey-Greenstein anisotropy per R,G,B
  std::array<int, 3> display_srgb{255, 255, 255};     ///< sRGB of a thick patch (calibration input)
  glm::dvec3 sigma_s() const { return sigma_t * albedo; }
  glm::dvec3 sigma_a() const { return sigma_t - sigma_s(); }
};

/// Which reflectance curve R(albedo) of a thick slab the mapping was built with.
enum class ReflectanceModel { ElekEq4, MonteCarlo };

/// The RGB -> CMYKW look-up table: a cube of `size`^3 nodes over gamma-encoded (sRGB) RGB,
/// node (r, g, b) at index (b * size + g) * size + r, each holding C, M, Y, K, W fractions.
struct CmykwTable {
  int size = 0;
  std::vector<Cmykw> nodes;
  /// Trilinear lookup at a linear RGB colour (clamped to [0,1]).
  Cmykw lookup(const glm::dvec3& linear_rgb) const;
};

/// A printer gamut as calibration stores it: a segment-maxima boundary in CIE LCh, the largest
/// chroma any mixture reaches per hue sector and whole lightness step (-1 where none reaches
/// that lightness), row-major by sector (core/gamut/printer_gamut.h).
struct GamutBoundary {
  int hue_sectors = 0;
  int lightness_steps = 0;
  std::vector<float> max_chroma;  ///< hue_sectors x lightness_steps
  double min_lightness = 0.0, max_lightness = 0.0;
  bool empty() const { return max_chroma.empty(); }
};

/// The halftone-aware correction of the tonal mixture model (issue #13): how much of the light
/// each ink's halftoned voxels take, as an effective fraction per channel. A sparse voxel of a
/// strongly absorbing ink shields part of itself, so it absorbs less than its volume fraction
/// says: e = f Q with Q <= 1, Q = 1 for a solid block (no halftone). White takes what the inks
/// leave, 1 - sum e.
///
/// Q is measured on single-ink patches at the knot fractions (e at each knot; e linear between
/// knots, from 0 to the first and from the last to 1; Q(g) = e(g) / g). How isolated a voxel is
/// depends on the other inks too, because error diffusion spreads all inks as one pattern: ink
/// i's Q is read at its coverage g = f_i + sharing (F - f_i), F the total ink fraction, with
/// `sharing` (per channel, in [0, 1]) fitted to patches of two inks. Empty: the linear model.
struct HalftoneCoverage {
  std::vector<double> knots;  ///< increasing fractions in (0, 1)
  /// Per ink (C, M, Y, K), e at each knot per R, G, B channel; non-decreasing along the knots.
  std::array<std::vector<glm::dvec3>, kMixingMaterials - 1> effective;
  glm::dvec3 sharing{0.0};  ///< per channel: how much the other inks count toward a coverage
  bool empty() const { return knots.empty(); }
  /// e of ink `ink` (0..3) alone at fraction `fraction` per channel (the knots' curve), and
  /// de/df when `slope` is given.
  glm::dvec3 effective_fraction(int ink, double fraction, glm::dvec3* slope = nullptr) const;
  /// e of every ink of a mixture with ink fractions `inks` (C, M, Y, K), and when `jacobian` is
  /// given, (*jacobian)[i][j] = de_i / df_j per channel.
  std::array<glm::dvec3, kMixingMaterials - 1> effective_fractions(
      const std::array<double, kMixingMaterials - 1>& inks,
      std::array<std::array<glm::dvec3, kMixingMaterials - 1>, kMixingMaterials - 1>* jacobian =
          nullptr) const;
};

/// Everything unscatter knows about one printer.
struct PrinterProfile {
  std::string id;    ///< e.g. "j750"
  std::string name;  ///< human-readable
  std::string vendor;
  std::filesystem::path source;  ///< the JSON file it was read from
  std::array<double, 3> tray_mm{490.0, 390.0, 200.0};
  double dpi_x = 600.0;
  double dpi_y = 300.0;
  double layer_mm = 0.027;
  double clear_coat_mm = 0.12;
  int max_colors_per_slice = 6;
  double index_of_refraction = 1.5;
  std::vector<Material> materials;  ///< every role exactly once
  ReflectanceModel reflectance_model = ReflectanceModel::ElekEq4;
  int mixture_levels = 0;  ///< C, M, Y, K levels of the mixture grid the table was built from
  CmykwTable cmykw;
  /// The (albedo, R) table of the Monte Carlo curve R_mc the mapping was built with
  /// (calibration.reflectance_curve); empty for Eq. 4 profiles.
  std::vector<std::pair<double, double>> reflectance_curve;
  /// The gamut calibration computed from the mixtures (calibration.gamut); empty for profiles
  /// calibrated before it was stored, whose gamut is computed when a job needs it.
  GamutBoundary gamut;
  /// The pair gamut of thin walls (calibration.pair_gamut); empty when the profile has none.
  PairGamut pair_gamut;
  /// The halftone-aware correction the table and gamut were built with
  /// (calibration.halftone_coverage); empty: the linear mixture model.
  HalftoneCoverage coverage;

  double pitch_x_mm() const { return 25.4 / dpi_x; }
  double pitch_y_mm() const { return 25.4 / dpi_y; }
  /// Solution-grid voxel size: the coarsest printer axis (DESIGN section 2).
  double solution_voxel_mm() const;
  /// The material with the given role (validated to exist).
  const Material& material(MaterialRole role) const;
  /// Index into `materials` of the given role.
  int material_index(MaterialRole role) const;
};

/// Name of a role as written in profiles ("cyan", ...).
const char* role_name(MaterialRole role);

}  // namespace unscatter
