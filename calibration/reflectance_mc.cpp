#include "calibration/reflectance_mc.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "core/common/error.h"
#include "core/predict/fresnel.h"
#include "core/predict/slab.h"
#include "formats/comment_lines.h"
#include "formats/reflectance_curve_io.h"

namespace unscatter {

namespace fs = std::filesystem;

std::vector<double> monte_carlo_curve_albedos() {
  // u = sqrt(1 - a). The display colours' linear values (0.001 .. 0.87) need u from about 0.02
  // (the white) to 1; the steps grow with u as R flattens.
  static const double u[] = {0.0,  0.005, 0.01, 0.015, 0.02, 0.025, 0.03, 0.04, 0.05,
                             0.06, 0.08,  0.1,  0.125, 0.15, 0.2,   0.25, 0.3,  0.35,
                             0.4,  0.5,   0.6,  0.7,   0.8,  0.9,   1.0};
  std::vector<double> albedo;
  for (auto it = std::rbegin(u); it != std::rend(u); ++it) albedo.push_back(1.0 - *it * *it);
  return albedo;
}

MonteCarloCurve monte_carlo_reflectance_curve(const MonteCarloCurveOptions& options,
                                              Interrupter& interrupter) {
  const auto started = std::chrono::steady_clock::now();
  const std::vector<double> albedo = monte_carlo_curve_albedos();
  // Interior nodes are the channels of one slab: one pass over all of them.
  std::vector<double> traced(albedo.begin() + 1, albedo.end() - 1);
  SlabSpec spec = homogeneous_slab(traced, {1.0}, 1e5, {options.g});
  spec.index_of_refraction = options.index_of_refraction;
  spec.light = SlabLight::All;
  SlabOptions slab;
  slab.spp = options.spp;
  slab.seed = options.seed;
  slab.threads = options.threads;
  const SlabResult result = predict_slab(spec, slab, interrupter);

  MonteCarloCurve curve;
  curve.albedo = albedo;
  curve.reflectance.push_back(0.0);
  curve.reflectance_stderr.push_back(0.0);
  for (size_t i = 0; i < traced.size(); ++i) {
    curve.reflectance.push_back(result.reflectance[i]);
    curve.reflectance_stderr.push_back(result.reflectance_stderr[i]);
  }
  curve.reflectance.push_back(fresnel_transmittance(1.0, options.index_of_refraction));
  curve.reflectance_stderr.push_back(0.0);
  curve.spp = options.spp;
  curve.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return curve;
}

void write_monte_carlo_curve(const MonteCarloCurve& curve, const fs::path& path,
                             const std::string& comment) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw OutputError(path.string() + ": cannot create the reflectance curve file");
  write_comment_lines(out, comment);
  out << "albedo\treflectance\tstderr\n";
  char row[96];
  for (size_t i = 0; i < curve.albedo.size(); ++i) {
    // 17 significant digits: the file gives back the doubles the calibration used.
    std::snprintf(row, sizeof row, "%.17g\t%.17g\t%.3g\n", curve.albedo[i], curve.reflectance[i],
                  curve.reflectance_stderr[i]);
    out << row;
  }
  out.flush();
  if (!out) throw OutputError(path.string() + ": write failed");
}

MonteCarloCurve read_monte_carlo_curve(const fs::path& path) {
  ReflectanceCurveRows rows = read_reflectance_curve_tsv(path);
  MonteCarloCurve curve;
  curve.albedo = std::move(rows.albedo);
  curve.reflectance = std::move(rows.reflectance);
  curve.reflectance_stderr = std::move(rows.reflectance_stderr);
  return curve;
}

}  // namespace unscatter
