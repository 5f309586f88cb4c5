#pragma once
// The print's outer surface as a smooth dielectric boundary (DESIGN section 4 "Predict", §5.4):
// the clear coat's outer surface, i.e. the level set sdf = clear_coat_mm of the solution grid's
// signed distance, meshed with OpenVDB and intersected with Embree. The Fresnel physics lives
// with the transport; this is the geometry.
#include <array>
#include <cstddef>
#include <cstdint>
#include <glm/vec3.hpp>
#include <limits>
#include <memory>
#include <optional>

#include "core/common/interrupter.h"
#include "core/profile/printer_profile.h"
#include "core/voxelize/solution_grid.h"

namespace unscatter {

/// Where a ray meets the boundary.
struct BoundaryCrossing {
  double distance = 0.0;   ///< along the (unit) ray direction [mm]
  glm::dvec3 point{0.0};   ///< origin + distance * direction [mm]
  glm::dvec3 normal{0.0};  ///< outward (away from the object) unit geometric normal
  uint32_t triangle = 0;   ///< boundary triangle hit
};

/// Where the sensor of a surface sample sits: on the boundary above the sample.
struct SensorStart {
  glm::dvec3 point{0.0};     ///< on the boundary [mm]
  glm::dvec3 normal{0.0};    ///< outward boundary normal there (the sample's normal on fallback)
  double height_mm = 0.0;    ///< distance from the sample along its normal
  bool on_boundary = false;  ///< false: the ray missed and point = position + coat * normal
};

/// The clear coat's outer surface. Read-only once built: every query is safe from any number of
/// threads. Moves, does not copy (it owns an Embree device and scene).
class Boundary {
 public:
  /// Offset [mm] used to step off the boundary after a hit, well above float rounding of
  /// Embree's hit distances for prints of tray size (float ulp at 490 mm is 3e-5 mm).
  static constexpr double kEpsilonMm = 1e-4;

  /// Meshes the level set sdf = coat_mm of `grid` (the band must reach past it) and builds the
  /// Embree scene. Throws Error when the surface is empty or Embree fails.
  Boundary(const SolutionGrid& grid, double coat_mm, Interrupter& interrupter = null_interrupter());
  ~Boundary();
  Boundary(Boundary&&) noexcept;
  Boundary& operator=(Boundary&&) noexcept;
  Boundary(const Boundary&) = delete;
  Boundary& operator=(const Boundary&) = delete;

  /// First boundary crossing along origin + t * direction for t in [tnear, tmax]; `direction`
  /// must be unit length (distances are then in mm). Either side of the surface counts.
  std::optional<BoundaryCrossing> intersect(const glm::dvec3& origin_mm,
                                            const glm::dvec3& direction,
                                            double tmax = std::numeric_limits<double>::infinity(),
                                            double tnear = 0.0) const;

  /// The first crossing along origin + t * direction, t in [0, tmax], at which the ray leaves
  /// the print (direction . outward normal > 0), for rays from inside. Crossings into the print
  /// are skipped: a ray from inside meets one only through rounding at its origin (a ray that
  /// starts on the boundary, or a hair outside it), so no tnear is needed and a ray from a
  /// boundary point cannot step over a real crossing close by.
  std::optional<BoundaryCrossing> exit_crossing(
      const glm::dvec3& origin_mm, const glm::dvec3& direction,
      double tmax = std::numeric_limits<double>::infinity()) const;

  /// True where the point is inside the print (coat included): sdf < coat, trilinear.
  bool inside(const glm::dvec3& point_mm) const { return signed_distance(point_mm) < 0.0; }
  /// The solution grid's signed distance minus the coat [mm]: negative inside the boundary.
  /// Exact only within the grid's band; beyond it only the sign holds (|value| is then a
  /// lower bound of the distance).
  double signed_distance(const glm::dvec3& point_mm) const;
  /// A distance [mm] within which the point surely has no boundary (0 near or outside it): a
  /// flight shorter than this needs no intersect() call. Asked after every collision, so it is
  /// two precomputed tables: a coarse one that serves deep inside (it loses about 0.4 mm) and,
  /// where the distance field has values, the field's bound coat - sdf - one voxel at its
  /// lattice points, interpolated trilinearly (boundary.cpp, "clearance field").
  double clearance(const glm::dvec3& point_mm) const;

  /// The sensor start of a surface sample (position p, outward unit normal n): the first
  /// boundary point along p + t n, t > 0; p + coat * n when the ray misses (numerically).
  SensorStart sensor_start(const glm::dvec3& position, const glm::dvec3& normal) const;
  /// sensor_start() of a surface sample.
  SensorStart sensor_start(const SurfaceSample& sample) const {
    return sensor_start(glm::dvec3(sample.position), glm::dvec3(sample.normal));
  }

  /// A point kEpsilonMm off a boundary point on the side `direction` leaves to, for starting
  /// the next ray after a reflection (direction against the normal's side) or refraction.
  static glm::dvec3 offset_from(const glm::dvec3& point, const glm::dvec3& normal,
                                const glm::dvec3& direction);

  /// The coat thickness the boundary was built at [mm].
  double coat_mm() const;
  /// Size of the boundary mesh.
  size_t triangle_count() const;
  /// Corners of boundary triangle t (t < triangle_count()), wound so that the right-hand
  /// normal points outward [mm].
  std::array<glm::dvec3, 3> triangle(size_t t) const;
  size_t vertex_count() const;
  /// Corners of the boundary mesh's bounding box [mm].
  glm::dvec3 bounds_min() const;
  glm::dvec3 bounds_max() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace unscatter
