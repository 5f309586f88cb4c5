#pragma once
// A picture of the predicted print (§5.4, Fig. 8): a perspective camera looks at the print
// under uniform white light from all around, through the same medium (the halftoned material
// grid) and dielectric boundary (the clear coat's outer surface) as the surface prediction,
// now with the specular reflection the camera sees.
//
// Per pixel and colour channel, each path is a primary ray jittered in the pixel. A miss shows
// the background. A hit reflects with the Fresnel probability F and then brings the uniform
// white environment (1: the highlight of a uniform environment); otherwise it refracts into
// the print with weight 1 and walks (trace_path) until it leaves, bringing its exit weight
// (the white light arriving along the exit direction, times the weight). Simplifications: a
// reflected or exiting ray sees the environment even where the print itself would block it
// (no occlusion or inter-reflection between parts of the print).
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include <glm/vec3.hpp>

#include "core/common/interrupter.h"
#include "core/predict/boundary.h"
#include "core/predict/material_grid.h"
#include "core/profile/printer_profile.h"
#include "core/scene/scene.h"

namespace unscatter {

/// Camera and sampling of a preview.
struct PreviewOptions {
  int width = 256;           ///< pixels; the image is square (height = width)
  std::uint64_t paths = 16;  ///< paths per pixel and channel
  std::uint64_t seed = 0;
  double field_of_view_deg = 30.0;  ///< full vertical (= horizontal) angle
  /// Camera direction seen from the centre of the object's bounding box, in the printer frame (z
  /// up). Azimuth 0 looks from the model's front (printer -y for a glTF model with y up: model +z),
  /// positive turns towards +x; elevation is above the horizontal.
  double azimuth_deg = 30.0;
  double elevation_deg = 25.0;
  /// Extra distance factor: 1 puts the camera where the boundary's bounding sphere just fits
  /// the field of view.
  double distance_factor = 1.0;
  glm::dvec3 background{0.5};  ///< linear RGB of a miss (mid grey, so the print stands out)
  bool shell_tracing = true;   ///< big steps through homogeneous material (where available)
  /// false: no highlights; every hit refracts with weight 1 - F (the print's colour alone).
  bool specular = true;
};

/// A rendered preview: linear RGB (the mean over paths, not clamped) and, per pixel, the
/// fraction of its primary rays that hit the print.
struct PreviewImage {
  int width = 0;
  int height = 0;
  std::vector<glm::dvec3> linear;  ///< row-major, row 0 at the top
  std::vector<double> coverage;    ///< in [0, 1]; 1: every primary ray hit the boundary
  double seconds = 0.0;

  /// 8-bit sRGB of pixel (x, y): clamped to [0, 1], encoded, rounded.
  std::array<std::uint8_t, 3> srgb8(int x, int y) const;
};

/// The preview's pinhole camera: where it stands and its image plane's axes.
struct PreviewCamera {
  glm::dvec3 eye{0.0}, forward{0.0, 1.0, 0.0}, right{1.0, 0.0, 0.0}, up{0.0, 0.0, 1.0};
  double tan_half = 0.0;  ///< tangent of half the field of view
  /// Direction through image point (sx, sy) in pixels (0, 0 the top-left corner).
  glm::dvec3 direction(double sx, double sy, int width, int height) const;
};

/// The camera render_preview uses for `options` (looks at the centre of `object`, far enough
/// that the boundary's bounding sphere fits the field of view).
PreviewCamera preview_camera(const Bounds& object, const Boundary& boundary,
                             const PreviewOptions& options);

/// Where each pixel centre's primary ray first meets the boundary (row-major, row 0 at the
/// top), or nullopt: lets other pictures (targets, error maps) share the preview's framing.
std::vector<std::optional<glm::dvec3>> preview_primary_hits(const Bounds& object,
                                                            const Boundary& boundary,
                                                            const PreviewOptions& options);

/// Renders the preview of the print whose object (without coat) spans `object` [mm]. Path p of
/// channel c of pixel i draws from PathRng(seed, i, p, c) (its jitter from stream 3), so the result
/// depends only on the inputs, never on the thread count. Rows run in parallel (TBB); throws
/// CancelledError when `interrupter` asks to stop, Error for options out of range.
PreviewImage render_preview(const Bounds& object, const MaterialGrid& medium,
                            const Boundary& boundary, const PrinterProfile& profile,
                            const PreviewOptions& options,
                            Interrupter& interrupter = null_interrupter());

}  // namespace unscatter
