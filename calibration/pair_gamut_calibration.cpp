#include "calibration/pair_gamut_calibration.h"

#include <chrono>
#include <cmath>
#include <fstream>
#include <ostream>

#include <nlohmann/json.hpp>

#include "calibration/calibrate.h"
#include "calibration/volume_study.h"
#include "core/common/error.h"
#include "core/common/parallel_waves.h"
#include "core/optimize/volume_optimizer.h"
#include "formats/atomic_output.h"
#include "formats/json_text.h"
#include "formats/pair_gamut_io.h"
#include "formats/profile_bundle.h"
#include "formats/profile_json.h"

namespace unscatter {
namespace fs = std::filesystem;

namespace {

// The hulls of one wall from its pairs' hulls (the hull of a union is the hull of the hulls).
std::array<PairHull, 3> merge_hulls(const std::vector<std::array<PairHull, 3>>& parts) {
  std::array<PairHull, 3> merged;
  for (int c = 0; c < 3; ++c) {
    std::vector<glm::dvec2> points;
    for (const auto& part : parts)
      points.insert(points.end(), part[size_t(c)].begin(), part[size_t(c)].end());
    merged[size_t(c)] = convex_hull(points);
  }
  return merged;
}

// The achievable pairs of one run: every evaluation's (front, back), per channel.
void add_pairs(const std::vector<glm::dvec3>& appearance,
               std::array<std::vector<glm::dvec2>, 3>& points) {
  for (int c = 0; c < 3; ++c) {
    const double front = std::clamp(appearance[0][c], 0.0, 1.0);
    const double back = std::clamp(appearance[1][c], 0.0, 1.0);
    points[size_t(c)].emplace_back(0.5 * (front + back), std::abs(front - back));
  }
}

}  // namespace

VolumeOptimizerOptions pair_gamut_optimizer_options(const PairGamutOptions& options,
                                                    const ReflectanceCurve& curve) {
  VolumeOptimizerOptions o;
  o.curve = &curve;
  o.max_iterations = options.iterations;
  o.prediction.spp = options.spp;
  o.prediction.seed = options.seed;
  o.prediction.roulette_weight = 1e-3;
  o.final_seed = options.seed + 1;
  return o;
}

fs::path checkpoint_folder(const fs::path& out) {
  return fs::path(out.string() + ".checkpoint");
}

std::vector<std::pair<glm::dvec3, glm::dvec3>> pair_gamut_pairs(const std::vector<double>& levels) {
  std::vector<glm::dvec3> colours;
  for (double r : levels)
    for (double g : levels)
      for (double b : levels) colours.emplace_back(r, g, b);
  std::vector<std::pair<glm::dvec3, glm::dvec3>> pairs;
  for (size_t i = 0; i < colours.size(); ++i)
    for (size_t j = i + 1; j < colours.size(); ++j) pairs.emplace_back(colours[i], colours[j]);
  return pairs;
}

PairGamut compute_pair_gamut(const PrinterProfile& profile, const PairGamutOptions& options,
                             const fs::path& out, const std::string& comment, std::ostream& log,
                             Interrupter& interrupter) {
  if (options.thickness_mm.empty()) throw Error("pair gamut: no wall thickness");
  for (size_t i = 0; i < options.thickness_mm.size(); ++i)
    if (!(options.thickness_mm[i] > 0.0 && options.thickness_mm[i] <= 10.0) ||
        (i > 0 && !(options.thickness_mm[i] > options.thickness_mm[i - 1])))
      throw Error("pair gamut: thicknesses must increase, each in (0, 10] mm");
  if (options.levels.size() < 2) throw Error("pair gamut: at least two channel levels");
  for (double level : options.levels)
    if (!(level >= 0.0 && level <= 1.0)) throw Error("pair gamut: levels must be in [0, 1]");
  if (options.layers < 2 || options.layers > 64) throw Error("pair gamut: layers in [2, 64]");
  if (options.spp < 2) throw Error("pair gamut: spp must be >= 2");
  if (options.iterations < 1) throw Error("pair gamut: iterations must be >= 1");
  if (options.pair_limit < 0) throw Error("pair gamut: the pair limit must be >= 0");
  std::vector<std::pair<glm::dvec3, glm::dvec3>> pairs = pair_gamut_pairs(options.levels);
  if (options.pair_limit > 0 && size_t(options.pair_limit) < pairs.size())
    pairs.resize(size_t(options.pair_limit));

  // Checkpoint folder: one finished thickness per file, and the settings that made them.
  const nlohmann::json settings = {{"profile", profile.id},
                                   {"thickness_mm", options.thickness_mm},
                                   {"levels", options.levels},
                                   {"pairs", pairs.size()},
                                   {"layers", options.layers},
                                   {"spp", options.spp},
                                   {"iterations", options.iterations},
                                   {"seed", options.seed}};
  const fs::path folder = checkpoint_folder(out);
  if (!(options.resume && check_resume_settings(folder, settings, "pair gamut"))) {
    std::error_code ec;
    fs::remove_all(folder, ec);
  }
  fs::create_directories(folder);
  write_file_atomically(folder / "settings.json", json_text(settings, 2) + "\n");

  const ReflectanceCurve curve = study_curve(profile);
  PairGamut gamut;
  for (size_t t = 0; t < options.thickness_mm.size(); ++t) {
    const double thickness = options.thickness_mm[t];
    const fs::path done = folder / ("thickness_" + std::to_string(t) + ".tsv");
    gamut.thickness_mm.push_back(thickness);
    if (fs::exists(done)) {
      const PairGamut kept = read_pair_gamut_tsv(done);
      if (kept.thickness_mm.size() != 1 || kept.thickness_mm[0] != thickness)
        throw InputError(done.string() + ": not the checkpoint of the " +
                         std::to_string(thickness) + " mm wall");
      gamut.hulls.push_back(kept.hulls[0]);
      log << "pair gamut " << thickness << " mm: done before, kept\n";
      continue;
    }
    const auto started = std::chrono::steady_clock::now();
    const VolumeStudyCase wall{"pair", TestBedSides::TwoSided, thickness, VolumeMetric::LinearRgb};
    SlabTestBed column = study_test_bed(profile, wall, 4, options.layers);
    column.roi = 1;  // one column, edge-padded: the laterally uniform wall
    std::vector<std::array<PairHull, 3>> per_pair(pairs.size());
    auto run_pair = [&](std::uint64_t i) {
      SlabTestBed bed = column;
      bed.front_target = {pairs[i].first};
      bed.back_target = {pairs[i].second};
      const VolumeOptimizerOptions o = pair_gamut_optimizer_options(options, curve);
      std::array<std::vector<glm::dvec2>, 3> points;
      const VolumeOptimization run =
          optimize_volume(bed, initial_volume(bed, VolumeStart::ExtrudedTarget, curve), o,
                          [&](const VolumeIteration&, const AlbedoVolume&,
                              const TestBedPrediction& p) { add_pairs(p.appearance, points); });
      add_pairs(run.start_appearance, points);
      add_pairs(run.prediction.appearance, points);
      for (int c = 0; c < 3; ++c) per_pair[i][size_t(c)] = convex_hull(points[size_t(c)]);
    };
    interrupter.start("pair gamut");
    try {
      parallel_for_in_waves(pairs.size(), 8, interrupter, "pair gamut cancelled", run_pair);
    } catch (const CancelledError&) {
      interrupter.end();
      throw;
    }
    interrupter.end();
    gamut.hulls.push_back(merge_hulls(per_pair));
    PairGamut one{{thickness}, {gamut.hulls.back()}};
    write_atomically(done, [&](const fs::path& tmp) { write_pair_gamut_tsv(one, tmp, ""); });
    log << "pair gamut " << thickness << " mm: " << pairs.size() << " pairs, largest |c - c'| "
        << gamut.max_difference(t, 0) << " / " << gamut.max_difference(t, 1) << " / "
        << gamut.max_difference(t, 2) << " (R / G / B), "
        << std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count()
        << " s\n";
  }
  write_atomically(out, [&](const fs::path& tmp) { write_pair_gamut_tsv(gamut, tmp, comment); });
  std::error_code ec;
  fs::remove_all(folder, ec);
  return gamut;
}

void register_pair_gamut(const fs::path& profile_json, const fs::path& table,
                         const std::string& command, std::uint64_t seed) {
  nlohmann::ordered_json doc;
  {
    std::ifstream in(profile_json);
    if (!in) throw InputError(profile_json.string() + ": cannot open the profile");
    try {
      doc = nlohmann::ordered_json::parse(in);
    } catch (const std::exception& e) {
      throw InputError(profile_json.string() + ": " + e.what());
    }
  }
  if (!doc.is_object()) throw InputError(profile_json.string() + ": not a profile object");
  const fs::path folder = fs::absolute(profile_json).parent_path();
  doc["calibration"]["pair_gamut"] =
      fs::absolute(table).lexically_relative(folder).generic_string();
  doc["calibration"]["pair_gamut_command"] = command;
  doc["calibration"]["pair_gamut_seed"] = seed;
  write_profile_document(profile_json, doc);
  const auto dirs = default_profile_dirs();
  (void)load_profile(profile_json, dirs);
}

}  // namespace unscatter
