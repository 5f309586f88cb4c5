// PLY (Stanford polygon format) reader: ASCII and binary (little and big endian), the vertex
// element's x y z, optional normals, colours and texture coordinates, the face element's index
// lists (polygons triangulated as fans), MeshLab's per-corner `texcoord` lists, and the
// `comment TextureFile NAME` convention for the image. Other elements are read past and ignored.
//
// Written here rather than through assimp: assimp converts PLY colours to floats and reorders
// vertices, and a reader of ~400 lines is easier to make refuse every malformed file cleanly
// (sizes checked against the bytes present before anything is allocated).
#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "core/common/error.h"
#include "formats/mesh_io.h"
#include "formats/mesh_io_detail.h"

namespace unscatter {

using namespace mesh_detail;

namespace {

/// Elements a PLY may declare before the reader refuses it as implausible (a corrupt count).
constexpr std::uint64_t kMaxPlyVertices = 100'000'000;
constexpr unsigned kMaxPolygonCorners = 1024;

enum class Format { Ascii, BinaryLittle, BinaryBig };

enum class Type { Int8, Uint8, Int16, Uint16, Int32, Uint32, Float32, Float64 };

std::optional<Type> parse_type(const std::string& name) {
  if (name == "char" || name == "int8") return Type::Int8;
  if (name == "uchar" || name == "uint8") return Type::Uint8;
  if (name == "short" || name == "int16") return Type::Int16;
  if (name == "ushort" || name == "uint16") return Type::Uint16;
  if (name == "int" || name == "int32") return Type::Int32;
  if (name == "uint" || name == "uint32") return Type::Uint32;
  if (name == "float" || name == "float32") return Type::Float32;
  if (name == "double" || name == "float64") return Type::Float64;
  return std::nullopt;
}

size_t type_size(Type t) {
  switch (t) {
    case Type::Int8:
    case Type::Uint8:
      return 1;
    case Type::Int16:
    case Type::Uint16:
      return 2;
    case Type::Int32:
    case Type::Uint32:
    case Type::Float32:
      return 4;
    case Type::Float64:
      return 8;
  }
  return 1;
}

// The largest value an unsigned colour channel of this type holds (integer colours are
// normalised by it; float colours are taken as 0..1).
double type_full_scale(Type t) {
  switch (t) {
    case Type::Int8:
      return 127.0;
    case Type::Uint8:
      return 255.0;
    case Type::Int16:
      return 32767.0;
    case Type::Uint16:
      return 65535.0;
    case Type::Int32:
      return 2147483647.0;
    case Type::Uint32:
      return 4294967295.0;
    default:
      return 1.0;
  }
}

struct Property {
  std::string name;
  Type type = Type::Float32;
  bool is_list = false;
  Type count_type = Type::Uint8;
};

struct Element {
  std::string name;
  std::uint64_t count = 0;
  std::vector<Property> properties;
  int line = 0;  ///< header line that declared it
  int find(const std::string& wanted) const {
    for (size_t i = 0; i < properties.size(); ++i)
      if (properties[i].name == wanted) return int(i);
    return -1;
  }
  // Fewest bytes one instance takes in a binary file (lists at least their count).
  size_t min_binary_size() const {
    size_t n = 0;
    for (const Property& p : properties)
      n += p.is_list ? type_size(p.count_type) : type_size(p.type);
    return n;
  }
};

struct Header {
  Format format = Format::Ascii;
  std::vector<Element> elements;
  std::string texture_file;
  size_t body_offset = 0;  ///< first byte after "end_header\n"
};

/// Where a body value is, for messages: "element face 7 property vertex_indices (count)". Spelt
/// out only when a message needs it; building it for every value would cost more than reading.
struct Location {
  const std::string& element;  ///< "element face"
  std::uint64_t index = 0;
  const std::string* property = nullptr;
  const char* suffix = "";
  std::string entry() const { return element + " " + std::to_string(index); }
  std::string text() const {
    return entry() + (property ? " property " + *property : std::string()) + suffix;
  }
};

/// Reads values of the file's body one at a time, ASCII tokens or binary numbers.
class BodyReader {
 public:
  BodyReader(const std::filesystem::path& path, const std::string& bytes, const Header& header)
      : path_(path), bytes_(bytes), format_(header.format), at_(header.body_offset) {}

  double value(Type type, const Location& where) {
    if (format_ == Format::Ascii) return ascii_value(type, where);
    const size_t n = type_size(type);
    if (at_ + n > bytes_.size()) fail(path_, where.text() + ": the file ends early (truncated)");
    unsigned char raw[8];
    std::memcpy(raw, bytes_.data() + at_, n);
    at_ += n;
    const bool swap =
        (format_ == Format::BinaryBig) == (std::endian::native == std::endian::little);
    if (swap) std::reverse(raw, raw + n);
    switch (type) {
      case Type::Int8:
        return double(std::int8_t(raw[0]));
      case Type::Uint8:
        return double(raw[0]);
      case Type::Int16:
        return double(load<std::int16_t>(raw));
      case Type::Uint16:
        return double(load<std::uint16_t>(raw));
      case Type::Int32:
        return double(load<std::int32_t>(raw));
      case Type::Uint32:
        return double(load<std::uint32_t>(raw));
      case Type::Float32:
        return double(load<float>(raw));
      case Type::Float64:
        return load<double>(raw);
    }
    return 0.0;
  }

  size_t remaining() const { return bytes_.size() - at_; }

 private:
  template <typename T>
  static T load(const unsigned char* raw) {
    T v;
    std::memcpy(&v, raw, sizeof v);
    return v;
  }

  double ascii_value(Type type, const Location& where) {
    while (at_ < bytes_.size() && std::isspace(static_cast<unsigned char>(bytes_[at_]))) ++at_;
    if (at_ >= bytes_.size()) fail(path_, where.text() + ": the file ends early (truncated)");
    const size_t start = at_;
    while (at_ < bytes_.size() && !std::isspace(static_cast<unsigned char>(bytes_[at_]))) ++at_;
    const std::string token = bytes_.substr(start, std::min<size_t>(at_ - start, 64));
    char* end = nullptr;
    const double v = std::strtod(token.c_str(), &end);
    if (token.empty() || end != token.c_str() + token.size())
      fail(path_, where.text() + ": '" + library_message(token) + "' is not a number");
    const bool integral = type != Type::Float32 && type != Type::Float64;
    if (integral && v != std::floor(v))
      fail(path_, where.text() + ": '" + library_message(token) + "' is not an integer");
    return v;
  }

  const std::filesystem::path& path_;
  const std::string& bytes_;
  Format format_;
  size_t at_;
};

Header parse_header(const std::filesystem::path& path, const std::string& bytes) {
  Header header;
  size_t at = 0;
  int line_number = 0;
  bool have_format = false;
  auto next_line = [&](std::string& line) {
    if (at >= bytes.size()) return false;
    size_t end = bytes.find('\n', at);
    if (end == std::string::npos) end = bytes.size();
    line = bytes.substr(at, std::min<size_t>(end - at, 4096));
    if (!line.empty() && line.back() == '\r') line.pop_back();
    at = end + 1;
    ++line_number;
    return true;
  };
  auto where = [&] { return "header line " + std::to_string(line_number); };
  std::string line;
  if (!next_line(line) || line != "ply")
    fail(path, "not a PLY file (it does not start with 'ply')");
  for (;;) {
    if (!next_line(line)) fail(path, "the header has no 'end_header'");
    std::istringstream words(line);
    std::string keyword;
    words >> keyword;
    if (keyword.empty() || keyword == "obj_info") continue;
    if (keyword == "comment") {
      std::string tag, name;
      words >> tag;
      if (tag == "TextureFile" && std::getline(words >> std::ws, name)) header.texture_file = name;
      continue;
    }
    if (keyword == "end_header") break;
    if (keyword == "format") {
      std::string format, version;
      words >> format >> version;
      if (format == "ascii")
        header.format = Format::Ascii;
      else if (format == "binary_little_endian")
        header.format = Format::BinaryLittle;
      else if (format == "binary_big_endian")
        header.format = Format::BinaryBig;
      else
        fail(path, where() + ": unknown format '" + library_message(format) + "'");
      if (version != "1.0")
        fail(path, where() + ": unsupported version '" + library_message(version) + "'");
      have_format = true;
    } else if (keyword == "element") {
      Element e;
      e.line = line_number;
      std::string count;
      words >> e.name >> count;
      char* end = nullptr;
      const unsigned long long n = std::strtoull(count.c_str(), &end, 10);
      if (e.name.empty() || count.empty() || *end != '\0' || count[0] == '-')
        fail(path, where() + ": expected 'element NAME COUNT'");
      e.count = n;
      header.elements.push_back(e);
    } else if (keyword == "property") {
      if (header.elements.empty()) fail(path, where() + ": a property before any element");
      Property p;
      std::string type;
      words >> type;
      if (type == "list") {
        std::string count_type, item_type;
        words >> count_type >> item_type >> p.name;
        const auto c = parse_type(count_type), i = parse_type(item_type);
        if (!c || !i || p.name.empty())
          fail(path, where() + ": expected 'property list COUNT_TYPE ITEM_TYPE NAME'");
        if (*c == Type::Float32 || *c == Type::Float64)
          fail(path, where() + ": a list count must be an integer type");
        p.is_list = true;
        p.count_type = *c;
        p.type = *i;
      } else {
        const auto t = parse_type(type);
        words >> p.name;
        if (!t || p.name.empty())
          fail(path, where() + ": unknown property type '" + library_message(type) + "'");
        p.type = *t;
      }
      header.elements.back().properties.push_back(p);
    } else {
      fail(path, where() + ": unknown keyword '" + library_message(keyword) + "'");
    }
  }
  if (!have_format) fail(path, "the header has no 'format' line");
  header.body_offset = std::min(at, bytes.size());
  return header;
}

// The first of `names` the element has, or -1.
int find_any(const Element& e, std::initializer_list<const char*> names) {
  for (const char* n : names)
    if (int i = e.find(n); i >= 0) return i;
  return -1;
}

}  // namespace

Scene load_ply(const std::filesystem::path& path, Diagnostics& diagnostics,
               const ModelLimits& limits) {
  const std::string bytes = read_model_file(path);
  const Header header = parse_header(path, bytes);
  BodyReader body(path, bytes, header);

  Scene scene;
  scene.source_path = path.string();
  std::vector<glm::vec2> corner_uvs;  // MeshLab's per-face texcoord lists, 3 per triangle
  bool have_vertices = false, have_faces = false, any_corner_uvs = false;
  size_t skipped_polygons = 0;
  std::vector<double> values;
  for (const Element& e : header.elements) {
    const std::string element = "element " + e.name;
    // A count the rest of the file cannot hold is a corrupt header: refuse before allocating.
    const size_t least =
        header.format == Format::Ascii ? 2 * e.properties.size() : e.min_binary_size();
    if (least > 0 && e.count > body.remaining() / least)
      fail(path, element + " (header line " + std::to_string(e.line) +
                     "): " + std::to_string(e.count) + " entries cannot fit in the " +
                     std::to_string(body.remaining()) + " bytes left (truncated or corrupt)");
    if (e.properties.empty()) continue;  // nothing stored per entry
    const bool is_vertex = e.name == "vertex", is_face = e.name == "face";
    if (is_vertex && have_vertices) fail(path, "a second vertex element");
    if (is_face && have_faces) fail(path, "a second face element");
    if (is_vertex && e.count > kMaxPlyVertices)
      fail(path, element + ": " + std::to_string(e.count) + " vertices, more than the " +
                     std::to_string(kMaxPlyVertices) + " a print can use");
    // Each face is at least one triangle: refused before anything is allocated.
    if (is_face) check_triangle_limit(path, element, 0, e.count, limits);

    int x = -1, y = -1, z = -1, nx = -1, ny = -1, nz = -1, r = -1, g = -1, b = -1, u = -1, v = -1;
    int indices = -1, texcoords = -1;
    if (is_vertex) {
      x = e.find("x"), y = e.find("y"), z = e.find("z");
      if (x < 0 || y < 0 || z < 0 || e.properties[size_t(x)].is_list ||
          e.properties[size_t(y)].is_list || e.properties[size_t(z)].is_list)
        fail(path, element + ": needs scalar properties x, y and z");
      nx = e.find("nx"), ny = e.find("ny"), nz = e.find("nz");
      if (nx < 0 || ny < 0 || nz < 0) nx = ny = nz = -1;
      r = find_any(e, {"red", "diffuse_red", "r"});
      g = find_any(e, {"green", "diffuse_green", "g"});
      b = find_any(e, {"blue", "diffuse_blue", "b"});
      if (r < 0 || g < 0 || b < 0) r = g = b = -1;
      u = find_any(e, {"s", "u", "texture_u", "texture_s"});
      v = find_any(e, {"t", "v", "texture_v", "texture_t"});
      if (u < 0 || v < 0) u = v = -1;
      for (int p : {nx, ny, nz, r, g, b, u, v})
        if (p >= 0 && e.properties[size_t(p)].is_list)
          fail(path, element + ": property '" + e.properties[size_t(p)].name + "' is a list");
      scene.positions.reserve(size_t(e.count));
    }
    if (is_face) {
      indices = find_any(e, {"vertex_indices", "vertex_index"});
      if (indices < 0 || !e.properties[size_t(indices)].is_list)
        fail(path, element + ": needs a list property vertex_indices");
      if (e.properties[size_t(indices)].type == Type::Float32 ||
          e.properties[size_t(indices)].type == Type::Float64)
        fail(path, element + ": vertex_indices must be integers");
      texcoords = e.find("texcoord");
      if (texcoords >= 0 && !e.properties[size_t(texcoords)].is_list) texcoords = -1;
    }

    // Reused for every entry: a face list would otherwise allocate twice per face.
    std::vector<std::uint32_t> polygon;
    std::vector<glm::vec2> polygon_uvs;
    for (std::uint64_t i = 0; i < e.count; ++i) {
      const Location item{element, i};
      polygon.clear();
      polygon_uvs.clear();
      values.assign(e.properties.size(), 0.0);
      for (size_t p = 0; p < e.properties.size(); ++p) {
        const Property& prop = e.properties[p];
        const Location where{element, i, &prop.name};
        if (!prop.is_list) {
          values[p] = body.value(prop.type, where);
          continue;
        }
        const double count = body.value(prop.count_type, {element, i, &prop.name, " (count)"});
        if (count < 0.0 || count > double(kMaxPolygonCorners))
          fail(path, where.text() + ": " + std::to_string(std::llround(count)) +
                         " entries (at most " + std::to_string(kMaxPolygonCorners) + ")");
        for (int k = 0; k < int(count); ++k) {
          const double value = body.value(prop.type, where);
          if (int(p) == indices) {
            if (value < 0.0 || value >= double(scene.positions.size()))
              fail(path, item.entry() + ": vertex index " + std::to_string(std::llround(value)) +
                             " out of range (" + std::to_string(scene.positions.size()) +
                             " vertices" + (have_vertices ? "" : " read before this face") + ")");
            polygon.push_back(std::uint32_t(value));
          } else if (int(p) == texcoords) {
            if (k % 2 == 0)
              polygon_uvs.emplace_back(float(value), 0.0f);
            else
              polygon_uvs.back().y = float(value);
          }
        }
      }
      if (is_vertex) {
        const auto position =
            glm::vec3(float(values[size_t(x)]), float(values[size_t(y)]), float(values[size_t(z)]));
        if (!std::isfinite(position.x) || !std::isfinite(position.y) || !std::isfinite(position.z))
          fail(path, item.entry() + ": position is not finite");
        scene.positions.push_back(position);
        if (nx >= 0) {
          auto n = glm::vec3(float(values[size_t(nx)]), float(values[size_t(ny)]),
                             float(values[size_t(nz)]));
          const float length = std::sqrt(n.x * n.x + n.y * n.y + n.z * n.z);
          // Zero: surface_normal falls back to the face normal.
          n = length > 0.0f && std::isfinite(length) ? n / length : glm::vec3(0.0f);
          scene.normals.push_back(n);
        }
        if (r >= 0) {
          // PLY colours are display (sRGB-encoded) values, like OBJ's and the images'.
          glm::vec3 color;
          const int channel[3] = {r, g, b};
          for (int c = 0; c < 3; ++c) {
            const Property& prop = e.properties[size_t(channel[c])];
            const double raw = values[size_t(channel[c])];
            if (prop.type == Type::Uint8) {
              color[c] = srgb8_table()[size_t(std::clamp(raw, 0.0, 255.0))];
            } else {
              color[c] = srgb_decode(float(raw / type_full_scale(prop.type)));
            }
          }
          scene.colors.push_back(color);
        }
        if (u >= 0)
          // PLY texture coordinates have v up (like OBJ); the scene keeps glTF's v down.
          scene.uvs.emplace_back(float(values[size_t(u)]), 1.0f - float(values[size_t(v)]));
      } else if (is_face) {
        if (polygon.size() < 3) {
          ++skipped_polygons;
          continue;
        }
        const bool with_uvs = texcoords >= 0 && polygon_uvs.size() == polygon.size();
        if (scene.triangles.size() + polygon.size() - 2 > limits.max_triangles)
          check_triangle_limit(path, item.entry(), scene.triangles.size(), polygon.size() - 2,
                               limits);
        for (size_t k = 1; k + 1 < polygon.size(); ++k) {
          scene.triangles.push_back({polygon[0], polygon[k], polygon[k + 1]});
          if (with_uvs) {
            for (size_t c : {size_t(0), k, k + 1})
              corner_uvs.emplace_back(polygon_uvs[c].x, 1.0f - polygon_uvs[c].y);
            any_corner_uvs = true;
          } else if (texcoords >= 0) {
            corner_uvs.insert(corner_uvs.end(), 3, glm::vec2(0.0f));
          }
        }
      }
    }
    have_vertices = have_vertices || is_vertex;
    have_faces = have_faces || is_face;
  }
  if (!have_vertices) fail(path, "no vertex element");
  if (scene.triangles.empty()) fail(path, "no faces with three or more corners");
  if (skipped_polygons > 0)
    diagnostics.warn(file_label(path) + ": " + std::to_string(skipped_polygons) +
                     " faces with fewer than three corners skipped");

  // Per-corner texture coordinates: one scene vertex per triangle corner.
  if (any_corner_uvs) {
    Scene split;
    split.source_path = scene.source_path;
    for (size_t t = 0; t < scene.triangles.size(); ++t) {
      glm::uvec3 tri;
      for (int c = 0; c < 3; ++c) {
        const std::uint32_t v = scene.triangles[t][c];
        split.positions.push_back(scene.positions[v]);
        if (!scene.normals.empty()) split.normals.push_back(scene.normals[v]);
        if (!scene.colors.empty()) split.colors.push_back(scene.colors[v]);
        split.uvs.push_back(corner_uvs[3 * t + size_t(c)]);
        tri[c] = std::uint32_t(split.positions.size() - 1);
      }
      split.triangles.push_back(tri);
    }
    scene = std::move(split);
  }

  SurfaceMaterial material;
  material.name = "ply";
  if (!header.texture_file.empty()) {
    const std::filesystem::path image = path.parent_path() / header.texture_file;
    if (scene.uvs.empty()) {
      diagnostics.warn(file_label(path) + ": TextureFile '" + header.texture_file +
                       "' but no texture coordinates; the texture is not used");
    } else {
      try {
        scene.textures.push_back(load_texture_image(image, limits.max_texture_pixels));
        material.texture = 0;
      } catch (const InputError& error) {
        diagnostics.warn(unusable_texture(
            file_label(path) + ": TextureFile '" + header.texture_file + "': " + error.what(),
            limits, "printing without the texture"));
      }
    }
  }
  scene.materials.push_back(material);
  scene.triangle_material.assign(scene.triangles.size(), 0);
  return scene;
}

}  // namespace unscatter
