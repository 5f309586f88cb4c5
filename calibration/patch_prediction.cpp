#include "calibration/patch_prediction.h"

#include <chrono>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <glm/common.hpp>
#include <glm/exponential.hpp>

#include "core/common/error.h"
#include "core/job/job.h"
#include "core/predict/boundary.h"
#include "core/predict/material_grid.h"
#include "core/predict/rng.h"
#include "core/predict/surface_prediction.h"
#include "core/scene/scene.h"

namespace unscatter {
struct PatchPredictor::Impl {
  PatchPredictionOptions options;
  PrinterProfile profile;
  JobState job;
  SolutionGrid sensors;  // the job's grid with only the top centre's samples
  openvdb::Vec3SGrid::Ptr volume;
  HalftoneOptions halftone;

  MaterialGrid print(PrinterProfile patch_profile, const Cmykw& fractions,
                     Interrupter& interrupter) const;
  PatchPrediction walk(const MaterialGrid& medium, const PrinterProfile& optics,
                       std::uint64_t patch, Interrupter& interrupter) const;
  PatchPrediction run(const PrinterProfile& patch_profile, const Cmykw& fractions,
                      std::uint64_t patch, Interrupter& interrupter) const;
};

PatchPredictor::PatchPredictor(const PrinterProfile& profile, const PatchPredictionOptions& options,
                               Interrupter& interrupter)
    : impl_(std::make_unique<Impl>()) {
  if (!(options.width_mm > 0.0 && options.thickness_mm > 0.0))
    throw Error("patch prediction: the block needs a positive width and thickness");
  if (!(options.sensor_mm > 0.0 && options.sensor_mm < options.width_mm))
    throw Error("patch prediction: sensor square of " + std::to_string(options.sensor_mm) +
                " mm does not fit a block of " + std::to_string(options.width_mm) + " mm");
  if (options.spp == 0) throw Error("patch prediction: needs at least one path per sample");
  Impl& d = *impl_;
  d.options = options;
  d.profile = profile;
  JobSettings settings;
  settings.mode = PrintMode::Direct;
  settings.placement.unit_mm = 1.0;
  Diagnostics diagnostics;
  // Model y is up: width x thickness x width.
  d.job = prepare_job(
      box_scene({options.width_mm, options.thickness_mm, options.width_mm}, "calibration patch"),
      profile, settings, interrupter, diagnostics);
  job_boundary(d.job, profile, interrupter);
  // The solution colour the constant tables below map: white (1) for the patch, black (0)
  // for the liner. Trilinear up-sampling blends them over one solution voxel at the seam.
  const openvdb::math::Transform::Ptr transform = d.job.grid.sdf->transform().copy();
  d.volume = openvdb::Vec3SGrid::create(openvdb::Vec3s(1.0f));
  d.volume->setTransform(transform);
  if (options.liner_mm > 0.0) {
    if (!(2.0 * options.liner_mm + options.sensor_mm < options.width_mm &&
          options.liner_mm < options.thickness_mm))
      throw Error("patch prediction: a liner of " + std::to_string(options.liner_mm) +
                  " mm leaves no patch around the sensors");
    const double h = d.job.grid.voxel_mm, coat = d.job.coat_mm;
    const glm::dvec3 lo_mm(coat), hi_mm = lo_mm + d.job.object_size_mm;
    const int pad = int(std::ceil(2.0 * coat / h)) + 2;
    auto index = [&](double mm) { return int(std::floor(mm / h)); };
    const openvdb::Coord all_lo(index(lo_mm.x) - pad, index(lo_mm.y) - pad, index(lo_mm.z) - pad);
    const openvdb::Coord all_hi(index(hi_mm.x) + pad, index(hi_mm.y) + pad, index(hi_mm.z) + pad);
    const int x0 = index(lo_mm.x + options.liner_mm), x1 = index(hi_mm.x - options.liner_mm) + 1;
    const int y0 = index(lo_mm.y + options.liner_mm), y1 = index(hi_mm.y - options.liner_mm) + 1;
    const int z0 = index(lo_mm.z + options.liner_mm);
    const openvdb::Vec3s black(0.0f);
    auto fill = [&](openvdb::Coord a, openvdb::Coord b) {
      d.volume->tree().fill(openvdb::CoordBBox(a, b), black, true);
    };
    fill(all_lo, {all_hi.x(), all_hi.y(), z0});  // bottom
    fill(all_lo, {x0, all_hi.y(), all_hi.z()});  // -x
    fill({x1, all_lo.y(), all_lo.z()}, all_hi);  // +x
    fill(all_lo, {all_hi.x(), y0, all_hi.z()});  // -y
    fill({all_lo.x(), y1, all_lo.z()}, all_hi);  // +y
  }
  // The whole block is the mixture, as the compensation's volume is (no white core).
  d.halftone = d.job.halftone;
  d.halftone.colored_shell_mm = std::numeric_limits<double>::infinity();

  glm::dvec3 lo(1e300), hi(-1e300);
  for (const SurfaceSample& s : d.job.grid.samples) {
    lo = glm::min(lo, glm::dvec3(s.position));
    hi = glm::max(hi, glm::dvec3(s.position));
  }
  const glm::dvec3 centre = 0.5 * (lo + hi);
  d.sensors = d.job.grid;
  d.sensors.samples.clear();
  const double half = 0.5 * options.sensor_mm;
  for (const SurfaceSample& s : d.job.grid.samples)
    if (s.normal.z > 0.99f && std::abs(s.position.x - centre.x) < half &&
        std::abs(s.position.y - centre.y) < half)
      d.sensors.samples.push_back(s);
  if (d.sensors.samples.empty())
    throw Error("patch prediction: no surface sample on the block's top centre");
}

PatchPredictor::~PatchPredictor() = default;
PatchPredictor::PatchPredictor(PatchPredictor&&) noexcept = default;
PatchPredictor& PatchPredictor::operator=(PatchPredictor&&) noexcept = default;

std::size_t PatchPredictor::sensor_samples() const {
  return impl_->sensors.samples.size();
}
const PatchPredictionOptions& PatchPredictor::options() const {
  return impl_->options;
}

PatchPrediction PatchPredictor::predict(const Cmykw& fractions, std::uint64_t patch,
                                        const PrinterProfile* optics,
                                        Interrupter& interrupter) const {
  return impl_->run(optics ? *optics : impl_->profile, fractions, patch, interrupter);
}

PatchPrediction PatchPredictor::predict_homogeneous(const glm::dvec3& sigma_t,
                                                    const glm::dvec3& albedo, std::uint64_t patch,
                                                    const PrinterProfile* optics,
                                                    Interrupter& interrupter) const {
  PrinterProfile profile = optics ? *optics : impl_->profile;
  Material& white = profile.materials[size_t(profile.material_index(MaterialRole::White))];
  white.sigma_t = sigma_t;
  white.albedo = glm::clamp(albedo, 0.0, 1.0);
  return impl_->run(profile, Cmykw{0, 0, 0, 0, 1}, patch, interrupter);
}

MaterialGrid PatchPredictor::Impl::print(PrinterProfile patch_profile, const Cmykw& fractions,
                                         Interrupter& interrupter) const {
  // The print path halftones what the RGB -> CMYKW table says; a table that says `fractions`
  // for every colour (but black at RGB 0, the liner) makes it halftone the patch's mixture
  // exactly as a print's volume.
  patch_profile.cmykw.size = 2;
  patch_profile.cmykw.nodes.assign(8, fractions);
  patch_profile.cmykw.nodes[0] = Cmykw{0, 0, 0, 1, 0};
  return build_material_grid(job.grid, *volume, job.printer, halftone, patch_profile, interrupter);
}

PatchPrediction PatchPredictor::Impl::walk(const MaterialGrid& medium, const PrinterProfile& optics,
                                           std::uint64_t patch, Interrupter& interrupter) const {
  const auto start = std::chrono::steady_clock::now();
  SurfacePredictionOptions paths;
  paths.spp = options.spp;
  paths.seed = hash_key(options.seed, patch, 0, 0x7a7c4);
  const SurfacePrediction p =
      predict_surface_samples(sensors, medium, *job.boundary, optics, paths, interrupter);
  PatchPrediction result;
  result.samples = p.mean.size();
  const double n = double(result.samples);
  glm::dvec3 variance(0.0);
  for (std::size_t s = 0; s < p.mean.size(); ++s) {
    result.linear_rgb += p.mean[s] / n;
    variance += p.stderr_of_mean[s] * p.stderr_of_mean[s] / (n * n);
  }
  result.stderr_of_mean = glm::sqrt(variance);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

PatchPrediction PatchPredictor::Impl::run(const PrinterProfile& patch_profile,
                                          const Cmykw& fractions, std::uint64_t patch,
                                          Interrupter& interrupter) const {
  const auto start = std::chrono::steady_clock::now();
  const MaterialGrid medium = print(patch_profile, fractions, interrupter);
  PatchPrediction result = walk(medium, patch_profile, patch, interrupter);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

MaterialGrid PatchPredictor::print_mixture(const Cmykw& fractions, Interrupter& interrupter) const {
  return impl_->print(impl_->profile, fractions, interrupter);
}

MaterialGrid PatchPredictor::print_layer(MaterialRole layer, double layer_mm, MaterialRole base,
                                         Interrupter& interrupter) const {
  const Impl& d = *impl_;
  if (!(layer_mm >= 0.0)) throw Error("patch prediction: a layer needs a thickness >= 0");
  const MaterialGrid block = d.print(d.profile, Cmykw{0, 0, 0, 0, 1}, interrupter);
  const uint8_t white = uint8_t(d.profile.material_index(MaterialRole::White));
  const uint8_t layer_label = uint8_t(d.profile.material_index(layer));
  const uint8_t base_label = uint8_t(d.profile.material_index(base));
  const PrinterGrid& g = block.printer();
  const int layers = int(std::lround(layer_mm / g.layer_mm));
  // Per column, the top of its material: the layer is counted down from there.
  std::vector<int> top(size_t(g.nx) * size_t(g.ny), -1);
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i)
        if (block.label(i, j, k) == white) top[size_t(j) * size_t(g.nx) + size_t(i)] = k;
  MaterialGridBuilder builder(g, d.profile);
  MaterialSlice slice;
  slice.width = g.nx;
  slice.height = g.ny;
  slice.labels.resize(size_t(g.nx) * size_t(g.ny));
  for (int k = 0; k < g.nz; ++k) {
    slice.index = k;
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        uint8_t label = block.label(i, j, k);
        if (label == white)
          label = k > top[size_t(j) * size_t(g.nx) + size_t(i)] - layers ? layer_label : base_label;
        // Slice rows run down y (printer_slices.h).
        slice.labels[size_t(g.ny - 1 - j) * size_t(g.nx) + size_t(i)] = label;
      }
    builder.add(slice);
  }
  return builder.finish();
}

PatchPrediction PatchPredictor::walk(const MaterialGrid& voxels, std::uint64_t patch,
                                     const PrinterProfile* optics, Interrupter& interrupter) const {
  if (!optics) return impl_->walk(voxels, impl_->profile, patch, interrupter);
  MaterialGrid trial = voxels;
  trial.set_materials(*optics);
  return impl_->walk(trial, *optics, patch, interrupter);
}

}  // namespace unscatter
