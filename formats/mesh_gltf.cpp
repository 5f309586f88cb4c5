// glTF 2.0 reader (.gltf and .glb) on top of tinygltf. tinygltf parses the JSON, the buffers
// and decodes the images; everything it hands over is validated here before use, because a
// corrupt file must end in an InputError, never in an out-of-bounds read.
#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_NO_STB_IMAGE_WRITE  // libstb provides stb_image; nothing here writes images
#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <limits>
#include <map>
#include <new>

#include "core/common/error.h"
#include "formats/mesh_io.h"
#include "formats/mesh_io_detail.h"

namespace unscatter {

namespace {

using namespace mesh_detail;

/// What the image callback needs: the model being filled (its buffers are parsed before the
/// images) and a place for the reasons of images that could not be decoded, by image index.
struct ImageContext {
  const tinygltf::Model* model = nullptr;
  std::uint64_t max_pixels = 0;
  std::map<int, std::string> failures;
};

/// True when [bytes, bytes + size) lies inside one of the model's buffers.
bool inside_buffers(const tinygltf::Model& model, const unsigned char* bytes, int size) {
  const auto address = reinterpret_cast<uintptr_t>(bytes);
  for (const tinygltf::Buffer& buffer : model.buffers) {
    const auto begin = reinterpret_cast<uintptr_t>(buffer.data.data());
    if (address >= begin && address - begin <= buffer.data.size() &&
        size_t(size) <= buffer.data.size() - (address - begin))
      return true;
  }
  return false;
}

/// tinygltf's image callback: decodes with tinygltf's own stb-based loader, but turns a failure
/// into an empty image plus a note instead of failing the whole model, so that an undecodable
/// texture costs a warning and the factor colour rather than the print. tinygltf does not check
/// that an image's buffer view lies inside its buffer, so that is checked here before stb
/// reads a byte.
bool load_image_leniently(tinygltf::Image* image, const int image_index, std::string* err,
                          std::string* warn, int req_width, int req_height,
                          const unsigned char* bytes, int size, void* user_data) {
  (void)err;
  auto& context = *static_cast<ImageContext*>(user_data);
  std::string reason;
  int width = 0, height = 0, components = 0;
  if (size <= 0) {
    reason = "no image data";
  } else if (image->bufferView >= 0 && !inside_buffers(*context.model, bytes, size)) {
    reason = "buffer view " + std::to_string(image->bufferView) + " exceeds its buffer";
  } else if (stbi_info_from_memory(bytes, size, &width, &height, &components) &&
             std::uint64_t(width) * std::uint64_t(height) > context.max_pixels) {
    // Read from the header before stb allocates the pixels.
    reason = "image too large (" + std::to_string(width) + "x" + std::to_string(height) +
             ", more than the limit of " + std::to_string(context.max_pixels) +
             " pixels; raise it with --max-texture-pixels)";
  } else if (tinygltf::LoadImageData(image, image_index, &reason, warn, req_width, req_height,
                                     bytes, size, nullptr)) {
    return true;
  }
  image->image.clear();
  image->width = image->height = 0;
  context.failures[image_index] = library_message(reason.empty() ? "unknown error" : reason);
  return true;
}

/// Extensions whose absence would not change geometry or base colour.
bool extension_supported(const std::string& name) {
  return name == "KHR_texture_transform" || name == "KHR_mesh_quantization" ||
         name.rfind("KHR_materials_", 0) == 0;
}

/// An affine map of texture coordinates (KHR_texture_transform): uv' = m * (u, v, 1).
struct UvTransform {
  glm::dmat3 m{1.0};
  bool identity = true;
  glm::vec2 apply(glm::vec2 uv) const {
    if (identity) return uv;
    const glm::dvec3 r = m * glm::dvec3(uv, 1.0);
    return glm::vec2(r);
  }
};

/// What a primitive needs to know about its glTF material.
struct ResolvedMaterial {
  int scene_material = -1;  ///< index into Scene::materials, -1 for none
  bool textured = false;    ///< the scene material has a usable texture
  int texcoord = 0;         ///< TEXCOORD_n set of the base colour texture
  UvTransform transform;
};

/// Components of one element of an accessor type, 0 if unknown.
int type_components(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR:
      return 1;
    case TINYGLTF_TYPE_VEC2:
      return 2;
    case TINYGLTF_TYPE_VEC3:
      return 3;
    case TINYGLTF_TYPE_VEC4:
    case TINYGLTF_TYPE_MAT2:
      return 4;
    case TINYGLTF_TYPE_MAT3:
      return 9;
    case TINYGLTF_TYPE_MAT4:
      return 16;
    default:
      return 0;
  }
}

/// Bytes of one component, 0 if the component type is unknown.
int component_bytes(int component_type) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return 2;
    case TINYGLTF_COMPONENT_TYPE_INT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return 4;
    default:
      return 0;
  }
}

/// One component at `p` as a double, normalized to [0,1] / [-1,1] when asked (glTF 3.11).
double read_component(const unsigned char* p, int component_type, bool normalized) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      int8_t v;
      std::memcpy(&v, p, 1);
      return normalized ? std::max(double(v) / 127.0, -1.0) : double(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: {
      uint8_t v;
      std::memcpy(&v, p, 1);
      return normalized ? double(v) / 255.0 : double(v);
    }
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      int16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? std::max(double(v) / 32767.0, -1.0) : double(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? double(v) / 65535.0 : double(v);
    }
    case TINYGLTF_COMPONENT_TYPE_INT: {
      int32_t v;
      std::memcpy(&v, p, 4);
      return double(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      uint32_t v;
      std::memcpy(&v, p, 4);
      return normalized ? double(v) / 4294967295.0 : double(v);
    }
    default: {
      float v;
      std::memcpy(&v, p, 4);
      return double(v);
    }
  }
}

/// Reads one model into a Scene; one instance per load.
class GltfReader {
 public:
  GltfReader(const std::filesystem::path& path, Diagnostics& diagnostics, const ModelLimits& limits)
      : path_(path), diagnostics_(diagnostics), limits_(limits) {}

  Scene read() {
    check_input_file(path_);
    parse();
    scene_.source_path = path_.string();
    scene_.native_unit_mm = 1000.0;  // glTF lengths are metres
    material_cache_.assign(model_.materials.size(), {});
    material_resolved_.assign(model_.materials.size(), false);
    texture_cache_.assign(model_.textures.size(), -2);
    walk_scene();
    if (scene_.triangles.empty()) fail(path_, "no triangles");
    // Attributes only some primitives have were padded with neutral values; attributes no
    // primitive has are dropped, as Scene expects.
    if (!any_normals_) scene_.normals.clear();
    if (!any_uvs_) scene_.uvs.clear();
    if (!any_colors_) scene_.colors.clear();
    if (scene_.materials.empty()) scene_.triangle_material.clear();
    return std::move(scene_);
  }

 private:
  void warn(const std::string& message) {
    diagnostics_.warn(file_label(path_) + ": " + one_line(message));
  }
  [[noreturn]] void fail_at(const std::string& element, const std::string& problem) {
    fail(path_, element + ": " + problem);
  }

  void parse() {
    char magic[4] = {};
    {
      std::ifstream probe(path_, std::ios::binary);
      probe.read(magic, 4);
    }
    // Sniff rather than trust the extension: a .gltf that is really a GLB still loads.
    const bool binary = std::memcmp(magic, "glTF", 4) == 0;
    tinygltf::TinyGLTF loader;
    image_context_.model = &model_;
    image_context_.max_pixels = limits_.max_texture_pixels;
    loader.SetImageLoader(load_image_leniently, &image_context_);
    std::string err, warn_text;
    bool ok = false;
    try {
      ok = binary ? loader.LoadBinaryFromFile(&model_, &err, &warn_text, path_.string())
                  : loader.LoadASCIIFromFile(&model_, &err, &warn_text, path_.string());
    } catch (const std::bad_alloc&) {
      throw;
    } catch (const std::exception& e) {
      // tinygltf's JSON library may throw on malformed values.
      err = e.what();
      ok = false;
    }
    if (!ok) {
      if (err.empty()) err = "unknown error";
      // A missing external buffer: name the path it was looked for at, which tinygltf does not.
      const std::string not_found = "File not found : ";
      if (err.rfind(not_found, 0) == 0) {
        std::string name = err.substr(not_found.size());
        name = name.substr(0, name.find('\n'));
        fail(path_, "buffer file '" + library_message(name) + "' not found (" +
                        (path_.parent_path() / name).string() + ")");
      }
      fail(path_, std::string(binary ? "truncated or corrupt glTF binary: "
                                     : "truncated or corrupt glTF: ") +
                      library_message(err));
    }
    // Image problems are reported per texture below, more precisely than tinygltf does.
    std::string line;
    for (size_t start = 0; start < warn_text.size();) {
      size_t end = warn_text.find('\n', start);
      if (end == std::string::npos) end = warn_text.size();
      line = warn_text.substr(start, end - start);
      start = end + 1;
      if (line.empty() || line.find("image") != std::string::npos ||
          line.find("File not found") != std::string::npos)
        continue;
      warn("glTF: " + library_message(line));
    }
    for (const std::string& ext : model_.extensionsRequired)
      if (!extension_supported(ext))
        fail(path_, "requires glTF extension '" + ext + "', which is not supported");
  }

  // ---- node hierarchy ------------------------------------------------------------------

  glm::dmat4 local_transform(int index) {
    const tinygltf::Node& node = model_.nodes[size_t(index)];
    const std::string element = "node " + std::to_string(index);
    auto check = [&](const std::vector<double>& v, size_t n, const char* what) {
      if (!v.empty() && v.size() != n)
        fail_at(element, std::string(what) + " needs " + std::to_string(n) + " numbers");
      for (double x : v)
        if (!std::isfinite(x)) fail_at(element, std::string(what) + " is not finite");
    };
    check(node.matrix, 16, "matrix");
    check(node.translation, 3, "translation");
    check(node.rotation, 4, "rotation");
    check(node.scale, 3, "scale");
    if (node.matrix.size() == 16) return glm::make_mat4(node.matrix.data());  // column-major
    glm::dmat4 m(1.0);
    if (node.translation.size() == 3)
      m = glm::translate(m,
                         glm::dvec3(node.translation[0], node.translation[1], node.translation[2]));
    if (node.rotation.size() == 4) {
      // glTF stores (x, y, z, w); glm's constructor takes w first.
      glm::dquat q(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
      const double length = glm::length(q);
      if (length > 0.0) m = m * glm::mat4_cast(q / length);
    }
    if (node.scale.size() == 3)
      m = glm::scale(m, glm::dvec3(node.scale[0], node.scale[1], node.scale[2]));
    return m;
  }

  void walk_node(int index, const glm::dmat4& parent, int depth) {
    if (index < 0 || size_t(index) >= model_.nodes.size())
      fail(path_, "node " + std::to_string(index) + " does not exist");
    // glTF nodes form trees; a cycle would recurse forever and heavy sharing could explode
    // the instance count, so both end in an error.
    if (on_path_[size_t(index)])
      fail_at("node " + std::to_string(index), "is its own ancestor (cycle in the hierarchy)");
    if (depth > 1000 || ++node_visits_ > 1000000)
      fail(path_, "node hierarchy too deep or too large");
    on_path_[size_t(index)] = true;
    const glm::dmat4 world = parent * local_transform(index);
    const tinygltf::Node& node = model_.nodes[size_t(index)];
    if (node.mesh >= 0) append_mesh(node.mesh, world);
    for (int child : node.children) walk_node(child, world, depth + 1);
    on_path_[size_t(index)] = false;
  }

  void walk_scene() {
    on_path_.assign(model_.nodes.size(), false);
    const glm::dmat4 identity(1.0);
    if (!model_.scenes.empty()) {
      int s = model_.defaultScene;
      if (s < 0 || size_t(s) >= model_.scenes.size()) s = 0;
      for (int root : model_.scenes[size_t(s)].nodes) walk_node(root, identity, 0);
      return;
    }
    // No scene: the model is a library of nodes or meshes; show all of it rather than nothing.
    if (!model_.nodes.empty()) {
      std::vector<bool> has_parent(model_.nodes.size(), false);
      for (const tinygltf::Node& node : model_.nodes)
        for (int child : node.children)
          if (child >= 0 && size_t(child) < has_parent.size()) has_parent[size_t(child)] = true;
      for (size_t i = 0; i < model_.nodes.size(); ++i)
        if (!has_parent[i]) walk_node(int(i), identity, 0);
      return;
    }
    for (size_t m = 0; m < model_.meshes.size(); ++m) append_mesh(int(m), identity);
  }

  // ---- accessors ---------------------------------------------------------------------

  /// Start and stride of `count` elements of `element_bytes` bytes at `offset` inside buffer
  /// view `view_index`, after checking that all of them lie inside the view and its buffer.
  const unsigned char* view_data(int view_index, size_t offset, size_t element_bytes, size_t count,
                                 size_t* stride, const std::string& element) {
    if (view_index < 0 || size_t(view_index) >= model_.bufferViews.size())
      fail_at(element, "buffer view " + std::to_string(view_index) + " does not exist");
    const tinygltf::BufferView& view = model_.bufferViews[size_t(view_index)];
    if (view.buffer < 0 || size_t(view.buffer) >= model_.buffers.size())
      fail_at(element, "buffer " + std::to_string(view.buffer) + " does not exist");
    const std::vector<unsigned char>& data = model_.buffers[size_t(view.buffer)].data;
    if (view.byteOffset > data.size() || view.byteLength > data.size() - view.byteOffset)
      fail_at(element, "buffer view " + std::to_string(view_index) + " exceeds buffer " +
                           std::to_string(view.buffer) + " (" + std::to_string(data.size()) +
                           " bytes)");
    *stride = view.byteStride > 0 ? view.byteStride : element_bytes;
    if (count > 0) {
      const size_t length = view.byteLength;
      // (count - 1) * stride + offset + element_bytes <= length, without overflow.
      if (offset > length || element_bytes > length - offset ||
          (count - 1) > (length - offset - element_bytes) / *stride)
        fail_at(element, std::to_string(count) + " elements exceed buffer view " +
                             std::to_string(view_index) + " (" + std::to_string(length) +
                             " bytes)");
    }
    return data.data() + view.byteOffset + offset;
  }

  /// All components of accessor `index` as doubles (count * components, normalized integers
  /// mapped to [0,1] or [-1,1]), sparse substitution applied. `allowed_types` lists the
  /// acceptable TINYGLTF_TYPE_ values.
  std::vector<double> read_accessor(int index, const std::string& element,
                                    std::initializer_list<int> allowed_types, int* components_out) {
    if (index < 0 || size_t(index) >= model_.accessors.size())
      fail_at(element, "accessor " + std::to_string(index) + " does not exist");
    const tinygltf::Accessor& a = model_.accessors[size_t(index)];
    const std::string where = element + " (accessor " + std::to_string(index) + ")";
    if (std::find(allowed_types.begin(), allowed_types.end(), a.type) == allowed_types.end())
      fail_at(where, "unexpected element type");
    const int components = type_components(a.type);
    const int bytes = component_bytes(a.componentType);
    if (bytes == 0) fail_at(where, "unknown component type " + std::to_string(a.componentType));
    const size_t element_bytes = size_t(components) * size_t(bytes);
    // Without a buffer view nothing bounds the count, and the zeros would be allocated.
    if (a.bufferView < 0 && a.count > (size_t(1) << 26)) fail_at(where, "count too large");
    size_t stride = 0;
    // Validated before allocating, so that the count is bounded by real bytes.
    const unsigned char* p = a.bufferView >= 0 ? view_data(a.bufferView, a.byteOffset,
                                                           element_bytes, a.count, &stride, where)
                                               : nullptr;
    std::vector<double> out(a.count * size_t(components), 0.0);
    if (p) {
      for (size_t i = 0; i < a.count; ++i)
        for (int c = 0; c < components; ++c)
          out[i * size_t(components) + size_t(c)] = read_component(
              p + i * stride + size_t(c) * size_t(bytes), a.componentType, a.normalized);
    }
    if (a.sparse.isSparse) {
      const std::string sparse_where = where + " sparse";
      if (a.sparse.count < 0 || size_t(a.sparse.count) > a.count)
        fail_at(sparse_where, "count " + std::to_string(a.sparse.count) + " out of range");
      const size_t n = size_t(a.sparse.count);
      const int index_type = a.sparse.indices.componentType;
      const int index_bytes = component_bytes(index_type);
      if (index_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
          index_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
          index_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
        fail_at(sparse_where, "indices must be unsigned integers");
      if (a.sparse.indices.byteOffset < 0 || a.sparse.values.byteOffset < 0)
        fail_at(sparse_where, "negative byte offset");
      size_t index_stride = 0, value_stride = 0;
      const unsigned char* ip =
          view_data(a.sparse.indices.bufferView, size_t(a.sparse.indices.byteOffset),
                    size_t(index_bytes), n, &index_stride, sparse_where + " indices");
      const unsigned char* vp =
          view_data(a.sparse.values.bufferView, size_t(a.sparse.values.byteOffset), element_bytes,
                    n, &value_stride, sparse_where + " values");
      // Sparse data is tightly packed whatever the view says.
      index_stride = size_t(index_bytes);
      value_stride = element_bytes;
      for (size_t k = 0; k < n; ++k) {
        const double target = read_component(ip + k * index_stride, index_type, false);
        if (target >= double(a.count))
          fail_at(sparse_where, "index " + std::to_string(size_t(target)) + " out of range (" +
                                    std::to_string(a.count) + " elements)");
        for (int c = 0; c < components; ++c)
          out[size_t(target) * size_t(components) + size_t(c)] = read_component(
              vp + k * value_stride + size_t(c) * size_t(bytes), a.componentType, a.normalized);
      }
    }
    if (components_out) *components_out = components;
    return out;
  }

  // ---- materials and textures --------------------------------------------------------

  /// A texture that cannot be used: an error unless --allow-missing-textures.
  void texture_problem(const std::string& problem) {
    diagnostics_.warn(unusable_texture(file_label(path_) + ": " + one_line(problem), limits_,
                                       "using the base colour factor"));
  }

  /// Scene texture index for glTF texture `index`, -1 when it has no usable image (warned
  /// about once).
  int scene_texture(int index) {
    if (index < 0 || size_t(index) >= model_.textures.size()) {
      texture_problem("texture " + std::to_string(index) + " does not exist");
      return -1;
    }
    int& cached = texture_cache_[size_t(index)];
    if (cached != -2) return cached;
    cached = -1;
    const tinygltf::Texture& gltf_texture = model_.textures[size_t(index)];
    const std::string element = "texture " + std::to_string(index);
    if (gltf_texture.source < 0 || size_t(gltf_texture.source) >= model_.images.size()) {
      texture_problem(element + " has no image in a supported format");
      return cached;
    }
    const int image_index = gltf_texture.source;
    const tinygltf::Image& image = model_.images[size_t(image_index)];
    const bool external = !image.uri.empty() && image.uri.rfind("data:", 0) != 0;
    const std::string name =
        external ? "'" + image.uri + "'" : "image " + std::to_string(image_index);
    if (image.image.empty()) {
      const auto failure = image_context_.failures.find(image_index);
      if (failure != image_context_.failures.end())
        texture_problem(element + ": " + name + " cannot be decoded (" + failure->second + ")");
      else if (external)
        texture_problem(element + ": image " + name + " not found (" +
                        (path_.parent_path() / image.uri).string() + ")");
      else
        texture_problem(element + ": " + name + " has no data");
      return cached;
    }
    Texture texture;
    texture.source =
        external ? image.uri : file_label(path_) + "#image " + std::to_string(image_index);
    const int w = image.width, h = image.height, channels = image.component;
    const int bytes = image.bits == 16 ? 2 : 1;
    if (w <= 0 || h <= 0 || channels < 1 || channels > 4 || (image.bits != 8 && image.bits != 16) ||
        image.image.size() < size_t(w) * size_t(h) * size_t(channels) * size_t(bytes)) {
      warn(element + ": " + name + " has an unusable pixel layout; using the base colour factor");
      return cached;
    }
    texture.width = w;
    texture.height = h;
    texture.texels.resize(size_t(w) * size_t(h));
    const auto& table = srgb8_table();
    auto value = [&](size_t i) {
      // Images hold sRGB-encoded base colour (glTF 3.9.2); the scene wants linear.
      if (bytes == 1) return table[image.image[i]];
      uint16_t v;
      std::memcpy(&v, &image.image[2 * i], 2);
      return srgb_decode(float(v) / 65535.0f);
    };
    for (size_t t = 0; t < texture.texels.size(); ++t) {
      const size_t i = t * size_t(channels);
      texture.texels[t] =
          channels >= 3 ? glm::vec3(value(i), value(i + 1), value(i + 2)) : glm::vec3(value(i));
    }
    if (channels == 2 || channels == 4) {  // alpha is linear coverage, not sRGB
      texture.alpha.resize(texture.texels.size());
      for (size_t t = 0; t < texture.alpha.size(); ++t) {
        const size_t i = t * size_t(channels) + size_t(channels - 1);
        uint16_t v = image.image[i];
        if (bytes == 2) std::memcpy(&v, &image.image[2 * i], 2);
        texture.alpha[t] = float(v) / (bytes == 2 ? 65535.0f : 255.0f);
      }
    }
    if (gltf_texture.sampler >= 0 && size_t(gltf_texture.sampler) < model_.samplers.size()) {
      auto wrap = [](int mode) {
        switch (mode) {
          case TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE:
            return TextureWrap::ClampToEdge;
          case TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT:
            return TextureWrap::MirroredRepeat;
          default:
            return TextureWrap::Repeat;
        }
      };
      texture.wrap_s = wrap(model_.samplers[size_t(gltf_texture.sampler)].wrapS);
      texture.wrap_t = wrap(model_.samplers[size_t(gltf_texture.sampler)].wrapT);
    }
    scene_.textures.push_back(std::move(texture));
    cached = int(scene_.textures.size()) - 1;
    return cached;
  }

  /// KHR_texture_transform of a texture reference (glTF extension spec: T * R * S).
  UvTransform texture_transform(const tinygltf::TextureInfo& info, int* texcoord,
                                const std::string& element) {
    UvTransform t;
    const auto ext = info.extensions.find("KHR_texture_transform");
    if (ext == info.extensions.end() || !ext->second.IsObject()) return t;
    const tinygltf::Value& v = ext->second;
    auto pair = [&](const char* key, glm::dvec2 fallback) {
      if (!v.Has(key)) return fallback;
      const tinygltf::Value& a = v.Get(key);
      if (!a.IsArray() || a.ArrayLen() != 2 || !a.Get(0).IsNumber() || !a.Get(1).IsNumber())
        fail_at(element, std::string("KHR_texture_transform ") + key + " needs 2 numbers");
      return glm::dvec2(a.Get(0).GetNumberAsDouble(), a.Get(1).GetNumberAsDouble());
    };
    const glm::dvec2 offset = pair("offset", glm::dvec2(0.0));
    const glm::dvec2 scale = pair("scale", glm::dvec2(1.0));
    double rotation = 0.0;
    if (v.Has("rotation")) {
      if (!v.Get("rotation").IsNumber())
        fail_at(element, "KHR_texture_transform rotation is not a number");
      rotation = v.Get("rotation").GetNumberAsDouble();
    }
    if (v.Has("texCoord") && v.Get("texCoord").IsNumber())
      *texcoord = v.Get("texCoord").GetNumberAsInt();
    if (!std::isfinite(offset.x + offset.y + scale.x + scale.y + rotation))
      fail_at(element, "KHR_texture_transform is not finite");
    const double c = std::cos(rotation), s = std::sin(rotation);
    // Column-major: u' = c*sx*u + s*sy*v + ox, v' = -s*sx*u + c*sy*v + oy.
    t.m =
        glm::dmat3(glm::dvec3(c * scale.x, -s * scale.x, 0.0),
                   glm::dvec3(s * scale.y, c * scale.y, 0.0), glm::dvec3(offset.x, offset.y, 1.0));
    t.identity = offset == glm::dvec2(0.0) && scale == glm::dvec2(1.0) && rotation == 0.0;
    return t;
  }

  const ResolvedMaterial& resolve_material(int index) {
    static const ResolvedMaterial none;
    if (index < 0) return none;
    ResolvedMaterial& r = material_cache_[size_t(index)];
    if (material_resolved_[size_t(index)]) return r;
    material_resolved_[size_t(index)] = true;
    const tinygltf::Material& m = model_.materials[size_t(index)];
    const std::string element = "material " + std::to_string(index);
    SurfaceMaterial material;
    material.name = m.name.empty() ? element : m.name;
    const std::vector<double>& f = m.pbrMetallicRoughness.baseColorFactor;
    if (f.size() >= 3) {
      for (int c = 0; c < 3; ++c) {
        const double x = f[size_t(c)];
        if (!std::isfinite(x)) fail_at(element, "baseColorFactor is not finite");
        material.base_color_factor[c] = float(std::clamp(x, 0.0, 1.0));
      }
    }
    if (m.alphaMode == "MASK") {
      if (!std::isfinite(m.alphaCutoff)) fail_at(element, "alphaCutoff is not finite");
      material.alpha_cutoff = float(std::clamp(m.alphaCutoff, 0.0, 1.0));
      if (f.size() >= 4 && std::isfinite(f[3]))
        material.base_alpha = float(std::clamp(f[3], 0.0, 1.0));
    } else if (m.alphaMode == "BLEND") {
      warn(element + ": alphaMode BLEND is printed opaque (a print has no partial coverage)");
    }
    const tinygltf::TextureInfo& info = m.pbrMetallicRoughness.baseColorTexture;
    if (info.index >= 0) {
      r.texcoord = info.texCoord;
      r.transform = texture_transform(info, &r.texcoord, element);
      material.texture = scene_texture(info.index);
      r.textured = material.texture >= 0;
    }
    scene_.materials.push_back(material);
    r.scene_material = int(scene_.materials.size()) - 1;
    return r;
  }

  // ---- primitives --------------------------------------------------------------------

  void append_mesh(int mesh_index, const glm::dmat4& world) {
    if (mesh_index < 0 || size_t(mesh_index) >= model_.meshes.size())
      fail(path_, "mesh " + std::to_string(mesh_index) + " does not exist");
    const tinygltf::Mesh& mesh = model_.meshes[size_t(mesh_index)];
    for (size_t p = 0; p < mesh.primitives.size(); ++p)
      append_primitive(mesh.primitives[p],
                       "mesh " + std::to_string(mesh_index) + " primitive " + std::to_string(p),
                       world);
  }

  int attribute(const tinygltf::Primitive& primitive, const std::string& name) {
    const auto it = primitive.attributes.find(name);
    return it == primitive.attributes.end() ? -1 : it->second;
  }

  /// Vertex indices of the primitive's triangles (strips and fans unrolled, winding kept).
  std::vector<uint32_t> triangle_indices(const tinygltf::Primitive& primitive, int mode,
                                         size_t vertex_count, const std::string& element) {
    std::vector<uint32_t> list;
    if (primitive.indices >= 0) {
      const std::vector<double> raw =
          read_accessor(primitive.indices, element + " indices", {TINYGLTF_TYPE_SCALAR}, nullptr);
      const tinygltf::Accessor& a = model_.accessors[size_t(primitive.indices)];
      if (a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
          a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
          a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
        fail_at(element, "indices must be unsigned integers");
      list.reserve(raw.size());
      for (double x : raw) {
        if (x >= double(vertex_count))
          fail_at(element, "index " + std::to_string(uint64_t(x)) + " out of range (" +
                               std::to_string(vertex_count) + " vertices)");
        list.push_back(uint32_t(x));
      }
    } else {
      list.resize(vertex_count);
      for (size_t i = 0; i < vertex_count; ++i) list[i] = uint32_t(i);
    }
    std::vector<uint32_t> out;
    if (mode == TINYGLTF_MODE_TRIANGLES) {
      if (list.size() % 3 != 0)
        warn(element + ": " + std::to_string(list.size()) +
             " indices are not a whole number of triangles; ignoring the last " +
             std::to_string(list.size() % 3));
      list.resize(list.size() - list.size() % 3);
      return list;
    }
    if (list.size() < 3) return out;
    out.reserve(3 * (list.size() - 2));
    for (size_t i = 0; i + 2 < list.size(); ++i) {
      uint32_t a, b, c;
      if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
        // glTF 3.7.2.1: odd triangles swap their last two vertices to keep the winding.
        a = list[i];
        b = list[i + 1 + (i % 2)];
        c = list[i + 2 - (i % 2)];
      } else {
        a = list[i + 1];
        b = list[i + 2];
        c = list[0];
      }
      // Strips use repeated vertices to restart; those zero-area triangles are not surface.
      if (a == b || b == c || a == c) continue;
      out.insert(out.end(), {a, b, c});
    }
    return out;
  }

  void append_primitive(const tinygltf::Primitive& primitive, const std::string& element,
                        const glm::dmat4& world) {
    const int mode = primitive.mode < 0 ? TINYGLTF_MODE_TRIANGLES : primitive.mode;
    if (mode == TINYGLTF_MODE_POINTS || mode == TINYGLTF_MODE_LINE ||
        mode == TINYGLTF_MODE_LINE_LOOP || mode == TINYGLTF_MODE_LINE_STRIP) {
      warn(element + ": points or lines skipped (only triangles are printed)");
      return;
    }
    if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
        mode != TINYGLTF_MODE_TRIANGLE_FAN) {
      warn(element + ": unknown mode " + std::to_string(mode) + " skipped");
      return;
    }
    const int position_accessor = attribute(primitive, "POSITION");
    if (position_accessor < 0) {
      warn(element + ": no POSITION attribute; skipped");
      return;
    }
    if (primitive.material >= 0 && size_t(primitive.material) >= model_.materials.size())
      fail_at(element, "material " + std::to_string(primitive.material) + " does not exist");

    int components = 0;
    const std::vector<double> positions =
        read_accessor(position_accessor, element + " POSITION", {TINYGLTF_TYPE_VEC3}, &components);
    const size_t n = positions.size() / 3;
    if (n == 0) return;
    auto read_attribute = [&](const std::string& name, std::initializer_list<int> types,
                              int* comps) {
      const int accessor = attribute(primitive, name);
      if (accessor < 0) return std::vector<double>();
      std::vector<double> values = read_accessor(accessor, element + " " + name, types, comps);
      if (values.size() / size_t(*comps) != n)
        fail_at(element, name + " has " + std::to_string(values.size() / size_t(*comps)) +
                             " elements but POSITION has " + std::to_string(n));
      return values;
    };
    int normal_components = 3, uv_components = 2, color_components = 3;
    const std::vector<double> normals =
        read_attribute("NORMAL", {TINYGLTF_TYPE_VEC3}, &normal_components);
    ResolvedMaterial material = resolve_material(primitive.material);
    const std::string uv_name = "TEXCOORD_" + std::to_string(material.texcoord);
    const std::vector<double> uvs = read_attribute(uv_name, {TINYGLTF_TYPE_VEC2}, &uv_components);
    const std::vector<double> colors =
        read_attribute("COLOR_0", {TINYGLTF_TYPE_VEC3, TINYGLTF_TYPE_VEC4}, &color_components);
    if (material.textured && uvs.empty()) {
      warn(element + ": no " + uv_name +
           " for its base colour texture; using the base colour factor");
      material.scene_material =
          untextured_material(scene_, material.scene_material, untextured_cache_);
    }
    const std::vector<uint32_t> indices = triangle_indices(primitive, mode, n, element);
    if (indices.empty()) return;
    // Nodes may instance a mesh many times: the limit is on the scene they make.
    check_triangle_limit(path_, element, scene_.triangles.size(), indices.size() / 3, limits_);

    const size_t base = scene_.positions.size();
    if (base + n > size_t(std::numeric_limits<uint32_t>::max()))
      fail_at(element, "too many vertices in the model");
    const glm::dmat3 linear(world);
    // Normals transform with the inverse transpose; a mirroring transform turns the faces
    // inside out unless the winding is flipped too.
    const glm::dmat3 normal_matrix = glm::transpose(glm::inverse(linear));
    const bool mirrored = glm::determinant(linear) < 0.0;
    for (size_t i = 0; i < n; ++i) {
      const glm::dvec4 p =
          world * glm::dvec4(positions[3 * i], positions[3 * i + 1], positions[3 * i + 2], 1.0);
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
        fail_at(element, "POSITION " + std::to_string(i) + " is not finite");
      scene_.positions.emplace_back(glm::vec3(p));
      glm::vec3 normal(0.0f);  // zero: surface_normal falls back to the face normal
      if (!normals.empty()) {
        const glm::dvec3 v =
            normal_matrix * glm::dvec3(normals[3 * i], normals[3 * i + 1], normals[3 * i + 2]);
        const double length = glm::length(v);
        if (length > 0.0 && std::isfinite(length)) normal = glm::vec3(v / length);
      }
      scene_.normals.push_back(normal);
      glm::vec2 uv(0.0f);
      if (!uvs.empty())
        uv = material.transform.apply(glm::vec2(float(uvs[2 * i]), float(uvs[2 * i + 1])));
      scene_.uvs.push_back(uv);
      glm::vec3 color(1.0f);
      if (!colors.empty()) {
        const size_t k = i * size_t(color_components);
        // Vertex colours are linear already (glTF 3.7.2.1); clamp stray float values.
        for (int c = 0; c < 3; ++c)
          color[c] = std::isfinite(colors[k + size_t(c)])
                         ? float(std::clamp(colors[k + size_t(c)], 0.0, 1.0))
                         : 1.0f;
      }
      scene_.colors.push_back(color);
    }
    any_normals_ = any_normals_ || !normals.empty();
    any_uvs_ = any_uvs_ || !uvs.empty();
    any_colors_ = any_colors_ || !colors.empty();
    for (size_t t = 0; t + 2 < indices.size(); t += 3) {
      glm::uvec3 tri(uint32_t(base) + indices[t], uint32_t(base) + indices[t + 1],
                     uint32_t(base) + indices[t + 2]);
      if (mirrored) std::swap(tri.y, tri.z);
      scene_.triangles.push_back(tri);
      scene_.triangle_material.push_back(material.scene_material);
    }
  }

  std::filesystem::path path_;
  Diagnostics& diagnostics_;
  const ModelLimits& limits_;
  tinygltf::Model model_;
  ImageContext image_context_;
  Scene scene_;
  std::vector<ResolvedMaterial> material_cache_;
  std::vector<bool> material_resolved_;
  std::vector<int> texture_cache_;  ///< scene texture per glTF texture; -2 not yet resolved
  std::vector<int> untextured_cache_;
  std::vector<bool> on_path_;
  size_t node_visits_ = 0;
  bool any_normals_ = false;
  bool any_uvs_ = false;
  bool any_colors_ = false;
};

}  // namespace

Scene load_gltf(const std::filesystem::path& path, Diagnostics& diagnostics,
                const ModelLimits& limits) {
  try {
    return GltfReader(path, diagnostics, limits).read();
  } catch (const std::bad_alloc&) {
    // A corrupt count can ask for more memory than exists; that is the file's fault.
    fail(path, "too large to load (out of memory)");
  } catch (const std::length_error&) {
    fail(path, "too large to load");
  }
}

}  // namespace unscatter
