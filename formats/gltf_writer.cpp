#include "formats/gltf_writer.h"

#include <png.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <system_error>

#include "core/common/error.h"
#include "formats/json_text.h"

namespace unscatter {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// GLB stores every number little-endian; the buffers below are copied from memory as they are.
static_assert(std::endian::native == std::endian::little, "the GLB writer assumes little-endian");
static_assert(sizeof(glm::vec3) == 12 && sizeof(glm::vec2) == 8, "glm vectors must be packed");

// glTF enumerations (glTF 2.0 sections 3.6 and 5).
constexpr int kFloat = 5126;
constexpr int kUnsignedInt = 5125;
constexpr int kArrayBuffer = 34962;
constexpr int kElementArrayBuffer = 34963;
constexpr int kTriangles = 4;
constexpr int kNearest = 9728;
constexpr int kLinear = 9729;
constexpr int kClampToEdge = 33071;
constexpr uint32_t kChunkJson = 0x4E4F534A;  // "JSON"
constexpr uint32_t kChunkBin = 0x004E4942;   // "BIN\0"

/// Where libpng's output goes: the bytes so far, and whether an append ran out of memory.
struct PngSink {
  std::vector<uint8_t> bytes;
  bool failed = false;
};

[[noreturn]] void png_fail(png_structp png, png_const_charp message) {
  // libpng requires that error handlers do not return; unwind with longjmp as it expects.
  (void)message;
  png_longjmp(png, 1);
}

void png_append(png_structp png, png_bytep data, png_size_t length) {
  auto* sink = static_cast<PngSink*>(png_get_io_ptr(png));
  if (sink->failed) return;
  // No exception may cross libpng's C frames, and no longjmp may leave a catch block, so a
  // failed append only sets a flag that is checked once libpng is done.
  try {
    sink->bytes.insert(sink->bytes.end(), data, data + length);
  } catch (...) {
    sink->failed = true;
  }
}

void png_flush_nothing(png_structp png) {
  (void)png;
}

/// The growing BIN chunk: each piece starts on a 4-byte boundary, as every accessor of 4-byte
/// components must (glTF 2.0 section 3.6.2.4).
struct BinChunk {
  std::vector<uint8_t> bytes;
  json views = json::array();

  /// Appends `size` bytes as a new buffer view (with `target` unless 0); returns its index.
  int add_view(const void* data, size_t size, int target) {
    while (bytes.size() % 4 != 0) bytes.push_back(0);
    const size_t offset = bytes.size();
    const auto* begin = static_cast<const uint8_t*>(data);
    bytes.insert(bytes.end(), begin, begin + size);
    json view = {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", size}};
    if (target != 0) view["target"] = target;
    views.push_back(std::move(view));
    return int(views.size()) - 1;
  }
};

void put_u32(std::string& out, uint32_t value) {
  char bytes[4];
  std::memcpy(bytes, &value, 4);
  out.append(bytes, 4);
}

/// Throws OutputError unless the mesh can be written as it is.
void check_mesh(const fs::path& path, const GlbMesh& mesh) {
  const auto fail = [&](const std::string& problem) {
    throw OutputError(path.string() + ": cannot write glTF: " + problem);
  };
  const size_t n = mesh.positions_mm.size();
  if (n == 0 || mesh.indices.empty()) fail("the mesh has no triangles");
  if (n > size_t(std::numeric_limits<uint32_t>::max())) fail("too many vertices");
  if (mesh.normals.size() != n)
    fail(std::to_string(mesh.normals.size()) + " normals for " + std::to_string(n) + " positions");
  if (mesh.uvs.size() != n)
    fail(std::to_string(mesh.uvs.size()) + " texture coordinates for " + std::to_string(n) +
         " positions");
  if (mesh.indices.size() % 3 != 0)
    fail(std::to_string(mesh.indices.size()) + " indices are not whole triangles");
  for (const uint32_t i : mesh.indices)
    if (i >= n) fail("index " + std::to_string(i) + " out of range");
  for (const glm::dvec3& p : mesh.positions_mm)
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      fail("a position is not finite");
  const RgbImage& t = mesh.texture;
  if (t.width <= 0 || t.height <= 0 || t.pixels.size() != size_t(t.width) * size_t(t.height) * 3)
    fail("the texture has no pixels or the wrong number of bytes");
}

}  // namespace

std::vector<uint8_t> encode_png(const RgbImage& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.pixels.size() != size_t(image.width) * size_t(image.height) * 3)
    throw OutputError("PNG encoder: the image has no pixels or the wrong number of bytes");
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, png_fail, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) {
    png_destroy_write_struct(&png, &info);
    throw OutputError("PNG encoder: out of memory");
  }
  PngSink sink;
  std::vector<png_bytep> rows(size_t(image.height));
  for (int y = 0; y < image.height; ++y)
    rows[size_t(y)] =
        const_cast<png_bytep>(image.pixels.data() + size_t(y) * size_t(image.width) * 3);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw OutputError("PNG encoder: libpng failed");
  }
  png_set_write_fn(png, &sink, png_append, png_flush_nothing);
  png_set_IHDR(png, info, png_uint_32(image.width), png_uint_32(image.height), 8,
               PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  if (image.pixels_per_metre_x > 0 && image.pixels_per_metre_y > 0)
    png_set_pHYs(png, info, image.pixels_per_metre_x, image.pixels_per_metre_y,
                 PNG_RESOLUTION_METER);
  png_write_info(png, info);
  png_write_image(png, rows.data());
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  if (sink.failed) throw OutputError("PNG encoder: out of memory");
  return std::move(sink.bytes);
}

void write_glb(const fs::path& path, const GlbMesh& mesh) {
  check_mesh(path, mesh);
  const size_t n = mesh.positions_mm.size();

  // glTF lengths are metres. Dividing the double by 1000 before the single rounding to float
  // keeps coincident vertices coincident, which the welder relies on.
  std::vector<float> positions(3 * n);
  glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
  for (size_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) {
      const float v = float(mesh.positions_mm[i][c] / 1000.0);
      positions[3 * i + size_t(c)] = v;
      lo[c] = std::min(lo[c], v);
      hi[c] = std::max(hi[c], v);
    }
  std::vector<uint8_t> png;
  try {
    png = encode_png(mesh.texture);
  } catch (const OutputError& e) {
    throw OutputError(path.string() + ": " + e.what());
  }

  BinChunk bin;
  const int position_view = bin.add_view(positions.data(), positions.size() * 4, kArrayBuffer);
  const int normal_view = bin.add_view(mesh.normals.data(), n * 12, kArrayBuffer);
  const int uv_view = bin.add_view(mesh.uvs.data(), n * 8, kArrayBuffer);
  const int index_view =
      bin.add_view(mesh.indices.data(), mesh.indices.size() * 4, kElementArrayBuffer);
  const int image_view = bin.add_view(png.data(), png.size(), 0);
  while (bin.bytes.size() % 4 != 0) bin.bytes.push_back(0);

  json gltf;
  gltf["asset"] = {{"version", "2.0"}, {"generator", "unscatter"}};
  gltf["scene"] = 0;
  gltf["scenes"] = json::array({{{"nodes", json::array({0})}}});
  gltf["nodes"] = json::array({{{"mesh", 0}, {"name", mesh.name}}});
  json primitive = {
      {"attributes", {{"POSITION", 0}, {"NORMAL", 1}, {"TEXCOORD_0", 2}}},
      {"indices", 3},
      {"material", 0},
      {"mode", kTriangles},
  };
  gltf["meshes"] = json::array({{{"name", mesh.name}, {"primitives", json::array({primitive})}}});
  gltf["materials"] = json::array({{{"name", mesh.name},
                                    {"pbrMetallicRoughness",
                                     {{"baseColorFactor", {1.0, 1.0, 1.0, 1.0}},
                                      {"baseColorTexture", {{"index", 0}}},
                                      {"metallicFactor", 0.0},
                                      {"roughnessFactor", 1.0}}}}});
  // Nearest magnification shows the chart's texels as they are in a viewer; clamping keeps
  // texels of the far edge from bleeding in at the borders.
  gltf["samplers"] = json::array({{{"magFilter", kNearest},
                                   {"minFilter", kLinear},
                                   {"wrapS", kClampToEdge},
                                   {"wrapT", kClampToEdge}}});
  gltf["textures"] = json::array({{{"sampler", 0}, {"source", 0}}});
  gltf["images"] = json::array({{{"bufferView", image_view}, {"mimeType", "image/png"}}});
  gltf["buffers"] = json::array({{{"byteLength", bin.bytes.size()}}});
  gltf["bufferViews"] = bin.views;
  gltf["accessors"] = json::array({
      {{"bufferView", position_view},
       {"componentType", kFloat},
       {"count", n},
       {"type", "VEC3"},
       {"min", {lo.x, lo.y, lo.z}},
       {"max", {hi.x, hi.y, hi.z}}},
      {{"bufferView", normal_view}, {"componentType", kFloat}, {"count", n}, {"type", "VEC3"}},
      {{"bufferView", uv_view}, {"componentType", kFloat}, {"count", n}, {"type", "VEC2"}},
      {{"bufferView", index_view},
       {"componentType", kUnsignedInt},
       {"count", mesh.indices.size()},
       {"type", "SCALAR"}},
  });

  std::string text = json_text(gltf);
  while (text.size() % 4 != 0) text += ' ';  // the JSON chunk is padded with spaces
  const uint64_t total = 12 + 8 + uint64_t(text.size()) + 8 + uint64_t(bin.bytes.size());
  if (total > std::numeric_limits<uint32_t>::max())
    throw OutputError(path.string() + ": cannot write glTF: larger than 4 GiB");
  std::string head;
  head += "glTF";
  put_u32(head, 2);
  put_u32(head, uint32_t(total));
  put_u32(head, uint32_t(text.size()));
  put_u32(head, kChunkJson);
  std::string bin_head;
  put_u32(bin_head, uint32_t(bin.bytes.size()));
  put_u32(bin_head, kChunkBin);

  fs::path temporary = path;
  temporary += ".partial";
  std::error_code ec;
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw OutputError(path.string() + ": cannot create " + temporary.string());
    out.write(head.data(), std::streamsize(head.size()));
    out.write(text.data(), std::streamsize(text.size()));
    out.write(bin_head.data(), std::streamsize(bin_head.size()));
    out.write(reinterpret_cast<const char*>(bin.bytes.data()), std::streamsize(bin.bytes.size()));
    out.close();
    if (!out) {
      fs::remove(temporary, ec);
      throw OutputError(path.string() + ": writing failed (disk full?)");
    }
  }
  fs::rename(temporary, path, ec);
  if (ec) {
    const std::string reason = ec.message();
    fs::remove(temporary, ec);
    throw OutputError(path.string() + ": cannot rename from " + temporary.string() + " (" + reason +
                      ")");
  }
}

}  // namespace unscatter
