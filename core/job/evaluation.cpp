#include "core/job/evaluation.h"

#include <openvdb/tools/Interpolation.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>

#include "core/color/color.h"
#include "core/common/quantile.h"
#include "core/predict/surface_prediction.h"

namespace unscatter {

SolutionValues direct_solution(const JobState& job, double shell_mm) {
  return initialize_solution(job.correspondences, job.grid.targets(),
                             shell_mm + 1.5 * job.grid.voxel_mm);
}

SolutionEvaluation evaluate_solution(JobState& job, const PrinterProfile& profile,
                                     const SolutionValues& solution,
                                     const HalftoneOptions& halftone, std::uint64_t spp,
                                     std::uint64_t seed, Interrupter& interrupter) {
  const auto started = std::chrono::steady_clock::now();
  SolutionEvaluation out;
  out.spp = spp;
  const Boundary& boundary = job_boundary(job, profile, interrupter);
  const openvdb::Vec3SGrid::Ptr volume = solution_volume(job.grid, job.correspondences, solution);
  out.medium = build_material_grid(job.grid, *volume, job.printer, halftone, profile, interrupter);
  SurfacePredictionOptions options;
  options.spp = spp;
  options.seed = seed;
  SurfacePrediction prediction =
      predict_surface_samples(job.grid, out.medium, boundary, profile, options, interrupter);
  out.predicted = std::move(prediction.mean);
  out.delta_e = delta_e_per_sample(job.mapped_targets, out.predicted);
  for (double d : out.delta_e) out.mean_delta_e += d / double(out.delta_e.size());
  out.p95_delta_e = quantile(out.delta_e, 0.95);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return out;
}

double absorber_share_near_surface(const JobState& job, const PrinterProfile& profile,
                                   const MaterialGrid& medium, double depth_mm) {
  std::array<bool, 256> absorbing{};
  for (MaterialRole role :
       {MaterialRole::Cyan, MaterialRole::Magenta, MaterialRole::Yellow, MaterialRole::Black})
    absorbing[size_t(profile.material_index(role))] = true;
  const PrinterGrid& p = medium.printer();
  const double inv_h = 1.0 / job.grid.voxel_mm;
  openvdb::FloatGrid::ConstAccessor sdf(job.grid.sdf->tree());
  std::uint64_t near = 0, all = 0;
  for (int k = 0; k < p.object_slices; ++k)
    for (int j = 0; j < p.ny; ++j)
      for (int i = 0; i < p.nx; ++i) {
        if (!absorbing[medium.label(i, j, k)]) continue;
        ++all;
        const openvdb::Vec3R at((i + 0.5) * p.pitch_x_mm * inv_h, (j + 0.5) * p.pitch_y_mm * inv_h,
                                (k + 0.5) * p.layer_mm * inv_h);
        if (openvdb::tools::BoxSampler::sample(sdf, at) >= -depth_mm) ++near;
      }
  return all ? double(near) / double(all) : 0.0;
}

double michelson_contrast(const std::vector<glm::dvec3>& linear_rgb,
                          const std::vector<double>& phase) {
  double dark = 0.0, light = 0.0;
  size_t dark_n = 0, light_n = 0;
  for (size_t i = 0; i < linear_rgb.size() && i < phase.size(); ++i) {
    const double y = linear_rgb_to_xyz(glm::clamp(linear_rgb[i], 0.0, 1.0)).y;
    const double p = phase[i] - std::floor(phase[i]);
    if (p >= 0.125 && p < 0.375) {
      dark += y;
      ++dark_n;
    } else if (p >= 0.625 && p < 0.875) {
      light += y;
      ++light_n;
    }
  }
  if (dark_n == 0 || light_n == 0) return 0.0;
  dark /= double(dark_n);
  light /= double(light_n);
  const double hi = std::max(dark, light), lo = std::min(dark, light);
  return hi + lo > 0.0 ? (hi - lo) / (hi + lo) : 0.0;
}

double imprint_correlation(const std::vector<glm::dvec3>& predicted,
                           const std::vector<glm::dvec3>& aimed,
                           const std::vector<glm::dvec3>& other) {
  const size_t n = std::min({predicted.size(), aimed.size(), other.size()});
  if (n == 0) return 0.0;
  std::vector<double> rest, back;
  for (int c = 0; c < 3; ++c) {
    double mt = 0.0, mp = 0.0, mb = 0.0;
    for (size_t i = 0; i < n; ++i) {
      mt += aimed[i][c] / double(n);
      mp += predicted[i][c] / double(n);
      mb += other[i][c] / double(n);
    }
    double stt = 0.0, stp = 0.0;
    for (size_t i = 0; i < n; ++i) {
      stt += (aimed[i][c] - mt) * (aimed[i][c] - mt);
      stp += (aimed[i][c] - mt) * (predicted[i][c] - mp);
    }
    const double slope = stt > 0.0 ? stp / stt : 0.0;
    for (size_t i = 0; i < n; ++i) {
      rest.push_back(predicted[i][c] - mp - slope * (aimed[i][c] - mt));
      back.push_back(other[i][c] - mb);
    }
  }
  double cov = 0.0, vr = 0.0, vb = 0.0;
  for (size_t i = 0; i < rest.size(); ++i) {
    cov += rest[i] * back[i];
    vr += rest[i] * rest[i];
    vb += back[i] * back[i];
  }
  return vr > 0.0 && vb > 0.0 ? cov / std::sqrt(vr * vb) : 0.0;
}

FaceCrossTalk face_cross_talk(const JobState& job, const std::vector<glm::dvec3>& predicted,
                              int side) {
  FaceCrossTalk out;
  if (job.thin.opposite.size() != job.grid.samples.size()) return out;  // thin parts not measured
  std::vector<glm::dvec3> prediction, aimed, other;
  double sum = 0.0;
  for (size_t s = 0; s < job.grid.samples.size() && s < predicted.size(); ++s) {
    const SurfaceSample& sample = job.grid.samples[s];
    if (!job.thin.thin(s)) continue;
    const int32_t o = job.thin.opposite[s];
    if (o < 0 || double(side) * double(sample.normal.z) <= 0.5) continue;
    prediction.push_back(predicted[s]);
    aimed.push_back(glm::dvec3(job.mapped_targets[s]));
    other.push_back(glm::dvec3(job.grid.samples[size_t(o)].target));
    sum += ciede2000_linear_rgb(glm::dvec3(sample.target), predicted[s]);
  }
  out.samples = prediction.size();
  if (out.samples == 0) return out;
  out.imprint = imprint_correlation(prediction, aimed, other);
  out.mean_de2000_original = sum / double(out.samples);
  return out;
}

}  // namespace unscatter
