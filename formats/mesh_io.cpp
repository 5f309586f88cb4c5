// Entry point of the mesh readers (dispatch by extension), image textures through
// OpenImageIO, and the helpers the glTF and OBJ readers share.
#include "formats/mesh_io.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <glm/geometric.hpp>
#include <limits>
#include <memory>
#include <sstream>
#include <string_view>

#include "core/color/color.h"
#include "core/common/error.h"
#include "formats/jpeg_markers.h"
#include "formats/mesh_io_detail.h"

namespace unscatter {

namespace mesh_detail {

std::string file_label(const std::filesystem::path& path) {
  const std::string name = path.filename().string();
  return name.empty() ? path.string() : name;
}

std::string one_line(const std::string& text) {
  std::string out;
  bool pending_break = false;
  bool pending_space = false;
  for (const char c : text) {
    if (c == '\n' || c == '\r') {
      pending_break = !out.empty();
      pending_space = false;
    } else if (std::isspace(static_cast<unsigned char>(c)) ||
               std::iscntrl(static_cast<unsigned char>(c))) {
      pending_space = !out.empty();
    } else {
      if (pending_break) {
        // Sentences from libraries often end with a dot or colon already.
        if (out.back() != ';' && out.back() != '.' && out.back() != ':') out += ';';
        out += ' ';
      } else if (pending_space) {
        out += ' ';
      }
      pending_break = pending_space = false;
      out += c;
    }
  }
  return out;
}

std::string library_message(const std::string& text) {
  std::string clean = text;
  for (char& c : clean)
    if (static_cast<unsigned char>(c) >= 0x7f) c = '?';
  clean = one_line(clean);
  constexpr size_t kMax = 300;
  if (clean.size() > kMax) clean = clean.substr(0, kMax) + "...";
  return clean;
}

void fail(const std::filesystem::path& path, const std::string& problem) {
  throw InputError(file_label(path) + ": " + one_line(problem));
}

std::string unusable_texture(const std::string& labelled_problem, const ModelLimits& limits,
                             const std::string& fallback) {
  if (!limits.allow_missing_textures)
    throw InputError(one_line(labelled_problem) +
                     " (use --allow-missing-textures to print without it)");
  return one_line(labelled_problem) + "; " + fallback + " (--allow-missing-textures)";
}

void check_input_file(const std::filesystem::path& path) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(status)) fail(path, "file not found (" + path.string() + ")");
  if (!std::filesystem::is_regular_file(status))
    fail(path, "not a regular file (" + path.string() + ")");
  const auto size = std::filesystem::file_size(path, ec);
  std::ifstream probe(path, std::ios::binary);
  if (ec || !probe) fail(path, "cannot be read (" + path.string() + ")");
  if (size == 0) fail(path, "empty file");
}

void check_triangle_limit(const std::filesystem::path& path, const std::string& element,
                          std::uint64_t current, std::uint64_t adding, const ModelLimits& limits) {
  if (adding <= limits.max_triangles && current <= limits.max_triangles - adding) return;
  fail(path, element + ": more than " + std::to_string(limits.max_triangles) +
                 " triangles (the limit; raise it with --max-triangles)");
}

std::string read_model_file(const std::filesystem::path& path) {
  check_input_file(path);
  std::ifstream in(path, std::ios::binary);
  std::ostringstream all;
  all << in.rdbuf();
  if (!in && !in.eof()) fail(path, "cannot read the file");
  return all.str();
}

std::string lower_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

float srgb_decode(float encoded) {
  // Clamped first: stray values (16-bit rounding, float vertex colours) must not leave [0,1].
  return float(srgb_to_linear(std::clamp(double(encoded), 0.0, 1.0)));
}

const std::array<float, 256>& srgb8_table() {
  static const std::array<float, 256> table = [] {
    std::array<float, 256> t{};
    for (size_t i = 0; i < t.size(); ++i) t[i] = float(srgb_to_linear(double(i) / 255.0));
    return t;
  }();
  return table;
}

int untextured_material(Scene& scene, int m, std::vector<int>& cache) {
  if (cache.size() < scene.materials.size()) cache.resize(scene.materials.size(), -1);
  if (cache[size_t(m)] < 0) {
    SurfaceMaterial copy = scene.materials[size_t(m)];
    copy.name += " (no texture coordinates)";
    copy.texture = -1;
    scene.materials.push_back(copy);
    cache[size_t(m)] = int(scene.materials.size()) - 1;
  }
  return cache[size_t(m)];
}

std::vector<size_t> triangulate(const std::vector<glm::dvec3>& corners) {
  const size_t n = corners.size();
  std::vector<size_t> out;
  if (n < 3) return out;
  if (n == 3) return {0, 1, 2};
  glm::dvec3 normal(0.0);
  for (size_t i = 0; i < n; ++i) {
    const glm::dvec3& a = corners[i];
    const glm::dvec3& b = corners[(i + 1) % n];
    normal +=
        glm::dvec3((a.y - b.y) * (a.z + b.z), (a.z - b.z) * (a.x + b.x), (a.x - b.x) * (a.y + b.y));
  }
  auto fan = [&](const std::vector<size_t>& ring) {
    for (size_t i = 1; i + 1 < ring.size(); ++i)
      out.insert(out.end(), {ring[0], ring[i], ring[i + 1]});
  };
  std::vector<size_t> ring(n);
  for (size_t i = 0; i < n; ++i) ring[i] = i;
  const double length = glm::length(normal);
  if (!(length > 0.0) || !std::isfinite(length)) {
    fan(ring);
    return out;
  }
  normal /= length;
  // A basis (u, v) of the polygon's plane with u x v = normal, so that the polygon runs
  // counter-clockwise in 2D.
  const glm::dvec3 helper = std::abs(normal.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
  const glm::dvec3 u = glm::normalize(glm::cross(helper, normal));
  const glm::dvec3 v = glm::cross(normal, u);
  std::vector<glm::dvec2> p(n);
  for (size_t i = 0; i < n; ++i)
    p[i] = glm::dvec2(glm::dot(corners[i], u), glm::dot(corners[i], v));
  auto cross = [](glm::dvec2 a, glm::dvec2 b, glm::dvec2 c) {
    return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
  };
  while (ring.size() > 3) {
    bool clipped = false;
    const size_t m = ring.size();
    // Trying corner 1 first makes a convex polygon come out as the usual fan from corner 0.
    for (size_t step = 0; step < m && !clipped; ++step) {
      const size_t k = (step + 1) % m;
      const size_t ia = ring[(k + m - 1) % m], ib = ring[k], ic = ring[(k + 1) % m];
      if (cross(p[ia], p[ib], p[ic]) <= 0.0) continue;  // reflex or flat corner
      bool empty = true;
      for (size_t j : ring) {
        if (j == ia || j == ib || j == ic) continue;
        if (cross(p[ia], p[ib], p[j]) >= 0.0 && cross(p[ib], p[ic], p[j]) >= 0.0 &&
            cross(p[ic], p[ia], p[j]) >= 0.0) {
          empty = false;
          break;
        }
      }
      if (!empty) continue;
      out.insert(out.end(), {ia, ib, ic});
      ring.erase(ring.begin() + std::ptrdiff_t(k));
      clipped = true;
    }
    if (!clipped) break;  // self-intersecting or collinear: finish with a fan
  }
  fan(ring);
  return out;
}

}  // namespace mesh_detail

using namespace mesh_detail;

Scene load_mesh(const std::filesystem::path& path, Diagnostics& diagnostics,
                const ModelLimits& limits) {
  const std::string ext = lower_extension(path);
  if (ext == ".gltf" || ext == ".glb") return load_gltf(path, diagnostics, limits);
  if (ext == ".obj") return load_obj(path, diagnostics, limits);
  if (ext == ".ply") return load_ply(path, diagnostics, limits);
  if (ext == ".3mf") return load_3mf(path, diagnostics, limits);
  if (ext == ".wrl" || ext == ".vrml") return load_vrml(path, diagnostics, limits);
  fail(path,
       "unsupported model format '" + ext + "' (expected .gltf, .glb, .obj, .ply, .3mf or .wrl)");
}

namespace {

// Decodes the image `input` has open into a linear-RGB texture; `label` names it in messages
// and becomes Texture::source.
Texture read_texture(OIIO::ImageInput& input, const std::string& label, std::uint64_t max_pixels) {
  auto fail_image = [&](const std::string& problem) -> void {
    throw InputError(label + ": " + one_line(problem));
  };
  const OIIO::ImageSpec spec = input.spec();
  const int64_t pixels = int64_t(spec.width) * int64_t(spec.height);
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0) fail_image("image has no pixels");
  // Checked on the header, before the pixels are allocated (a corrupt header claims any size).
  if (std::uint64_t(pixels) > max_pixels)
    fail_image("image too large (" + std::to_string(spec.width) + "x" +
               std::to_string(spec.height) + ", more than the limit of " +
               std::to_string(max_pixels) + " pixels; raise it with --max-texture-pixels)");
  // Read in the file's own type and channels: a conversion while reading makes OpenImageIO
  // stage the image in 64 MiB chunks of floats. 8-bit and 16-bit files (nearly all textures)
  // are then decoded here; other integer types are read as float.
  const int stored = spec.nchannels;
  const bool is_float = spec.format.basetype == OIIO::TypeDesc::FLOAT ||
                        spec.format.basetype == OIIO::TypeDesc::HALF ||
                        spec.format.basetype == OIIO::TypeDesc::DOUBLE;
  const OIIO::TypeDesc read_as =
      spec.format.basetype == OIIO::TypeDesc::UINT8    ? OIIO::TypeDesc::UINT8
      : spec.format.basetype == OIIO::TypeDesc::UINT16 ? OIIO::TypeDesc::UINT16
                                                       : OIIO::TypeDesc::FLOAT;
  std::vector<unsigned char> raw(size_t(pixels) * size_t(stored) * read_as.size());
  // UNKNOWN asks for the file's type, the one request OpenImageIO reads without staging.
  const OIIO::TypeDesc request = read_as == spec.format ? OIIO::TypeDesc::UNKNOWN : read_as;
  if (!input.read_image(0, 0, 0, stored, request, raw.data()))
    fail_image("cannot decode image: " + library_message(input.geterror()));
  input.close();

  Texture texture;
  texture.source = label;
  texture.width = spec.width;
  texture.height = spec.height;
  texture.texels.resize(size_t(pixels));
  const auto& table = srgb8_table();
  // Linear value of stored value number `i`.
  auto decode = [&](size_t i) -> float {
    if (read_as == OIIO::TypeDesc::UINT8) return table[raw[i]];
    if (read_as == OIIO::TypeDesc::UINT16) {
      std::uint16_t v;
      std::memcpy(&v, &raw[2 * i], 2);
      return srgb_decode(float(v) / 65535.0f);
    }
    float v;
    std::memcpy(&v, &raw[4 * i], 4);
    // Floating-point files (EXR, HDR) hold linear values already.
    if (is_float) return std::isfinite(v) ? std::max(v, 0.0f) : 0.0f;
    return srgb_decode(v);
  };
  // Grey (+ alpha) images are spread to RGB; alpha is dropped.
  for (size_t i = 0; i < texture.texels.size(); ++i) {
    const size_t first = i * size_t(stored);
    if (stored >= 3) {
      texture.texels[i] = glm::vec3(decode(first), decode(first + 1), decode(first + 2));
    } else {
      texture.texels[i] = glm::vec3(decode(first));
    }
  }
  return texture;
}

// PNG alpha is premultiplied by OpenImageIO unless asked not to; the texture's colour must
// not darken where the image happens to be transparent, since alpha is ignored.
OIIO::ImageSpec unassociated_alpha() {
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);
  return config;
}

// The OpenImageIO reader for a texture whose first bytes are `head`: "png" or "jpeg", the
// image types 3MF, glTF and VRML allow; nullptr for anything else.
const char* texture_image_format(std::string_view head) {
  if (head.size() >= 8 && head.substr(0, 8) == std::string_view("\x89PNG\r\n\x1a\n", 8))
    return "png";
  if (head.size() >= 3 && head.substr(0, 3) == "\xFF\xD8\xFF") return "jpeg";
  return nullptr;
}

const std::string not_png_or_jpeg =
    "cannot decode image: not a PNG or JPEG image (textures must be PNG or JPEG)";

// Opens `name` with the one reader `format`. ImageInput::open would, when that reader refuses
// the bytes, offer them to each of its other ~28 readers in turn (camera raw, DICOM, FFmpeg,
// PSD ...), parsers not made for hostile bytes.
std::unique_ptr<OIIO::ImageInput> open_image_reader(const char* format, const std::string& name,
                                                    const OIIO::ImageSpec& config) {
  auto input = OIIO::ImageInput::create(format, false, &config);
  if (!input)
    throw InputError(name + ": no " + format + " reader: " + library_message(OIIO::geterror()));
  OIIO::ImageSpec spec;
  if (!input->open(name, spec, config))
    throw InputError(name + ": cannot decode image: " + library_message(input->geterror()));
  return input;
}

}  // namespace

Texture load_texture_image(const std::filesystem::path& path, std::uint64_t max_pixels) {
  // Through memory, like a texture inside a 3MF package: one path for both, and a JPEG's
  // metadata must be cut out of its bytes anyway (jpeg_markers.h). The bytes of a PNG are
  // seldom more than its pixels, so the peak of a read grows by at most about that.
  return decode_texture_image(read_model_file(path), file_label(path), max_pixels);
}

Texture decode_texture_image(const std::string& bytes, const std::string& name,
                             std::uint64_t max_pixels) {
  if (bytes.empty()) throw InputError(name + ": empty image");
  const char* format = texture_image_format(bytes);
  if (!format) throw InputError(name + ": " + not_png_or_jpeg);
  const std::string jpeg =
      std::string_view(format) == "jpeg" ? jpeg_without_metadata(bytes) : std::string();
  const std::string& image = jpeg.empty() ? bytes : jpeg;
  OIIO::Filesystem::IOMemReader proxy(image.data(), image.size());
  OIIO::ImageSpec config = unassociated_alpha();
  // OpenImageIO 2.4's PNG reader ignores open()'s proxy argument but takes this attribute.
  void* proxy_pointer = &proxy;
  config.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &proxy_pointer);
  auto input = open_image_reader(format, name, config);
  return read_texture(*input, name, max_pixels);
}

}  // namespace unscatter
