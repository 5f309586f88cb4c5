#pragma once
// Placement in the printer frame (DESIGN section 2): units to mm, per-axis scale, up axis to
// printer z, optional fit of the longest side, bounding box (coat included) at the origin.
#include <glm/vec3.hpp>
#include <optional>

#include "core/scene/scene.h"

namespace unscatter {

/// Which model axis points up (becomes printer z).
enum class UpAxis { X, Y, Z };

/// How to turn model coordinates into printer millimetres.
struct PlacementOptions {
  std::optional<double> unit_mm;  ///< mm per model unit; empty: the format's own, else 1 (mm)
  glm::dvec3 scale{1.0};          ///< per model axis, after units
  std::optional<double> size_mm;  ///< uniform fit: the longest side becomes this long
  UpAxis up = UpAxis::Y;
  /// Turn about printer z [degrees, counter-clockwise seen from above], after the fit: how a
  /// part lies on the tray (the fit measures the model as it stands, not as it is turned).
  double rotation_deg = 0.0;
};

/// Maps a model-axis vector to printer axes for the given up axis (a rotation: never mirrors).
glm::dvec3 model_to_printer_axes(const glm::dvec3& v, UpAxis up);

/// Moves the scene into the printer frame in millimetres so that its bounding box grown by
/// `coat_mm` on every side starts at the origin. Normals follow (inverse transpose); a
/// mirroring scale flips the winding. Returns the object's size in mm (without the coat).
glm::dvec3 place_in_printer_frame(Scene& scene, const PlacementOptions& options, double coat_mm);

}  // namespace unscatter
