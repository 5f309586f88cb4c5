// Wavefront OBJ + MTL reader on top of tinyobjloader. tinyobjloader parses the text; the
// triangulation, the index validation and the material/texture resolution are done here so that
// a malformed file ends in an InputError and a missing .mtl or image in a warning.
#include <tiny_obj_loader.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <glm/geometric.hpp>
#include <limits>
#include <map>
#include <new>
#include <set>
#include <sstream>
#include <unordered_map>

#include "core/common/error.h"
#include "formats/mesh_io.h"
#include "formats/mesh_io_detail.h"

namespace unscatter {

namespace {

using namespace mesh_detail;

/// Loads the .mtl libraries an OBJ names, relative to the OBJ's folder, and remembers what
/// tinyobjloader does not tell: which libraries were missing, the folder each material came
/// from (its map_Kd is relative to that), and whether it stated Kd at all.
class MtlReader : public tinyobj::MaterialReader {
 public:
  explicit MtlReader(std::filesystem::path obj_folder) : obj_folder_(std::move(obj_folder)) {}

  bool operator()(const std::string& name, std::vector<tinyobj::material_t>* materials,
                  std::map<std::string, int>* material_map, std::string* warn,
                  std::string* err) override {
    const std::filesystem::path file = obj_folder_ / name;
    std::ifstream in(file, std::ios::binary);
    if (!in) {
      missing.emplace_back(name, file);
      return false;
    }
    std::stringstream text;
    text << in.rdbuf();
    const std::string content = text.str();
    const size_t before = materials->size();
    std::istringstream stream(content);
    tinyobj::LoadMtl(material_map, materials, &stream, warn, err);
    const std::set<std::string> with_kd = materials_with_kd(content);
    folders.resize(materials->size(), obj_folder_);
    kd_given.resize(materials->size(), false);
    for (size_t i = before; i < materials->size(); ++i) {
      folders[i] = file.parent_path();
      kd_given[i] = with_kd.count((*materials)[i].name) > 0;
    }
    return true;
  }

  std::vector<std::pair<std::string, std::filesystem::path>> missing;
  std::vector<std::filesystem::path> folders;  ///< per material: folder of its library
  std::vector<bool> kd_given;                  ///< per material: the library states Kd

 private:
  /// Names of the materials of an MTL text that have a Kd line.
  static std::set<std::string> materials_with_kd(const std::string& content) {
    std::set<std::string> names;
    std::istringstream lines(content);
    std::string line, current;
    while (std::getline(lines, line)) {
      std::istringstream words(line);
      std::string keyword;
      if (!(words >> keyword)) continue;
      if (keyword == "newmtl") {
        std::getline(words >> std::ws, current);
        while (!current.empty() && std::isspace(static_cast<unsigned char>(current.back())))
          current.pop_back();
      } else if (keyword == "Kd") {
        names.insert(current);
      }
    }
    return names;
  }

  std::filesystem::path obj_folder_;
};

/// A scene vertex is one distinct (position, texcoord, normal) triple; `material` is part of
/// the key only for materials whose texture options (-s, -o) change the UVs.
struct VertexKey {
  int position, texcoord, normal, material;
  bool operator==(const VertexKey&) const = default;
};
struct VertexKeyHash {
  size_t operator()(const VertexKey& k) const {
    size_t h = std::hash<int>()(k.position);
    for (int x : {k.texcoord, k.normal, k.material})
      h ^= std::hash<int>()(x) + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2);
    return h;
  }
};

/// An OBJ material as placed in the scene.
struct ResolvedMaterial {
  int scene_material = -1;
  bool textured = false;
  bool uv_transform = false;  ///< -s / -o given on map_Kd
  glm::vec2 scale{1.0f}, offset{0.0f};
};

class ObjReader {
 public:
  ObjReader(const std::filesystem::path& path, Diagnostics& diagnostics, const ModelLimits& limits)
      : path_(path), diagnostics_(diagnostics), limits_(limits), mtl_(path.parent_path()) {}

  Scene read() {
    check_input_file(path_);
    std::ifstream in(path_, std::ios::binary);
    std::string warn_text, err;
    const bool ok = tinyobj::LoadObj(&attrib_, &shapes_, &materials_, &warn_text, &err, &in, &mtl_,
                                     /*triangulate=*/false,
                                     /*default_vcols_fallback=*/false);
    if (!ok)
      fail(path_,
           "cannot be parsed as OBJ: " + library_message(err.empty() ? "unknown error" : err));
    scene_.source_path = path_.string();
    resolved_.assign(materials_.size(), {});
    resolved_done_.assign(materials_.size(), false);
    build();
    if (scene_.triangles.empty()) fail(path_, "no triangles");
    // Warnings only once the model is known to load: a failing file gets its error alone.
    for (const auto& [name, file] : mtl_.missing)
      warn("material library '" + name + "' not found (" + file.string() + "); using white");
    report_library_messages(warn_text + err);
    for (const std::string& message : texture_warnings_) diagnostics_.warn(message);
    if (!any_normals_) scene_.normals.clear();
    if (!any_uvs_) scene_.uvs.clear();
    if (scene_.materials.empty()) scene_.triangle_material.clear();
    return std::move(scene_);
  }

 private:
  void warn(const std::string& message) {
    diagnostics_.warn(file_label(path_) + ": " + one_line(message));
  }

  /// Passes tinyobjloader's own messages on, except those that restate what the missing
  /// library warning or the index checks already said.
  void report_library_messages(const std::string& text) {
    std::istringstream lines(text);
    std::string line;
    while (std::getline(lines, line)) {
      line = library_message(line);
      if (line.empty() || line == "." || line.find("Failed to load material file") == 0 ||
          line.find("Material file [") == 0 || line.find("out of bounds") != std::string::npos)
        continue;
      if (!mtl_.missing.empty() && line.find("not found in .mtl") != std::string::npos) continue;
      warn("OBJ: " + line);
    }
  }

  /// The image a map_Kd names, relative to the .mtl's folder. Files written on Windows often
  /// use backslashes or an absolute path of the author's machine; the image beside the .mtl
  /// is the one meant then. Returns the plain candidate when none exists, for the message.
  static std::filesystem::path find_image(const std::filesystem::path& folder,
                                          const std::string& name) {
    const std::filesystem::path plain = folder / name;
    std::string slashed = name;
    std::replace(slashed.begin(), slashed.end(), '\\', '/');
    std::error_code ec;
    for (const std::filesystem::path& candidate :
         {plain, folder / slashed, folder / std::filesystem::path(slashed).filename()})
      if (std::filesystem::is_regular_file(candidate, ec)) return candidate;
    return plain;
  }

  /// Scene texture for an image named by a material, -1 (and a warning) when it cannot be used.
  int texture_for(const tinyobj::material_t& m, size_t id, const std::string& fallback) {
    const std::filesystem::path folder =
        id < mtl_.folders.size() ? mtl_.folders[id] : path_.parent_path();
    const std::filesystem::path file = find_image(folder, m.diffuse_texname);
    const bool clamp = m.diffuse_texopt.clamp;
    const auto key = std::make_pair(file.string(), clamp);
    const auto found = texture_cache_.find(key);
    if (found != texture_cache_.end()) return found->second;
    int index = -1;
    std::error_code ec;
    if (!std::filesystem::is_regular_file(file, ec)) {
      texture_warnings_.push_back(unusable_texture(file_label(path_) + ": texture '" +
                                                       m.diffuse_texname + "' not found (" +
                                                       file.string() + ")",
                                                   limits_, fallback));
    } else {
      try {
        Texture texture = load_texture_image(file, limits_.max_texture_pixels);
        // MTL textures repeat unless "-clamp on".
        texture.wrap_s = texture.wrap_t = clamp ? TextureWrap::ClampToEdge : TextureWrap::Repeat;
        scene_.textures.push_back(std::move(texture));
        index = int(scene_.textures.size()) - 1;
      } catch (const InputError& e) {
        texture_warnings_.push_back(unusable_texture(file_label(path_) + ": texture '" +
                                                         m.diffuse_texname + "' unreadable (" +
                                                         e.what() + ")",
                                                     limits_, fallback));
      }
    }
    texture_cache_[key] = index;
    return index;
  }

  const ResolvedMaterial& resolve(int id) {
    static const ResolvedMaterial none;
    if (id < 0 || size_t(id) >= materials_.size()) return none;
    ResolvedMaterial& r = resolved_[size_t(id)];
    if (resolved_done_[size_t(id)]) return r;
    resolved_done_[size_t(id)] = true;
    const tinyobj::material_t& m = materials_[size_t(id)];
    SurfaceMaterial material;
    material.name = m.name;
    // A material without Kd means "texture (or white) as is", not black, which is what
    // tinyobjloader's zero default would give.
    const bool kd = size_t(id) < mtl_.kd_given.size() && mtl_.kd_given[size_t(id)];
    if (kd) {
      for (int c = 0; c < 3; ++c) {
        const double x = double(m.diffuse[c]);
        material.base_color_factor[c] = std::isfinite(x) ? float(std::clamp(x, 0.0, 1.0)) : 1.0f;
      }
    }
    if (!m.diffuse_texname.empty()) {
      material.texture = texture_for(m, size_t(id), kd ? "using Kd colour" : "using white");
      r.textured = material.texture >= 0;
      const auto& o = m.diffuse_texopt;
      r.scale = glm::vec2(float(o.scale[0]), float(o.scale[1]));
      r.offset = glm::vec2(float(o.origin_offset[0]), float(o.origin_offset[1]));
      r.uv_transform = r.textured && (r.scale != glm::vec2(1.0f) || r.offset != glm::vec2(0.0f));
    }
    scene_.materials.push_back(material);
    r.scene_material = int(scene_.materials.size()) - 1;
    return r;
  }

  /// Scene vertex for one face corner, created on first use.
  uint32_t vertex(const tinyobj::index_t& corner, int material_id, const ResolvedMaterial& m) {
    const VertexKey key{corner.vertex_index, corner.texcoord_index, corner.normal_index,
                        m.uv_transform ? material_id : -1};
    const auto found = vertices_.find(key);
    if (found != vertices_.end()) return found->second;
    if (scene_.positions.size() >= size_t(std::numeric_limits<uint32_t>::max()))
      fail(path_, "too many vertices");
    const size_t v = size_t(corner.vertex_index);
    scene_.positions.emplace_back(attrib_.vertices[3 * v], attrib_.vertices[3 * v + 1],
                                  attrib_.vertices[3 * v + 2]);
    glm::vec3 normal(0.0f);  // zero: surface_normal falls back to the face normal
    if (corner.normal_index >= 0) {
      const size_t k = size_t(corner.normal_index);
      const glm::vec3 raw(attrib_.normals[3 * k], attrib_.normals[3 * k + 1],
                          attrib_.normals[3 * k + 2]);
      const float length = glm::length(raw);
      if (length > 0.0f && std::isfinite(length)) normal = raw / length;
      any_normals_ = true;
    }
    scene_.normals.push_back(normal);
    glm::vec2 uv(0.0f);
    if (corner.texcoord_index >= 0) {
      const size_t k = size_t(corner.texcoord_index);
      glm::vec2 t(attrib_.texcoords[2 * k], attrib_.texcoords[2 * k + 1]);
      // MTL -s / -o act on OBJ texture coordinates (v up); then flip v to glTF's v down.
      if (m.uv_transform) t = t * m.scale + m.offset;
      uv = glm::vec2(t.x, 1.0f - t.y);
      any_uvs_ = true;
    }
    scene_.uvs.push_back(uv);
    if (!attrib_.colors.empty()) {
      // OBJ vertex colours are display (sRGB-encoded) values, like the images beside them.
      glm::vec3 color;
      for (int c = 0; c < 3; ++c) color[c] = srgb_decode(attrib_.colors[3 * v + size_t(c)]);
      scene_.colors.push_back(color);
    }
    const uint32_t index = uint32_t(scene_.positions.size() - 1);
    vertices_.emplace(key, index);
    return index;
  }

  void check_corner(const tinyobj::index_t& c, size_t shape, size_t face) {
    const size_t nv = attrib_.vertices.size() / 3, nn = attrib_.normals.size() / 3,
                 nt = attrib_.texcoords.size() / 2;
    const std::string element = "shape " + std::to_string(shape) + " face " + std::to_string(face);
    if (c.vertex_index < 0 || size_t(c.vertex_index) >= nv)
      fail(path_, element + ": vertex index " + std::to_string(c.vertex_index + 1) +
                      " out of range (" + std::to_string(nv) + " vertices)");
    if (c.normal_index >= 0 && size_t(c.normal_index) >= nn)
      fail(path_, element + ": normal index " + std::to_string(c.normal_index + 1) +
                      " out of range (" + std::to_string(nn) + " normals)");
    if (c.texcoord_index >= 0 && size_t(c.texcoord_index) >= nt)
      fail(path_, element + ": texture coordinate index " + std::to_string(c.texcoord_index + 1) +
                      " out of range (" + std::to_string(nt) + " texture coordinates)");
  }

  void build() {
    for (size_t i = 0; i < attrib_.vertices.size(); ++i)
      if (!std::isfinite(attrib_.vertices[i]))
        fail(path_, "vertex " + std::to_string(i / 3 + 1) + " is not finite");
    if (!attrib_.colors.empty() && attrib_.colors.size() != attrib_.vertices.size())
      attrib_.colors.clear();  // colours on only some vertices: ignore them
    if (!attrib_.colors.empty()) scene_.colors.reserve(attrib_.vertices.size() / 3);
    size_t skipped_lines = 0;
    std::vector<glm::dvec3> corners;
    for (size_t s = 0; s < shapes_.size(); ++s) {
      const tinyobj::mesh_t& mesh = shapes_[s].mesh;
      skipped_lines += shapes_[s].lines.num_line_vertices.size() + shapes_[s].points.indices.size();
      size_t offset = 0;
      for (size_t f = 0; f < mesh.num_face_vertices.size(); ++f) {
        const size_t n = mesh.num_face_vertices[f];
        // The per-face count is a byte in tinyobjloader; a longer polygon desynchronises it.
        if (offset + n > mesh.indices.size())
          fail(path_, "shape " + std::to_string(s) + " face " + std::to_string(f) +
                          ": malformed polygon (more than 255 corners?)");
        corners.clear();
        for (size_t k = 0; k < n; ++k) {
          const tinyobj::index_t& c = mesh.indices[offset + k];
          check_corner(c, s, f);
          const size_t v = size_t(c.vertex_index);
          corners.emplace_back(attrib_.vertices[3 * v], attrib_.vertices[3 * v + 1],
                               attrib_.vertices[3 * v + 2]);
        }
        const int material_id = f < mesh.material_ids.size() ? mesh.material_ids[f] : -1;
        const ResolvedMaterial& material = resolve(material_id);
        int scene_material = material.scene_material;
        if (material.textured) {
          bool all_uvs = true;
          for (size_t k = 0; k < n; ++k)
            all_uvs = all_uvs && mesh.indices[offset + k].texcoord_index >= 0;
          if (!all_uvs)
            scene_material = untextured_material(scene_, scene_material, untextured_cache_);
        }
        const std::vector<size_t> tris = triangulate(corners);
        check_triangle_limit(path_, "shape " + std::to_string(s) + " face " + std::to_string(f),
                             scene_.triangles.size(), tris.size() / 3, limits_);
        for (size_t t = 0; t + 2 < tris.size(); t += 3) {
          glm::uvec3 tri;
          for (int k = 0; k < 3; ++k)
            tri[k] = vertex(mesh.indices[offset + tris[t + size_t(k)]], material_id, material);
          scene_.triangles.push_back(tri);
          scene_.triangle_material.push_back(scene_material);
        }
        offset += n;
      }
    }
    if (skipped_lines > 0 && !scene_.triangles.empty())
      warn(std::to_string(skipped_lines) +
           " line or point elements skipped (only faces are printed)");
  }

  std::filesystem::path path_;
  Diagnostics& diagnostics_;
  const ModelLimits& limits_;
  MtlReader mtl_;
  tinyobj::attrib_t attrib_;
  std::vector<tinyobj::shape_t> shapes_;
  std::vector<tinyobj::material_t> materials_;
  Scene scene_;
  std::vector<ResolvedMaterial> resolved_;
  std::vector<bool> resolved_done_;
  std::vector<int> untextured_cache_;
  std::map<std::pair<std::string, bool>, int> texture_cache_;
  std::vector<std::string> texture_warnings_;
  std::unordered_map<VertexKey, uint32_t, VertexKeyHash> vertices_;
  bool any_normals_ = false;
  bool any_uvs_ = false;
};

}  // namespace

Scene load_obj(const std::filesystem::path& path, Diagnostics& diagnostics,
               const ModelLimits& limits) {
  try {
    return ObjReader(path, diagnostics, limits).read();
  } catch (const std::bad_alloc&) {
    fail(path, "too large to load (out of memory)");
  } catch (const std::length_error&) {
    fail(path, "too large to load");
  }
}

}  // namespace unscatter
