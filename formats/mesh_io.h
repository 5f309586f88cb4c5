#pragma once
// Reading textured meshes: glTF 2.0 (.gltf/.glb), OBJ + MTL, PLY, 3MF and VRML 2.0.
#include <cstdint>
#include <filesystem>
#include <string>

#include "core/common/interrupter.h"
#include "core/scene/scene.h"

namespace unscatter {

/// Loads a model by extension (.gltf, .glb, .obj, .ply, .3mf, .wrl). A model past `limits` (more
/// triangles, a larger texture) is refused with an InputError naming the limit. Positions stay in
/// model units (glTF node transforms applied; Scene::native_unit_mm set for glTF), UVs in glTF
/// convention, textures decoded to linear RGB. Throws InputError naming the file and the problem
/// for an unreadable, truncated or empty file or one without triangles, and for a texture that is
/// missing or cannot be decoded unless `limits.allow_missing_textures`; warns through
/// `diagnostics` about recoverable problems (a missing .mtl: white; with that flag, a missing
/// image: the material's colour).
Scene load_mesh(const std::filesystem::path& path, Diagnostics& diagnostics,
                const ModelLimits& limits = {});

/// glTF 2.0, text or binary.
Scene load_gltf(const std::filesystem::path& path, Diagnostics& diagnostics,
                const ModelLimits& limits = {});
/// Wavefront OBJ with its MTL.
Scene load_obj(const std::filesystem::path& path, Diagnostics& diagnostics,
               const ModelLimits& limits = {});
/// PLY, ASCII or binary: positions, optional normals, sRGB vertex colours (8-bit, 16-bit or
/// float), texture coordinates per vertex (s/t, u/v) or per face corner (MeshLab's `texcoord`
/// list) with the image of `comment TextureFile NAME`; polygons become triangle fans. Units are
/// the file's (no unit is stored: millimetres unless --units). Counts are checked against the
/// bytes present before anything is allocated.
Scene load_ply(const std::filesystem::path& path, Diagnostics& diagnostics,
               const ModelLimits& limits = {});
/// 3MF (core specification and the Materials and Properties extension) through lib3mf: every
/// build item's object with its transform, components resolved, texture coordinates with the
/// package's PNG/JPEG textures, colour groups and base materials' display colours (sRGB, as
/// vertex colours). The model's unit sets Scene::native_unit_mm. The package's uncompressed
/// size is checked before lib3mf parses it.
Scene load_3mf(const std::filesystem::path& path, Diagnostics& diagnostics,
               const ModelLimits& limits = {});

/// VRML 2.0 / VRML97 (.wrl): IndexedFaceSet geometry under Transform, Group, Anchor, Billboard,
/// Collision, Switch and LOD, with DEF/USE; Material.diffuseColor, ImageTexture (PNG, JPEG)
/// and Color per vertex or per face, all sRGB. Metres unless --units. Primitive geometry,
/// Inline and prototype instances are skipped with a warning.
Scene load_vrml(const std::filesystem::path& path, Diagnostics& diagnostics,
                const ModelLimits& limits = {});

/// Decodes an 8-bit or 16-bit PNG or JPEG file (told by its first bytes, whatever its name) into
/// a linear-RGB texture, treating the stored values as sRGB. Throws InputError naming the file
/// when it cannot be read or is another kind of image.
Texture load_texture_image(const std::filesystem::path& path,
                           std::uint64_t max_pixels = ModelLimits{}.max_texture_pixels);

/// The same for an image held in memory (a texture inside a 3MF package); `name` names it in
/// messages.
Texture decode_texture_image(const std::string& bytes, const std::string& name,
                             std::uint64_t max_pixels = ModelLimits{}.max_texture_pixels);

}  // namespace unscatter
