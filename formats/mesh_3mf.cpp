// 3MF reader on lib3mf 1.8 (Debian's lib3mf-dev), through its C interface: the core
// specification's build items, mesh and components objects with their transforms, and the
// Materials and Properties extension's texture 2D groups, colour groups and base materials.
//
// lib3mf parses the XML and resolves the property references; everything it hands over is
// checked here (indices, texture ids, component depth) before use. 3MF has no normals, so the
// scene has none; its colours are sRGB bytes and its texture v points up (as OBJ's).
#include <Common/NMR_ErrorConst.h>
#include <Model/COM/NMR_DLLInterfaces.h>
#include <zip.h>

#include <array>
#include <cstring>
#include <glm/mat4x4.hpp>
#include <map>
#include <string>
#include <vector>

#include "core/common/error.h"
#include "formats/mesh_io.h"
#include "formats/mesh_io_detail.h"

namespace unscatter {

using namespace mesh_detail;

namespace {

/// Components may nest (a components object of components objects); deeper than this is a
/// reference cycle lib3mf did not catch, or a file built to make the reader recurse forever.
constexpr int kMaxComponentDepth = 32;
/// Uncompressed bytes a package may hold before lib3mf is asked to parse it: a 3MF is a zip,
/// and a small file can claim gigabytes of XML (a zip bomb).
constexpr std::uint64_t kMaxPackageBytes = std::uint64_t(4) << 30;
/// The largest expansion deflate can encode (258-byte matches of 2 bits each, about 1032:1).
constexpr std::uint64_t kMaxDeflateRatio = 1032;

/// One lib3mf object, released when the wrapper goes out of scope.
class Handle {
 public:
  Handle() = default;
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() {
    if (p_ != nullptr) NMR::lib3mf_release(p_);
  }
  NMR::PLib3MFBase** out() { return &p_; }
  NMR::PLib3MFBase* get() const { return p_; }

 private:
  NMR::PLib3MFBase* p_ = nullptr;
};

// Refuses a package whose entries would unpack to more than kMaxPackageBytes, or that is not
// a zip at all, with the file named; lib3mf's own messages for these are less clear.
void check_package(const std::filesystem::path& path) {
  int error = 0;
  zip_t* archive = zip_open(path.c_str(), ZIP_RDONLY, &error);
  if (archive == nullptr) fail(path, "not a 3MF package (not a zip archive)");
  std::uint64_t total = 0;
  std::string implausible;
  const zip_int64_t entries = zip_get_num_entries(archive, 0);
  for (zip_int64_t i = 0; i < entries && implausible.empty(); ++i) {
    zip_stat_t stat;
    if (zip_stat_index(archive, zip_uint64_t(i), 0, &stat) != 0 || !(stat.valid & ZIP_STAT_SIZE))
      continue;
    total += stat.size;
    // lib3mf allocates an entry's stated size before inflating it, so a corrupt size field
    // would cost that memory. Deflate expands at most 1032:1; a stored entry not at all.
    if ((stat.valid & ZIP_STAT_COMP_SIZE) && (stat.valid & ZIP_STAT_COMP_METHOD)) {
      const std::uint64_t most = stat.comp_method == ZIP_CM_STORE
                                     ? stat.comp_size
                                     : kMaxDeflateRatio * stat.comp_size + 1024;
      if (stat.size > most)
        implausible = "entry '" + library_message(stat.name ? stat.name : "?") + "' claims " +
                      std::to_string(stat.size) + " bytes from " + std::to_string(stat.comp_size) +
                      " compressed, more than its compression can hold (corrupt)";
    }
  }
  zip_discard(archive);
  if (!implausible.empty()) fail(path, implausible);
  if (total > kMaxPackageBytes)
    fail(path, "the package unpacks to " + std::to_string(total >> 20) + " MiB, more than the " +
                   std::to_string(kMaxPackageBytes >> 20) + " MiB a model may hold");
}

/// Mm per model unit for lib3mf's eModelUnit.
double unit_mm(DWORD unit) {
  switch (unit) {
    case NMR::MODELUNIT_MICROMETER:
      return 0.001;
    case NMR::MODELUNIT_CENTIMETER:
      return 10.0;
    case NMR::MODELUNIT_INCH:
      return 25.4;
    case NMR::MODELUNIT_FOOT:
      return 304.8;
    case NMR::MODELUNIT_METER:
      return 1000.0;
    default:
      return 1.0;
  }
}

// 3MF's 3 x 4 matrix (x'_j = sum_i f[j][i] p_i + f[j][3]) as an affine glm matrix.
glm::dmat4 to_matrix(const NMR::MODELTRANSFORM& t) {
  glm::dmat4 m(1.0);
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 4; ++i) m[i][j] = double(t.m_fFields[j][i]);
  return m;
}

/// What one triangle corner shows besides its position.
struct CornerLook {
  glm::vec2 uv{0.0f};
  std::array<BYTE, 3> srgb{255, 255, 255};
  bool operator==(const CornerLook& o) const {
    return std::memcmp(&uv, &o.uv, sizeof uv) == 0 && srgb == o.srgb;
  }
};

class Reader {
 public:
  Reader(const std::filesystem::path& path, Diagnostics& diagnostics, const ModelLimits& limits)
      : path_(path), diagnostics_(diagnostics), limits_(limits) {}

  Scene read() {
    check_input_file(path_);
    check_package(path_);
    check(NMR::lib3mf_createmodel(model_.out()), nullptr, "cannot create a lib3mf model");
    Handle reader;
    check(NMR::lib3mf_model_queryreader(model_.get(), "3mf", reader.out()), model_.get(),
          "cannot create a 3MF reader");
    check(NMR::lib3mf_reader_readfromfileutf8(reader.get(), path_.string().c_str()), reader.get(),
          "cannot read the package");
    report_reader_warnings(reader.get());

    DWORD unit = NMR::MODELUNIT_MILLIMETER;
    check(NMR::lib3mf_model_getunit(model_.get(), &unit), model_.get(), "cannot read the unit");
    scene_.native_unit_mm = unit_mm(unit);
    scene_.source_path = path_.string();

    Handle items;
    check(NMR::lib3mf_model_getbuilditems(model_.get(), items.out()), model_.get(),
          "cannot list the build items");
    int item_number = 0;
    for (;;) {
      BOOL has_next = false;
      check(NMR::lib3mf_builditemiterator_movenext(items.get(), &has_next), items.get(),
            "cannot list the build items");
      if (!has_next) break;
      Handle item, object;
      const std::string element = "build item " + std::to_string(item_number++);
      check(NMR::lib3mf_builditemiterator_getcurrent(items.get(), item.out()), items.get(),
            element);
      check(NMR::lib3mf_builditem_getobjectresource(item.get(), object.out()), item.get(),
            element + ": no object");
      NMR::MODELTRANSFORM transform;
      check(NMR::lib3mf_builditem_getobjecttransform(item.get(), &transform), item.get(),
            element + ": transform");
      add_object(object.get(), to_matrix(transform), 0, element);
    }
    if (item_number == 0) fail(path_, "the build has no items (nothing to print)");
    if (scene_.triangles.empty()) fail(path_, "no triangles in the build's objects");
    finish_colors();
    return std::move(scene_);
  }

 private:
  // Throws InputError "<file>: <what>: <lib3mf's message>" unless `result` is LIB3MF_OK.
  void check(HRESULT result, NMR::PLib3MFBase* instance, const std::string& what) {
    if (result == LIB3MF_OK) return;
    std::string message;
    if (instance != nullptr) {
      DWORD code = 0;
      LPCSTR text = nullptr;
      if (NMR::lib3mf_getlasterror(instance, &code, &text) == LIB3MF_OK && text != nullptr &&
          *text != '\0')
        message = library_message(text);
    }
    if (message.empty()) message = "lib3mf error " + std::to_string(std::uint32_t(result));
    fail(path_, what + ": " + message);
  }

  // lib3mf's warnings, but for the missing object default property, which many writers omit
  // (the 3MF Consortium's own samples) and which only means white where a triangle has none.
  void report_reader_warnings(NMR::PLib3MFModelReader* reader) {
    DWORD count = 0;
    if (NMR::lib3mf_reader_getwarningcount(reader, &count) != LIB3MF_OK) return;
    DWORD reported = 0;
    std::string first;
    for (DWORD i = 0; i < count; ++i) {
      DWORD code = 0;
      ULONG needed = 0;
      if (NMR::lib3mf_reader_getwarningutf8(reader, i, &code, nullptr, 0, &needed) != LIB3MF_OK ||
          code == NMR_ERROR_MISSINGDEFAULTPID)
        continue;
      if (++reported > 1) continue;
      std::vector<char> text(size_t(needed) + 1, '\0');
      if (NMR::lib3mf_reader_getwarningutf8(reader, i, &code, text.data(), needed + 1, &needed) ==
          LIB3MF_OK)
        first = library_message(text.data());
    }
    if (reported == 0) return;
    diagnostics_.warn(file_label(path_) + ": lib3mf reported " + std::to_string(reported) +
                      (reported == 1 ? " warning" : " warnings") +
                      (first.empty() ? "" : " (first: " + first + ")"));
  }

  std::string object_label(NMR::PLib3MFModelObjectResource* object) {
    DWORD id = 0;
    NMR::lib3mf_resource_getresourceid(object, &id);
    return "object " + std::to_string(id);
  }

  void add_object(NMR::PLib3MFModelObjectResource* object, const glm::dmat4& transform, int depth,
                  const std::string& via) {
    const std::string element = via + " -> " + object_label(object);
    if (depth > kMaxComponentDepth)
      fail(path_, element + ": components nested more than " + std::to_string(kMaxComponentDepth) +
                      " deep (a reference cycle?)");
    DWORD type = NMR::MODELOBJECTTYPE_MODEL;
    check(NMR::lib3mf_object_gettype(object, &type), object, element);
    if (type == NMR::MODELOBJECTTYPE_SUPPORT || type == NMR::MODELOBJECTTYPE_SOLIDSUPPORT) {
      diagnostics_.warn(file_label(path_) + ": " + element +
                        " is a support object; not printed (the printer adds its own support)");
      return;
    }
    BOOL is_mesh = false, is_components = false;
    check(NMR::lib3mf_object_ismeshobject(object, &is_mesh), object, element);
    check(NMR::lib3mf_object_iscomponentsobject(object, &is_components), object, element);
    if (is_mesh) {
      add_mesh(object, transform, element);
      return;
    }
    if (!is_components) fail(path_, element + ": neither a mesh nor a components object");
    DWORD count = 0;
    check(NMR::lib3mf_componentsobject_getcomponentcount(object, &count), object, element);
    for (DWORD c = 0; c < count; ++c) {
      const std::string part = element + " component " + std::to_string(c);
      Handle component, target;
      check(NMR::lib3mf_componentsobject_getcomponent(object, c, component.out()), object, part);
      check(NMR::lib3mf_component_getobjectresource(component.get(), target.out()), component.get(),
            part + ": no object");
      NMR::MODELTRANSFORM local;
      check(NMR::lib3mf_component_gettransform(component.get(), &local), component.get(),
            part + ": transform");
      // A component's transform places it in its parent's frame, which the parent's own
      // transform then places.
      add_object(target.get(), transform * to_matrix(local), depth + 1, part);
    }
  }

  void add_mesh(NMR::PLib3MFModelMeshObject* mesh, const glm::dmat4& transform,
                const std::string& element) {
    DWORD vertex_count = 0, triangle_count = 0;
    check(NMR::lib3mf_meshobject_getvertexcount(mesh, &vertex_count), mesh, element);
    check(NMR::lib3mf_meshobject_gettrianglecount(mesh, &triangle_count), mesh, element);
    // Instances count again: the limit is on the scene the build makes.
    check_triangle_limit(path_, element, scene_.triangles.size(), triangle_count, limits_);
    if (triangle_count == 0) return;
    std::vector<NMR::MODELMESHVERTEX> vertices(vertex_count);
    std::vector<NMR::MODELMESHTRIANGLE> triangles(triangle_count);
    DWORD got = 0;
    if (vertex_count > 0)
      check(NMR::lib3mf_meshobject_getvertices(mesh, vertices.data(), vertex_count, &got), mesh,
            element + ": vertices");
    check(NMR::lib3mf_meshobject_gettriangleindices(mesh, triangles.data(), triangle_count, &got),
          mesh, element + ": triangles");

    // Positions in the build's frame, computed once per mesh vertex.
    std::vector<glm::vec3> placed(vertex_count);
    for (DWORD v = 0; v < vertex_count; ++v) {
      const float* p = vertices[v].m_fPosition;
      const glm::dvec4 world = transform * glm::dvec4(p[0], p[1], p[2], 1.0);
      placed[v] = glm::vec3(world);
      if (!std::isfinite(placed[v].x) || !std::isfinite(placed[v].y) || !std::isfinite(placed[v].z))
        fail(path_, element + " vertex " + std::to_string(v) + ": position is not finite");
    }

    Handle properties;
    check(NMR::lib3mf_meshobject_createpropertyhandler(mesh, properties.out()), mesh,
          element + ": properties");
    // Scene vertices made from each mesh vertex, one per distinct look, so that corners that
    // agree keep sharing a vertex.
    std::vector<std::vector<std::pair<CornerLook, std::uint32_t>>> made(vertex_count);
    for (DWORD t = 0; t < triangle_count; ++t) {
      const std::string where = element + " triangle " + std::to_string(t);
      const DWORD* index = triangles[t].m_nIndices;
      for (int c = 0; c < 3; ++c)
        if (index[c] >= vertex_count)
          fail(path_, where + ": vertex index " + std::to_string(index[c]) + " out of range (" +
                          std::to_string(vertex_count) + " vertices)");
      std::array<CornerLook, 3> look;
      const int material = triangle_look(properties.get(), t, where, look);
      glm::uvec3 tri;
      for (int c = 0; c < 3; ++c) {
        auto& variants = made[index[c]];
        std::uint32_t id = 0;
        bool found = false;
        for (const auto& [seen, scene_index] : variants)
          if (seen == look[size_t(c)]) {
            id = scene_index;
            found = true;
            break;
          }
        if (!found) {
          id = std::uint32_t(scene_.positions.size());
          scene_.positions.push_back(placed[index[c]]);
          uvs_.push_back(look[size_t(c)].uv);
          srgb_.push_back(look[size_t(c)].srgb);
          variants.emplace_back(look[size_t(c)], id);
        }
        tri[c] = id;
      }
      scene_.triangles.push_back(tri);
      scene_.triangle_material.push_back(material);
    }
  }

  // The look of triangle `t`'s corners; returns its scene material.
  int triangle_look(NMR::PLib3MFPropertyHandler* properties, DWORD t, const std::string& where,
                    std::array<CornerLook, 3>& look) {
    NMR::eModelPropertyType type = NMR::MODELPROPERTYTYPE_NONE;
    check(NMR::lib3mf_propertyhandler_getpropertytype(properties, t, &type), properties, where);
    switch (type) {
      case NMR::MODELPROPERTYTYPE_COLOR: {
        NMR::MODELMESH_TRIANGLECOLOR_SRGB colors;
        check(NMR::lib3mf_propertyhandler_getcolor(properties, t, &colors), properties,
              where + ": colour");
        for (int c = 0; c < 3; ++c) {
          const NMR::MODELMESHCOLOR_SRGB& rgba = colors.m_Colors[c];
          look[size_t(c)].srgb = {rgba.m_Red, rgba.m_Green, rgba.m_Blue};
        }
        any_color_ = true;
        return plain_material();
      }
      case NMR::MODELPROPERTYTYPE_BASEMATERIALS: {
        DWORD group = 0, index = 0;
        check(NMR::lib3mf_propertyhandler_getbasematerial(properties, t, &group, &index),
              properties, where + ": base material");
        const std::array<BYTE, 3> srgb = base_material_color(group, index, where);
        for (CornerLook& corner : look) corner.srgb = srgb;
        any_color_ = true;
        return plain_material();
      }
      case NMR::MODELPROPERTYTYPE_TEXCOORD2D: {
        NMR::MODELMESHTEXTURE2D coords;
        check(NMR::lib3mf_propertyhandler_gettexture(properties, t, &coords), properties,
              where + ": texture coordinates");
        const int texture = texture_for(coords.m_nTextureID, where);
        for (int c = 0; c < 3; ++c) {
          if (!std::isfinite(coords.m_fU[c]) || !std::isfinite(coords.m_fV[c]))
            fail(path_, where + ": texture coordinate is not finite");
          // 3MF's v runs up from the image's lower edge; the scene keeps glTF's v down.
          look[size_t(c)].uv = glm::vec2(coords.m_fU[c], 1.0f - coords.m_fV[c]);
        }
        any_uv_ = any_uv_ || texture >= 0;
        return texture >= 0 ? textured_material(texture) : plain_material();
      }
      default:
        // Composite and multi-properties (lib3mf 1.8 does not expose their mixtures): shown
        // as the default white, once noted.
        if (type != NMR::MODELPROPERTYTYPE_NONE && !warned_composite_) {
          diagnostics_.warn(file_label(path_) + ": " + where +
                            " uses composite materials, which this reader does not mix; "
                            "printed white");
          warned_composite_ = true;
        }
        return plain_material();
    }
  }

  std::array<BYTE, 3> base_material_color(DWORD group, DWORD index, const std::string& where) {
    Handle materials;
    check(NMR::lib3mf_model_getbasematerialbyid(model_.get(), group, materials.out()), model_.get(),
          where + ": base material group " + std::to_string(group));
    DWORD count = 0;
    check(NMR::lib3mf_basematerial_getcount(materials.get(), &count), materials.get(), where);
    if (index >= count)
      fail(path_, where + ": base material " + std::to_string(index) + " out of range (group " +
                      std::to_string(group) + " has " + std::to_string(count) + ")");
    BYTE r = 255, g = 255, b = 255, a = 255;
    check(NMR::lib3mf_basematerial_getdisplaycolor(materials.get(), index, &r, &g, &b, &a),
          materials.get(), where + ": display colour");
    return {r, g, b};
  }

  // Scene texture for 3MF texture resource `id`, decoded on first use. An image that cannot be
  // decoded is an error, or with --allow-missing-textures a warning and -1: the triangles
  // show white.
  int texture_for(DWORD id, const std::string& where) {
    const auto known = texture_of_resource_.find(id);
    if (known != texture_of_resource_.end()) return known->second;
    int result = -1;
    try {
      Handle texture, attachment;
      check(NMR::lib3mf_model_gettexture2dbyid(model_.get(), id, texture.out()), model_.get(),
            where + ": no texture " + std::to_string(id));
      check(NMR::lib3mf_texture2d_getattachment(texture.get(), attachment.out()), texture.get(),
            where + ": the texture has no image");
      ULONG64 size = 0;
      check(NMR::lib3mf_attachment_getstreamsize(attachment.get(), &size), attachment.get(), where);
      if (size > kMaxPackageBytes) fail(path_, where + ": texture image too large");
      std::string bytes(size_t(size), '\0');
      if (size > 0)
        check(NMR::lib3mf_attachment_writetobuffer(attachment.get(),
                                                   reinterpret_cast<BYTE*>(bytes.data()), size),
              attachment.get(), where + ": the texture's image");
      // Named by its part in the package (lib3mf renumbers resource ids); decoded as PNG or
      // JPEG by its bytes, whatever its content type says.
      const std::string name = file_label(path_) + "#" + texture_path(texture.get());
      Texture decoded = decode_texture_image(bytes, name, limits_.max_texture_pixels);
      NMR::eModelTextureTileStyle tile_u = NMR::MODELTEXTURETILESTYLE_WRAP;
      NMR::eModelTextureTileStyle tile_v = NMR::MODELTEXTURETILESTYLE_WRAP;
      check(NMR::lib3mf_texture2d_gettilestyleuv(texture.get(), &tile_u, &tile_v), texture.get(),
            where);
      decoded.wrap_s = wrap_mode(tile_u);
      decoded.wrap_t = wrap_mode(tile_v);
      scene_.textures.push_back(std::move(decoded));
      result = int(scene_.textures.size()) - 1;
    } catch (const InputError& error) {
      // Errors name the file first, as every reader's do; the image's own name may not.
      std::string problem = error.what();
      if (problem.rfind(file_label(path_) + ": ", 0) != 0)
        problem = file_label(path_) + ": " + problem;
      diagnostics_.warn(unusable_texture(problem, limits_, "printing its triangles white"));
    }
    texture_of_resource_[id] = result;
    return result;
  }

  std::string texture_path(NMR::PLib3MFModelTexture2D* texture) {
    ULONG needed = 0;
    if (NMR::lib3mf_texture2d_getpathutf8(texture, nullptr, 0, &needed) != LIB3MF_OK)
      return "texture";
    std::vector<char> text(size_t(needed) + 1, '\0');
    if (NMR::lib3mf_texture2d_getpathutf8(texture, text.data(), needed + 1, &needed) != LIB3MF_OK)
      return "texture";
    return library_message(text.data());
  }

  static TextureWrap wrap_mode(NMR::eModelTextureTileStyle style) {
    switch (style) {
      case NMR::MODELTEXTURETILESTYLE_MIRROR:
        return TextureWrap::MirroredRepeat;
      // "none" shows nothing outside [0,1]; the nearest edge is the closest a print can show.
      case NMR::MODELTEXTURETILESTYLE_CLAMP:
      case NMR::MODELTEXTURETILESTYLE_NONE:
        return TextureWrap::ClampToEdge;
      default:
        return TextureWrap::Repeat;
    }
  }

  int plain_material() {
    if (plain_material_ < 0) {
      SurfaceMaterial material;
      material.name = "3mf";
      scene_.materials.push_back(material);
      plain_material_ = int(scene_.materials.size()) - 1;
    }
    return plain_material_;
  }

  int textured_material(int texture) {
    const auto known = material_of_texture_.find(texture);
    if (known != material_of_texture_.end()) return known->second;
    SurfaceMaterial material;
    material.name = scene_.textures[size_t(texture)].source;
    material.texture = texture;
    scene_.materials.push_back(material);
    material_of_texture_[texture] = int(scene_.materials.size()) - 1;
    return material_of_texture_[texture];
  }

  // Attribute arrays are all or nothing: kept only when some triangle uses them.
  void finish_colors() {
    if (any_uv_) scene_.uvs = std::move(uvs_);
    if (any_color_) {
      scene_.colors.reserve(srgb_.size());
      const auto& table = srgb8_table();
      for (const auto& c : srgb_) scene_.colors.emplace_back(table[c[0]], table[c[1]], table[c[2]]);
    }
  }

  const std::filesystem::path& path_;
  Diagnostics& diagnostics_;
  const ModelLimits& limits_;
  Handle model_;
  Scene scene_;
  std::vector<glm::vec2> uvs_;
  std::vector<std::array<BYTE, 3>> srgb_;
  std::map<DWORD, int> texture_of_resource_;
  std::map<int, int> material_of_texture_;
  int plain_material_ = -1;
  bool any_uv_ = false, any_color_ = false, warned_composite_ = false;
};

}  // namespace

Scene load_3mf(const std::filesystem::path& path, Diagnostics& diagnostics,
               const ModelLimits& limits) {
  return Reader(path, diagnostics, limits).read();
}

}  // namespace unscatter
