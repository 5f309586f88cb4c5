#include "core/profile/printer_profile.h"

#include <algorithm>
#include <string>

#include "core/common/error.h"

namespace unscatter {

glm::dvec3 HalftoneCoverage::effective_fraction(int ink, double fraction, glm::dvec3* slope) const {
  const double f = fraction < 0.0 ? 0.0 : (fraction > 1.0 ? 1.0 : fraction);
  if (empty()) {
    if (slope) *slope = glm::dvec3(1.0);
    return glm::dvec3(f);
  }
  const std::vector<glm::dvec3>& e = effective[size_t(ink)];
  // The segment [f0, f1] holding f, with (0, 0) and (1, 1) as the outer knots.
  size_t k = 0;
  while (k < knots.size() && knots[k] <= f) ++k;
  const double f0 = k == 0 ? 0.0 : knots[k - 1], f1 = k == knots.size() ? 1.0 : knots[k];
  const glm::dvec3 e0 = k == 0 ? glm::dvec3(0.0) : e[k - 1];
  const glm::dvec3 e1 = k == knots.size() ? glm::dvec3(1.0) : e[k];
  const glm::dvec3 s = (e1 - e0) / (f1 - f0);
  if (slope) *slope = s;
  return e0 + s * (f - f0);
}

std::array<glm::dvec3, kMixingMaterials - 1> HalftoneCoverage::effective_fractions(
    const std::array<double, kMixingMaterials - 1>& inks,
    std::array<std::array<glm::dvec3, kMixingMaterials - 1>, kMixingMaterials - 1>* jacobian)
    const {
  constexpr size_t n = kMixingMaterials - 1;
  std::array<glm::dvec3, n> e;
  if (empty()) {
    for (size_t i = 0; i < n; ++i) {
      e[i] = glm::dvec3(std::clamp(inks[i], 0.0, 1.0));
      if (jacobian)
        for (size_t j = 0; j < n; ++j) (*jacobian)[i][j] = glm::dvec3(i == j ? 1.0 : 0.0);
    }
    return e;
  }
  double total = 0.0;
  for (double f : inks) total += std::clamp(f, 0.0, 1.0);
  for (size_t i = 0; i < n; ++i) {
    const double f = std::clamp(inks[i], 0.0, 1.0);
    for (int c = 0; c < 3; ++c) {
      // Q(g) = e(g) / g at the coverage g the ink's voxels see.
      const double share = sharing[c];
      const double g = std::clamp(f + share * (total - f), 0.0, 1.0);
      glm::dvec3 slope;
      double q, dq;  // Q and dQ/dg
      if (g <= knots.front()) {
        // e is linear from 0 to the first knot: Q is constant there.
        q = effective[i].front()[c] / knots.front();
        dq = 0.0;
      } else {
        const double eg = effective_fraction(int(i), g, &slope)[c];
        q = eg / g;
        dq = (slope[c] * g - eg) / (g * g);
      }
      e[i][c] = f * q;
      if (jacobian)
        for (size_t j = 0; j < n; ++j) {
          const double dg = (i == j ? 1.0 - share : 0.0) + share;  // dg/df_j
          (*jacobian)[i][j][c] = (i == j ? q : 0.0) + f * dq * dg;
        }
    }
  }
  return e;
}

double PrinterProfile::solution_voxel_mm() const {
  // The solution grid is isotropic, so it follows the coarsest axis: a finer voxel would hold
  // detail the printer cannot place along that axis.
  return std::max(pitch_x_mm(), pitch_y_mm());
}

int PrinterProfile::material_index(MaterialRole role) const {
  for (size_t i = 0; i < materials.size(); ++i)
    if (materials[i].role == role) return static_cast<int>(i);
  // load_profile guarantees every role, so this only fires on a hand-built profile.
  throw ProfileError((source.empty() ? std::string("profile '") + id + "'" : source.string()) +
                     ": materials." + role_name(role) + ": no such material in the profile");
}

const Material& PrinterProfile::material(MaterialRole role) const {
  return materials[static_cast<size_t>(material_index(role))];
}

const char* role_name(MaterialRole role) {
  switch (role) {
    case MaterialRole::Cyan:
      return "cyan";
    case MaterialRole::Magenta:
      return "magenta";
    case MaterialRole::Yellow:
      return "yellow";
    case MaterialRole::Black:
      return "black";
    case MaterialRole::White:
      return "white";
    case MaterialRole::Clear:
      return "clear";
  }
  return "unknown";
}

}  // namespace unscatter
