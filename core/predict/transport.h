#pragma once
// The Monte Carlo transport core of the predictor (DESIGN section 4 "Predict", paper §5.4): a
// delta-tracking (Woodcock) random walk with Henyey-Greenstein scattering inside a smooth
// dielectric boundary, subsurface transport only.
//
// Written once over two small compile-time interfaces, so the laterally infinite slab and the
// voxel medium of a whole print run the same walk with no virtual call in the inner loop:
//  - a TransportMedium gives, for ONE colour channel, the coefficients at a point and a
//    majorant of sigma_t over the whole medium;
//  - a TransportBoundary gives the distance along a ray to the next boundary crossing and the
//    outward normal there.
//
// Colour channels are traced as separate paths, each against its own majorant. The materials
// of a print share sigma_t per channel (DESIGN section 3: 6, 9, 24 1/mm), so a per-channel
// majorant equals sigma_t almost everywhere and the walk makes no null collisions outside the
// clear coat; one majorant for all three channels with spectral (ratio) tracking would make 3x
// (red) and 1.7x (green) more collisions against sigma_t = 24 and would carry per-channel
// weights sigma_c / majorant whose spread adds variance. The paths' lengths also differ a lot
// per channel (335 / 505 / 1300 collisions in the calibrated white), so sharing the walk would
// not save work. Measured on slabs of the print's materials (BENCHMARKS.md, "Faster walk",
// tests/bench/spectral_tracking_bench_test.cpp): 24-430x less efficient in white.
//
// Absorption is by albedo weighting (weight *= albedo at each real collision), which is exact;
// below kRouletteWeight an unbiased Russian roulette plays (survivors carry weight / p, so the
// mean is unchanged). Where the medium and the boundary can say how far the material around a
// point extends, the walk takes big steps through it from precomputed sphere crossings (shell
// tracing, shell_tracing.h).
#include <algorithm>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <limits>
#include <utility>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "core/predict/fresnel.h"
#include "core/predict/phase.h"
#include "core/predict/rng.h"
#include "core/predict/sampling_math.h"
#include "core/predict/shell_tracing.h"

namespace unscatter {

/// The coefficients of one colour channel at a point, in the form the walk uses them.
struct ScatteringCoefficients {
  double sigma_t = 0.0;  ///< extinction [1/mm]
  double albedo = 0.0;   ///< single-scattering albedo sigma_s / sigma_t
  HenyeyGreenstein phase;
  /// Shell tables for this material's g, or null: no big steps through it (see
  /// shell_tracing.h; the medium must also give homogeneous_radius() and the boundary
  /// clearance()).
  const ShellTables* shells = nullptr;
  double log_albedo = 0.0;  ///< log(albedo), for the weight albedo^n of a big step

  /// Validated coefficients: sigma_t >= 0, albedo in [0, 1], g in (-1, 1) (throws Error).
  static ScatteringCoefficients make(double sigma_t, double albedo, double g);
  /// The same with big steps through it (builds or fetches the shell tables of g: call before
  /// any parallel work, not from inside it).
  static ScatteringCoefficients make_with_shells(double sigma_t, double albedo, double g);
};

/// A medium for one colour channel: `coefficients(p)` at any point inside the boundary and a
/// `majorant()` >= every sigma_t the medium returns (0 for a vacuum).
template <class M>
concept TransportMedium = requires(const M& m, const glm::dvec3& p) {
  { m.majorant() } -> std::convertible_to<double>;
  { m.coefficients(p) } -> std::convertible_to<const ScatteringCoefficients&>;
};

/// Where a ray from inside meets the boundary.
struct BoundaryHit {
  double distance = std::numeric_limits<double>::infinity();  ///< along the unit direction
  glm::dvec3 normal{0.0, 0.0, 1.0};  ///< outward unit normal at the crossing
  int face = -1;                     ///< which part of the boundary (slab: kTopFace, ...)
};

/// A closed boundary seen from inside: `intersect(origin, direction, tmax)` returns the first
/// crossing at a distance > 0 (a crossing at the origin itself must be skipped: after an
/// internal reflection the walk restarts on the boundary). A crossing beyond `tmax` may be
/// returned or not (an infinite distance then says "none up to tmax"): the walk only needs to
/// know whether the boundary comes before the flight's end, and a ray cast with a short tmax
/// costs much less in a large mesh. Optionally `clearance(p)`, a lower bound on the distance
/// from p to the boundary in any direction; when present the walk asks intersect() only for
/// flights that reach past it (most flights deep inside a print never do).
template <class B>
concept TransportBoundary = requires(const B& b, const glm::dvec3& p, const glm::dvec3& d,
                                     double tmax) {
  { b.intersect(p, d, tmax) } -> std::convertible_to<BoundaryHit>;
};

template <class B>
concept BoundaryWithClearance = TransportBoundary<B> && requires(const B& b, const glm::dvec3& p) {
  { b.clearance(p) } -> std::convertible_to<double>;
};

/// A medium that can say how far its material around p extends: `homogeneous_radius(p)`, a
/// radius of a ball around p inside which coefficients() is the same as at p. With a boundary
/// that has clearance(), the walk can take big steps (shell tracing) through such balls.
template <class M>
concept MediumWithHomogeneousRadius = TransportMedium<M> &&
    requires(const M& m, const glm::dvec3& p) {
  { m.homogeneous_radius(p) } -> std::convertible_to<double>;
};

/// Event counts of a set of paths (for benchmarks and sanity checks).
struct TransportCounters {
  std::uint64_t paths = 0;
  std::uint64_t real_collisions = 0;       ///< scattering / absorption events
  std::uint64_t null_collisions = 0;       ///< delta-tracking's fictitious collisions
  std::uint64_t boundary_hits = 0;         ///< arrivals at the boundary
  std::uint64_t internal_reflections = 0;  ///< Fresnel or total internal reflections
  std::uint64_t exits = 0;                 ///< paths that left through the boundary
  std::uint64_t terminated = 0;            ///< ended inside (zero albedo or roulette)
  std::uint64_t truncated = 0;             ///< stopped at WalkSettings::max_collisions (biased)
  std::uint64_t shell_steps = 0;           ///< big steps through homogeneous material
  std::uint64_t shell_collisions = 0;      ///< real collisions those steps stood for

  /// Collisions the walk made itself (real and null; not those big steps stood for).
  std::uint64_t collisions() const { return real_collisions + null_collisions; }
  /// Adds another set of counts (for reductions).
  TransportCounters& operator+=(const TransportCounters& other);
};

/// Weight below which Russian roulette plays (the sensor starts at 0.96). A survivor's weight is
/// raised back to this value, so a contribution never exceeds the starting weight. Measured on
/// semi-infinite slabs (albedo 0.9, 0.99, 0.99947; g 0.4): 1 / (variance x collisions) peaks
/// near 0.5-0.6, 1.1-2x better than 0.01 (long paths of tiny weight) and than 0.96 (analog
/// absorption: variance up by 1.6x).
inline constexpr double kRouletteWeight = 0.5;

/// WalkSettings::ray_lookahead_mfp of the fast walk. Measured on the 2 cm bench sphere: the coat's
/// rays per path fell from 5.5 / 7.8 / 10.9 (R, G, B) to 2.9 / 3.4 / 3.8 at 4 mean free paths
/// and 2.7 / 2.9 / 2.4 at 16; a longer ray costs Embree little more in a narrow coat.
inline constexpr double kRayLookaheadMfp = 16.0;

/// Parameters of the walk that are not the medium's.
struct WalkSettings {
  /// Index of refraction inside the boundary relative to outside (print in air: 1.5).
  double eta_inside = 1.5;
  /// Safety cap per path (a non-absorbing medium of huge optical size has paths of unbounded
  /// expected length); a path stopped here contributes 0 and is counted as truncated.
  std::uint64_t max_collisions = 100'000'000;
  /// Weight below which Russian roulette plays (see kRouletteWeight).
  double roulette_weight = kRouletteWeight;
  /// How far [mean free paths of the majorant] a boundary ray looks past the flight's end while
  /// the path goes straight on (after a null collision, a reflection, and at its start): in the
  /// clear coat, where nearly every collision is null, one ray then serves the whole crossing
  /// instead of one per flight. 0: rays end at the flight's end.
  double ray_lookahead_mfp = 0.0;
  /// Reuse a clearance while the path stays near where it was asked: the distance to the
  /// boundary changes by at most the distance moved, so clearance(p0) - |p - p0| bounds it at p,
  /// and clearance() is asked again only when a flight or a big step needs more (the same
  /// decisions as asking at every collision, without the table look-ups).
  bool reuse_clearance = false;
  /// Prefetch the shell table entry a big step is likely to read (ShellTables::prefetch).
  bool prefetch_steps = false;
};

/// What the walk tells an observer as it goes (the seam pbrt-v4's SampleT_maj gives its
/// integrators): every real collision, with the medium there, before its albedo weights the
/// path; every big step, with the ball's centre and the collisions it stood for. The prediction
/// observes nothing (NullWalkObserver's calls compile away); the albedo gradient of the volume
/// optimizer (core/optimize/) records which voxel each collision hit, so both run this one walk.
template <class O>
concept WalkObserver = requires(O& o, const glm::dvec3& p, const ScatteringCoefficients& c,
                                std::uint64_t collisions) {
  o.real_collision(p, c);
  o.big_step(p, c, collisions);
};

/// The observer that observes nothing.
struct NullWalkObserver {
  void real_collision(const glm::dvec3&, const ScatteringCoefficients&) {}
  void big_step(const glm::dvec3&, const ScatteringCoefficients&, std::uint64_t) {}
};

/// How a path ended.
struct PathExit {
  double weight = 0.0;        ///< contribution: the weight it left with (0 when it ended inside)
  int face = -1;              ///< BoundaryHit::face it left through; -1 when it ended inside
  glm::dvec3 position{0.0};   ///< last position (on the boundary for an exit)
  glm::dvec3 direction{0.0};  ///< last direction inside (for an exit: towards the outside)
};

/// Walks one path of one channel from `position` (inside or on the boundary) along the unit
/// `direction` with `weight`, until it leaves through the boundary or ends inside. At the
/// boundary it reflects with the Fresnel probability F (total internal reflection: F = 1) and
/// otherwise leaves; because leaving is chosen with probability 1 - F, an exit contributes its
/// weight, which is "radiance 1 times the Fresnel transmittance" in expectation.
/// `observer` hears of every real collision and big step (WalkObserver).
template <TransportMedium Medium, TransportBoundary Boundary,
          WalkObserver Observer = NullWalkObserver>
PathExit trace_path(const Medium& medium, const Boundary& boundary, glm::dvec3 position,
                    glm::dvec3 direction, double weight, const WalkSettings& settings, PathRng& rng,
                    TransportCounters& counters, Observer&& observer = Observer{}) {
  const double majorant = medium.majorant();
  // A vacuum (or perfectly clear medium) has no collision ever: flights are infinite.
  const bool vacuum = !(majorant > 0.0);
  const double inv_majorant = vacuum ? 0.0 : 1.0 / majorant;
  const double eta_out = 1.0 / settings.eta_inside;  // n_outside / n_inside, leaving
  const ExponentialZiggurat& exponential = exponential_ziggurat();
  std::uint64_t collisions = 0;
  ++counters.paths;
  const double lookahead = settings.ray_lookahead_mfp * inv_majorant;
  // The path goes on along `direction` past this flight unless a real collision turns it.
  bool straight = true;
  int last_step = -1;  // table of the path's last big step

  // `reach` is the distance to the boundary along `direction` when `exact`, else a lower bound
  // (the clearance, or 0: unknown); `hit` is valid only when exact. With reuse_clearance,
  // `reach` may also be the bound of the ball of radius `ball_clearance` around `ball_centre`
  // (`from_ball`): a flight past it asks clearance() before casting a ray.
  BoundaryHit hit;
  double reach = 0.0;
  bool exact = false;
  bool from_ball = false;
  glm::dvec3 ball_centre = position;
  double ball_clearance = 0.0;
  // A lower bound of the distance from `position` to the boundary, asked afresh.
  auto ask_clearance = [&] {
    if constexpr (BoundaryWithClearance<Boundary>) {
      ball_centre = position;
      ball_clearance = boundary.clearance(position);
      return ball_clearance;
    } else {
      return 0.0;
    }
  };
  // The same, from the last ball when it says something (never more than ask_clearance()).
  auto known_clearance = [&] { return ball_clearance - glm::length(position - ball_centre); };
  auto locate_boundary = [&] {
    exact = false;
    from_ball = false;
    if constexpr (BoundaryWithClearance<Boundary>) {
      if (settings.reuse_clearance) {
        reach = known_clearance();
        from_ball = true;
        return;
      }
    }
    reach = ask_clearance();
  };
  locate_boundary();

  for (;;) {
    // Free flight against the majorant; memoryless, so it can be drawn before the boundary is
    // known exactly.
    const double t = vacuum ? std::numeric_limits<double>::infinity()
                            : sample_exponential(rng, exponential) * inv_majorant;
    if (t >= reach && from_ball) {
      reach = ask_clearance();
      from_ball = false;
    }
    if (t >= reach) {
      if (!exact) {
        const double tmax = straight ? std::max(t, lookahead) : t;
        hit = boundary.intersect(position, direction, tmax);
        if (hit.distance < std::numeric_limits<double>::infinity()) {
          reach = hit.distance;
          exact = true;
        } else if (!(t < std::numeric_limits<double>::infinity())) {
          // A flight that never meets the boundary (a vacuum and a direction along the faces).
          ++counters.truncated;
          return {0.0, -1, position, direction};
        } else {
          reach = tmax;  // no crossing up to tmax, and beyond it unknown
        }
      }
      if (exact && t >= reach) {
        // At the boundary: reflect with probability F, otherwise leave.
        position += reach * direction;
        ++counters.boundary_hits;
        const double cos_i = glm::dot(direction, hit.normal);
        const double reflectance = fresnel_reflectance(cos_i, eta_out);
        if (reflectance >= 1.0 || rng.uniform() < reflectance) {
          ++counters.internal_reflections;
          direction = reflect(direction, hit.normal);
          // reflect() keeps the length only up to rounding, and a path may reflect thousands
          // of times; boundary hits are rare next to collisions, so renormalising is cheap.
          direction = glm::normalize(direction);
          reach = 0.0;  // on the boundary: the next flight asks intersect()
          exact = false;
          straight = true;
          continue;
        }
        ++counters.exits;
        return {weight, hit.face, position, direction};
      }
    }
    position += t * direction;
    reach -= t;
    if (++collisions > settings.max_collisions) {
      ++counters.truncated;
      return {0.0, -1, position, direction};
    }
    const ScatteringCoefficients& c = medium.coefficients(position);
    // Null collision with probability 1 - sigma_t / majorant; no draw where sigma_t is the
    // majorant (everywhere in a print but the clear coat).
    if (c.sigma_t < majorant && rng.uniform() * majorant >= c.sigma_t) {
      ++counters.null_collisions;
      straight = true;
      continue;
    }
    ++counters.real_collisions;
    straight = false;
    observer.real_collision(position, c);
    weight *= c.albedo;
    if (settings.prefetch_steps && last_step >= 0 && c.shells != nullptr)
      // The entry a big step from here would read, if it used the last step's table: its index
      // is the draw after the roulette's (if it plays) and the two of the scattering.
      c.shells->prefetch(last_step, rng.peek_u64(weight < settings.roulette_weight ? 3 : 2) >> 11);
    if (weight < settings.roulette_weight) {
      // Unbiased Russian roulette: survive with probability weight / roulette_weight, then
      // carry roulette_weight. A zero weight (clear material, albedo 0) always ends here.
      if (!(rng.uniform() * settings.roulette_weight < weight)) {
        ++counters.terminated;
        return {0.0, -1, position, direction};
      }
      weight = settings.roulette_weight;
    }
    const double u1 = rng.uniform();
    const double u2 = rng.uniform();
    direction = scatter_direction(c.phase, direction, u1, u2);
    if constexpr (MediumWithHomogeneousRadius<Medium> && BoundaryWithClearance<Boundary>) {
      // Big steps while the ball around the path is homogeneous and inside the boundary. After
      // a step the path is mid-flight on the sphere; flights are memoryless, so that is the
      // same state as the table walks' start, and another step may follow at once.
      // The homogeneous radius is asked first: it is cheaper than the clearance, and near the
      // surface it alone rules a step out. A clearance found here at the path's final position
      // serves the next flight too.
      const ScatteringCoefficients* here = &c;  // the medium at `position`
      bool located = false;
      while (here->shells != nullptr) {
        const double radius = medium.homogeneous_radius(position);
        if (!(here->sigma_t * radius >= kShellMinRadius)) break;
        // Past the ball's bound the step would be limited by the clearance: ask it then.
        double clear = settings.reuse_clearance ? known_clearance() : -1.0;
        if (!(clear >= radius)) clear = ask_clearance();
        const int k = here->shells->pick(here->sigma_t * std::min(radius, clear));
        if (k < 0) {
          reach = clear;
          exact = false;
          from_ball = false;  // no step: the clearance limited it, so it was asked here
          located = true;
          break;
        }
        const ShellExit& step = here->shells->entry(k, rng.next_u64() >> 11);
        observer.big_step(position, *here, step.collisions);
        last_step = k;
        ++counters.shell_steps;
        counters.shell_collisions += step.collisions;
        collisions += step.collisions;
        // Place the crossing: at angle acos(cos_exit) from the direction, uniform azimuth.
        const double cos_exit = double(step.cos_exit);
        const glm::dvec3 e = rotate_direction(direction, cos_exit, rng.uniform());
        glm::dvec3 tangent = direction - cos_exit * e;  // direction's part orthogonal to e
        const double length = glm::length(tangent);
        tangent = length > 1e-9 ? tangent / length : rotate_direction(e, 0.0, 0.0);  // poles
        const glm::dvec3 binormal = glm::cross(e, tangent);
        // The table holds floats; renormalise in double.
        direction =
            glm::normalize(double(step.exit_radial) * e + double(step.exit_tangent) * tangent +
                           double(step.exit_binormal) * binormal);
        position += (here->shells->radius(k) / here->sigma_t) * e;
        if (step.collisions > 0) {
          weight *= std::exp(double(step.collisions) * here->log_albedo);
          if (weight < settings.roulette_weight) {
            if (!(rng.uniform() * settings.roulette_weight < weight)) {
              ++counters.terminated;
              return {0.0, -1, position, direction};
            }
            weight = settings.roulette_weight;
          }
        }
        here = &medium.coefficients(position);
      }
      if (located) continue;
    }
    locate_boundary();
  }
}

/// The sensor of DESIGN section 4: a path that starts on the boundary at `point` (outward unit
/// normal `normal`), enters along -normal with weight = Fresnel transmittance at normal
/// incidence, and walks. Its exit weight is this sample's contribution under light from all
/// around; its face says which part of the boundary it left by. `observer` as for trace_path.
template <TransportMedium Medium, TransportBoundary Boundary,
          WalkObserver Observer = NullWalkObserver>
PathExit trace_sensor_path(const Medium& medium, const Boundary& boundary, const glm::dvec3& point,
                           const glm::dvec3& normal, const WalkSettings& settings, PathRng& rng,
                           TransportCounters& counters, Observer&& observer = Observer{}) {
  const double weight = fresnel_transmittance(1.0, settings.eta_inside);
  return trace_path(medium, boundary, point, -normal, weight, settings, rng, counters,
                    std::forward<Observer>(observer));
}

}  // namespace unscatter
