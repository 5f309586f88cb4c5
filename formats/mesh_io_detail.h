#pragma once
// Helpers shared by the mesh readers (mesh_io.cpp and mesh_*.cpp); not part of
// the public interface.
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "core/scene/scene.h"

namespace unscatter::mesh_detail {

/// The name used for `path` in messages: its file name, as the user usually typed it.
std::string file_label(const std::filesystem::path& path);

/// Collapses a possibly multi-line message (tinygltf, tinyobjloader, OpenImageIO) into one line:
/// line breaks become "; ", runs of blanks one space.
std::string one_line(const std::string& text);

/// A message from a library (tinygltf, tinyobjloader, OpenImageIO) made fit for a one-line
/// error: one line, printable ASCII only (corrupt files get echoed back in these), and cut to
/// a few hundred characters (tinygltf quotes whole data URIs).
std::string library_message(const std::string& text);

/// Throws InputError "<file>: <problem>" with the problem condensed to one line.
[[noreturn]] void fail(const std::filesystem::path& path, const std::string& problem);

/// Throws InputError unless `path` names an existing, readable, non-empty regular file.
void check_input_file(const std::filesystem::path& path);

/// Throws InputError "<file>: <element>: more than N triangles ... (--max-triangles)" when
/// adding `adding` triangles to `current` would pass limits.max_triangles.
void check_triangle_limit(const std::filesystem::path& path, const std::string& element,
                          std::uint64_t current, std::uint64_t adding, const ModelLimits& limits);

/// A texture the model names that cannot be used (missing, undecodable, too large), given as
/// "<file>: <problem>". Throws it as an InputError, with the option that would print anyway,
/// unless `limits.allow_missing_textures`; then returns the warning to give: the problem and
/// what the triangles show instead (`fallback`, e.g. "using white").
std::string unusable_texture(const std::string& labelled_problem, const ModelLimits& limits,
                             const std::string& fallback);

/// The whole file after check_input_file (the readers that parse from memory).
std::string read_model_file(const std::filesystem::path& path);

/// The extension of `path` in lower case, with its dot (".glb").
std::string lower_extension(const std::filesystem::path& path);

/// sRGB-encoded value to linear (srgb_to_linear of core/color), clamped to [0,1] first.
float srgb_decode(float encoded);

/// srgb_decode of v / 255 for every 8-bit code v.
const std::array<float, 256>& srgb8_table();

/// A copy of material `m` of `scene` without its texture, appended once and reused: for
/// triangles that have a textured material but no texture coordinates, so that they show the
/// factor colour instead of whatever texel (0,0) holds. Returns the copy's index.
int untextured_material(Scene& scene, int m, std::vector<int>& cache);

/// Splits a simple polygon (given by its corner positions, in order) into triangles with the
/// polygon's winding, by ear clipping in the plane of its Newell normal. Returns corner indices,
/// three per triangle. Falls back to a fan where the polygon is too degenerate to clip.
std::vector<size_t> triangulate(const std::vector<glm::dvec3>& corners);

}  // namespace unscatter::mesh_detail
