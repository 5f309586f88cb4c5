#include "core/scene/texture.h"

#include <cmath>

namespace unscatter {

namespace {

/// Brings a texel-space coordinate into a small range so that the int conversion below cannot
/// overflow for huge or non-finite UVs. Only whole wrap periods are removed, so the result
/// wraps to the same texels; the wrapping itself is done on integer indices by wrap_index.
double reduce_coordinate(double x, int size, TextureWrap wrap) {
  if (!std::isfinite(x)) return 0.0;
  const double n = double(size);
  switch (wrap) {
    case TextureWrap::Repeat:
      return x - std::floor(x / n) * n;  // [0, n)
    case TextureWrap::MirroredRepeat:
      return x - std::floor(x / (2.0 * n)) * (2.0 * n);  // [0, 2n)
    case TextureWrap::ClampToEdge:
      break;
  }
  // Clamping to one texel beyond either edge keeps the interpolation weights right.
  return std::fmin(std::fmax(x, -1.0), n);
}

/// Maps an integer texel index into [0, size) according to the wrap mode.
int wrap_index(int i, int size, TextureWrap wrap) {
  switch (wrap) {
    case TextureWrap::Repeat: {
      const int m = i % size;
      return m < 0 ? m + size : m;
    }
    case TextureWrap::MirroredRepeat: {
      const int period = 2 * size;
      int m = i % period;
      if (m < 0) m += period;
      return m < size ? m : period - 1 - m;
    }
    case TextureWrap::ClampToEdge:
      break;
  }
  return i < 0 ? 0 : (i >= size ? size - 1 : i);
}

}  // namespace

template <typename T>
T Texture::bilinear(const std::vector<T>& values, glm::vec2 uv, T fallback) const {
  // An empty texture is a neutral factor rather than a crash: the colour falls back to the
  // material's other factors.
  if (width <= 0 || height <= 0 || values.size() < size_t(width) * size_t(height)) return fallback;
  // Texel centres sit at (i + 0.5) / width, so shift by half a texel before splitting into
  // integer index and fraction.
  const double x = reduce_coordinate(double(uv.x) * width - 0.5, width, wrap_s);
  const double y = reduce_coordinate(double(uv.y) * height - 0.5, height, wrap_t);
  const double fx0 = std::floor(x);
  const double fy0 = std::floor(y);
  const float tx = float(x - fx0);
  const float ty = float(y - fy0);
  const int x0 = int(fx0);
  const int y0 = int(fy0);
  const int xa = wrap_index(x0, width, wrap_s);
  const int xb = wrap_index(x0 + 1, width, wrap_s);
  const int ya = wrap_index(y0, height, wrap_t);
  const int yb = wrap_index(y0 + 1, height, wrap_t);
  auto at = [&](int i, int j) -> const T& { return values[size_t(j) * size_t(width) + size_t(i)]; };
  const T top = at(xa, ya) * (1.0f - tx) + at(xb, ya) * tx;
  const T bottom = at(xa, yb) * (1.0f - tx) + at(xb, yb) * tx;
  return top * (1.0f - ty) + bottom * ty;
}

glm::vec3 Texture::sample_bilinear(glm::vec2 uv) const {
  return bilinear(texels, uv, glm::vec3(1.0f));
}

float Texture::sample_alpha(glm::vec2 uv) const {
  return bilinear(alpha, uv, 1.0f);
}

}  // namespace unscatter
