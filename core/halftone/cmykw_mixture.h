#pragma once
// The tonal mixture model of the RGB -> CMYKW mapping (DESIGN section 4, Halftone): a mixture of
// the five mixing materials has sigma_s and sigma_a mixed linearly by the fractions, and its
// colour is the reflectance R(albedo) of a thick slab of it, per channel. The look-up table
// inverts this model over the RGB cube.
#include <array>
#include <utility>
#include <vector>

#include <glm/vec3.hpp>

#include "core/common/interrupter.h"
#include "core/profile/printer_profile.h"

namespace unscatter {

/// The roles of the mixing materials in Cmykw order.
inline constexpr std::array<MaterialRole, kMixingMaterials> kMixingRoles{
    MaterialRole::Cyan, MaterialRole::Magenta, MaterialRole::Yellow, MaterialRole::Black,
    MaterialRole::White};

/// Reflectance R(albedo) of a semi-infinite homogeneous slab under uniform diffuse light, one
/// curve for all colour channels; non-decreasing in the albedo on [0, 1].
class ReflectanceCurve {
 public:
  /// The published fit of Elek et al. 2017, Eq. 4 (coefficients in DESIGN section 3).
  static ReflectanceCurve eq4();
  /// A tabulated curve, e.g. the project's Monte Carlo R_mc: (albedo, R) pairs with strictly
  /// increasing albedos in [0, 1] and non-decreasing R in [0, 1], at least two of them.
  /// Interpolated monotonically (piecewise cubic Hermite in sqrt(1 - albedo)); albedos outside
  /// the tabulated range take the end values. Throws Error on a table that breaks these rules.
  static ReflectanceCurve from_table(std::vector<std::pair<double, double>> albedo_reflectance);

  /// Which model this curve is (ElekEq4 for eq4(), MonteCarlo for from_table()).
  ReflectanceModel model() const { return model_; }
  /// R at a single-scattering albedo (clamped to [0, 1]).
  double operator()(double albedo) const;
  /// R per channel.
  glm::dvec3 operator()(const glm::dvec3& albedo) const;
  /// dR/dalbedo (finite: capped where the table's sqrt(1 - albedo) slope diverges at 1; 0
  /// outside the curve's domain).
  double derivative(double albedo) const;
  /// R and, when `slope` is not null, dR/dalbedo in one pass (what a solver needs).
  double evaluate(double albedo, double* slope) const;
  /// The albedo whose R is `reflectance` (bisection; R outside the curve's range clamps to the
  /// end albedos). Where the curve is flat, the smallest such albedo.
  double inverse(double reflectance) const;
  /// Inverse per channel.
  glm::dvec3 inverse(const glm::dvec3& reflectance) const;
  /// The table of a from_table() curve; empty for eq4().
  const std::vector<std::pair<double, double>>& table() const { return table_; }

 private:
  ReflectanceModel model_ = ReflectanceModel::ElekEq4;
  std::vector<std::pair<double, double>> table_;  // (albedo, R), albedo increasing
  std::vector<double> u_;                         // sqrt(1 - albedo), decreasing
  std::vector<double> slope_;                     // dR/du at the table's knots
};

/// The five mixing materials of a profile, ready to predict mixtures.
class CmykwMixture {
 public:
  /// Reads sigma_t and albedo of the cyan, magenta, yellow, black and white materials.
  CmykwMixture(const PrinterProfile& profile, ReflectanceCurve curve);

  /// Per-channel single-scattering albedo of a mixture (fractions in Cmykw order, summing to 1):
  /// the materials' sigma_s and sigma_t mixed by their effective fractions (the profile's
  /// halftone coverage; the fractions themselves when it has none).
  /// effective_fractions(): those fractions per channel, white last.
  glm::dvec3 albedo(const std::array<double, kMixingMaterials>& fractions) const;
  /// Predicted linear RGB of a thick uniform patch of the mixture.
  glm::dvec3 predict_linear_rgb(const std::array<double, kMixingMaterials>& fractions) const;
  /// Predicted linear RGB of a thick uniform patch of the mixture.
  glm::dvec3 predict_linear_rgb(const Cmykw& fractions) const;

  std::array<glm::dvec3, kMixingMaterials> effective_fractions(
      const std::array<double, kMixingMaterials>& fractions) const;

  const ReflectanceCurve& curve() const { return curve_; }
  const HalftoneCoverage& coverage() const { return coverage_; }
  const std::array<glm::dvec3, kMixingMaterials>& sigma_s() const { return sigma_s_; }
  const std::array<glm::dvec3, kMixingMaterials>& sigma_t() const { return sigma_t_; }

 private:
  std::array<glm::dvec3, kMixingMaterials> sigma_s_;
  std::array<glm::dvec3, kMixingMaterials> sigma_t_;
  ReflectanceCurve curve_;
  HalftoneCoverage coverage_;
};

/// Predicted linear RGB of a thick patch of the mixture `fractions` of the profile's materials.
glm::dvec3 predict_mixture_rgb(const PrinterProfile& profile, const ReflectanceCurve& curve,
                               const Cmykw& fractions);

/// The mixture grid: C, M, Y, K each on the levels (i / (levels - 1))^2, i = 0..levels-1, and
/// W = 1 - (C + M + Y + K) where that is >= 0. Order: C fastest, then M, Y, K.
std::vector<Cmykw> cmykw_mixture_grid(int mixture_levels);

/// Builds the RGB -> CMYKW look-up table of `table_size`^3 nodes over gamma-encoded RGB: each
/// node starts from the grid mixture nearest to it in gamma-encoded RGB and is refined
/// continuously (projected Levenberg-Marquardt on C, M, Y, K inside the simplex) to the mixture
/// of least gamma-RGB error, of least total C+M+Y+K among equals; then the nodes are fitted
/// together so that trilinear interpolation between them reproduces the colours of in-gamut
/// training mixtures (which mostly moves nodes outside the gamut, next to its boundary).
/// Deterministic, whatever the thread count. Reports progress (start, wasInterrupted per step,
/// end); throws CancelledError when interrupted.
CmykwTable build_cmykw_table(const PrinterProfile& profile, const ReflectanceCurve& curve,
                             int mixture_levels, int table_size,
                             Interrupter& interrupter = null_interrupter());

}  // namespace unscatter
