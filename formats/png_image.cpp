#include "formats/png_image.h"

#include <png.h>
#include <zlib.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <functional>
#include <memory>

#include "core/common/error.h"
#include "formats/run_deflate.h"

namespace unscatter {
namespace {

struct FileCloser {
  void operator()(FILE* f) const {
    if (f) std::fclose(f);
  }
};
using File = std::unique_ptr<FILE, FileCloser>;

[[noreturn]] void png_fail(png_structp png, png_const_charp message) {
  // libpng requires that error handlers do not return; we unwind with longjmp as it expects.
  (void)message;
  png_longjmp(png, 1);
}

// Writes an RGB PNG whose row y (3 bytes a pixel) `row_at(y)` gives, rows in order.
void write_rgb_rows(const std::filesystem::path& path, int width, int height,
                    uint32_t pixels_per_metre_x, uint32_t pixels_per_metre_y,
                    PngCompression compression,
                    const std::function<const png_byte*(int y)>& row_at) {
  File file(std::fopen(path.c_str(), "wb"));
  if (!file) throw OutputError(path.string() + ": cannot create file");
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, png_fail, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) {
    png_destroy_write_struct(&png, &info);
    throw OutputError(path.string() + ": out of memory creating PNG");
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw OutputError(path.string() + ": writing PNG failed (disk full?)");
  }
  png_init_io(png, file.get());
  // Slices are mostly large runs of few colours: no filter; deflate by runs (or level 6).
  png_set_filter(png, 0, PNG_FILTER_NONE);
  if (compression == PngCompression::Rle) {
    png_set_compression_strategy(png, Z_RLE);
    png_set_compression_level(png, 1);
  } else {
    png_set_compression_level(png, 6);
  }
  png_set_IHDR(png, info, png_uint_32(width), png_uint_32(height), 8, PNG_COLOR_TYPE_RGB,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  if (pixels_per_metre_x > 0 && pixels_per_metre_y > 0)
    png_set_pHYs(png, info, pixels_per_metre_x, pixels_per_metre_y, PNG_RESOLUTION_METER);
  png_write_info(png, info);
  for (int y = 0; y < height; ++y) png_write_row(png, const_cast<png_bytep>(row_at(y)));
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  if (std::fflush(file.get()) != 0) throw OutputError(path.string() + ": writing PNG failed");
}

// The colours of `width` labels, 3 bytes each, into `rgb`.
void labels_to_rgb(const uint8_t* labels, int width, const LabelPalette& palette, uint8_t* rgb) {
  for (int x = 0; x < width; ++x) std::memcpy(rgb + 3 * size_t(x), palette[labels[x]].data(), 3);
}

void put_u32(std::vector<uint8_t>& out, uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) out.push_back(uint8_t(v >> shift));
}

// Appends a PNG chunk: length, type, data, CRC of type and data.
void put_chunk(std::vector<uint8_t>& out, const char* type, const uint8_t* data, size_t size) {
  put_u32(out, uint32_t(size));
  const size_t start = out.size();
  out.insert(out.end(), type, type + 4);
  out.insert(out.end(), data, data + size);
  put_u32(out, uint32_t(crc32(0L, out.data() + start, uInt(out.size() - start))));
}

// The label PNG through RunDeflater: the zlib stream's Adler-32 is of the RGB rows (with their
// filter byte), computed once per distinct row and combined for repeats.
// The end of the run of line[x]'s label that starts at x: eight labels per step.
int run_end(const uint8_t* line, int x, int width) {
  const uint8_t value = line[x];
  int end = x + 1;
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
  const uint64_t pattern = 0x0101010101010101ull * value;
  while (end + 8 <= width) {
    uint64_t word;
    std::memcpy(&word, line + end, 8);
    const uint64_t differ = word ^ pattern;
    if (differ) return end + (__builtin_ctzll(differ) >> 3);  // the first differing label
    end += 8;
  }
#endif
  while (end < width && line[end] == value) ++end;
  return end;
}

void write_label_png_runs(const std::filesystem::path& path, const uint8_t* labels, int width,
                          int height, const LabelPalette& palette, uint32_t pixels_per_metre_x,
                          uint32_t pixels_per_metre_y) {
  // Each row: its filter byte, then per run of one label that colour's three bytes as literals
  // and the rest as repeats of the pixel before; a row like the one above repeats its tokens.
  // The zlib checksum is summed by runs too (Adler32::add_repeated_pixel): no RGB row is made.
  RunDeflater deflater;
  const size_t row_bytes = 1 + 3 * size_t(width);
  uint32_t adler = uint32_t(adler32(0L, Z_NULL, 0));
  uint32_t row_adler = 0;
  const uint8_t* previous = nullptr;
  size_t previous_begin = 0, previous_end = 0;
  for (int y = 0; y < height; ++y) {
    const uint8_t* line = labels + size_t(y) * size_t(width);
    if (previous && std::memcmp(previous, line, size_t(width)) == 0) {
      const size_t begin = deflater.tokens();
      deflater.append_copy(previous_begin, previous_end);
      previous_begin = begin;
      previous_end = deflater.tokens();
      adler = uint32_t(adler32_combine(adler, row_adler, z_off_t(row_bytes)));
      continue;
    }
    previous = line;
    previous_begin = deflater.tokens();
    const uint8_t filter = 0;
    Adler32 row;
    row.add(&filter, 1);
    deflater.literal(filter);
    for (int x = 0; x < width;) {
      const int end = run_end(line, x, width);
      const auto& colour = palette[line[x]];
      for (int c = 0; c < 3; ++c) deflater.literal(colour[size_t(c)]);
      deflater.repeat_pixel(3 * size_t(end - x - 1));
      row.add(colour.data(), 3);
      row.add_repeated_pixel(colour.data(), size_t(end - x - 1));
      x = end;
    }
    row_adler = row.value();
    adler = uint32_t(adler32_combine(adler, row_adler, z_off_t(row_bytes)));
    previous_end = deflater.tokens();
  }
  std::vector<uint8_t> stream = {0x78, 0x01};  // zlib header: deflate, 32 kB window
  const std::vector<uint8_t> deflated = deflater.finish();
  stream.insert(stream.end(), deflated.begin(), deflated.end());
  put_u32(stream, adler);

  std::vector<uint8_t> file = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  std::vector<uint8_t> header;
  put_u32(header, uint32_t(width));
  put_u32(header, uint32_t(height));
  header.insert(header.end(), {8, 2, 0, 0, 0});  // 8-bit RGB, deflate, filter 0, no interlace
  put_chunk(file, "IHDR", header.data(), header.size());
  if (pixels_per_metre_x > 0 && pixels_per_metre_y > 0) {
    std::vector<uint8_t> phys;
    put_u32(phys, pixels_per_metre_x);
    put_u32(phys, pixels_per_metre_y);
    phys.push_back(1);  // unit: metre
    put_chunk(file, "pHYs", phys.data(), phys.size());
  }
  put_chunk(file, "IDAT", stream.data(), stream.size());
  put_chunk(file, "IEND", nullptr, 0);
  File out(std::fopen(path.c_str(), "wb"));
  if (!out) throw OutputError(path.string() + ": cannot create file");
  if (std::fwrite(file.data(), 1, file.size(), out.get()) != file.size() ||
      std::fflush(out.get()) != 0)
    throw OutputError(path.string() + ": writing PNG failed (disk full?)");
}

}  // namespace

void write_png(const std::filesystem::path& path, const RgbImage& image) {
  write_rgb_rows(path, image.width, image.height, image.pixels_per_metre_x,
                 image.pixels_per_metre_y, PngCompression::Reference,
                 [&](int y) { return image.pixels.data() + size_t(y) * size_t(image.width) * 3; });
}

void write_label_png(const std::filesystem::path& path, const uint8_t* labels, int width,
                     int height, const LabelPalette& palette, uint32_t pixels_per_metre_x,
                     uint32_t pixels_per_metre_y, PngCompression compression) {
  if (compression == PngCompression::Runs) {
    write_label_png_runs(path, labels, width, height, palette, pixels_per_metre_x,
                         pixels_per_metre_y);
    return;
  }
  std::vector<png_byte> row(size_t(width) * 3);
  const uint8_t* previous = nullptr;
  write_rgb_rows(path, width, height, pixels_per_metre_x, pixels_per_metre_y, compression,
                 [&](int y) {
                   // Slices repeat rows (empty ones above all): convert only new ones.
                   const uint8_t* line = labels + size_t(y) * size_t(width);
                   if (previous && std::memcmp(previous, line, size_t(width)) == 0)
                     return row.data();
                   previous = line;
                   labels_to_rgb(line, width, palette, row.data());
                   return row.data();
                 });
}

RgbImage read_png(const std::filesystem::path& path) {
  File file(std::fopen(path.c_str(), "rb"));
  if (!file) throw InputError(path.string() + ": cannot open file");
  png_byte signature[8];
  if (std::fread(signature, 1, 8, file.get()) != 8 || png_sig_cmp(signature, 0, 8) != 0)
    throw InputError(path.string() + ": not a PNG file");
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, png_fail, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) {
    png_destroy_read_struct(&png, &info, nullptr);
    throw InputError(path.string() + ": out of memory reading PNG");
  }
  RgbImage image;
  std::vector<png_bytep> rows;
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    throw InputError(path.string() + ": corrupt or truncated PNG");
  }
  png_init_io(png, file.get());
  png_set_sig_bytes(png, 8);
  png_read_info(png, info);
  png_set_expand(png);
  png_set_strip_16(png);
  png_set_strip_alpha(png);
  png_set_gray_to_rgb(png);
  png_read_update_info(png, info);
  image.width = int(png_get_image_width(png, info));
  image.height = int(png_get_image_height(png, info));
  png_uint_32 res_x = 0, res_y = 0;
  int unit = 0;
  if (png_get_pHYs(png, info, &res_x, &res_y, &unit) && unit == PNG_RESOLUTION_METER) {
    image.pixels_per_metre_x = res_x;
    image.pixels_per_metre_y = res_y;
  }
  image.pixels.resize(size_t(image.width) * size_t(image.height) * 3);
  rows.resize(size_t(image.height));
  for (int y = 0; y < image.height; ++y)
    rows[size_t(y)] = image.pixels.data() + size_t(y) * size_t(image.width) * 3;
  png_read_image(png, rows.data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return image;
}

}  // namespace unscatter
