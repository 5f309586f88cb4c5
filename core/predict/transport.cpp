#include "core/predict/transport.h"

#include <cmath>
#include <string>

#include "core/common/error.h"

namespace unscatter {

ScatteringCoefficients ScatteringCoefficients::make(double sigma_t, double albedo, double g) {
  if (!(sigma_t >= 0.0) || !std::isfinite(sigma_t))
    throw Error("extinction sigma_t = " + std::to_string(sigma_t) +
                " 1/mm must be finite and >= 0");
  if (!(albedo >= 0.0 && albedo <= 1.0))
    throw Error("single-scattering albedo " + std::to_string(albedo) + " is outside [0, 1]");
  ScatteringCoefficients c;
  c.sigma_t = sigma_t;
  c.albedo = albedo;
  c.phase = HenyeyGreenstein(g);
  return c;
}

ScatteringCoefficients ScatteringCoefficients::make_with_shells(double sigma_t, double albedo,
                                                                double g) {
  ScatteringCoefficients c = make(sigma_t, albedo, g);
  // A material without scattering has nothing to step through.
  if (albedo > 0.0 && sigma_t > 0.0) {
    c.shells = &ShellTables::for_g(g);
    c.log_albedo = std::log(albedo);
  }
  return c;
}

TransportCounters& TransportCounters::operator+=(const TransportCounters& other) {
  paths += other.paths;
  real_collisions += other.real_collisions;
  null_collisions += other.null_collisions;
  boundary_hits += other.boundary_hits;
  internal_reflections += other.internal_reflections;
  exits += other.exits;
  terminated += other.terminated;
  truncated += other.truncated;
  shell_steps += other.shell_steps;
  shell_collisions += other.shell_collisions;
  return *this;
}

}  // namespace unscatter
