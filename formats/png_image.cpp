#include "formats/png_image.h"

#include <png.h>

#include <cstdio>
#include <memory>

#include "core/common/error.h"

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

}  // namespace

void write_png(const std::filesystem::path& path, const RgbImage& image) {
  File file(std::fopen(path.c_str(), "wb"));
  if (!file) throw OutputError(path.string() + ": cannot create file");
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, png_fail, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) {
    png_destroy_write_struct(&png, &info);
    throw OutputError(path.string() + ": out of memory creating PNG");
  }
  std::vector<png_bytep> rows(size_t(image.height));
  for (int y = 0; y < image.height; ++y)
    rows[size_t(y)] =
        const_cast<png_bytep>(image.pixels.data() + size_t(y) * size_t(image.width) * 3);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw OutputError(path.string() + ": writing PNG failed (disk full?)");
  }
  png_init_io(png, file.get());
  // Slices are mostly large runs of few colours: no filter and fast deflate compress them well.
  png_set_filter(png, 0, PNG_FILTER_NONE);
  png_set_compression_level(png, 6);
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
  if (std::fflush(file.get()) != 0) throw OutputError(path.string() + ": writing PNG failed");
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
