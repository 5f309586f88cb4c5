#pragma once
// The scene: triangles with per-vertex attributes, materials and textures, in millimetres once
// placed in the printer frame (see placement.h).
#include <cstdint>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/scene/texture.h"

namespace unscatter {

/// Surface appearance of a group of triangles: base colour factor times texture times
/// vertex colour, all linear RGB.
struct SurfaceMaterial {
  std::string name;
  glm::vec3 base_color_factor{1.0f};  ///< linear RGB (glTF baseColorFactor, OBJ Kd)
  int texture = -1;                   ///< index into Scene::textures, -1 for none
  /// glTF alphaMode MASK: there is no surface where the coverage (base alpha times texture
  /// alpha) is below this; negative: opaque (OPAQUE, and BLEND, which a print cannot show).
  float alpha_cutoff = -1.0f;
  float base_alpha = 1.0f;  ///< glTF baseColorFactor's alpha
};

/// A triangle mesh. Attribute arrays are indexed like `positions`; `normals`, `uvs` and
/// `colors` are either empty or the same length as `positions`.
struct Scene {
  std::string source_path;             ///< the model file, for messages
  std::vector<glm::vec3> positions;    ///< model units until placed, then printer-frame mm
  std::vector<glm::vec3> normals;      ///< unit vertex normals (optional)
  std::vector<glm::vec2> uvs;          ///< texture coordinates, glTF convention (optional)
  std::vector<glm::vec3> colors;       ///< linear RGB vertex colours (optional)
  std::vector<glm::uvec3> triangles;   ///< vertex indices, counter-clockwise seen from outside
  std::vector<int> triangle_material;  ///< material per triangle (index into `materials`)
  std::vector<SurfaceMaterial> materials;
  std::vector<Texture> textures;
  /// Millimetres per model unit when the file format fixes its unit (glTF: 1000).
  std::optional<double> native_unit_mm;
};

/// What the readers accept: how big a model before refusing it as too large for this machine (or
/// as a corrupt or hostile file), checked before the memory is allocated where the format
/// allows, and whether a texture that cannot be used fails the model.
struct ModelLimits {
  std::uint64_t max_triangles = 200'000'000;      ///< after polygons are split, all instances
  std::uint64_t max_texture_pixels = 1ull << 28;  ///< per image (2^28: 3 GiB of linear RGB)
  /// A texture that is missing or cannot be decoded is a warning (its triangles take the
  /// material's colour) instead of an InputError.
  bool allow_missing_textures = false;
};

/// Thickness open sheets of zero thickness print at by default [mm]: about the thinnest wall
/// PolyJet printers hold their shape at.
inline constexpr double kDefaultSheetMm = 1.0;

/// Linear RGB target colour of triangle `tri` at barycentric coordinates (b0, b1, b2).
glm::vec3 surface_color(const Scene& scene, size_t tri, const glm::vec3& barycentric);
/// Coverage of triangle `tri` at barycentric coordinates, 1 unless its material is masked
/// (SurfaceMaterial::alpha_cutoff); compare with the cutoff.
float surface_alpha(const Scene& scene, size_t tri, const glm::vec3& barycentric);
/// True when triangle `tri`'s material cuts its surface by coverage (alphaMode MASK).
bool masked(const Scene& scene, size_t tri);
/// Interpolated unit normal of triangle `tri` (geometric normal where the mesh has none).
glm::vec3 surface_normal(const Scene& scene, size_t tri, const glm::vec3& barycentric);
/// Axis-aligned bounds of the positions.
struct Bounds {
  glm::dvec3 min{0.0};
  glm::dvec3 max{0.0};
  glm::dvec3 size() const { return max - min; }
};
Bounds scene_bounds(const Scene& scene);

/// An axis-aligned box from the origin to `size` (model units), 12 triangles with outward
/// winding and white vertex colours, named `source_path`: the calibration's patch block and the
/// tests' box.
Scene box_scene(const glm::dvec3& size, const std::string& source_path = "box");

}  // namespace unscatter
