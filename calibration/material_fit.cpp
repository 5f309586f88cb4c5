#include "calibration/material_fit.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <memory>
#include <optional>
#include <ostream>
#include <set>

#include <glm/common.hpp>
#include <glm/exponential.hpp>
#include <glm/mat3x3.hpp>
#include <nlohmann/json.hpp>

#include "core/color/color.h"
#include "core/common/error.h"
#include "core/predict/rng.h"
#include "formats/comment_lines.h"
#include "formats/text_fields.h"

namespace unscatter {
namespace {

// The materials the fit changes, in the order it visits them: the bases first, since every
// layer patch sees one of them.
constexpr MaterialRole kFitted[] = {MaterialRole::White, MaterialRole::Black, MaterialRole::Cyan,
                                    MaterialRole::Magenta, MaterialRole::Yellow};
static_assert(std::size(kFitted) == size_t(kFittedMaterials));

std::string folded(const std::string& name) {
  std::string out;
  for (char c : lower(name))
    if (c != ' ' && c != '\t') out += c;
  return out;
}

// The local metric of dE00 at a colour in linear RGB: dE00(y, y + d)^2 ~ d^T M d for small d,
// by central differences of dE00^2 (dE00 is a norm near zero, its square smooth).
glm::dmat3 delta_e_metric(const glm::dvec3& y) {
  const glm::dvec3 lab = linear_rgb_to_lab(y);
  glm::dvec3 h;
  for (int c = 0; c < 3; ++c) h[c] = 1e-3 * std::max(y[c], 1e-3);
  auto e2 = [&](const glm::dvec3& d) {
    const double e = ciede2000(lab, linear_rgb_to_lab(y + d));
    return e * e;
  };
  glm::dmat3 m(0.0);
  for (int i = 0; i < 3; ++i) {
    glm::dvec3 di(0.0);
    di[i] = h[i];
    m[i][i] = 0.5 * (e2(di) + e2(-di)) / (h[i] * h[i]);
  }
  for (int i = 0; i < 3; ++i)
    for (int j = i + 1; j < 3; ++j) {
      glm::dvec3 dij(0.0);
      dij[i] = h[i];
      dij[j] = h[j];
      glm::dvec3 dimj = dij;
      dimj[j] = -h[j];
      // (e2(+,+) - e2(+,-)) / 4 h_i h_j, averaged with the mirrored pair.
      m[i][j] = m[j][i] = (e2(dij) + e2(-dij) - e2(dimj) - e2(-dimj)) / (8.0 * h[i] * h[j]);
    }
  return m;
}

using Matrix6 = std::array<std::array<double, 6>, 6>;

// Solves a x = b by Gaussian elimination with partial pivoting (a is symmetric positive
// definite here: the prior makes it so).
std::array<double, 6> solve6(Matrix6 a, std::array<double, 6> b) {
  for (size_t k = 0; k < 6; ++k) {
    size_t pivot = k;
    for (size_t i = k + 1; i < 6; ++i)
      if (std::abs(a[i][k]) > std::abs(a[pivot][k])) pivot = i;
    std::swap(a[k], a[pivot]);
    std::swap(b[k], b[pivot]);
    for (size_t i = k + 1; i < 6; ++i) {
      const double f = a[i][k] / a[k][k];
      for (size_t j = k; j < 6; ++j) a[i][j] -= f * a[k][j];
      b[i] -= f * b[k];
    }
  }
  std::array<double, 6> x{};
  for (size_t k = 6; k-- > 0;) {
    double sum = b[k];
    for (size_t j = k + 1; j < 6; ++j) sum -= a[k][j] * x[j];
    x[k] = sum / a[k][k];
  }
  return x;
}

// The inverse of a, or nothing when a is (numerically) singular: what the data cannot see.
std::optional<Matrix6> inverse6(const Matrix6& a) {
  double scale = 0.0;
  for (size_t i = 0; i < 6; ++i) scale = std::max(scale, std::abs(a[i][i]));
  if (!(scale > 0.0)) return std::nullopt;
  Matrix6 inverse{};
  for (size_t col = 0; col < 6; ++col) {
    std::array<double, 6> e{};
    e[col] = 1.0;
    const std::array<double, 6> x = solve6(a, e);
    for (size_t row = 0; row < 6; ++row) {
      if (!std::isfinite(x[row])) return std::nullopt;
      inverse[row][col] = x[row];
    }
  }
  // A column far beyond 1 / scale is a direction the data does not constrain.
  for (size_t i = 0; i < 6; ++i)
    if (!(inverse[i][i] > 0.0) || inverse[i][i] * scale > 1e12) return std::nullopt;
  return inverse;
}

// The materials a patch's voxels hold (clear aside), and whether it is a pure-material patch.
struct PatchMaterials {
  std::set<MaterialRole> roles;
  bool pure = false;
};

PatchMaterials materials_of(const CalibrationPatch& p) {
  PatchMaterials m;
  if (p.layer) {
    m.pure = true;
    for (MaterialRole role : {p.layer_material, p.base})
      if (role != MaterialRole::Clear) m.roles.insert(role);
    return m;
  }
  int present = 0;
  for (int i = 0; i < kMixingMaterials; ++i)
    if (p.mixture[size_t(i)] > 0.0f) {
      m.roles.insert(MaterialRole(i));
      ++present;
    }
  m.pure = present == 1;
  return m;
}

MaterialGrid print_patch(const PatchPredictor& predictor, const CalibrationPatch& p,
                         Interrupter& interrupter) {
  return p.layer ? predictor.print_layer(p.layer_material, p.layer_mm, p.base, interrupter)
                 : predictor.print_mixture(p.mixture, interrupter);
}

// ln sigma_a and ln sigma_s of one material, per channel.
struct LogCoefficients {
  glm::dvec3 sigma_a{0.0}, sigma_s{0.0};
};

LogCoefficients log_coefficients(const Material& m) {
  // An albedo of exactly 1 or 0 has no logarithm; 1e-7 of sigma_t is below anything a chart shows.
  const glm::dvec3 floor = 1e-7 * m.sigma_t;
  return {glm::log(glm::max(m.sigma_a(), floor)), glm::log(glm::max(m.sigma_s(), floor))};
}

void set_coefficients(Material& m, const LogCoefficients& c) {
  const glm::dvec3 a = glm::exp(c.sigma_a), s = glm::exp(c.sigma_s);
  m.sigma_t = a + s;
  m.albedo = s / (a + s);
}

}  // namespace

nlohmann::json material_fit_state_json(const MaterialFitState& state) {
  auto vec = [](const glm::dvec3& v) { return nlohmann::json::array({v.x, v.y, v.z}); };
  nlohmann::json materials = nlohmann::json::array();
  for (int i = 0; i < kMixingMaterials; ++i)
    materials.push_back({{"log_sigma_a", vec(state.log_sigma_a[size_t(i)])},
                         {"log_sigma_s", vec(state.log_sigma_s[size_t(i)])},
                         {"sd_sigma_t", vec(state.uncertainty[size_t(i)].sigma_t)},
                         {"sd_albedo", vec(state.uncertainty[size_t(i)].albedo)}});
  nlohmann::json current = nlohmann::json::array();
  for (const glm::dvec3& c : state.current) current.push_back(vec(c));
  return {{"sweeps_done", state.sweeps_done},
          {"steps_done", state.steps_done},
          {"materials", materials},
          {"current", current},
          {"mean_de00", state.mean_de00}};
}

MaterialFitState material_fit_state_from_json(const nlohmann::json& j, const std::string& source) {
  auto vec = [&](const nlohmann::json& a, const std::string& key) {
    if (!a.is_array() || a.size() != 3 || !a[0].is_number() || !a[1].is_number() ||
        !a[2].is_number())
      throw InputError(source + ": " + key + ": expected 3 numbers");
    return glm::dvec3(a[0].get<double>(), a[1].get<double>(), a[2].get<double>());
  };
  try {
    MaterialFitState state;
    state.sweeps_done = j.at("sweeps_done").get<int>();
    state.steps_done = j.at("steps_done").get<int>();
    const nlohmann::json& materials = j.at("materials");
    if (!materials.is_array() || materials.size() != size_t(kMixingMaterials))
      throw InputError(source + ": materials: expected " + std::to_string(kMixingMaterials));
    for (size_t i = 0; i < size_t(kMixingMaterials); ++i) {
      const nlohmann::json& m = materials[i];
      const std::string at = "materials[" + std::to_string(i) + "].";
      state.log_sigma_a[i] = vec(m.at("log_sigma_a"), at + "log_sigma_a");
      state.log_sigma_s[i] = vec(m.at("log_sigma_s"), at + "log_sigma_s");
      state.uncertainty[i].sigma_t = vec(m.at("sd_sigma_t"), at + "sd_sigma_t");
      state.uncertainty[i].albedo = vec(m.at("sd_albedo"), at + "sd_albedo");
    }
    for (const nlohmann::json& c : j.at("current")) state.current.push_back(vec(c, "current"));
    state.mean_de00 = j.at("mean_de00").get<std::vector<double>>();
    return state;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(source + ": not a material fit's state (" + e.what() + ")");
  }
}

std::vector<ChartMeasurement> match_chart_measurements(const std::vector<CalibrationPatch>& chart,
                                                       const std::vector<MeasuredPatch>& measured,
                                                       const std::string& file,
                                                       const std::string& chart_source) {
  std::vector<ChartMeasurement> matched;
  std::vector<bool> seen(chart.size(), false);
  for (const MeasuredPatch& m : measured) {
    const auto it = std::find_if(chart.begin(), chart.end(),
                                 [&](const CalibrationPatch& p) { return p.id == m.id; });
    const std::string where = file + ":" + std::to_string(m.line) + ": ";
    if (it == chart.end())
      throw InputError(where + "patch " + std::to_string(m.id) + " is not on the chart (" +
                       chart_source + " has patches 1.." + std::to_string(chart.size()) +
                       "): this measures another chart");
    if (!m.name.empty() && folded(m.name) != folded(it->name))
      throw InputError(where + "patch " + std::to_string(m.id) + " is '" + m.name + "' here but '" +
                       it->name + "' on the chart (" + chart_source +
                       "): this measures another chart, or its rows are out of order");
    seen[size_t(it - chart.begin())] = true;
    matched.push_back({*it, m.linear_rgb});
  }
  std::string missing;
  int count = 0;
  for (size_t i = 0; i < chart.size(); ++i)
    if (!seen[i] && ++count <= 5)
      missing +=
          (missing.empty() ? "" : ", ") + std::to_string(chart[i].id) + " (" + chart[i].name + ")";
  if (count > 0)
    throw InputError(file + ": " + std::to_string(count) + " of the chart's " +
                     std::to_string(chart.size()) + " patches are not measured: " + missing +
                     (count > 5 ? ", ..." : "") + " (chart: " + chart_source + ")");
  std::sort(
      matched.begin(), matched.end(),
      [](const ChartMeasurement& a, const ChartMeasurement& b) { return a.patch.id < b.patch.id; });
  return matched;
}

PatchPredictionOptions chart_patch_block(const CalibrationChartOptions& chart, std::uint64_t spp,
                                         std::uint64_t seed) {
  PatchPredictionOptions block;
  block.width_mm = chart.patch_mm;
  block.thickness_mm = chart.height_mm;
  block.sensor_mm = std::min(3.0, 0.5 * chart.patch_mm);
  block.spp = spp;
  block.seed = seed;
  return block;
}

MaterialFit fit_materials(const PrinterProfile& profile,
                          const std::vector<ChartMeasurement>& measured,
                          const MaterialFitOptions& options, Interrupter& interrupter,
                          std::ostream* log) {
  const auto start = std::chrono::steady_clock::now();
  PatchInterrupter quiet(interrupter);
  interrupter.start("print chart patches");
  const PatchPredictor predictor(profile, options.block, quiet);
  std::vector<MaterialGrid> voxels;
  std::vector<PatchMaterials> roles;
  for (size_t p = 0; p < measured.size(); ++p) {
    quiet.set_percent(int(100 * p / measured.size()));
    if (interrupter.wasInterrupted(int(100 * p / measured.size())))
      throw CancelledError("material fit cancelled");
    voxels.push_back(print_patch(predictor, measured[p].patch, quiet));
    roles.push_back(materials_of(measured[p].patch));
  }
  interrupter.end();

  PrinterProfile trial = profile;
  std::array<LogCoefficients, kMixingMaterials> theta{};
  for (MaterialRole role : kFitted) theta[size_t(role)] = log_coefficients(profile.material(role));
  auto material_of = [&](MaterialRole role) -> Material& {
    return trial.materials[size_t(trial.material_index(role))];
  };
  auto apply = [&](MaterialRole role, const LogCoefficients& c) {
    set_coefficients(material_of(role), c);
  };
  auto walk = [&](size_t p) {
    return predictor.walk(voxels[p], std::uint64_t(measured[p].patch.id), &trial, quiet).linear_rgb;
  };

  MaterialFit fit;
  fit.block = options.block;
  for (size_t p = 0; p < measured.size(); ++p) {
    MaterialFitPatch r;
    r.id = measured[p].patch.id;
    r.name = measured[p].patch.name;
    r.fitted = roles[p].pure;
    r.measured = measured[p].linear_rgb;
    fit.patches.push_back(r);
  }
  std::vector<size_t> fitted_patches;
  for (size_t p = 0; p < measured.size(); ++p)
    if (roles[p].pure) fitted_patches.push_back(p);
  auto mean_de00 = [&](const std::vector<glm::dvec3>& predicted) {
    double sum = 0.0;
    for (size_t p : fitted_patches)
      sum += ciede2000_linear_rgb(predicted[p], measured[p].linear_rgb);
    return fitted_patches.empty() ? 0.0 : sum / double(fitted_patches.size());
  };

  // Each pure patch belongs to the material it shows: a layer to its layer (clear's to the base
  // under it), so a base is not pulled by the errors of the inks still to be fitted over it.
  auto owner = [](const CalibrationPatch& p) {
    if (p.layer) return p.layer_material == MaterialRole::Clear ? p.base : p.layer_material;
    for (int i = 0; i < kMixingMaterials; ++i)
      if (p.mixture[size_t(i)] > 0.0f) return MaterialRole(i);
    return MaterialRole::White;
  };
  // Residuals in dE00, weighted by the measurement's error; the prior keeps what the chart
  // cannot see (an ink's scattering in the channel it absorbs) near the base's value
  // instead of letting noise carry it off.
  const double noise = options.measurement_de00;
  const double prior = 1.0 / (options.prior_log_sd * options.prior_log_sd);
  const std::array<LogCoefficients, kMixingMaterials> theta0 = theta;
  std::vector<glm::dvec3> current(measured.size(), glm::dvec3(0.0));
  int first_sweep = 0, first_step = 0;
  if (options.resume) {
    const MaterialFitState& r = *options.resume;
    if (r.current.size() != measured.size() || r.sweeps_done < 0 ||
        r.sweeps_done >= options.sweeps || r.steps_done < 0 || r.steps_done > kFittedMaterials ||
        r.mean_de00.size() != size_t(r.sweeps_done))
      throw InputError("material fit: the state to resume is not one of this fit's (" +
                       std::to_string(r.current.size()) + " patches, sweep " +
                       std::to_string(r.sweeps_done) + ", step " + std::to_string(r.steps_done) +
                       "): start the fit over");
    first_sweep = r.sweeps_done;
    first_step = r.steps_done;
    current = r.current;
    fit.uncertainty = r.uncertainty;
    fit.mean_de00 = r.mean_de00;
    // Only materials stepped before: the others still hold the base's own values, which a trip
    // through the logarithm would change in the last bit.
    for (int i = 0; i < kFittedMaterials; ++i)
      if (first_sweep > 0 || i < first_step) {
        const MaterialRole role = kFitted[i];
        theta[size_t(role)] = {r.log_sigma_a[size_t(role)], r.log_sigma_s[size_t(role)]};
        apply(role, theta[size_t(role)]);
      }
  }
  auto state_after = [&](int sweeps_done, int steps_done) {
    MaterialFitState state;
    state.sweeps_done = sweeps_done;
    state.steps_done = steps_done;
    for (MaterialRole role : kFitted) {
      state.log_sigma_a[size_t(role)] = theta[size_t(role)].sigma_a;
      state.log_sigma_s[size_t(role)] = theta[size_t(role)].sigma_s;
    }
    state.current = current;
    state.uncertainty = fit.uncertainty;
    state.mean_de00 = fit.mean_de00;
    return state;
  };
  for (int sweep = first_sweep; sweep < options.sweeps; ++sweep) {
    char stage[48];
    std::snprintf(stage, sizeof stage, "fit materials, sweep %d/%d", sweep + 1, options.sweeps);
    interrupter.start(stage);
    for (int step = sweep == first_sweep ? first_step : 0; step < kFittedMaterials; ++step) {
      const MaterialRole role = kFitted[step];
      quiet.set_percent(100 * step / kFittedMaterials);
      if (interrupter.wasInterrupted(100 * step / kFittedMaterials))
        throw CancelledError("material fit cancelled");
      std::vector<size_t> patches;
      for (size_t p : fitted_patches)
        if (owner(measured[p].patch) == role) patches.push_back(p);
      if (patches.empty())
        throw InputError(std::string("material fit: no measured patch of ") + role_name(role) +
                         " alone or as a layer");
      // f(theta), then f with ln sigma_a and ln sigma_s of this material one step up (every
      // channel at once: channels do not interact).
      std::vector<glm::dvec3> f0, fa, fs;
      for (size_t p : patches) f0.push_back(current[p] = walk(p));
      LogCoefficients c = theta[size_t(role)];
      apply(role, {c.sigma_a + options.log_step, c.sigma_s});
      for (size_t p : patches) fa.push_back(walk(p));
      apply(role, {c.sigma_a, c.sigma_s + options.log_step});
      for (size_t p : patches) fs.push_back(walk(p));
      // Gauss-Newton on the patches' dE00: each residual measured in the local metric of
      // dE00 at the measured colour, so a saturated colour's dark channel (where dE00 forgives
      // much) weighs as little as the measurement deserves. Unknowns: ln sigma_a, ln sigma_s
      // per channel (6); a patch's channel c depends on channel c's pair only.
      std::array<std::array<double, 6>, 6> a{};
      std::array<double, 6> b{};
      for (size_t i = 0; i < patches.size(); ++i) {
        const size_t p = patches[i];
        const glm::dmat3 metric = delta_e_metric(measured[p].linear_rgb) / (noise * noise);
        const glm::dvec3 r = f0[i] - measured[p].linear_rgb;
        const glm::dvec3 da = (fa[i] - f0[i]) / options.log_step;
        const glm::dvec3 ds = (fs[i] - f0[i]) / options.log_step;
        for (int c1 = 0; c1 < 3; ++c1)
          for (int c2 = 0; c2 < 3; ++c2) {
            const double m = metric[c1][c2];
            const double j1[2] = {da[c1], ds[c1]}, j2[2] = {da[c2], ds[c2]};
            for (int u = 0; u < 2; ++u) {
              b[size_t(2 * c1 + u)] += j1[u] * m * r[c2];
              for (int v = 0; v < 2; ++v)
                a[size_t(2 * c1 + u)][size_t(2 * c2 + v)] += j1[u] * m * j2[v];
            }
          }
      }
      const LogCoefficients& c0 = theta0[size_t(role)];
      MaterialUncertainty& uncertainty = fit.uncertainty[size_t(role)];
      // The judged quantities' standard deviations from the data alone: ln sigma_t and ln of
      // the smaller of albedo and 1 - albedo, linear in the pair (wa = sigma_a / sigma_t):
      // d ln sigma_t = wa da + (1 - wa) ds; d ln(1 - albedo) = (1 - wa)(da - ds);
      // d ln albedo = wa (ds - da).
      if (const auto covariance = inverse6(a)) {
        for (int ch = 0; ch < 3; ++ch) {
          const double wa = 1.0 / (1.0 + std::exp(c.sigma_s[ch] - c.sigma_a[ch]));
          const double t[2] = {wa, 1.0 - wa};
          const double q[2] = {wa <= 0.5 ? 1.0 - wa : -wa, wa <= 0.5 ? wa - 1.0 : wa};
          auto sd = [&](const double v[2]) {
            double var = 0.0;
            for (int u = 0; u < 2; ++u)
              for (int w = 0; w < 2; ++w)
                var += v[u] * v[w] * (*covariance)[size_t(2 * ch + u)][size_t(2 * ch + w)];
            return std::min(99.0, std::sqrt(std::max(0.0, var)));
          };
          uncertainty.sigma_t[ch] = sd(t);
          uncertainty.albedo[ch] = sd(q);
        }
      } else {
        uncertainty = MaterialUncertainty{};
      }
      for (int ch = 0; ch < 3; ++ch) {
        a[size_t(2 * ch)][size_t(2 * ch)] += prior;
        a[size_t(2 * ch + 1)][size_t(2 * ch + 1)] += prior;
        b[size_t(2 * ch)] += prior * (c.sigma_a[ch] - c0.sigma_a[ch]);
        b[size_t(2 * ch + 1)] += prior * (c.sigma_s[ch] - c0.sigma_s[ch]);
      }
      std::array<double, 6> delta = solve6(a, b);
      double largest = 0.0;
      for (double d : delta) largest = std::max(largest, std::abs(d));
      // Backtracking: the step is taken only where the walked patches (same random numbers)
      // show a lower cost than before it, halved up to twice; else the material stays.
      auto cost = [&](const std::vector<glm::dvec3>& f, const LogCoefficients& x) {
        double sum = 0.0;
        for (size_t i = 0; i < patches.size(); ++i) {
          const double e = ciede2000_linear_rgb(f[i], measured[patches[i]].linear_rgb) / noise;
          sum += e * e;
        }
        for (int ch = 0; ch < 3; ++ch)
          sum += prior * (std::pow(x.sigma_a[ch] - c0.sigma_a[ch], 2.0) +
                          std::pow(x.sigma_s[ch] - c0.sigma_s[ch], 2.0));
        return sum;
      };
      const double start_cost = cost(f0, c);
      double scale = largest > options.max_log_change ? options.max_log_change / largest : 1.0;
      LogCoefficients accepted = c;
      for (int attempt = 0; attempt < 3; ++attempt, scale *= 0.5) {
        LogCoefficients x = c;
        for (int ch = 0; ch < 3; ++ch) {
          x.sigma_a[ch] -= scale * delta[size_t(2 * ch)];
          x.sigma_s[ch] -= scale * delta[size_t(2 * ch + 1)];
        }
        apply(role, x);
        std::vector<glm::dvec3> f1;
        for (size_t p : patches) f1.push_back(walk(p));
        if (cost(f1, x) < start_cost) {
          accepted = x;
          for (size_t i = 0; i < patches.size(); ++i) current[patches[i]] = f1[i];
          break;
        }
      }
      theta[size_t(role)] = accepted;
      apply(role, accepted);
      if (options.on_step) options.on_step(state_after(sweep, step + 1));
    }
    interrupter.end();
    if (log) {
      char line[160];
      std::snprintf(line, sizeof line,
                    "  sweep %d: mean dE00 of the fitted patches, as walked in it, %.3f\n",
                    sweep + 1, mean_de00(current));
      *log << line;
    }
    fit.mean_de00.push_back(mean_de00(current));
  }

  interrupter.start("predict chart patches");
  PrinterProfile before = profile;
  for (size_t p = 0; p < measured.size(); ++p) {
    quiet.set_percent(int(100 * p / measured.size()));
    if (interrupter.wasInterrupted(int(100 * p / measured.size())))
      throw CancelledError("material fit cancelled");
    MaterialFitPatch& r = fit.patches[p];
    r.before = predictor.walk(voxels[p], std::uint64_t(r.id), &before, quiet).linear_rgb;
    r.after = walk(p);
    r.de00_before = ciede2000_linear_rgb(r.before, r.measured);
    r.de00_after = ciede2000_linear_rgb(r.after, r.measured);
  }
  interrupter.end();
  fit.materials = trial.materials;
  fit.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return fit;
}

MaterialFitSummary summarize_material_fit(const MaterialFit& fit) {
  MaterialFitSummary s;
  const double n = double(std::max<size_t>(fit.patches.size(), 1));
  for (const MaterialFitPatch& p : fit.patches) {
    s.mean_before += p.de00_before / n;
    s.mean_after += p.de00_after / n;
    s.max_after = std::max(s.max_after, p.de00_after);
  }
  return s;
}

std::vector<glm::dvec3> predict_chart_patches(const PrinterProfile& profile,
                                              const std::vector<CalibrationPatch>& chart,
                                              const PatchPredictionOptions& block,
                                              const PrinterProfile* optics,
                                              Interrupter& interrupter) {
  PatchInterrupter quiet(interrupter);
  interrupter.start("predict chart patches");
  const PatchPredictor predictor(profile, block, quiet);
  std::vector<glm::dvec3> rgb;
  for (size_t p = 0; p < chart.size(); ++p) {
    quiet.set_percent(int(100 * p / chart.size()));
    if (interrupter.wasInterrupted(int(100 * p / chart.size())))
      throw CancelledError("chart prediction cancelled");
    const MaterialGrid voxels = print_patch(predictor, chart[p], quiet);
    rgb.push_back(predictor.walk(voxels, std::uint64_t(chart[p].id), optics, quiet).linear_rgb);
  }
  interrupter.end();
  return rgb;
}

PrinterProfile synthetic_printer(const PrinterProfile& profile, double min_change,
                                 double max_change, std::uint64_t seed) {
  PrinterProfile printer = profile;
  printer.id = profile.id + "-synthetic";
  auto draw = [&](std::uint64_t key) {
    PathRng rng(seed, key, 0, 0x5e7);
    const double size = min_change + (max_change - min_change) * rng.uniform();
    return rng.uniform() < 0.5 ? -size : size;
  };
  for (MaterialRole role : kFitted) {
    Material& m = printer.materials[size_t(printer.material_index(role))];
    for (int c = 0; c < 3; ++c) {
      const std::uint64_t key = std::uint64_t(role) * 8 + std::uint64_t(c);
      m.sigma_t[c] *= 1.0 + draw(2 * key);
      const double change = 1.0 + draw(2 * key + 1);
      if (m.albedo[c] >= 0.5)
        m.albedo[c] = 1.0 - (1.0 - m.albedo[c]) * change;
      else
        m.albedo[c] *= change;
    }
  }
  return printer;
}

std::vector<MeasuredPatch> measure_with_noise(const std::vector<CalibrationPatch>& chart,
                                              const std::vector<glm::dvec3>& linear_rgb,
                                              double de00, std::uint64_t seed) {
  std::vector<MeasuredPatch> out;
  for (size_t p = 0; p < chart.size(); ++p) {
    MeasuredPatch m;
    m.id = chart[p].id;
    m.name = chart[p].name;
    const glm::dvec3 lab = linear_rgb_to_lab_d50(linear_rgb[p]);
    // A uniform direction in Lab, then the distance along it that is `de00` away (bisection:
    // dE00 grows along a ray for the small distances a device's error has).
    PathRng rng(seed, std::uint64_t(m.id), 0, 0x0de);
    const double z = 2.0 * rng.uniform() - 1.0, phi = 2.0 * M_PI * rng.uniform();
    const double rho = std::sqrt(std::max(0.0, 1.0 - z * z));
    const glm::dvec3 direction(z, rho * std::cos(phi), rho * std::sin(phi));
    double lo = 0.0, hi = 4.0 * de00 + 1.0;
    for (int i = 0; i < 60; ++i) {
      const double mid = 0.5 * (lo + hi);
      (ciede2000(lab, lab + mid * direction) < de00 ? lo : hi) = mid;
    }
    m.lab_d50 = lab + 0.5 * (lo + hi) * direction;
    m.linear_rgb = lab_d50_to_linear_rgb(m.lab_d50);
    out.push_back(m);
  }
  return out;
}

MaterialParameterError material_parameter_error(const Material& fitted, const Material& truth,
                                                int channel) {
  MaterialParameterError e;
  e.sigma_t = std::abs(fitted.sigma_t[channel] / truth.sigma_t[channel] - 1.0);
  const double t = truth.albedo[channel], f = fitted.albedo[channel];
  e.albedo = t >= 0.5 ? std::abs((1.0 - f) / (1.0 - t) - 1.0) : std::abs(f / t - 1.0);
  return e;
}

void write_material_fit_tsv(const MaterialFit& fit, const std::filesystem::path& path,
                            const std::string& comment) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw OutputError(path.string() + ": cannot write the material fit's patches");
  write_comment_lines(out, comment);
  out << "# linear RGB of each chart patch: measured, predicted with the base's materials "
         "(before) and with the fitted ones (after); fitted: a pure-material patch the fit "
         "used\n"
      << "id\tname\tfitted\tmeasured_r\tmeasured_g\tmeasured_b\tbefore_r\tbefore_g\tbefore_b\t"
         "after_r\tafter_g\tafter_b\tde00_before\tde00_after\n";
  char text[320];
  for (const MaterialFitPatch& p : fit.patches) {
    std::snprintf(text, sizeof text,
                  "%d\t%s\t%d\t%.6f\t%.6f\t%.6f\t%.6f\t%.6f\t%.6f\t%.6f\t%.6f\t%.6f\t%.3f\t%.3f\n",
                  p.id, p.name.c_str(), p.fitted ? 1 : 0, p.measured.x, p.measured.y, p.measured.z,
                  p.before.x, p.before.y, p.before.z, p.after.x, p.after.y, p.after.z,
                  p.de00_before, p.de00_after);
    out << text;
  }
  out.flush();
  if (!out) throw OutputError(path.string() + ": write failed");
}

}  // namespace unscatter
