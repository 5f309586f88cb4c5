#include "calibration/volume_study.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <ostream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/color/color.h"
#include "core/color/colorchecker.h"
#include "core/common/error.h"
#include "core/job/evaluation.h"
#include "formats/atomic_output.h"
#include "formats/json_text.h"
#include "formats/png_image.h"

namespace unscatter {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const char* metric_name(VolumeMetric metric) {
  return metric == VolumeMetric::LinearRgb ? "rgb" : "cie76";
}

const char* start_name(VolumeStart start) {
  switch (start) {
    case VolumeStart::White:
      return "white";
    case VolumeStart::Random:
      return "random";
    case VolumeStart::ExtrudedTarget:
      return "extruded-target";
  }
  return "?";
}

// Pixels of `roi`-wide images, `scale` screen pixels per test-bed pixel.
RgbImage image_of(const std::vector<glm::dvec3>& linear, int roi, int scale) {
  RgbImage image;
  image.width = image.height = roi * scale;
  image.pixels.resize(size_t(image.width) * size_t(image.height) * 3);
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const glm::dvec3 srgb =
          linear_to_srgb(glm::clamp(linear[size_t((y / scale) * roi + x / scale)], 0.0, 1.0));
      for (int c = 0; c < 3; ++c)
        image.pixels[(size_t(y) * size_t(image.width) + size_t(x)) * 3 + size_t(c)] =
            uint8_t(std::lround(255.0 * srgb[c]));
    }
  return image;
}

// The volume as its layers side by side (front layer first, 8 to a row), each voxel shown as
// the appearance a thick slab of its albedo has.
RgbImage layers_image(const SlabTestBed& bed, const AlbedoVolume& volume,
                      const ReflectanceCurve& curve) {
  const int scale = 4, gap = 2, per_row = 8;
  const int tile = bed.roi * scale;
  const int columns = std::min(per_row, bed.layers);
  const int rows = (bed.layers + per_row - 1) / per_row;
  RgbImage image;
  image.width = columns * (tile + gap) - gap;
  image.height = rows * (tile + gap) - gap;
  image.pixels.assign(size_t(image.width) * size_t(image.height) * 3, 40);
  for (int z = 0; z < bed.layers; ++z) {
    const int ox = (z % per_row) * (tile + gap), oy = (z / per_row) * (tile + gap);
    for (int y = 0; y < tile; ++y)
      for (int x = 0; x < tile; ++x) {
        const glm::dvec3 a = volume[size_t(bed.voxel(x / scale, y / scale, z))];
        glm::dvec3 appearance;
        for (int c = 0; c < 3; ++c) appearance[c] = curve(a[c]) / bed.white_reflectance;
        const glm::dvec3 srgb = linear_to_srgb(glm::clamp(appearance, 0.0, 1.0));
        for (int c = 0; c < 3; ++c)
          image.pixels[(size_t(oy + y) * size_t(image.width) + size_t(ox + x)) * 3 + size_t(c)] =
              uint8_t(std::lround(255.0 * srgb[c]));
      }
  }
  return image;
}

std::vector<glm::dvec3> face(const std::vector<glm::dvec3>& sensors, int roi, bool back) {
  const size_t pixels = size_t(roi) * size_t(roi);
  const auto first = sensors.begin() + (back ? std::ptrdiff_t(pixels) : 0);
  return std::vector<glm::dvec3>(first, first + std::ptrdiff_t(pixels));
}

json settings_json(const PrinterProfile& profile, const VolumeStudyOptions& o) {
  return {{"profile", profile.id},
          {"roi", o.roi},
          {"layers", o.layers},
          {"spp", o.spp},
          {"final_spp", o.final_spp},
          {"iterations", o.iterations},
          {"heuristic_iterations", o.heuristic_iterations},
          {"start", start_name(o.start)},
          {"seed", o.seed}};
}

json result_json(const VolumeStudyResult& r) {
  json j = {{"name", r.name},
            {"rms_optimizer", r.rms_optimizer},
            {"rms_heuristic", r.rms_heuristic},
            {"iterations", r.iterations},
            {"seconds", r.seconds},
            {"seconds_per_iteration", r.seconds_per_iteration},
            {"start_rms", r.start_rms},
            {"near_surface_absorption", r.near_surface_absorption},
            {"rms_per_iteration", r.rms_per_iteration},
            {"heuristic_best_iteration", r.heuristic_best_iteration},
            {"absorption_by_layer", r.absorption_by_layer}};
  if (r.rms_planar >= 0.0) {
    j["rms_planar"] = r.rms_planar;
    j["imprint_optimizer"] = r.imprint_optimizer;
    j["imprint_heuristic"] = r.imprint_heuristic;
  }
  return j;
}

VolumeStudyResult result_from_json(const json& j) {
  VolumeStudyResult r;
  r.name = j.at("name").get<std::string>();
  r.rms_optimizer = j.at("rms_optimizer").get<double>();
  r.rms_heuristic = j.at("rms_heuristic").get<double>();
  r.iterations = j.at("iterations").get<int>();
  r.seconds = j.at("seconds").get<double>();
  r.seconds_per_iteration = j.at("seconds_per_iteration").get<double>();
  r.start_rms = j.at("start_rms").get<double>();
  r.near_surface_absorption = j.at("near_surface_absorption").get<double>();
  r.rms_per_iteration = j.at("rms_per_iteration").get<std::vector<double>>();
  r.heuristic_best_iteration = j.at("heuristic_best_iteration").get<int>();
  r.absorption_by_layer = j.at("absorption_by_layer").get<std::vector<double>>();
  if (j.contains("rms_planar")) {
    r.rms_planar = j.at("rms_planar").get<double>();
    r.imprint_optimizer = j.at("imprint_optimizer").get<double>();
    r.imprint_heuristic = j.at("imprint_heuristic").get<double>();
  }
  return r;
}

std::string format(double value, int digits = 4) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << value;
  return s.str();
}

void write_report_html(const fs::path& path, const json& settings,
                       const std::vector<VolumeStudyCase>& cases,
                       const std::vector<VolumeStudyResult>& results) {
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>unscatter volume study"
       "</title>\n<style>body{font-family:sans-serif;margin:2em;background:#fafafa}"
       "table{border-collapse:collapse}td,th{padding:4px 10px;border-bottom:1px solid #ccc;"
       "text-align:right}img{image-rendering:pixelated;margin:2px}figure{display:inline-block;"
       "margin:4px}figcaption{font-size:80%;text-align:center}</style></head><body>\n"
       "<h1>Full-volume optimization study (paper &sect;3)</h1>\n<p>Settings: <code>"
    << json_text(settings) << "</code></p>\n<table><tr><th>case</th><th>RMS optimizer</th>"
    << "<th>RMS heuristic</th><th>RMS planar</th><th>start</th><th>iterations</th>"
    << "<th>s</th><th>s / iteration</th><th>imprint opt.</th><th>imprint heur.</th>"
    << "<th>absorption near face</th></tr>\n";
  for (const VolumeStudyResult& r : results) {
    const bool two = r.rms_planar >= 0.0;
    h << "<tr><td style=\"text-align:left\">" << r.name << "</td><td>" << format(r.rms_optimizer)
      << "</td><td>" << format(r.rms_heuristic) << "</td><td>" << (two ? format(r.rms_planar) : "")
      << "</td><td>" << format(r.start_rms) << "</td><td>" << r.iterations << "</td><td>"
      << format(r.seconds, 1) << "</td><td>" << format(r.seconds_per_iteration, 2) << "</td><td>"
      << (two ? format(r.imprint_optimizer, 3) : "") << "</td><td>"
      << (two ? format(r.imprint_heuristic, 3) : "") << "</td><td>"
      << format(r.near_surface_absorption, 3) << "</td></tr>\n";
  }
  h << "</table>\n";
  for (size_t i = 0; i < results.size(); ++i) {
    const std::string& n = results[i].name;
    const bool two = cases[i].sides == TestBedSides::TwoSided;
    h << "<h2>" << n << "</h2>\n";
    auto figure = [&](const std::string& file, const std::string& caption) {
      h << "<figure><img src=\"" << n << "/" << file << "\" alt=\"" << caption << "\"><figcaption>"
        << caption << "</figcaption></figure>\n";
    };
    figure("target_front.png", "front target");
    if (two) figure("target_back.png", "back target");
    figure("optimizer_front.png", "optimizer, front");
    if (two) figure("optimizer_back.png", "optimizer, back");
    figure("heuristic_front.png", "heuristic, front");
    if (two) figure("heuristic_back.png", "heuristic, back");
    if (two) figure("planar_front.png", "planar halves, front");
    h << "<br>\n";
    figure("optimizer_layers.png", "optimizer volume, layers from the front");
    figure("heuristic_layers.png", "heuristic volume, layers from the front");
  }
  h << "</body></html>\n";
  write_file_atomically(path, h.str());
}

}  // namespace

bool check_resume_settings(const fs::path& folder, const json& settings, const std::string& what) {
  const fs::path file = folder / "settings.json";
  if (!fs::exists(file)) return false;
  json before;
  try {
    std::ifstream in(file);
    before = json::parse(in);
  } catch (const std::exception& e) {
    throw InputError(file.string() + ": " + e.what());
  }
  if (before != settings)
    throw Error(what + ": " + folder.string() + " was started with other settings (" +
                json_text(before) + "); run it again with those, or without --resume");
  return true;
}

std::vector<VolumeStudyCase> volume_study_cases() {
  std::vector<VolumeStudyCase> cases;
  for (VolumeMetric metric : {VolumeMetric::LinearRgb, VolumeMetric::Cie76})
    cases.push_back({metric == VolumeMetric::LinearRgb ? "one-sided-10mm" : "one-sided-10mm-lab",
                     TestBedSides::OneSided, 10.0, metric});
  for (const auto& [thickness, label] :
       {std::pair{0.5, "0.5mm"}, std::pair{1.0, "1mm"}, std::pair{2.5, "2.5mm"}})
    for (VolumeMetric metric : {VolumeMetric::LinearRgb, VolumeMetric::Cie76})
      cases.push_back({std::string("two-sided-") + label +
                           (metric == VolumeMetric::LinearRgb ? "-rgb" : "-lab"),
                       TestBedSides::TwoSided, thickness, metric});
  return cases;
}

ReflectanceCurve study_curve(const PrinterProfile& profile) {
  return profile.reflectance_curve.empty()
             ? ReflectanceCurve::eq4()
             : ReflectanceCurve::from_table(profile.reflectance_curve);
}

SlabTestBed study_test_bed(const PrinterProfile& profile, const VolumeStudyCase& study_case,
                           int roi, int layers) {
  const Material& white = profile.material(MaterialRole::White);
  SlabTestBed bed;
  bed.roi = roi;
  bed.layers = layers;
  bed.thickness_mm = study_case.thickness_mm;
  bed.sides = study_case.sides;
  bed.pitch_mm = profile.solution_voxel_mm();
  bed.optimized_depth_mm = std::min(study_case.thickness_mm, layers * bed.pitch_mm);
  bed.sigma_t = white.sigma_t;
  bed.bulk_albedo = white.albedo;
  bed.g = white.g.x;
  bed.index_of_refraction = profile.index_of_refraction;
  bed.white_reflectance = study_curve(profile)(1.0);
  // Front: 16 ColorChecker patches in a 4 x 4 grid (strong gradients at every patch edge);
  // back: diagonal stripes of a blue and a yellow, in conflict with most of the front and not
  // aligned with its patches (the imprint measure must not mistake one for the other).
  const auto& patches = colorchecker_patches();
  const int patch = std::max(1, roi / 4);
  for (int y = 0; y < roi; ++y)
    for (int x = 0; x < roi; ++x) {
      const ColorCheckerPatch& p = patches[size_t(((y / patch) % 4) * 4 + (x / patch) % 4)];
      bed.front_target.push_back(srgb8_to_linear(p.srgb[0], p.srgb[1], p.srgb[2]));
      bed.back_target.push_back(((x + y) / patch) % 2 == 0 ? glm::dvec3(0.03, 0.06, 0.45)
                                                           : glm::dvec3(0.75, 0.60, 0.03));
    }
  if (bed.sides == TestBedSides::OneSided) bed.back_target.clear();
  return bed;
}

double front_imprint(const SlabTestBed& bed, const std::vector<glm::dvec3>& appearance) {
  if (bed.sides != TestBedSides::TwoSided) return 0.0;
  const size_t pixels = size_t(bed.roi) * size_t(bed.roi);
  const std::vector<glm::dvec3> front(appearance.begin(),
                                      appearance.begin() + std::ptrdiff_t(pixels));
  return imprint_correlation(front, bed.front_target, bed.back_target);
}

std::vector<VolumeStudyResult> run_volume_study(const PrinterProfile& profile,
                                                const VolumeStudyOptions& options,
                                                std::ostream& log, Interrupter& interrupter) {
  if (options.out.empty()) throw Error("volume study: no output folder (--out)");
  if (options.roi < 4 || options.roi > 64) throw Error("volume study: --roi must be in [4, 64]");
  if (options.layers < 2 || options.layers > 64)
    throw Error("volume study: --layers must be in [2, 64]");
  if (options.spp < 2 || options.final_spp < 2) throw Error("volume study: --spp must be >= 2");
  if (options.iterations < 1 || options.heuristic_iterations < 0)
    throw Error("volume study: --iterations must be >= 1");
  std::vector<VolumeStudyCase> cases;
  for (const VolumeStudyCase& c : volume_study_cases())
    if (options.cases.empty() ||
        std::find(options.cases.begin(), options.cases.end(), c.name) != options.cases.end())
      cases.push_back(c);
  for (const std::string& name : options.cases)
    if (std::none_of(cases.begin(), cases.end(),
                     [&](const VolumeStudyCase& c) { return c.name == name; })) {
      std::string known;
      for (const VolumeStudyCase& c : volume_study_cases()) known += " " + c.name;
      throw Error("volume study: no case named '" + name + "' (cases:" + known + ")");
    }

  const json settings = settings_json(profile, options);
  if (options.resume) check_resume_settings(partial_path(options.out), settings, "volume study");
  const fs::path folder = start_partial_folder(options.out, options.force, options.resume);
  write_file_atomically(folder / "settings.json", json_text(settings, 2) + "\n");

  const ReflectanceCurve curve = study_curve(profile);
  std::vector<VolumeStudyResult> results;
  for (const VolumeStudyCase& study_case : cases) {
    const fs::path case_dir = folder / study_case.name;
    if (options.resume && fs::exists(case_dir / "case.json")) {
      std::ifstream in(case_dir / "case.json");
      results.push_back(result_from_json(json::parse(in)));
      log << study_case.name << ": done before, kept\n";
      continue;
    }
    log << study_case.name << ": " << (study_case.sides == TestBedSides::TwoSided ? "two" : "one")
        << "-sided " << study_case.thickness_mm << " mm, " << options.roi << " x " << options.roi
        << " x " << options.layers << ", " << metric_name(study_case.metric) << "\n";
    const SlabTestBed bed = study_test_bed(profile, study_case, options.roi, options.layers);
    VolumeOptimizerOptions o;
    o.metric = study_case.metric;
    o.max_iterations = options.iterations;
    o.prediction.spp = options.spp;
    o.prediction.seed = options.seed;
    o.final_spp = options.final_spp;
    o.final_seed = options.seed + 0x5eed;
    const VolumeOptimization optimum = optimize_volume(
        bed, initial_volume(bed, options.start, curve, options.seed), o,
        [&](const VolumeIteration& it, const AlbedoVolume&, const TestBedPrediction&) {
          log << "  iteration " << it.iteration << ": rms " << format(it.rms) << " ("
              << format(it.seconds, 2) << " s: predict " << format(it.predict_seconds, 2)
              << ", solve " << format(it.solve_seconds, 2) << "; " << it.rejected << " rejected, "
              << it.free_variables << " free)\n";
        },
        interrupter);
    HeuristicOptions h;
    h.iterations = options.heuristic_iterations;
    h.prediction.spp = options.spp;
    h.prediction.seed = options.seed;
    h.final_spp = options.final_spp;
    h.final_seed = o.final_seed;
    h.metric = study_case.metric;
    const HeuristicResult heuristic = run_test_bed_heuristic(bed, curve, h, interrupter);

    VolumeStudyResult r;
    r.name = study_case.name;
    r.rms_optimizer = optimum.rms;
    r.rms_heuristic = heuristic.rms;
    r.heuristic_best_iteration = heuristic.best_iteration;
    r.start_rms = optimum.start_rms;
    r.iterations = int(optimum.iterations.size());
    r.seconds = optimum.seconds;
    r.seconds_per_iteration = r.iterations > 0 ? optimum.seconds / r.iterations : 0.0;
    for (const VolumeIteration& it : optimum.iterations) r.rms_per_iteration.push_back(it.rms);
    const std::vector<double> absorption = absorption_by_layer(bed, optimum.volume);
    r.absorption_by_layer = absorption;
    double near = 0.0, total = 0.0;
    for (int z = 0; z < bed.layers; ++z) {
      const bool near_face = bed.sides == TestBedSides::TwoSided
                                 ? (z < bed.layers / 4 || z >= bed.layers - bed.layers / 4)
                                 : z < bed.layers / 2;
      total += absorption[size_t(z)];
      if (near_face) near += absorption[size_t(z)];
    }
    r.near_surface_absorption = total > 0.0 ? near / total : 0.0;

    fs::create_directories(case_dir);
    const int scale = std::max(1, 128 / bed.roi);
    write_png(case_dir / "target_front.png", image_of(bed.front_target, bed.roi, scale));
    write_png(case_dir / "optimizer_front.png",
              image_of(face(optimum.prediction.appearance, bed.roi, false), bed.roi, scale));
    write_png(case_dir / "heuristic_front.png",
              image_of(face(heuristic.prediction.appearance, bed.roi, false), bed.roi, scale));
    write_png(case_dir / "optimizer_layers.png", layers_image(bed, optimum.volume, curve));
    write_png(case_dir / "heuristic_layers.png", layers_image(bed, heuristic.volume, curve));
    if (bed.sides == TestBedSides::TwoSided) {
      h.update = HeuristicUpdate::Planar;
      const HeuristicResult planar = run_test_bed_heuristic(bed, curve, h, interrupter);
      r.rms_planar = planar.rms;
      r.imprint_optimizer = front_imprint(bed, optimum.prediction.appearance);
      r.imprint_heuristic = front_imprint(bed, heuristic.prediction.appearance);
      write_png(case_dir / "target_back.png", image_of(bed.back_target, bed.roi, scale));
      write_png(case_dir / "optimizer_back.png",
                image_of(face(optimum.prediction.appearance, bed.roi, true), bed.roi, scale));
      write_png(case_dir / "heuristic_back.png",
                image_of(face(heuristic.prediction.appearance, bed.roi, true), bed.roi, scale));
      write_png(case_dir / "planar_front.png",
                image_of(face(planar.prediction.appearance, bed.roi, false), bed.roi, scale));
    }
    write_file_atomically(case_dir / "case.json", json_text(result_json(r), 2) + "\n");
    log << "  optimizer " << format(r.rms_optimizer) << " (from " << format(r.start_rms)
        << "), heuristic " << format(r.rms_heuristic) << " (best iterate "
        << r.heuristic_best_iteration << ")";
    if (r.rms_planar >= 0.0)
      log << ", planar " << format(r.rms_planar) << "; imprint " << format(r.imprint_optimizer, 3)
          << " (heuristic " << format(r.imprint_heuristic, 3) << ")";
    log << "; " << format(r.seconds, 1) << " s\n";
    results.push_back(r);
  }

  json study = {{"settings", settings}, {"cases", json::array()}};
  for (const VolumeStudyResult& r : results) study["cases"].push_back(result_json(r));
  write_file_atomically(folder / "study.json", json_text(study, 2) + "\n");
  write_report_html(folder / "report.html", settings, cases, results);
  commit_partial_folder(folder, options.out);
  return results;
}

}  // namespace unscatter
