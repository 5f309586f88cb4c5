#include "driver/job_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <glm/geometric.hpp>

#include "core/color/color.h"
#include "core/correspond/thin_parts.h"
#include "core/predict/preview.h"
#include "formats/report_html.h"

namespace unscatter {
namespace {

std::array<uint8_t, 3> srgb8(const glm::dvec3& linear) {
  std::array<uint8_t, 3> out{};
  for (int c = 0; c < 3; ++c)
    out[size_t(c)] = uint8_t(std::lround(255.0 * linear_to_srgb(std::clamp(linear[c], 0.0, 1.0))));
  return out;
}

RgbImage blank(int width, int height, std::array<uint8_t, 3> colour) {
  RgbImage image;
  image.width = width;
  image.height = height;
  image.pixels.resize(size_t(width) * size_t(height) * 3);
  for (size_t p = 0; p < size_t(width) * size_t(height); ++p)
    std::copy(colour.begin(), colour.end(), image.pixels.begin() + std::ptrdiff_t(p * 3));
  return image;
}

void put(RgbImage& image, int x, int y, std::array<uint8_t, 3> c) {
  std::copy(
      c.begin(), c.end(),
      image.pixels.begin() + std::ptrdiff_t((size_t(y) * size_t(image.width) + size_t(x)) * 3));
}

RgbImage preview_png(const PreviewImage& preview) {
  RgbImage image = blank(preview.width, preview.height, {0, 0, 0});
  for (int y = 0; y < preview.height; ++y)
    for (int x = 0; x < preview.width; ++x) put(image, x, y, preview.srgb8(x, y));
  return image;
}

// The surface sample closest to each pixel's primary hit (on the coat, just outside the mesh).
std::vector<int32_t> pixel_samples(const SampleLocator& locator,
                                   const std::vector<std::optional<glm::dvec3>>& hits) {
  std::vector<int32_t> out(hits.size(), -1);
  for (size_t p = 0; p < hits.size(); ++p)
    if (hits[p]) out[p] = locator.closest(*hits[p], glm::dvec3(0.0), glm::dvec3(0.0), 3);
  return out;
}

// A colour ramp for CIEDE2000: dark blue (0) through green and yellow to red (>= scale).
std::array<uint8_t, 3> error_colour(double delta_e, double scale) {
  const double t = std::clamp(delta_e / scale, 0.0, 1.0);
  const glm::dvec3 stops[4] = {
      {0.05, 0.05, 0.35}, {0.1, 0.7, 0.3}, {0.95, 0.85, 0.1}, {0.85, 0.1, 0.05}};
  const double f = t * 3.0;
  const int i = std::min(2, int(f));
  const glm::dvec3 c = stops[i] + (f - i) * (stops[i + 1] - stops[i]);
  return {uint8_t(std::lround(255 * c.x)), uint8_t(std::lround(255 * c.y)),
          uint8_t(std::lround(255 * c.z))};
}

// A vertical cut (the x-z plane through the middle of the print) of the halftoned labels, in
// their label colours, resampled to square pixels of the x pitch; clear is drawn light grey.
RgbImage cross_section(const MaterialGrid& medium, const PrinterProfile& profile) {
  const PrinterGrid& p = medium.printer();
  const int j = p.ny / 2;
  const int height = std::max(1, int(std::lround(p.object_slices * p.layer_mm / p.pitch_x_mm)));
  RgbImage image = blank(p.nx, height, {40, 40, 40});
  const int clear = profile.material_index(MaterialRole::Clear);
  for (int row = 0; row < height; ++row) {
    const int k =
        std::min(p.object_slices - 1, int((height - 1 - row + 0.5) * p.pitch_x_mm / p.layer_mm));
    for (int i = 0; i < p.nx; ++i) {
      const uint8_t label = medium.label(i, j, k);
      if (label == kEmptyVoxel) continue;
      if (label == clear) {
        put(image, i, row, {200, 200, 200});
        continue;
      }
      const auto& c = profile.materials[label].label;
      put(image, i, row, {c[0], c[1], c[2]});
    }
  }
  return image;
}

std::string fixed(double v, int digits) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", digits, v);
  return text;
}

}  // namespace

void write_job_report_page(const std::filesystem::path& dir, JobState& job,
                           const PrinterProfile& profile, const SolutionEvaluation& printed,
                           const SolutionEvaluation* direct, const nlohmann::json& figures,
                           const ReportPictureOptions& options, Interrupter& interrupter) {
  const Boundary& boundary = job_boundary(job, profile, interrupter);
  const Bounds object = scene_bounds(job.scene);
  PreviewOptions preview;
  preview.width = options.width;
  preview.paths = options.paths;
  const std::string mode = figures.value("mode", "compensate");

  ReportPage page;
  page.title =
      "unscatter report: " + std::filesystem::path(figures.value("model", "")).filename().string() +
      " (" + mode + ")";
  auto add = [&](std::string group, std::string title, std::string caption, std::string file,
                 RgbImage image) {
    page.images.push_back(
        {std::move(title), std::move(caption), std::move(file), std::move(image)});
    page.image_groups.push_back(std::move(group));
  };

  // Renders: the target (what the texture asks for, mapped into the gamut, no light transport),
  // then the predicted prints. Thin parts show their other side from below and behind too.
  auto target_image = [&](const std::vector<int32_t>& sample_of,
                          const std::vector<glm::vec3>& targets) {
    RgbImage image = blank(preview.width, preview.width, srgb8(preview.background));
    for (size_t p = 0; p < sample_of.size(); ++p)
      if (sample_of[p] >= 0)
        put(image, int(p % size_t(preview.width)), int(p / size_t(preview.width)),
            srgb8(glm::dvec3(targets[size_t(sample_of[p])])));
    return image;
  };
  const bool content_aware = job.has(kStepContentAwareMapped);
  auto renders = [&](const PreviewOptions& camera, const std::string& group,
                     const std::string& suffix, const std::string& file_suffix,
                     const std::vector<int32_t>& sample_of) {
    add(group, "target" + suffix, "the texture mapped into the printer gamut, as it should look",
        "previews/target" + file_suffix + ".png",
        target_image(sample_of, job.conventional_targets));
    if (content_aware)
      add(group, "content-aware target" + suffix,
          "the target the loop aimed at: thin parts mapped into the pair gamut of their thickness",
          "previews/target_content_aware" + file_suffix + ".png",
          target_image(sample_of, job.mapped_targets));
    if (direct)
      add(group, "direct" + suffix,
          "predicted print of the direct mode (texture in a 0.1 mm shell)",
          "previews/direct" + file_suffix + ".png",
          preview_png(
              render_preview(object, direct->medium, boundary, profile, camera, interrupter)));
    add(group, mode + suffix, "predicted print of this job under uniform white light",
        "previews/" + mode + file_suffix + ".png",
        preview_png(
            render_preview(object, printed.medium, boundary, profile, camera, interrupter)));
  };
  const auto hits = preview_primary_hits(object, boundary, preview);
  const SampleLocator locator(job.grid);
  const std::vector<int32_t> sample_of = pixel_samples(locator, hits);
  renders(preview, "renders", "", "", sample_of);
  if (!job.thin.mostly_thick()) {
    PreviewOptions behind = preview;
    behind.azimuth_deg = preview.azimuth_deg + 180.0;
    behind.elevation_deg = -preview.elevation_deg;
    renders(behind, "renders, other side", " (other side)", "_other_side",
            pixel_samples(locator, preview_primary_hits(object, boundary, behind)));
  }

  // Error maps: each pixel's sample's CIEDE2000 against the mapped target.
  auto error_map = [&](const SolutionEvaluation& e) {
    RgbImage image = blank(preview.width, preview.width, {255, 255, 255});
    for (size_t p = 0; p < sample_of.size(); ++p)
      if (sample_of[p] >= 0)
        put(image, int(p % size_t(preview.width)), int(p / size_t(preview.width)),
            error_colour(e.delta_e[size_t(sample_of[p])], options.error_scale));
    return image;
  };
  const std::string scale = "blue 0, green, yellow, red " + fixed(options.error_scale, 0) + "+";
  if (direct)
    add("error maps", "direct error", "CIEDE2000 per surface sample, " + scale,
        "previews/error_direct.png", error_map(*direct));
  add("error maps", mode + " error", "CIEDE2000 per surface sample, " + scale,
      "previews/error_" + mode + ".png", error_map(printed));

  // Cross-sections: where the absorbing material sits (paper Fig. 9).
  if (direct)
    add("cross-sections", "direct, cross-section",
        "halftoned materials, x-z plane through the middle", "previews/section_direct.png",
        cross_section(direct->medium, profile));
  add("cross-sections", mode + ", cross-section",
      "halftoned materials, x-z plane through the middle", "previews/section_" + mode + ".png",
      cross_section(printed.medium, profile));

  auto figure = [&](const char* label, const char* key, int digits) {
    if (figures.contains(key) && figures[key].is_number())
      page.figures.push_back({label, fixed(figures[key].get<double>(), digits)});
  };
  figure("mean CIEDE2000 (this job)", "mean_de2000", 2);
  figure("95th percentile CIEDE2000 (this job)", "p95_de2000", 2);
  figure("mean CIEDE2000 (direct mode)", "direct_mean_de2000", 2);
  figure("95th percentile CIEDE2000 (direct mode)", "direct_p95_de2000", 2);
  figure("Michelson contrast, 0.5 mm line pairs (this job)", "contrast_0p5mm", 3);
  figure("Michelson contrast, 0.5 mm line pairs (direct mode)", "direct_contrast_0p5mm", 3);
  figure("share of absorbing voxels within 0.5 mm of the surface (this job)",
         "absorbing_share_0p5mm", 3);
  figure("share of absorbing voxels within 0.5 mm of the surface (direct mode)",
         "direct_absorbing_share_0p5mm", 3);
  figure("thin surface samples (thinner than 3 mm)", "thin_samples", 0);
  figure("voxels with further correspondences", "multi_connected_voxels", 0);
  figure("targets moved by the content-aware mapping", "content_aware_moved", 0);
  for (const char* face : {"front", "back"}) {
    const std::string f(face);
    const std::string imprint = "imprint_" + f, original = "mean_de2000_" + f + "_original";
    const std::string direct_imprint = "direct_" + imprint, direct_original = "direct_" + original;
    figure(("imprint of the other side on the " + f + " face (this job)").c_str(), imprint.c_str(),
           3);
    figure(("imprint of the other side on the " + f + " face (direct mode)").c_str(),
           direct_imprint.c_str(), 3);
    figure(("mean CIEDE2000 of the " + f + " face against the original target (this job)").c_str(),
           original.c_str(), 2);
    figure(
        ("mean CIEDE2000 of the " + f + " face against the original target (direct mode)").c_str(),
        direct_original.c_str(), 2);
  }
  figure("iterations", "iterations", 0);
  figure("paths per sample, loop", "spp", 0);
  figure("paths per sample, report", "report_spp", 0);
  figure("surface samples", "surface_samples", 0);
  figure("seconds", "seconds", 1);
  if (figures.contains("iteration_mean_de2000"))
    page.iteration_mean_de2000 = figures["iteration_mean_de2000"].get<std::vector<double>>();
  page.settings = figures.value("settings", nlohmann::json::object());
  page.settings["profile"] = figures.value("profile", "");
  write_report_html(dir, page);
}

}  // namespace unscatter
