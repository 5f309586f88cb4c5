#include "driver/job_settings.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

#include "core/common/error.h"

namespace unscatter {
namespace {

// An ABI setting whose 0 keeps the default and whose negative value turns it off (0 in
// `setting`); NaN or more than `max` is refused with `refusal`.
void set_or_turn_off(double value, double max, const char* refusal, double& setting) {
  if (std::isnan(value) || value > max) throw InputError(refusal);
  if (value < 0.0) setting = 0.0;
  if (value > 0.0) setting = value;
}

}  // namespace

JobSettings job_settings_from_abi(const unscatter_job_settings& s) {
  JobSettings settings;
  settings.mode = parse_mode(s.mode ? s.mode : "compensate");
  if (s.unit_mm > 0.0) settings.placement.unit_mm = s.unit_mm;
  if (s.scale[0] != 0.0 || s.scale[1] != 0.0 || s.scale[2] != 0.0)
    settings.placement.scale = {s.scale[0], s.scale[1], s.scale[2]};
  if (s.size_mm > 0.0) settings.placement.size_mm = s.size_mm;
  settings.placement.up = s.up == UNSCATTER_UP_Z   ? UpAxis::Z
                          : s.up == UNSCATTER_UP_X ? UpAxis::X
                                                   : UpAxis::Y;
  settings.seed = s.seed;
  settings.allow_open = s.allow_open != 0;
  if (s.struct_size >= offsetof(unscatter_job_settings, ca) + sizeof s.ca) {
    if (s.iterations < 0) throw InputError("--iterations: must be at least 1");
    if (s.iterations > 0) settings.refine.iterations = s.iterations;
    if (s.spp == 1) throw InputError("--spp: must be at least 2");
    if (s.spp > 0) {
      settings.refine.spp = s.spp;
      settings.refine.start_spp = std::max<uint64_t>(2, s.spp / 4);
    }
    if (s.ca != 0.0) {
      if (!(s.ca > 0.0 && s.ca <= 100.0)) throw InputError("--ca: must be in (0, 100]");
      settings.refine.parameters.c_a = s.ca;
    }
  }
  if (s.struct_size >=
      offsetof(unscatter_job_settings, max_texture_pixels) + sizeof s.max_texture_pixels) {
    if (s.max_triangles > 0) settings.model_limits.max_triangles = s.max_triangles;
    if (s.max_texture_pixels > 0) settings.model_limits.max_texture_pixels = s.max_texture_pixels;
  }
  if (s.struct_size >=
      offsetof(unscatter_job_settings, allow_missing_textures) + sizeof s.allow_missing_textures) {
    if (s.sheet_mm < 0.0) settings.sheet_mm = 0.0;
    if (s.sheet_mm > 0.0) {
      if (!(s.sheet_mm <= 50.0)) throw InputError("--sheet-mm: must be at most 50");
      settings.sheet_mm = s.sheet_mm;
    }
    settings.model_limits.allow_missing_textures = s.allow_missing_textures != 0;
  }
  if (s.struct_size >=
      offsetof(unscatter_job_settings, reference_export) + sizeof s.reference_export)
    settings.reference_export = s.reference_export != 0;
  if (s.struct_size >= offsetof(unscatter_job_settings, rotation_deg) + sizeof s.rotation_deg) {
    if (!std::isfinite(s.rotation_deg)) throw InputError("--rotate-deg: must be a finite angle");
    settings.placement.rotation_deg = s.rotation_deg;
  }
  if (s.struct_size >=
      offsetof(unscatter_job_settings, noise_threshold) + sizeof s.noise_threshold) {
    set_or_turn_off(s.noise_threshold, 10.0,
                    "--noise-threshold: must be at most 10 standard errors",
                    settings.refine.noise_threshold);
  }
  if (s.struct_size >= offsetof(unscatter_job_settings, report) + sizeof s.report) {
    if (s.converged_de < 0.0) settings.refine.converged_delta_e = 0.0;
    if (s.converged_de > 0.0) settings.refine.converged_delta_e = s.converged_de;
    if (s.report_spp == 1) throw InputError("--report-spp: must be at least 2");
    if (s.report_spp > 0) settings.report_spp = s.report_spp;
    settings.report = s.report != 0;
  }
  if (s.struct_size >=
      offsetof(unscatter_job_settings, no_content_aware) + sizeof s.no_content_aware) {
    settings.multi_connections = s.multi_connections != 0;
    settings.content_aware = s.no_content_aware == 0;
  }
  if (s.struct_size >=
      offsetof(unscatter_job_settings, content_aware_sigma_mm) + sizeof s.content_aware_sigma_mm) {
    set_or_turn_off(s.content_aware_sigma_mm, 3.0, "--content-aware-sigma-mm: must be at most 3 mm",
                    settings.content_aware_options.smoothing_mm);
  }
  if (s.struct_size >=
      offsetof(unscatter_job_settings, negotiation_length_mm) + sizeof s.negotiation_length_mm) {
    set_or_turn_off(s.negotiation_length_mm, 10.0, "--negotiation-length-mm: must be at most 10 mm",
                    settings.refine.parameters.negotiation_length_mm);
  }
  return settings;
}

}  // namespace unscatter
