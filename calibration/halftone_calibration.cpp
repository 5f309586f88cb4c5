#include "calibration/halftone_calibration.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <ostream>

#include "core/color/color.h"
#include "core/color/colorchecker.h"
#include "core/common/error.h"

namespace unscatter {
namespace {

constexpr int kInks = kMixingMaterials - 1;

const char* const kInkNames[kInks] = {"cyan", "magenta", "yellow", "black"};

std::array<double, kMixingMaterials> as_doubles(const Cmykw& m) {
  std::array<double, kMixingMaterials> f;
  for (size_t i = 0; i < f.size(); ++i) f[i] = m[i];
  return f;
}

// Extinction of a mixture: sigma_t mixed by the model's effective fractions.
glm::dvec3 mixture_sigma_t(const CmykwMixture& model, const Cmykw& m) {
  const auto e = model.effective_fractions(as_doubles(m));
  glm::dvec3 t(0.0);
  for (size_t i = 0; i < e.size(); ++i) t += e[i] * model.sigma_t()[i];
  return t;
}

// "1/16", "0.25": a knot as people write it.
std::string fraction_text(double f) {
  char text[32];
  const double inverse = 1.0 / f;
  if (std::abs(inverse - std::round(inverse)) < 1e-9 && inverse > 4.5)
    std::snprintf(text, sizeof text, "1/%d", int(std::round(inverse)));
  else
    std::snprintf(text, sizeof text, "%g", f);
  return text;
}

// A patch walked as voxels, and the albedo whose homogeneous block (same geometry, same random
// numbers) shows what the voxels show: first guess through the slab's curve, R(linear albedo)
// + (voxels - homogeneous), then secant steps on the block itself (its colour is smooth in the
// albedo under common random numbers), because near white the block's colour does not follow
// the semi-infinite curve (its light reaches the far faces).
struct MatchedPatch {
  HalftonePatch patch;
  glm::dvec3 albedo{0.0};
};

MatchedPatch match_patch(const PatchPredictor& predictor, const CmykwMixture& linear,
                         const ReflectanceCurve& curve, const Cmykw& mixture, std::string name,
                         std::uint64_t number, int secant_steps, Interrupter& quiet) {
  MatchedPatch m;
  m.patch.name = std::move(name);
  m.patch.mixture = mixture;
  const glm::dvec3 a_linear = linear.albedo(as_doubles(mixture));
  const glm::dvec3 sigma_t = mixture_sigma_t(linear, mixture);
  const PatchPrediction voxels = predictor.predict(mixture, number, nullptr, quiet);
  const PatchPrediction homogeneous =
      predictor.predict_homogeneous(sigma_t, a_linear, number, nullptr, quiet);
  m.patch.voxels = voxels.linear_rgb;
  m.patch.voxels_se = voxels.stderr_of_mean;
  const glm::dvec3 referred =
      glm::clamp(curve(a_linear) + voxels.linear_rgb - homogeneous.linear_rgb, 0.0, 1.0);
  glm::dvec3 a_previous = a_linear, b_previous = homogeneous.linear_rgb, a = a_linear;
  for (int c = 0; c < 3; ++c) a[c] = curve.inverse(referred[c]);
  for (int step = 0; step < secant_steps; ++step) {
    if (a == a_previous) break;
    const glm::dvec3 b =
        predictor.predict_homogeneous(sigma_t, a, number, nullptr, quiet).linear_rgb;
    glm::dvec3 next = a;
    for (int c = 0; c < 3; ++c) {
      const double slope = (b[c] - b_previous[c]) / (a[c] - a_previous[c]);
      if (a[c] != a_previous[c] && slope > 0.0 && std::isfinite(slope))
        next[c] = std::clamp(a[c] + (voxels.linear_rgb[c] - b[c]) / slope, 0.0, 1.0);
    }
    a_previous = a;
    b_previous = b;
    a = next;
  }
  m.patch.homogeneous = b_previous;  // the last block walked: how far the secant came
  m.albedo = a;
  return m;
}

}  // namespace

HalftoneFit fit_halftone_coverage(const PrinterProfile& profile, const ReflectanceCurve& curve,
                                  const HalftoneFitOptions& options, Interrupter& interrupter,
                                  std::ostream* log) {
  const auto start = std::chrono::steady_clock::now();
  const std::vector<double>& knots = options.knots;
  if (knots.empty()) throw Error("halftone calibration: no patch fractions");
  for (size_t k = 0; k < knots.size(); ++k)
    if (!(knots[k] > 0.0 && knots[k] < 1.0) || (k > 0 && !(knots[k] > knots[k - 1])))
      throw Error("halftone calibration: patch fractions must increase within (0, 1)");

  PrinterProfile linear_profile = profile;
  linear_profile.coverage = HalftoneCoverage{};
  const CmykwMixture linear(linear_profile, curve);
  const auto& ss = linear.sigma_s();
  const auto& st = linear.sigma_t();
  const glm::dvec3 white_r = curve(linear.albedo({0, 0, 0, 0, 1}));

  interrupter.start("halftone patches");
  PatchInterrupter quiet(interrupter);
  const PatchPredictor predictor(profile, options.block, quiet);
  HalftoneFit fit;
  fit.coverage.knots = knots;
  const size_t singles = size_t(kInks) * knots.size();
  const size_t total = singles + options.pairs.size();
  auto next_patch = [&](size_t number) {
    quiet.set_percent(int(100 * number / total));
    if (interrupter.wasInterrupted(int(100 * number / total)))
      throw CancelledError("halftone calibration cancelled");
  };
  auto log_patch = [&](const MatchedPatch& m, const glm::dvec3& e) {
    if (!log) return;
    char line[240];
    std::snprintf(line, sizeof line,
                  "  %-34s voxels %.4f %.4f %.4f  matched %.4f %.4f %.4f  e %.4f %.4f %.4f\n",
                  m.patch.name.c_str(), m.patch.voxels.x, m.patch.voxels.y, m.patch.voxels.z,
                  m.patch.homogeneous.x, m.patch.homogeneous.y, m.patch.homogeneous.z, e.x, e.y,
                  e.z);
    *log << line << std::flush;
  };

  for (int i = 0; i < kInks; ++i) {
    for (size_t k = 0; k < knots.size(); ++k) {
      const size_t number = size_t(i) * knots.size() + k;
      next_patch(number);
      const double f = knots[k];
      Cmykw mixture{};
      mixture[size_t(i)] = float(f);
      mixture[kMixingMaterials - 1] = float(1.0 - f);
      const MatchedPatch m = match_patch(predictor, linear, curve, mixture,
                                         std::string(kInkNames[i]) + " " + fraction_text(f), number,
                                         options.secant_steps, quiet);
      const glm::dvec3 r_linear = curve(linear.albedo(as_doubles(mixture)));
      glm::dvec3 e(f);
      for (int c = 0; c < 3; ++c) {
        if (std::abs(r_linear[c] - white_r[c]) < options.min_contrast) continue;
        // The single-ink mixture (e ink, 1 - e white) of albedo a: solve for e.
        const double a = m.albedo[c];
        const double denominator =
            a * (st[size_t(i)][c] - st[4][c]) - (ss[size_t(i)][c] - ss[4][c]);
        if (std::abs(denominator) < 1e-12) continue;
        e[c] = std::clamp((ss[4][c] - a * st[4][c]) / denominator, 0.0, 1.0);
      }
      fit.coverage.effective[size_t(i)].push_back(e);
      fit.patches.push_back(m.patch);
      log_patch(m, e);
    }
    // Noise must not make a curve fall back: each knot at least its predecessor.
    std::vector<glm::dvec3>& curve_i = fit.coverage.effective[size_t(i)];
    for (size_t k = 1; k < curve_i.size(); ++k) curve_i[k] = glm::max(curve_i[k], curve_i[k - 1]);
  }

  // The pairs, matched the same way, for the sharing.
  std::vector<glm::dvec3> matched;  // R of each pair's matched albedo
  for (size_t p = 0; p < options.pairs.size(); ++p) {
    const size_t number = singles + p;
    next_patch(number);
    std::string name = "mix";
    for (int i = 0; i < kInks; ++i)
      if (options.pairs[p][size_t(i)] > 0.0f)
        name += std::string(name == "mix" ? " " : " + ") + kInkNames[i] + " " +
                fraction_text(options.pairs[p][size_t(i)]);
    const MatchedPatch m = match_patch(predictor, linear, curve, options.pairs[p], name, number,
                                       options.secant_steps, quiet);
    matched.push_back(curve(m.albedo));
    fit.patches.push_back(m.patch);
    log_patch(m, glm::dvec3(std::numeric_limits<double>::quiet_NaN()));
  }
  interrupter.end();

  PrinterProfile corrected = profile;
  corrected.coverage = fit.coverage;
  if (!options.pairs.empty()) {
    // Jointly over the three channels, in the metric the table is judged by.
    double best_error = std::numeric_limits<double>::infinity();
    for (int r = 0; r <= 20; ++r)
      for (int g = 0; g <= 20; ++g)
        for (int b = 0; b <= 20; ++b) {
          corrected.coverage.sharing = glm::dvec3(r, g, b) / 20.0;
          const CmykwMixture trial(corrected, curve);
          double error = 0.0;
          for (size_t p = 0; p < matched.size(); ++p)
            error += ciede2000_linear_rgb(
                trial.predict_linear_rgb(fit.patches[singles + p].mixture), matched[p]);
          if (error < best_error) {
            best_error = error;
            fit.coverage.sharing = corrected.coverage.sharing;
          }
        }
    corrected.coverage = fit.coverage;
    if (log) {
      char line[160];
      std::snprintf(line, sizeof line, "  sharing of the other inks' coverage: %.2f %.2f %.2f\n",
                    fit.coverage.sharing.x, fit.coverage.sharing.y, fit.coverage.sharing.z);
      *log << line;
    }
  }
  const CmykwMixture model(corrected, curve);
  for (size_t n = 0; n < fit.patches.size(); ++n) {
    HalftonePatch& patch = fit.patches[n];
    patch.model = model.predict_linear_rgb(patch.mixture);
    patch.delta_e00 = n < singles ? ciede2000_linear_rgb(patch.voxels, patch.homogeneous)
                                  : ciede2000_linear_rgb(matched[n - singles], patch.model);
  }
  fit.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return fit;
}

std::vector<HalftonePatch> check_tonal_model(
    const PrinterProfile& profile, const ReflectanceCurve& curve, const PatchPredictor& predictor,
    const std::vector<glm::dvec3>& targets, const std::vector<std::string>& names,
    std::uint64_t first_patch, Interrupter& interrupter, std::ostream* log) {
  if (names.size() != targets.size())
    throw Error("check_tonal_model: one name per target expected");
  const CmykwMixture model(profile, curve);
  std::vector<HalftonePatch> patches;
  interrupter.start("tonal model check");
  PatchInterrupter quiet(interrupter);
  for (size_t k = 0; k < targets.size(); ++k) {
    quiet.set_percent(int(100 * k / targets.size()));
    if (interrupter.wasInterrupted(int(100 * k / targets.size())))
      throw CancelledError("tonal model check cancelled");
    HalftonePatch patch;
    patch.name = names[k];
    patch.mixture = profile.cmykw.lookup(targets[k]);
    const auto f = as_doubles(patch.mixture);
    const glm::dvec3 albedo = model.albedo(f);
    patch.model = curve(albedo);
    const PatchPrediction voxels =
        predictor.predict(patch.mixture, first_patch + k, &profile, quiet);
    const PatchPrediction homogeneous = predictor.predict_homogeneous(
        mixture_sigma_t(model, patch.mixture), albedo, first_patch + k, &profile, quiet);
    patch.voxels = voxels.linear_rgb;
    patch.voxels_se = voxels.stderr_of_mean;
    patch.homogeneous = homogeneous.linear_rgb;
    patch.delta_e00 = ciede2000_linear_rgb(patch.voxels, patch.homogeneous);
    if (log) {
      char line[200];
      std::snprintf(line, sizeof line,
                    "  %-28s voxels %.4f %.4f %.4f  model's material %.4f %.4f %.4f  dE00 %.2f\n",
                    patch.name.c_str(), patch.voxels.x, patch.voxels.y, patch.voxels.z,
                    patch.homogeneous.x, patch.homogeneous.y, patch.homogeneous.z, patch.delta_e00);
      *log << line << std::flush;
    }
    patches.push_back(patch);
  }
  interrupter.end();
  return patches;
}

std::vector<glm::dvec3> colorchecker_targets(std::vector<std::string>* names) {
  std::vector<glm::dvec3> targets;
  if (names) names->clear();
  for (const ColorCheckerPatch& p : colorchecker_patches()) {
    targets.push_back(srgb8_to_linear(p.srgb[0], p.srgb[1], p.srgb[2]));
    if (names) names->push_back(colorchecker_name(p));
  }
  return targets;
}

DeltaESummary summarize_delta_e(const std::vector<HalftonePatch>& patches) {
  DeltaESummary s;
  for (const HalftonePatch& p : patches) {
    s.mean += p.delta_e00 / double(patches.size());
    if (p.delta_e00 > s.max) {
      s.max = p.delta_e00;
      s.worst = p.name;
    }
  }
  return s;
}

}  // namespace unscatter
