#pragma once
// Prediction of a laterally infinite slab (§5.4, DESIGN section 4 "Predict"): homogeneous or
// layered (top first), with an optional clear coat on either face, through the same transport core
// (transport.h) as whole prints. The sensor of DESIGN section 4 sits on the top face, looking along
// the normal: paths enter along -z with the Fresnel transmittance at normal incidence as weight.
//  - light All (from all around): a path counts whichever face it leaves by; compare with the
//    adding-doubling R_uniform.
//  - light Top (from the upper half-space only): a path counts only when it leaves through the
//    top face; compare with R_diffuse (by reciprocity, light from above seen from above).
// The transmittance is the weighted fraction of sensor paths that leave through the bottom face
// (by reciprocity, the total transmittance UT1 of collimated light at normal incidence).
#include <algorithm>
#include <cstdint>
#include <limits>
#include <vector>

#include "core/common/interrupter.h"
#include "core/predict/transport.h"

namespace unscatter {

/// Which incident light a slab prediction assumes.
enum class SlabLight {
  All,  ///< uniform white light from all around (the predictor's normal setting)
  Top,  ///< light from above only: only paths leaving through the top face count
};

/// One layer of a slab. Each per-channel list has one entry (shared by every channel) or one
/// per channel; all lists of a spec agree on the channel count.
struct SlabLayer {
  std::vector<double> albedo;   ///< single-scattering albedo per channel
  std::vector<double> sigma_t;  ///< extinction per channel [1/mm]
  std::vector<double> g;        ///< Henyey-Greenstein anisotropy per channel
  double thickness_mm = 0.0;
};

/// A laterally infinite slab in air: its layers top first, the index of refraction shared by
/// every layer and the coat, and the light it is seen under.
struct SlabSpec {
  std::vector<SlabLayer> layers;
  double index_of_refraction = 1.5;
  /// Clear coat (no scattering, absorption coat_sigma_a) on the top and bottom faces [mm].
  double coat_top_mm = 0.0;
  double coat_bottom_mm = 0.0;
  /// Absorption of the clear coat [1/mm] (VeroClear, DESIGN section 3).
  double coat_sigma_a = 0.001;
  SlabLight light = SlabLight::All;

  /// The channel count the layers agree on; throws Error when they do not, or when the spec
  /// has no layer, a non-positive thickness, or an index of refraction <= 0.
  int channels() const;
  /// Total thickness, coats included [mm].
  double thickness_mm() const;
};

/// How to run a slab prediction.
struct SlabOptions {
  std::uint64_t spp = 65536;  ///< sensor paths per channel (>= 2)
  std::uint64_t seed = 0;
  /// Worker threads; 0 uses the current TBB arena (all cores, or a tbb::global_control limit).
  int threads = 0;
  /// Big steps through the deep homogeneous parts (shell_tracing.h): 4-9x more paths/s on
  /// white, the same mean within the tables' error (~1e-4). Tables are built once per process
  /// and radius on first use (up to ~3 s in all, counted in the first prediction's seconds).
  bool shell_tracing = true;
  WalkSettings walk;  ///< eta_inside is taken from the spec
};

/// The slab's predicted values per channel, with standard errors of the mean.
struct SlabResult {
  std::vector<double> reflectance;  ///< the sensor's value under spec.light
  std::vector<double> reflectance_stderr;
  std::vector<double> transmittance;  ///< weighted fraction leaving through the bottom face
  std::vector<double> transmittance_stderr;
  /// The reflectance under the other light too, from the same paths (tests compare both with
  /// the reference tables without tracing twice).
  std::vector<double> reflectance_all;  ///< light All
  std::vector<double> reflectance_all_stderr;
  std::vector<double> reflectance_top;  ///< light Top
  std::vector<double> reflectance_top_stderr;
  std::uint64_t spp = 0;
  double seconds = 0.0;
  TransportCounters counters;  ///< over all channels
};

/// Predicts the slab (see the top of this file). The result depends only on (spec, spp, seed),
/// byte for byte, whatever the thread count. Reports progress to `interrupter` (stage "slab")
/// and throws CancelledError when it asks to stop; throws Error on an invalid spec.
SlabResult predict_slab(const SlabSpec& spec, const SlabOptions& options = {},
                        Interrupter& interrupter = null_interrupter());

/// A homogeneous slab of one or more channels (albedo, sigma_t [1/mm], g per channel, or one
/// value for all) and thickness [mm], n = 1.5, no coat.
SlabSpec homogeneous_slab(std::vector<double> albedo, std::vector<double> sigma_t,
                          double thickness_mm, std::vector<double> g = {0.4},
                          SlabLight light = SlabLight::All);

/// Faces of the slab boundary (BoundaryHit::face).
inline constexpr int kTopFace = 0;
inline constexpr int kBottomFace = 1;

/// The two faces of a slab, z = 0 (top, outward +z) and z = -thickness (bottom, outward -z).
class SlabBoundary {
 public:
  explicit SlabBoundary(double thickness_mm) : bottom_z_(-thickness_mm) {}
  /// The face a ray from inside meets first (at any distance: tmax only bounds what a caller
  /// needs, and two planes cost nothing).
  BoundaryHit intersect(const glm::dvec3& p, const glm::dvec3& d,
                        double /*tmax*/ = std::numeric_limits<double>::infinity()) const {
    BoundaryHit hit;
    if (d.z > 0.0) {
      hit.distance = std::max(0.0, -p.z / d.z);
      hit.normal = {0.0, 0.0, 1.0};
      hit.face = kTopFace;
    } else if (d.z < 0.0) {
      hit.distance = std::max(0.0, (bottom_z_ - p.z) / d.z);
      hit.normal = {0.0, 0.0, -1.0};
      hit.face = kBottomFace;
    }
    return hit;
  }
  /// Distance from p to the nearer face: no ray from p meets the boundary closer. Lets the walk
  /// skip the ray test for the many steps deep inside a thick slab (the same path a print's
  /// boundary takes).
  double clearance(const glm::dvec3& p) const { return std::min(-p.z, p.z - bottom_z_); }
  /// z of the bottom face [mm].
  double bottom_z() const { return bottom_z_; }

 private:
  double bottom_z_;
};

/// One channel of a homogeneous medium.
class HomogeneousMedium {
 public:
  explicit HomogeneousMedium(const ScatteringCoefficients& c) : c_(c) {}
  /// sigma_t itself: delta tracking makes no null collisions here.
  double majorant() const { return c_.sigma_t; }
  /// The one material, wherever p is.
  const ScatteringCoefficients& coefficients(const glm::dvec3&) const { return c_; }
  /// Everywhere the same material (the boundary's clearance limits big steps).
  double homogeneous_radius(const glm::dvec3&) const {
    return std::numeric_limits<double>::infinity();
  }

 private:
  ScatteringCoefficients c_;
};

/// One channel of a medium layered in z (layers top first from z = 0 down).
class LayeredMedium {
 public:
  /// Layers top first with their thicknesses [mm].
  LayeredMedium(std::vector<ScatteringCoefficients> layers, const std::vector<double>& thickness);
  /// The largest sigma_t of the layers.
  double majorant() const { return majorant_; }
  /// The layer containing p (a point on an interface belongs to the layer above).
  const ScatteringCoefficients& coefficients(const glm::dvec3& p) const {
    // A handful of layers: a linear scan beats a search.
    const size_t last = layers_.size() - 1;
    for (size_t i = 0; i < last; ++i)
      if (p.z >= bottom_z_[i]) return layers_[i];
    return layers_[last];
  }
  /// Distance from p to the nearer face of its layer (the top and bottom faces of the slab
  /// count too; the boundary's clearance says the same there).
  double homogeneous_radius(const glm::dvec3& p) const {
    const size_t last = layers_.size() - 1;
    double top = 0.0;
    for (size_t i = 0; i < last; ++i) {
      if (p.z >= bottom_z_[i]) return std::min(top - p.z, p.z - bottom_z_[i]);
      top = bottom_z_[i];
    }
    return std::min(top - p.z, p.z - bottom_z_[last]);
  }

 private:
  std::vector<ScatteringCoefficients> layers_;
  std::vector<double> bottom_z_;  // z of each layer's lower face (descending)
  double majorant_ = 0.0;
};

}  // namespace unscatter
