#pragma once
// A decoded colour texture: texels stored as linear RGB, looked up bilinearly.
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <string>
#include <vector>

namespace unscatter {

/// How texture coordinates outside [0,1] are folded back (glTF sampler wrap modes).
enum class TextureWrap { Repeat, ClampToEdge, MirroredRepeat };

/// An image texture. Texel (0,0) is the first (top-left) pixel of the image file; texture
/// coordinate (0,0) is that texel's outer corner (glTF convention; OBJ v is flipped at load).
struct Texture {
  std::string source;  ///< file name or "<model>#image N", for messages
  int width = 0;
  int height = 0;
  std::vector<glm::vec3> texels;  ///< linear RGB, row-major, width*height entries
  std::vector<float> alpha;       ///< coverage per texel in [0,1]; empty when the image has none
  TextureWrap wrap_s = TextureWrap::Repeat;
  TextureWrap wrap_t = TextureWrap::Repeat;

  /// Texel at integer coordinates (already wrapped into range).
  const glm::vec3& texel(int x, int y) const {
    return texels[size_t(y) * size_t(width) + size_t(x)];
  }
  /// Bilinear lookup in linear RGB at texture coordinate uv (texel centres at (i+0.5)/width).
  glm::vec3 sample_bilinear(glm::vec2 uv) const;
  /// Bilinear lookup of the coverage (1 where the image has no alpha channel).
  float sample_alpha(glm::vec2 uv) const;

 private:
  template <typename T>
  T bilinear(const std::vector<T>& values, glm::vec2 uv, T fallback) const;
};

}  // namespace unscatter
