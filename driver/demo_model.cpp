#include "driver/demo_model.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <fstream>
#include <string>

#include "core/common/error.h"
#include "formats/png_image.h"

namespace unscatter {
namespace {

constexpr int kCell = 512;  // texels per cube face: 0.039 mm a texel on a 20 mm face

struct Canvas {
  RgbImage image;
  void fill(int x0, int y0, int w, int h, std::array<uint8_t, 3> c) {
    for (int y = std::max(0, y0); y < std::min(image.height, y0 + h); ++y)
      for (int x = std::max(0, x0); x < std::min(image.width, x0 + w); ++x) {
        uint8_t* p = &image.pixels[(size_t(y) * size_t(image.width) + size_t(x)) * 3];
        p[0] = c[0];
        p[1] = c[1];
        p[2] = c[2];
      }
  }
};

// A 5 x 7 bitmap font for the few characters the demo writes; each row is 5 bits, MSB left.
struct Glyph {
  char c;
  std::array<uint8_t, 7> rows;
};
constexpr Glyph kFont[] = {
    {'U', {0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}},
    {'N', {0x11, 0x19, 0x15, 0x13, 0x11, 0x11, 0x11}},
    {'S', {0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E}},
    {'C', {0x0E, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0E}},
    {'A', {0x0E, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}},
    {'T', {0x1F, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04}},
    {'E', {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x1F}},
    {'R', {0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11}},
    {'0', {0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E}},
    {'1', {0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E}},
    {'2', {0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F}},
    {'3', {0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E}},
    {'4', {0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02}},
    {'5', {0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E}},
    {'6', {0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E}},
    {'7', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08}},
    {'8', {0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E}},
    {'9', {0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C}},
    {'M', {0x11, 0x1B, 0x15, 0x15, 0x11, 0x11, 0x11}},
    {'-', {0x00, 0x00, 0x00, 0x1F, 0x00, 0x00, 0x00}},
};

void draw_text(Canvas& canvas, int x, int y, const std::string& text, int scale,
               std::array<uint8_t, 3> colour) {
  for (char ch : text) {
    for (const Glyph& g : kFont) {
      if (g.c != ch) continue;
      for (int row = 0; row < 7; ++row)
        for (int col = 0; col < 5; ++col)
          if (g.rows[size_t(row)] & (0x10 >> col))
            canvas.fill(x + col * scale, y + row * scale, scale, scale, colour);
    }
    x += 6 * scale;
  }
}

constexpr std::array<uint8_t, 3> kWhite{255, 255, 255}, kBlack{0, 0, 0};

// Face 0 (top): saturated colour patches.
void draw_patches(Canvas& c, int x0, int y0) {
  const std::array<std::array<uint8_t, 3>, 16> colours = {{{255, 0, 0},
                                                           {0, 255, 0},
                                                           {0, 0, 255},
                                                           {0, 255, 255},
                                                           {255, 0, 255},
                                                           {255, 255, 0},
                                                           {0, 0, 0},
                                                           {255, 255, 255},
                                                           {255, 128, 0},
                                                           {128, 0, 255},
                                                           {0, 128, 64},
                                                           {200, 30, 60},
                                                           {30, 90, 200},
                                                           {250, 200, 150},
                                                           {90, 60, 30},
                                                           {128, 128, 128}}};
  const int patch = kCell / 4;
  for (int i = 0; i < 16; ++i)
    c.fill(x0 + (i % 4) * patch, y0 + (i / 4) * patch, patch, patch, colours[size_t(i)]);
}

// Faces 1..4 (sides): line pairs of 1, 2, 4 and 8 texels and lettering at several sizes.
void draw_lines_and_text(Canvas& c, int x0, int y0, std::array<uint8_t, 3> ink, int face) {
  c.fill(x0, y0, kCell, kCell, kWhite);
  const int widths[4] = {1, 2, 4, 8};
  for (int w = 0; w < 4; ++w) {
    const int band_x = x0 + 16 + w * 60;
    for (int k = 0; k < 48 / widths[w] / 2 + 1; ++k)  // vertical lines
      c.fill(band_x + 2 * k * widths[w], y0 + 16, widths[w], 200, ink);
    const int band_y = y0 + 16 + w * 50;
    for (int k = 0; k < 40 / widths[w] / 2 + 1; ++k)  // horizontal lines
      c.fill(x0 + 270, band_y + 2 * k * widths[w], 220, widths[w], ink);
  }
  draw_text(c, x0 + 16, y0 + 240, "UNSCATTER", 4, kBlack);
  draw_text(c, x0 + 16, y0 + 290, "20 MM CUBE " + std::to_string(face), 3, ink);
  draw_text(c, x0 + 16, y0 + 330, "0123456789", 2, kBlack);
  draw_text(c, x0 + 16, y0 + 350, "0123456789", 1, kBlack);
  for (int x = 0; x < kCell - 32; ++x) {  // a hue ramp under the text
    const double t = double(x) / (kCell - 32);
    const std::array<uint8_t, 3> colour{uint8_t(255 * t), uint8_t(255 * (1 - t)),
                                        uint8_t(255 * (x % 64 < 32))};
    c.fill(x0 + 16 + x, y0 + 380, 1, 110, colour);
  }
}

// Face 5 (bottom): a checkerboard of 16-texel squares.
void draw_checker(Canvas& c, int x0, int y0) {
  for (int y = 0; y < kCell; y += 16)
    for (int x = 0; x < kCell; x += 16)
      c.fill(x0 + x, y0 + y, 16, 16,
             ((x + y) / 16) % 2 ? kBlack : std::array<uint8_t, 3>{255, 220, 0});
}

}  // namespace

std::filesystem::path write_demo_model(const std::filesystem::path& folder) {
  std::filesystem::create_directories(folder);
  Canvas canvas;
  canvas.image.width = 3 * kCell;
  canvas.image.height = 2 * kCell;
  canvas.image.pixels.assign(size_t(canvas.image.width) * size_t(canvas.image.height) * 3, 255);
  draw_patches(canvas, 0, 0);
  const std::array<std::array<uint8_t, 3>, 4> inks = {
      {{220, 0, 0}, {0, 120, 255}, {0, 160, 60}, {200, 0, 200}}};
  draw_lines_and_text(canvas, kCell, 0, inks[0], 1);
  draw_lines_and_text(canvas, 2 * kCell, 0, inks[1], 2);
  draw_lines_and_text(canvas, 0, kCell, inks[2], 3);
  draw_lines_and_text(canvas, kCell, kCell, inks[3], 4);
  draw_checker(canvas, 2 * kCell, kCell);
  write_png(folder / "demo_texture.png", canvas.image);

  std::ofstream mtl(folder / "demo.mtl");
  mtl << "# unscatter demo material\nnewmtl demo\nKd 1 1 1\nmap_Kd demo_texture.png\n";

  // Cube of 20 mm with +z up in the file (print with --up z); each face maps to one atlas cell.
  // Face corners counter-clockwise seen from outside, with cell (column, row) per face.
  struct Face {
    std::array<std::array<int, 3>, 4> corners;
    int column, row;
  };
  const Face faces[6] = {
      {{{{0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}}}, 0, 0},  // +z: colour patches
      {{{{0, 0, 0}, {1, 0, 0}, {1, 0, 1}, {0, 0, 1}}}, 1, 0},  // -y
      {{{{1, 0, 0}, {1, 1, 0}, {1, 1, 1}, {1, 0, 1}}}, 2, 0},  // +x
      {{{{1, 1, 0}, {0, 1, 0}, {0, 1, 1}, {1, 1, 1}}}, 0, 1},  // +y
      {{{{0, 1, 0}, {0, 0, 0}, {0, 0, 1}, {0, 1, 1}}}, 1, 1},  // -x
      {{{{0, 1, 0}, {1, 1, 0}, {1, 0, 0}, {0, 0, 0}}}, 2, 1},  // -z: checker
  };
  std::ofstream obj(folder / "demo.obj");
  obj << "# unscatter demo model: 20 mm cube, units mm, z up\nmtllib demo.mtl\nusemtl demo\n";
  for (const Face& f : faces)
    for (const auto& c : f.corners)
      obj << "v " << 20 * c[0] << ' ' << 20 * c[1] << ' ' << 20 * c[2] << '\n';
  // OBJ v runs upwards; the atlas has row 0 at the top. Corners 0..3 map to the cell's
  // bottom-left, bottom-right, top-right, top-left.
  for (const Face& f : faces) {
    const double u0 = f.column / 3.0, u1 = (f.column + 1) / 3.0;
    const double v_top = 1.0 - f.row / 2.0, v_bottom = 1.0 - (f.row + 1) / 2.0;
    obj << "vt " << u0 << ' ' << v_bottom << "\nvt " << u1 << ' ' << v_bottom << "\nvt " << u1
        << ' ' << v_top << "\nvt " << u0 << ' ' << v_top << '\n';
  }
  for (int f = 0; f < 6; ++f) {
    const int b = 4 * f + 1;
    obj << "f " << b << '/' << b << ' ' << b + 1 << '/' << b + 1 << ' ' << b + 2 << '/' << b + 2
        << '\n';
    obj << "f " << b << '/' << b << ' ' << b + 2 << '/' << b + 2 << ' ' << b + 3 << '/' << b + 3
        << '\n';
  }
  if (!obj || !mtl) throw OutputError(folder.string() + ": cannot write the demo model");
  return folder / "demo.obj";
}

}  // namespace unscatter
