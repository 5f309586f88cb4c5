#include "core/halftone/error_diffusion.h"

#include <algorithm>

namespace unscatter {
namespace {

// Columns of an error row that may hold non-zero error.
struct Dirty {
  int begin = 0;
  int end = 0;
  void add(int b, int e) {
    if (b >= e) return;
    if (begin >= end) {
      begin = b;
      end = e;
    } else {
      begin = std::min(begin, b);
      end = std::max(end, e);
    }
  }
};

// splitmix64's finalizer: 64 well-mixed bits of the key and the pixel.
uint64_t mix_bits(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// The modulation noise of one pixel, a 12-bit field of one hash per material, centred so that
// it stays strictly inside (-amplitude / 2, amplitude / 2).
Cmykw modulation_noise(const ThresholdModulation& modulation, size_t pixel) {
  const uint64_t bits = mix_bits(mix_bits(modulation.key) ^ uint64_t(pixel));
  Cmykw noise;
  for (int m = 0; m < kMixingMaterials; ++m) {
    const float u = (float((bits >> (12 * m)) & 0xFFFu) + 0.5f) * (1.0f / 4096.0f);
    noise[size_t(m)] = (u - 0.5f) * modulation.amplitude;
  }
  return noise;
}

}  // namespace

void diffuse_errors(int width, int height, const Cmykw* desired, const uint8_t* region,
                    const PixelSpan* spans, uint8_t* chosen,
                    const ThresholdModulation& modulation) {
  const bool modulated = modulation.amplitude > 0.0f;
  const size_t w = size_t(width);
  // Only the columns a row wrote are cleared before the row after next reuses its buffer, so
  // a slice costs its regions' pixels, not its width times height.
  std::vector<Cmykw> error_row(w, Cmykw{}), error_next(w, Cmykw{});
  Dirty dirty_row, dirty_next;
  for (int y = 0; y < height; ++y) {
    std::fill(error_next.begin() + dirty_next.begin, error_next.begin() + dirty_next.end, Cmykw{});
    dirty_next = Dirty{};
    const PixelSpan span = spans[y];
    const int begin = std::max(0, span.begin), end = std::min(width, span.end);
    if (begin < end) {
      const bool forward = (y % 2) == 0;
      const int dir = forward ? 1 : -1;
      const size_t row = size_t(y) * w;
      const bool has_next_row = y + 1 < height;
      const int lo = std::max(0, begin - 1), hi = std::min(width, end + 1);
      dirty_row.add(lo, hi);
      if (has_next_row) dirty_next.add(lo, hi);
      for (int i = begin; i < end; ++i) {
        const int x = forward ? i : begin + end - 1 - i;
        const size_t p = row + size_t(x);
        const uint8_t own = region[p];
        if (own == 0) continue;
        Cmykw value;
        for (int m = 0; m < kMixingMaterials; ++m)
          value[size_t(m)] = desired[p][size_t(m)] + error_row[size_t(x)][size_t(m)];
        int best = 0;
        if (modulated) {
          const Cmykw noise = modulation_noise(modulation, p);
          for (int m = 1; m < kMixingMaterials; ++m)
            if (value[size_t(m)] + noise[size_t(m)] > value[size_t(best)] + noise[size_t(best)])
              best = m;
        } else {
          for (int m = 1; m < kMixingMaterials; ++m)
            if (value[size_t(m)] > value[size_t(best)]) best = m;
        }
        chosen[p] = uint8_t(best);
        value[size_t(best)] -= 1.0f;

        // Neighbours: ahead in this row 7/16; below-behind 3/16, below 5/16, below-ahead 1/16.
        struct Target {
          int x;
          bool next_row;
          float weight;
        };
        const Target targets[4] = {{x + dir, false, 7.0f / 16.0f},
                                   {x - dir, true, 3.0f / 16.0f},
                                   {x, true, 5.0f / 16.0f},
                                   {x + dir, true, 1.0f / 16.0f}};
        float total = 0.0f;
        bool usable[4];
        for (int t = 0; t < 4; ++t) {
          const Target& target = targets[t];
          usable[t] = target.x >= 0 && target.x < width && (!target.next_row || has_next_row) &&
                      region[(target.next_row ? row + w : row) + size_t(target.x)] == own;
          if (usable[t]) total += target.weight;
        }
        if (total <= 0.0f) continue;
        for (int t = 0; t < 4; ++t) {
          if (!usable[t]) continue;
          const float share = targets[t].weight / total;
          Cmykw& e = targets[t].next_row ? error_next[size_t(targets[t].x)]
                                         : error_row[size_t(targets[t].x)];
          for (int m = 0; m < kMixingMaterials; ++m) e[size_t(m)] += share * value[size_t(m)];
        }
      }
    }
    error_row.swap(error_next);
    std::swap(dirty_row, dirty_next);
  }
}

void diffuse_errors(int width, int height, const std::vector<Cmykw>& desired,
                    const std::vector<uint8_t>& region, std::vector<uint8_t>& chosen,
                    const ThresholdModulation& modulation) {
  chosen.assign(size_t(width) * size_t(height), 0);
  const std::vector<PixelSpan> whole_rows(size_t(height), PixelSpan{0, width});
  diffuse_errors(width, height, desired.data(), region.data(), whole_rows.data(), chosen.data(),
                 modulation);
}

}  // namespace unscatter
