#include "core/profile/printer_profile.h"

#include <algorithm>
#include <string>

#include "core/common/error.h"

namespace unscatter {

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
