#include "core/optimize/volume_optimizer.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <string>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/color/color.h"
#include "core/common/error.h"
#include "core/predict/rng.h"

namespace unscatter {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// Residuals of one evaluation: r[3 s + k] and, per sensor, d residual_k / d appearance_c.
struct Residuals {
  std::vector<double> r;
  std::vector<std::array<glm::dvec3, 3>> m;  // m[s][k][c]
  double cost = 0.0;
};

glm::dvec3 lab_of(const glm::dvec3& rgb) {
  return linear_rgb_to_lab(rgb);
}

Residuals residuals(const std::vector<glm::dvec3>& targets,
                    const std::vector<glm::dvec3>& appearance, VolumeMetric metric) {
  Residuals out;
  const size_t sensors = targets.size();
  out.r.resize(3 * sensors);
  out.m.resize(sensors);
  for (size_t s = 0; s < sensors; ++s) {
    glm::dvec3 r;
    std::array<glm::dvec3, 3>& m = out.m[s];
    if (metric == VolumeMetric::LinearRgb) {
      r = appearance[s] - targets[s];
      m = {glm::dvec3(1, 0, 0), glm::dvec3(0, 1, 0), glm::dvec3(0, 0, 1)};
    } else {
      r = lab_of(appearance[s]) - lab_of(targets[s]);
      // d Lab / d RGB by central differences (Lab is smooth away from 0; the cube root's
      // linear toe keeps it finite there).
      const double h = 1e-6;
      for (int c = 0; c < 3; ++c) {
        glm::dvec3 up = appearance[s], down = appearance[s];
        up[c] += h;
        down[c] -= h;
        const glm::dvec3 d = (lab_of(up) - lab_of(down)) / (2.0 * h);
        for (int k = 0; k < 3; ++k) m[size_t(k)][c] = d[k];
      }
    }
    for (int k = 0; k < 3; ++k) {
      out.r[3 * s + size_t(k)] = r[k];
      out.cost += 0.5 * r[k] * r[k];
    }
  }
  return out;
}

double rms_of(double cost, size_t sensors, VolumeMetric metric) {
  const double n = metric == VolumeMetric::LinearRgb ? 3.0 * double(sensors) : double(sensors);
  return std::sqrt(2.0 * cost / n);
}

// Solves (A) x = b in place for a symmetric positive definite A (n x n, row-major), by
// Cholesky; rows of the factor are worked out in parallel below each pivot. Returns false when
// A is not positive definite.
bool cholesky_solve(std::vector<double>& a, std::vector<double>& b, size_t n) {
  for (size_t j = 0; j < n; ++j) {
    double* row_j = &a[j * n];
    double d = row_j[j];
    for (size_t k = 0; k < j; ++k) d -= row_j[k] * row_j[k];
    if (!(d > 0.0)) return false;
    const double pivot = std::sqrt(d);
    row_j[j] = pivot;
    tbb::parallel_for(tbb::blocked_range<size_t>(j + 1, n, 64),
                      [&](const tbb::blocked_range<size_t>& range) {
                        for (size_t i = range.begin(); i != range.end(); ++i) {
                          double* row_i = &a[i * n];
                          double sum = row_i[j];
                          for (size_t k = 0; k < j; ++k) sum -= row_i[k] * row_j[k];
                          row_i[j] = sum / pivot;
                        }
                      });
  }
  for (size_t i = 0; i < n; ++i) {  // L y = b
    double sum = b[i];
    for (size_t k = 0; k < i; ++k) sum -= a[i * n + k] * b[k];
    b[i] = sum / a[i * n + i];
  }
  for (size_t i = n; i-- > 0;) {  // L^T x = y
    double sum = b[i];
    for (size_t k = i + 1; k < n; ++k) sum -= a[k * n + i] * b[k];
    b[i] = sum / a[i * n + i];
  }
  return true;
}

}  // namespace

glm::dvec3 albedo_for_appearance(const ReflectanceCurve& curve, double white_reflectance,
                                 const glm::dvec3& appearance) {
  glm::dvec3 albedo;
  for (int c = 0; c < 3; ++c)
    albedo[c] = curve.inverse(std::clamp(appearance[c], 0.0, 1.0) * white_reflectance);
  return albedo;
}

AlbedoVolume initial_volume(const SlabTestBed& bed, VolumeStart start,
                            const ReflectanceCurve& curve, std::uint64_t seed) {
  bed.validate();
  AlbedoVolume volume(size_t(bed.voxels()), bed.bulk_albedo);
  if (start == VolumeStart::White) return volume;
  for (int z = 0; z < bed.layers; ++z)
    for (int y = 0; y < bed.roi; ++y)
      for (int x = 0; x < bed.roi; ++x) {
        const int v = bed.voxel(x, y, z);
        glm::dvec3 appearance;
        if (start == VolumeStart::Random) {
          PathRng rng(seed, std::uint64_t(v), 0, 0);
          appearance = glm::dvec3(rng.uniform(), rng.uniform(), rng.uniform());
        } else {
          appearance =
              (bed.back_half(z) ? bed.back_target : bed.front_target)[size_t(y * bed.roi + x)];
        }
        volume[size_t(v)] = albedo_for_appearance(curve, bed.white_reflectance, appearance);
      }
  return volume;
}

double volume_rms(const SlabTestBed& bed, const std::vector<glm::dvec3>& appearance,
                  VolumeMetric metric) {
  const std::vector<glm::dvec3> targets = bed.targets();
  if (appearance.size() != targets.size())
    throw Error("volume_rms: " + std::to_string(appearance.size()) + " appearances for " +
                std::to_string(targets.size()) + " targets");
  return rms_of(residuals(targets, appearance, metric).cost, targets.size(), metric);
}

std::vector<double> absorption_by_layer(const SlabTestBed& bed, const AlbedoVolume& volume) {
  std::vector<double> layers(size_t(bed.layers), 0.0);
  const size_t per_layer = size_t(bed.roi) * size_t(bed.roi);
  for (size_t v = 0; v < volume.size(); ++v) {
    const glm::dvec3& a = volume[v];
    layers[v / per_layer] += (3.0 - a.x - a.y - a.z) / (3.0 * double(per_layer));
  }
  return layers;
}

VolumeOptimization optimize_volume(const SlabTestBed& bed, AlbedoVolume start,
                                   const VolumeOptimizerOptions& options,
                                   const VolumeIterationCallback& on_iteration,
                                   Interrupter& interrupter) {
  const auto started = Clock::now();
  bed.validate();
  if (options.max_iterations < 1) throw Error("volume optimizer: iterations must be >= 1");
  if (!(options.min_albedo > 0.0 && options.min_albedo < 1.0))
    throw Error("volume optimizer: the lowest albedo must be in (0, 1)");
  if (start.size() != size_t(bed.voxels()))
    throw Error("volume optimizer: the start has " + std::to_string(start.size()) +
                " voxels, the bed " + std::to_string(bed.voxels()));
  // The variables: albedos, or (with a curve) appearances u with albedo = R^-1(white * u).
  const ReflectanceCurve* curve = options.curve;
  const double white = bed.white_reflectance;
  auto albedo_of = [&](double u) {
    return curve ? std::max(options.min_albedo, curve->inverse(std::clamp(u, 0.0, 1.0) * white))
                 : u;
  };
  // d albedo / d u, by central differences of the inverse (finite where R' vanishes at 0).
  auto albedo_slope = [&](double u) {
    if (!curve) return 1.0;
    const double h = 1e-3;
    const double up = std::min(1.0, u + h), down = std::max(0.0, u - h);
    return (albedo_of(up) - albedo_of(down)) / (up - down);
  };
  const double lo = curve ? (*curve)(options.min_albedo) / white : options.min_albedo;
  const double hi = 1.0;
  for (glm::dvec3& a : start) {
    a = glm::clamp(a, glm::dvec3(options.min_albedo), glm::dvec3(1.0));
    if (curve)
      for (int c = 0; c < 3; ++c) a[c] = std::clamp((*curve)(a[c]) / white, lo, hi);
  }
  auto albedos = [&](const AlbedoVolume& variables) {
    AlbedoVolume volume = variables;
    if (curve)
      for (glm::dvec3& a : volume)
        for (int c = 0; c < 3; ++c) a[c] = albedo_of(a[c]);
    return volume;
  };

  const std::vector<glm::dvec3> targets = bed.targets();
  const size_t sensors = targets.size();
  const size_t voxels = size_t(bed.voxels());
  const size_t n = 3 * sensors;
  TestBedOptions evaluation = options.prediction;
  evaluation.gradient = true;

  VolumeOptimization result;
  AlbedoVolume x = std::move(start);
  auto predict_started = Clock::now();
  TestBedPrediction p = predict_test_bed(bed, albedos(x), evaluation, interrupter);
  result.start_seconds = seconds_since(predict_started);
  double predict_seconds = 0.0;
  Residuals res = residuals(targets, p.appearance, options.metric);
  result.start_rms = rms_of(res.cost, sensors, options.metric);
  result.start_appearance = p.appearance;
  double mu = -1.0;  // set from J J^T at the first iteration

  std::array<std::vector<double>, 3> masked;
  std::array<std::vector<double>, 3> gram;
  std::array<std::vector<size_t>, 3> free_columns;
  for (int iteration = 1; iteration <= options.max_iterations; ++iteration) {
    const auto iteration_started = Clock::now();
    VolumeIteration record;
    record.iteration = iteration;
    auto solve_started = Clock::now();
    // Free variables: those not held at a bound by a gradient pointing out of the box.
    for (int c = 0; c < 3; ++c) {
      std::vector<double> q(sensors);
      for (size_t s = 0; s < sensors; ++s)
        q[s] = glm::dot(glm::dvec3(res.m[s][0][c], res.m[s][1][c], res.m[s][2][c]),
                        glm::dvec3(res.r[3 * s], res.r[3 * s + 1], res.r[3 * s + 2]));
      // The Jacobian in the variables: d appearance / d albedo times d albedo / d variable
      // (`slope`), formed only for the free columns below.
      const std::vector<double>& jac = p.jacobian[size_t(c)];
      std::vector<double> slope(voxels, 1.0);
      if (curve)
        for (size_t v = 0; v < voxels; ++v) slope[v] = albedo_slope(x[v][c]);
      std::vector<double> gradient(voxels, 0.0);
      for (size_t s = 0; s < sensors; ++s)
        for (size_t v = 0; v < voxels; ++v) gradient[v] += q[s] * (jac[s * voxels + v] * slope[v]);
      std::vector<size_t>& free = free_columns[size_t(c)];
      free.clear();
      for (size_t v = 0; v < voxels; ++v) {
        const double a = x[v][c];
        if (!((a <= lo && gradient[v] > 0.0) || (a >= hi && gradient[v] < 0.0))) free.push_back(v);
      }
      record.free_variables += int(free.size());
      // The free columns only (late on most variables sit at a bound): J_F, sensors x |F|.
      const size_t f = free.size();
      std::vector<double>& jm = masked[size_t(c)];
      jm.resize(sensors * f);
      for (size_t s = 0; s < sensors; ++s)
        for (size_t i = 0; i < f; ++i) jm[s * f + i] = jac[s * voxels + free[i]] * slope[free[i]];
      // Gram matrix J_F J_F^T of the channel.
      std::vector<double>& G = gram[size_t(c)];
      G.assign(sensors * sensors, 0.0);
      tbb::parallel_for(tbb::blocked_range<size_t>(0, sensors, 4),
                        [&](const tbb::blocked_range<size_t>& range) {
                          for (size_t s = range.begin(); s != range.end(); ++s) {
                            const double* a = &jm[s * f];
                            for (size_t t = 0; t <= s; ++t) {
                              const double* b = &jm[t * f];
                              double sum = 0.0;
                              for (size_t i = 0; i < f; ++i) sum += a[i] * b[i];
                              G[s * sensors + t] = sum;
                            }
                          }
                        });
      for (size_t s = 0; s < sensors; ++s)
        for (size_t t = s + 1; t < sensors; ++t) G[s * sensors + t] = G[t * sensors + s];
    }
    // A = M G M^T over the residuals (3 per sensor); linear RGB (M = I) solves the three
    // channel blocks G_c directly and needs only A's trace.
    std::vector<double> A;
    if (options.metric != VolumeMetric::LinearRgb) {
      A.assign(n * n, 0.0);
      for (size_t s = 0; s < sensors; ++s)
        for (size_t t = 0; t < sensors; ++t)
          for (int k = 0; k < 3; ++k)
            for (int l = 0; l < 3; ++l) {
              double sum = 0.0;
              for (int c = 0; c < 3; ++c)
                sum += res.m[s][size_t(k)][c] * res.m[t][size_t(l)][c] *
                       gram[size_t(c)][s * sensors + t];
              A[(3 * s + size_t(k)) * n + 3 * t + size_t(l)] = sum;
            }
    }
    if (mu < 0.0) {
      double trace = 0.0;
      for (size_t s = 0; s < sensors; ++s)
        for (int k = 0; k < 3; ++k) {
          double diagonal = 0.0;  // A's entry (3 s + k, 3 s + k)
          for (int c = 0; c < 3; ++c)
            diagonal +=
                res.m[s][size_t(k)][c] * res.m[s][size_t(k)][c] * gram[size_t(c)][s * sensors + s];
          trace += diagonal;
        }
      mu = options.initial_damping * std::max(trace / double(n), 1e-12);
    }
    record.solve_seconds += seconds_since(solve_started);

    bool accepted = false;
    AlbedoVolume trial;
    TestBedPrediction trial_p;
    Residuals trial_res;
    for (int attempt = 0; attempt <= options.max_rejections; ++attempt) {
      solve_started = Clock::now();
      std::vector<double> y = res.r;
      bool solved = true;
      if (options.metric == VolumeMetric::LinearRgb) {
        // M = I: A is block diagonal by channel, three systems of one row per sensor.
        for (int c = 0; c < 3 && solved; ++c) {
          std::vector<double> damped = gram[size_t(c)];
          for (size_t i = 0; i < sensors; ++i) damped[i * sensors + i] += mu;
          std::vector<double> yc(sensors);
          for (size_t s = 0; s < sensors; ++s) yc[s] = res.r[3 * s + size_t(c)];
          solved = cholesky_solve(damped, yc, sensors);
          for (size_t s = 0; s < sensors; ++s) y[3 * s + size_t(c)] = yc[s];
        }
      } else {
        std::vector<double> damped = A;
        for (size_t i = 0; i < n; ++i) damped[i * n + i] += mu;
        solved = cholesky_solve(damped, y, n);
      }
      if (!solved) {
        mu *= 4.0;
        ++record.rejected;
        continue;
      }
      trial = x;
      for (int c = 0; c < 3; ++c) {
        std::vector<double> z(sensors);
        for (size_t s = 0; s < sensors; ++s)
          z[s] = res.m[s][0][c] * y[3 * s] + res.m[s][1][c] * y[3 * s + 1] +
                 res.m[s][2][c] * y[3 * s + 2];
        const std::vector<double>& jm = masked[size_t(c)];
        const std::vector<size_t>& free = free_columns[size_t(c)];
        const size_t f = free.size();
        std::vector<double> step(f, 0.0);
        for (size_t s = 0; s < sensors; ++s)
          for (size_t i = 0; i < f; ++i) step[i] -= z[s] * jm[s * f + i];
        for (size_t i = 0; i < f; ++i)
          trial[free[i]][c] = std::clamp(x[free[i]][c] + step[i], lo, hi);
      }
      record.solve_seconds += seconds_since(solve_started);
      predict_started = Clock::now();
      trial_p = predict_test_bed(bed, albedos(trial), evaluation, interrupter);
      predict_seconds += seconds_since(predict_started);
      trial_res = residuals(targets, trial_p.appearance, options.metric);
      if (trial_res.cost < res.cost) {
        accepted = true;
        break;
      }
      mu *= 4.0;
      ++record.rejected;
    }
    record.predict_seconds = predict_seconds;
    predict_seconds = 0.0;
    if (!accepted) {
      result.converged = true;
      break;
    }
    const double decrease = (res.cost - trial_res.cost) / res.cost;
    x = std::move(trial);
    p = std::move(trial_p);
    res = std::move(trial_res);
    record.damping = mu;
    mu = std::max(mu / 3.0, 1e-15);
    record.cost = res.cost;
    record.rms = rms_of(res.cost, sensors, options.metric);
    record.seconds = seconds_since(iteration_started);
    result.iterations.push_back(record);
    if (on_iteration) on_iteration(record, albedos(x), p);
    if (decrease < options.tolerance) {
      result.converged = true;
      break;
    }
  }

  TestBedOptions final_options = options.prediction;
  final_options.gradient = false;
  final_options.seed = options.final_seed;
  if (options.final_spp > 0) final_options.spp = options.final_spp;
  result.volume = albedos(x);
  result.prediction = predict_test_bed(bed, result.volume, final_options, interrupter);
  result.rms = volume_rms(bed, result.prediction.appearance, options.metric);
  result.seconds = seconds_since(started);
  return result;
}

}  // namespace unscatter
