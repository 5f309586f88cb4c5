#pragma once
// Writing one textured triangle mesh as a binary glTF 2.0 file (.glb), for the models the
// project makes itself (test charts). Written by hand with nlohmann::json rather than through
// tinygltf's writer, so that the bytes are exactly what is described here: a 12-byte header, a
// JSON chunk and a BIN chunk, both 4-byte aligned, everything little-endian.
#include <cstdint>
#include <filesystem>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <string>
#include <vector>

#include "formats/png_image.h"

namespace unscatter {

/// One mesh with one material whose base colour is `texture`. Attribute arrays are indexed
/// like `positions_mm`.
struct GlbMesh {
  std::string name = "mesh";             ///< mesh, node and material name in the file
  std::vector<glm::dvec3> positions_mm;  ///< millimetres; written as float metres (glTF)
  std::vector<glm::vec3> normals;        ///< unit vertex normals, one per position
  std::vector<glm::vec2> uvs;            ///< TEXCOORD_0, glTF convention: (0,0) is the image's
                                         ///< top-left corner, v grows downwards
  std::vector<uint32_t> indices;  ///< three per triangle, counter-clockwise seen from outside
  RgbImage texture;               ///< 8-bit sRGB base colour, embedded as PNG (pHYs kept)
};

/// Writes `mesh` as a GLB: one scene, one node without transform, one triangle primitive with
/// POSITION (float metres, with min/max), NORMAL, TEXCOORD_0 and uint32 indices, and one
/// material whose baseColorTexture is the embedded PNG (clamp-to-edge sampler). The file is
/// written as `path`.partial and renamed, so `path` is either complete or untouched. Throws
/// OutputError naming the file when the mesh is inconsistent or the file cannot be written.
void write_glb(const std::filesystem::path& path, const GlbMesh& mesh);

/// The PNG file bytes of an 8-bit RGB image (pHYs written when the image has one). Throws
/// OutputError when libpng fails (out of memory, empty image).
std::vector<uint8_t> encode_png(const RgbImage& image);

}  // namespace unscatter
