#include "core/gamut/printer_gamut.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "core/color/color.h"
#include "core/common/error.h"

namespace unscatter {
namespace {

constexpr double kSectorDeg = 360.0 / PrinterGamut::kHueSectors;

struct Lch {
  double l, c, h;  // h in degrees [0, 360)
};

Lch to_lch(const glm::dvec3& lab) {
  double h = std::atan2(lab.z, lab.y) * 180.0 / std::numbers::pi;
  if (h < 0.0) h += 360.0;
  return {lab.x, std::hypot(lab.y, lab.z), h};
}

int sector_of(double hue_deg) {
  return std::clamp(int(hue_deg / kSectorDeg), 0, PrinterGamut::kHueSectors - 1);
}

}  // namespace

PrinterGamut::PrinterGamut(const std::vector<glm::dvec3>& patch_linear_rgb) {
  if (patch_linear_rgb.empty()) throw Error("printer gamut: no patch colours");
  chroma_.assign(size_t(kHueSectors) * kLightnessSteps, -1.0f);
  min_l_ = 100.0;
  max_l_ = 0.0;
  for (const glm::dvec3& rgb : patch_linear_rgb) {
    const Lch p = to_lch(linear_rgb_to_lab(glm::clamp(rgb, 0.0, 1.0)));
    min_l_ = std::min(min_l_, p.l);
    max_l_ = std::max(max_l_, p.l);
    const int step = std::clamp(int(std::lround(p.l)), 0, kLightnessSteps - 1);
    float& c = chroma_[size_t(sector_of(p.h)) * kLightnessSteps + size_t(step)];
    c = std::max(c, float(p.c));
  }
  // The neutral axis: greys (black and white mixed) reach every lightness between the darkest
  // and the lightest patch, at every hue.
  const int lo = int(std::ceil(min_l_)), hi = int(std::floor(max_l_));
  for (int s = 0; s < kHueSectors; ++s)
    for (int l = lo; l <= hi; ++l) {
      float& c = chroma_[size_t(s) * kLightnessSteps + size_t(l)];
      c = std::max(c, 0.0f);
    }
  // Segment maxima leave dips where no sample fell: raise each step to the straight line
  // between the nearest higher neighbours below and above it (the boundary is near convex).
  for (int s = 0; s < kHueSectors; ++s) {
    float* row = &chroma_[size_t(s) * kLightnessSteps];
    std::vector<float> raised(row, row + kLightnessSteps);
    for (int l = 0; l < kLightnessSteps; ++l) {
      if (row[l] < 0.0f) continue;
      float best = row[l];
      for (int a = 0; a < l; ++a) {
        if (row[a] <= row[l]) continue;
        for (int b = l + 1; b < kLightnessSteps; ++b) {
          if (row[b] <= row[l]) continue;
          const float t = float(l - a) / float(b - a);
          best = std::max(best, (1.0f - t) * row[a] + t * row[b]);
        }
      }
      raised[size_t(l)] = best;
    }
    std::copy(raised.begin(), raised.end(), row);
  }
}

PrinterGamut PrinterGamut::from_profile(const PrinterProfile& profile,
                                        const ReflectanceCurve& curve, int levels) {
  const CmykwMixture mixture(profile, curve);
  std::vector<glm::dvec3> colours;
  for (const Cmykw& m : cmykw_mixture_grid(levels))
    colours.push_back(mixture.predict_linear_rgb(m));
  return PrinterGamut(colours);
}

PrinterGamut::PrinterGamut(const GamutBoundary& boundary) {
  if (boundary.hue_sectors != kHueSectors || boundary.lightness_steps != kLightnessSteps ||
      boundary.max_chroma.size() != size_t(kHueSectors) * kLightnessSteps)
    throw Error("printer gamut: a stored gamut of " + std::to_string(boundary.hue_sectors) +
                " hue sectors x " + std::to_string(boundary.lightness_steps) +
                " lightness steps, this build uses " + std::to_string(kHueSectors) + " x " +
                std::to_string(kLightnessSteps));
  if (!(boundary.min_lightness <= boundary.max_lightness))
    throw Error("printer gamut: a stored gamut whose lightness range is empty");
  chroma_ = boundary.max_chroma;
  min_l_ = boundary.min_lightness;
  max_l_ = boundary.max_lightness;
}

GamutBoundary PrinterGamut::boundary() const {
  return {kHueSectors, kLightnessSteps, chroma_, min_l_, max_l_};
}

bool PrinterGamut::contains_lab(const glm::dvec3& lab) const {
  if (empty()) return true;
  const Lch p = to_lch(lab);
  const int step = int(std::lround(p.l));
  if (p.l < min_l_ - 0.5 || p.l > max_l_ + 0.5 || step < 0 || step >= kLightnessSteps) return false;
  return double(max_chroma(sector_of(p.h), step)) >= p.c;
}

glm::dvec3 PrinterGamut::map_lab(const glm::dvec3& lab) const {
  if (empty() || contains_lab(lab)) return lab;
  const Lch p = to_lch(lab);
  const int sector = sector_of(p.h);
  double best_l = std::clamp(p.l, min_l_, max_l_), best_c = 0.0;
  double best = (p.l - best_l) * (p.l - best_l) + p.c * p.c;
  auto consider = [&](double l, double limit) {
    if (limit < 0.0) return;
    const double c = std::min(p.c, limit);
    const double d = (p.l - l) * (p.l - l) + (p.c - c) * (p.c - c);
    if (d < best) {
      best = d;
      best_l = l;
      best_c = c;
    }
  };
  const int own = int(std::lround(p.l));
  if (own >= 0 && own < kLightnessSteps && p.l >= min_l_ && p.l <= max_l_)
    consider(p.l, max_chroma(sector, own));
  for (int l = 0; l < kLightnessSteps; ++l)
    if (l >= min_l_ - 0.5 && l <= max_l_ + 0.5)
      consider(std::clamp(double(l), min_l_, max_l_), max_chroma(sector, l));
  const double h = p.h * std::numbers::pi / 180.0;
  return {best_l, best_c * std::cos(h), best_c * std::sin(h)};
}

glm::dvec3 PrinterGamut::map_linear_rgb(const glm::dvec3& linear_rgb) const {
  const glm::dvec3 rgb = glm::clamp(linear_rgb, 0.0, 1.0);
  return glm::clamp(lab_to_linear_rgb(map_lab(linear_rgb_to_lab(rgb))), 0.0, 1.0);
}

}  // namespace unscatter
