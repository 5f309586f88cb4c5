#pragma once
// The Monte Carlo reflectance curve R_mc(a) (DESIGN section 3): the predictor's
// own reflectance of a semi-infinite slab of albedo a under uniform light from all around,
// traced by the same walk as whole prints (predict_slab). Calibrating against it rather than a
// closed form (Elek et al. 2017, Eq. 4) makes the profile's albedos, the RGB -> CMYKW table and
// the predictor agree: a thick patch of a calibrated material predicts its display colour.
//
// The slab's optical thickness (1e5 mean free paths) makes it semi-infinite for every node, so
// the curve depends on the albedo, g and the index of refraction only, not on sigma_t. Nodes
// are spaced in u = sqrt(1 - a), where R changes steadily (R is ~linear in u near a = 1); the
// end points are exact: R(0) = 0 (no path survives its first collision) and R(1) = the Fresnel
// transmittance at normal incidence (every path leaves again, energy conservation).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "core/common/interrupter.h"

namespace unscatter {

/// How to tabulate R_mc.
struct MonteCarloCurveOptions {
  double g = 0.4;                    ///< Henyey-Greenstein anisotropy of the materials
  double index_of_refraction = 1.5;  ///< of the print against air
  /// Sensor paths per node: 2^18 gives a standard error of ~0.0006 at every node.
  std::uint64_t spp = std::uint64_t(1) << 18;
  std::uint64_t seed = 0;
  int threads = 0;  ///< 0: the current TBB arena
};

/// The tabulated curve, albedo increasing.
struct MonteCarloCurve {
  std::vector<double> albedo;
  std::vector<double> reflectance;
  std::vector<double> reflectance_stderr;  ///< 0 at the exact end points
  std::uint64_t spp = 0;
  double seconds = 0.0;

  /// The (albedo, R) pairs ReflectanceCurve::from_table() takes.
  std::vector<std::pair<double, double>> table() const {
    std::vector<std::pair<double, double>> pairs;
    for (std::size_t i = 0; i < albedo.size(); ++i) pairs.emplace_back(albedo[i], reflectance[i]);
    return pairs;
  }
};

/// Albedos of the curve's nodes: a = 1 - u^2 over a u grid dense near a = 1 (where the
/// materials' display colours put the white and the light channels).
std::vector<double> monte_carlo_curve_albedos();

/// Traces the curve (predict_slab's stage "slab" on `interrupter`; CancelledError when it asks
/// to stop). The same bytes for the same options whatever the thread count.
MonteCarloCurve monte_carlo_reflectance_curve(const MonteCarloCurveOptions& options = {},
                                              Interrupter& interrupter = null_interrupter());

/// Writes the curve as TSV ("albedo\treflectance\tstderr", '#' comment lines first, one per line
/// of `comment`); throws OutputError. (calibrate writes it through a temporary and a rename.)
void write_monte_carlo_curve(const MonteCarloCurve& curve, const std::filesystem::path& path,
                             const std::string& comment);
/// Reads a curve written by write_monte_carlo_curve(); throws InputError naming the file and
/// line.
MonteCarloCurve read_monte_carlo_curve(const std::filesystem::path& path);

}  // namespace unscatter
