#include "driver/chart_model.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <system_error>

#include "core/common/error.h"
#include "formats/json_text.h"

namespace unscatter {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;
using Srgb = std::array<uint8_t, 3>;

constexpr Srgb kBlack{0, 0, 0};
constexpr Srgb kWhite{255, 255, 255};

constexpr double kHalfChart = kChartSizeMm / 2.0;
constexpr int kChartTexels = int(kChartSizeMm) * kChartTexelsPerMm;  // 800 a side
// White rows below the chart for the faces that show no chart: one texture, one material.
constexpr int kWhiteRows = 8;
constexpr int kTextureHeight = kChartTexels + kWhiteRows;
// Two-sided: the back image below the white rows.
constexpr int kTwoSidedTextureHeight = kTextureHeight + kChartTexels;
// The back image's ColorChecker cells [mm].
constexpr double kBackCellMm = 2.5;

// 256 x 128 facets: a flat facet departs from the 10 mm sphere by about 0.0015 mm, well under
// the 0.01 mm a chart may be off.
constexpr int kSphereSegments = 256;
constexpr int kSphereRings = 128;

// Feature rectangles are multiples of a texel; the extent is the user's number. The slack
// keeps a rectangle that touches the crop's border inside it.
constexpr double kSlackMm = 1e-9;

std::string number(double value) {
  std::ostringstream text;
  text << value;
  return text.str();
}

/// Texture coordinate of the chart point (x, z) [mm] (glTF convention, v grows with z) in a
/// texture `height` texels high whose image starts at row `first_row`.
glm::vec2 chart_uv(double x, double z, int height = kTextureHeight, int first_row = 0) {
  return glm::vec2(float((x + kHalfChart) / kChartSizeMm),
                   float((first_row + (z + kHalfChart) * kChartTexelsPerMm) / height));
}

/// The middle of the white rows: its bilinear neighbours are all white.
glm::vec2 white_uv(int height = kTextureHeight) {
  return glm::vec2(0.5f, float((kChartTexels + kWhiteRows / 2.0) / height));
}

/// The colour of feature `f` at the chart point (x, z) inside its rectangle.
Srgb feature_colour(const ChartFeature& f, double x, double z) {
  const double along = f.orientation == 'x' ? x : z;
  switch (f.kind) {
    case ChartFeatureKind::LinePairs: {
      const double start = f.orientation == 'x' ? f.rect_mm[0] : f.rect_mm[1];
      const auto line = static_cast<long long>(std::floor((along - start) / (f.period_mm / 2)));
      return line % 2 == 0 ? kBlack : kWhite;
    }
    case ChartFeatureKind::Edge:
      return along < f.edge_mm ? kBlack : kWhite;
    case ChartFeatureKind::Patch:
      break;
  }
  return colorchecker_patches()[size_t(f.patch - 1)].srgb;
}

/// Texel index of a chart coordinate that lies on a texel border.
int texel_border(double mm) {
  return int(std::lround((mm + kHalfChart) * kChartTexelsPerMm));
}

/// Draws the central extent x extent mm of `layout` into `image` from row `first_row`.
void draw_layout(RgbImage& image, const std::vector<ChartFeature>& layout, double extent_mm,
                 int first_row) {
  const double half = extent_mm / 2.0;
  for (const ChartFeature& f : layout) {
    // Texel centres decide, so colours never straddle a texel and the crop cuts between
    // texels the same way the slab's outline does.
    for (int row = texel_border(f.rect_mm[1]); row < texel_border(f.rect_mm[3]); ++row) {
      const double z = -kHalfChart + (row + 0.5) / kChartTexelsPerMm;
      if (std::abs(z) > half) continue;
      for (int column = texel_border(f.rect_mm[0]); column < texel_border(f.rect_mm[2]); ++column) {
        const double x = -kHalfChart + (column + 0.5) / kChartTexelsPerMm;
        if (std::abs(x) > half) continue;
        const Srgb colour = feature_colour(f, x, z);
        uint8_t* p =
            &image.pixels[(size_t(first_row + row) * size_t(image.width) + size_t(column)) * 3];
        std::copy(colour.begin(), colour.end(), p);
      }
    }
  }
}

/// The chart texture with only the central extent x extent mm drawn (white elsewhere); for a
/// two-sided chart the back image follows the white rows.
RgbImage chart_texture(double extent_mm, bool two_sided) {
  RgbImage image;
  image.width = kChartTexels;
  image.height = two_sided ? kTwoSidedTextureHeight : kTextureHeight;
  image.pixels.assign(size_t(image.width) * size_t(image.height) * 3, 255);
  image.pixels_per_metre_x = image.pixels_per_metre_y = uint32_t(kChartTexelsPerMm) * 1000u;
  draw_layout(image, chart_layout(), extent_mm, 0);
  if (two_sided) draw_layout(image, chart_back_layout(), extent_mm, kTextureHeight);
  return image;
}

/// Appends a planar quad with corners in cyclic order, wound so that it faces `normal`.
void add_quad(GlbMesh& mesh, const std::array<glm::dvec3, 4>& corners, const glm::dvec3& normal,
              const std::array<glm::vec2, 4>& uvs) {
  const auto base = uint32_t(mesh.positions_mm.size());
  for (size_t k = 0; k < 4; ++k) {
    mesh.positions_mm.push_back(corners[k]);
    mesh.normals.push_back(glm::vec3(normal));
    mesh.uvs.push_back(uvs[k]);
  }
  const glm::dvec3 winding = glm::cross(corners[1] - corners[0], corners[2] - corners[0]);
  if (glm::dot(winding, normal) > 0.0)
    mesh.indices.insert(mesh.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
  else
    mesh.indices.insert(mesh.indices.end(), {base, base + 2, base + 1, base, base + 3, base + 2});
}

/// The slab x, z in [-half, half], y in [0, thickness]: its top shows the chart, the rest white.
/// Each face has its own four vertices (flat normals, own UVs); the corners coincide exactly.
/// Two-sided: the bottom shows the back image.
void add_slab(GlbMesh& mesh, double half, double thickness, bool two_sided) {
  const double h = half, t = thickness;
  const int height = two_sided ? kTwoSidedTextureHeight : kTextureHeight;
  std::array<glm::vec2, 4> top_uv;
  const std::array<glm::dvec3, 4> top = {{{-h, t, -h}, {h, t, -h}, {h, t, h}, {-h, t, h}}};
  for (size_t k = 0; k < 4; ++k) top_uv[k] = chart_uv(top[k].x, top[k].z, height);
  add_quad(mesh, top, {0, 1, 0}, top_uv);
  const glm::vec2 w = white_uv(height);
  const std::array<glm::vec2, 4> white = {w, w, w, w};
  const std::array<glm::dvec3, 4> bottom = {{{-h, 0, -h}, {h, 0, -h}, {h, 0, h}, {-h, 0, h}}};
  std::array<glm::vec2, 4> bottom_uv = white;
  if (two_sided)
    for (size_t k = 0; k < 4; ++k)
      bottom_uv[k] = chart_uv(bottom[k].x, bottom[k].z, height, kTextureHeight);
  add_quad(mesh, bottom, {0, -1, 0}, bottom_uv);
  add_quad(mesh, {{{h, 0, -h}, {h, t, -h}, {h, t, h}, {h, 0, h}}}, {1, 0, 0}, white);
  add_quad(mesh, {{{-h, 0, -h}, {-h, t, -h}, {-h, t, h}, {-h, 0, h}}}, {-1, 0, 0}, white);
  add_quad(mesh, {{{-h, 0, h}, {h, 0, h}, {h, t, h}, {-h, t, h}}}, {0, 0, 1}, white);
  add_quad(mesh, {{{-h, 0, -h}, {h, 0, -h}, {h, t, -h}, {-h, t, -h}}}, {0, 0, -1}, white);
}

// The hollow chart's texture: the chart, white rows, the back image, white rows. Each side
// face is one quad whose texture coordinates run past the 20 mm image into white (columns by
// clamping to the image's white edge columns, rows into the white bands), so the mesh has no
// T-junctions and every border is white.
constexpr int kHollowWhiteRows = 208;  ///< 5.2 mm: more than the 5 mm border of a face
constexpr int kHollowBackRow = kChartTexels + kHollowWhiteRows;
constexpr int kHollowTextureHeight = 2 * kHollowBackRow;

RgbImage hollow_texture(double extent_mm) {
  RgbImage image;
  image.width = kChartTexels;
  image.height = kHollowTextureHeight;
  image.pixels.assign(size_t(image.width) * size_t(image.height) * 3, 255);
  image.pixels_per_metre_x = image.pixels_per_metre_y = uint32_t(kChartTexelsPerMm) * 1000u;
  draw_layout(image, chart_layout(), extent_mm, 0);
  draw_layout(image, chart_back_layout(), extent_mm, kHollowBackRow);
  return image;
}

/// One side face of the hollow chart: the plane through `centre` (the chart's middle) with the
/// horizontal unit `normal` towards its viewer, `half_width` to each side, heights [y0, y1];
/// the image starting at texture row `first_row` is centred on it, read by the viewer (right
/// = up x normal, the image's -z edge up).
void add_chart_face(GlbMesh& mesh, const glm::dvec3& centre, const glm::dvec3& normal,
                    double half_width, double y0, double y1, int first_row) {
  const glm::dvec3 right = glm::cross(glm::dvec3(0, 1, 0), normal);
  auto at = [&](double s, double y) {
    return glm::dvec3(centre.x, 0.0, centre.z) + s * right + glm::dvec3(0.0, y, 0.0);
  };
  const std::array<glm::dvec3, 4> corners = {at(-half_width, y0), at(half_width, y0),
                                             at(half_width, y1), at(-half_width, y1)};
  std::array<glm::vec2, 4> uv;
  for (size_t k = 0; k < 4; ++k)
    uv[k] = chart_uv(glm::dot(corners[k] - centre, right), centre.y - corners[k].y,
                     kHollowTextureHeight, first_row);
  add_quad(mesh, corners, normal, uv);
}

/// The hollow chart: an open box of side kChartHollowSideMm with walls and floor `wall` thick.
void add_hollow(GlbMesh& mesh, double wall) {
  const double o = kChartHollowSideMm / 2.0, i = o - wall, top = kChartHollowSideMm;
  const glm::vec2 w(0.5f, float((kChartTexels + kHollowWhiteRows / 2.0) / kHollowTextureHeight));
  const std::array<glm::vec2, 4> white = {w, w, w, w};
  const glm::dvec3 sides[4] = {{0, 0, 1}, {1, 0, 0}, {0, 0, -1}, {-1, 0, 0}};
  for (const glm::dvec3& n : sides) {
    add_chart_face(mesh, n * o + glm::dvec3(0, top / 2.0, 0), n, o, 0.0, top, 0);
    add_chart_face(mesh, n * i + glm::dvec3(0, (wall + top) / 2.0, 0), -n, i, wall, top,
                   kHollowBackRow);
    // The rim: a trapezoid from the outer to the inner top edge, mitred at the corners.
    const glm::dvec3 r = glm::cross(glm::dvec3(0, 1, 0), n);
    const glm::dvec3 up(0, top, 0);
    add_quad(mesh, {n * o - r * o + up, n * o + r * o + up, n * i + r * i + up, n * i - r * i + up},
             {0, 1, 0}, white);
  }
  add_quad(mesh, {{{-o, 0, -o}, {o, 0, -o}, {o, 0, o}, {-o, 0, o}}}, {0, -1, 0}, white);
  add_quad(mesh, {{{-i, wall, -i}, {i, wall, -i}, {i, wall, i}, {-i, wall, i}}}, {0, 1, 0}, white);
}

/// The sphere of kChartSphereDiameterMm resting on y = 0, both hemispheres textured by
/// projecting the chart along y. The texture coordinate depends on the position only, so no
/// vertex needs a twin: one vertex per pole, the seam column shared, the mesh closed as built.
void add_sphere(GlbMesh& mesh) {
  const double r = kChartSphereDiameterMm / 2.0;
  const glm::dvec3 centre(0.0, r, 0.0);
  const auto add_vertex = [&](const glm::dvec3& direction) {
    const glm::dvec3 p = centre + r * direction;
    mesh.positions_mm.push_back(p);
    mesh.normals.push_back(glm::vec3(direction));
    mesh.uvs.push_back(chart_uv(p.x, p.z));
  };
  // Direction (sin t cos p, cos t, sin t sin p): t from the +y pole, p around y. Increasing p
  // then increasing t turns counter-clockwise seen from outside.
  add_vertex({0.0, 1.0, 0.0});
  for (int ring = 1; ring < kSphereRings; ++ring) {
    const double t = std::numbers::pi * ring / kSphereRings;
    for (int segment = 0; segment < kSphereSegments; ++segment) {
      const double p = 2.0 * std::numbers::pi * segment / kSphereSegments;
      add_vertex({std::sin(t) * std::cos(p), std::cos(t), std::sin(t) * std::sin(p)});
    }
  }
  add_vertex({0.0, -1.0, 0.0});
  const auto bottom_pole = uint32_t(mesh.positions_mm.size() - 1);
  const auto at = [](int ring, int segment) {
    return uint32_t(1 + (ring - 1) * kSphereSegments + segment % kSphereSegments);
  };
  for (int s = 0; s < kSphereSegments; ++s)
    mesh.indices.insert(mesh.indices.end(), {0u, at(1, s + 1), at(1, s)});
  for (int ring = 1; ring + 1 < kSphereRings; ++ring)
    for (int s = 0; s < kSphereSegments; ++s) {
      const uint32_t a = at(ring, s), b = at(ring, s + 1), c = at(ring + 1, s + 1),
                     d = at(ring + 1, s);
      mesh.indices.insert(mesh.indices.end(), {a, b, c, a, c, d});
    }
  for (int s = 0; s < kSphereSegments; ++s)
    mesh.indices.insert(mesh.indices.end(),
                        {at(kSphereRings - 1, s), at(kSphereRings - 1, s + 1), bottom_pole});
}

bool inside_crop(const ChartFeature& f, double half) {
  const auto& r = f.rect_mm;
  return r[0] >= -half - kSlackMm && r[1] >= -half - kSlackMm && r[2] <= half + kSlackMm &&
         r[3] <= half + kSlackMm;
}

/// Whether the whole rectangle lies over the sphere seen from above.
bool inside_disc(const ChartFeature& f, double radius) {
  const auto& r = f.rect_mm;
  for (const double x : {r[0], r[2]})
    for (const double z : {r[1], r[3]})
      if (x * x + z * z > radius * radius + kSlackMm) return false;
  return true;
}

/// "dark skin" -> "dark_skin", "white 9.5" -> "white_9p5": for feature ids.
std::string id_part(const std::string& name) {
  std::string out;
  for (const char c : name) {
    if (std::isalnum(static_cast<unsigned char>(c)))
      out += char(std::tolower(static_cast<unsigned char>(c)));
    else if (c == '.')
      out += 'p';
    else
      out += '_';
  }
  return out;
}

/// "colorchecker_01_dark_skin": the id of a ColorChecker patch feature.
std::string patch_id(const ColorCheckerPatch& p) {
  char index[4];
  std::snprintf(index, sizeof index, "%02d", p.index);
  return std::string("colorchecker_") + index + "_" + id_part(p.name);
}

Json rect_json(const std::array<double, 4>& r) {
  return Json::array({r[0], r[1], r[2], r[3]});
}

Json srgb_json(const Srgb& c) {
  return Json::array({int(c[0]), int(c[1]), int(c[2])});
}

Json feature_json(const ChartFeature& f) {
  Json j;
  j["id"] = f.id;
  if (f.face == ChartFace::Bottom) j["face"] = "bottom";
  const std::string axis(1, f.orientation);
  switch (f.kind) {
    case ChartFeatureKind::LinePairs:
      j["kind"] = "line_pairs";
      j["rect_mm"] = rect_json(f.rect_mm);
      j["period_mm"] = f.period_mm;
      j["orientation"] = axis;
      j["first"] = "black";
      break;
    case ChartFeatureKind::Edge:
      j["kind"] = "edge";
      j["rect_mm"] = rect_json(f.rect_mm);
      j["orientation"] = axis;
      j["edge_mm"] = f.edge_mm;
      j["dark_side"] = axis + "<" + number(f.edge_mm);
      break;
    case ChartFeatureKind::Patch: {
      const ColorCheckerPatch& p = colorchecker_patches()[size_t(f.patch - 1)];
      j["kind"] = "patch";
      j["rect_mm"] = rect_json(f.rect_mm);
      j["index"] = p.index;
      j["name"] = p.name;
      j["srgb"] = srgb_json(p.srgb);
      break;
    }
  }
  return j;
}

/// Writes `text` to `path` through `path`.partial; returns the .partial path, not yet renamed.
fs::path write_partial(const fs::path& path, const std::string& text) {
  fs::path partial = path;
  partial += ".partial";
  std::ofstream out(partial, std::ios::binary | std::ios::trunc);
  if (!out) throw OutputError(path.string() + ": cannot create " + partial.string());
  out << text;
  out.close();
  if (!out) {
    std::error_code ignored;
    fs::remove(partial, ignored);
    throw OutputError(path.string() + ": writing failed (disk full?)");
  }
  return partial;
}

}  // namespace

ChartSpec chart_spec(const std::string& kind, double extent_mm, double thickness_mm) {
  ChartSpec spec;
  if (kind == "slab")
    spec.kind = ChartKind::Slab;
  else if (kind == "sphere")
    spec.kind = ChartKind::Sphere;
  else if (kind == "two-sided")
    spec.kind = ChartKind::TwoSided;
  else if (kind == "hollow")
    spec.kind = ChartKind::Hollow;
  else
    throw InputError("chart: '" + kind +
                     "' is not a chart (expected slab, sphere, two-sided or hollow)");
  // Written so that NaN fails too.
  if (!(extent_mm > 0.0 && extent_mm <= kChartSizeMm))
    throw InputError("chart: --extent-mm " + number(extent_mm) + " is outside (0, " +
                     number(kChartSizeMm) + "] (the chart is " + number(kChartSizeMm) +
                     " mm; it is cropped, never scaled)");
  if (!(thickness_mm > 0.0 && std::isfinite(thickness_mm)))
    throw InputError("chart: --thickness-mm " + number(thickness_mm) + " must be greater than 0");
  if (spec.kind == ChartKind::Hollow && thickness_mm > 4.0)
    throw InputError("chart: --thickness-mm " + number(thickness_mm) +
                     " is too thick for the hollow chart's walls (at most 4 mm: the inner faces "
                     "must hold the 20 mm image)");
  spec.extent_mm = extent_mm;
  spec.thickness_mm = thickness_mm;
  return spec;
}

const char* chart_kind_name(ChartKind kind) {
  switch (kind) {
    case ChartKind::Slab:
      return "slab";
    case ChartKind::Sphere:
      return "sphere";
    case ChartKind::TwoSided:
      return "two-sided";
    case ChartKind::Hollow:
      return "hollow";
  }
  return "?";
}

std::vector<ChartFeature> chart_back_layout() {
  std::vector<ChartFeature> back;
  // Cell borders at odd multiples of 1.25 mm, which no border of the front's features shares.
  const double first = -kHalfChart - kBackCellMm / 2.0;
  const int cells = int(std::lround(kChartSizeMm / kBackCellMm)) + 1;
  for (int j = 0; j < cells; ++j)
    for (int i = 0; i < cells; ++i) {
      ChartFeature f;
      f.kind = ChartFeatureKind::Patch;
      f.face = ChartFace::Bottom;
      f.patch = (3 * i + 7 * j) % 24 + 1;
      f.rect_mm = {std::max(-kHalfChart, first + kBackCellMm * i),
                   std::max(-kHalfChart, first + kBackCellMm * j),
                   std::min(kHalfChart, first + kBackCellMm * (i + 1)),
                   std::min(kHalfChart, first + kBackCellMm * (j + 1))};
      f.id = "back_cell_" + std::to_string(i) + "_" + std::to_string(j) + "_" +
             patch_id(colorchecker_patches()[size_t(f.patch - 1)]);
      back.push_back(f);
    }
  return back;
}

std::vector<ChartFeature> chart_layout() {
  std::vector<ChartFeature> features;
  const auto lines = [&](const char* id, double period_mm, char orientation,
                         std::array<double, 4> rect) {
    ChartFeature f;
    f.id = id;
    f.kind = ChartFeatureKind::LinePairs;
    f.rect_mm = rect;
    f.orientation = orientation;
    f.period_mm = period_mm;
    features.push_back(f);
  };
  const auto edge = [&](const char* id, char orientation, double edge_mm,
                        std::array<double, 4> rect) {
    ChartFeature f;
    f.id = id;
    f.kind = ChartFeatureKind::Edge;
    f.rect_mm = rect;
    f.orientation = orientation;
    f.edge_mm = edge_mm;
    features.push_back(f);
  };
  // The central 6 x 6 mm, which a reduced test keeps (--extent-mm 6). The edge runs along x so
  // that its profile (across z) is far from the line pairs' grating.
  lines("line_pairs_0p5mm", 0.5, 'x', {-3, -3, 0, 3});
  edge("edge", 'z', 0.0, {0.5, -2.5, 3, 2.5});
  // Beside the centre, 0.5 mm apart from it and from each other, within the sphere's outline.
  lines("line_pairs_0p25mm", 0.25, 'x', {-7.5, -3, -3.5, 3});
  lines("line_pairs_1mm", 1.0, 'x', {3.5, -3, 7.5, 3});
  // The corners: the same across z, the printer's coarser axis for --up y (slab only; they lie
  // beyond the sphere's outline).
  lines("line_pairs_0p25mm_z", 0.25, 'z', {-9.5, -9.5, -6.5, -3.5});
  lines("line_pairs_1mm_z", 1.0, 'z', {6.5, -9.5, 9.5, -3.5});
  lines("line_pairs_0p5mm_z", 0.5, 'z', {-9.5, 3.5, -6.5, 9.5});
  edge("edge_x", 'x', 8.0, {6.5, 3.5, 9.5, 9.5});
  // The ColorChecker in its standard 6 x 4 order, rows 1-2 before the centre and rows 3-4
  // after it: 8 mm of 2 mm patches do not fit in the 7 mm beside the central 6 mm.
  for (const ColorCheckerPatch& p : colorchecker_patches()) {
    const int row = (p.index - 1) / 6, column = (p.index - 1) % 6;
    const double x0 = -6.0 + 2.0 * column;
    const double z0 = row < 2 ? -7.5 + 2.0 * row : -0.5 + 2.0 * row;
    ChartFeature f;
    f.id = patch_id(p);
    f.kind = ChartFeatureKind::Patch;
    f.rect_mm = {x0, z0, x0 + 2.0, z0 + 2.0};
    f.patch = p.index;
    features.push_back(f);
  }
  return features;
}

ChartModel build_chart(const ChartSpec& spec) {
  ChartModel model;
  model.spec = spec;
  model.mesh.name = std::string("unscatter chart ") + chart_kind_name(spec.kind);
  const bool two_sided = spec.kind == ChartKind::TwoSided;
  const double half = spec.extent_mm / 2.0;
  if (spec.kind == ChartKind::Hollow) {
    model.mesh.texture = hollow_texture(spec.extent_mm);
    add_hollow(model.mesh, spec.thickness_mm);
    return model;
  }
  model.mesh.texture = chart_texture(spec.extent_mm, two_sided);
  if (spec.kind == ChartKind::Sphere)
    add_sphere(model.mesh);
  else
    add_slab(model.mesh, half, spec.thickness_mm, two_sided);
  std::vector<ChartFeature> layout = chart_layout();
  if (two_sided)
    for (const ChartFeature& f : chart_back_layout()) layout.push_back(f);
  for (const ChartFeature& f : layout)
    if (inside_crop(f, half) &&
        (spec.kind != ChartKind::Sphere || inside_disc(f, kChartSphereDiameterMm / 2.0)))
      model.features.push_back(f);
  return model;
}

nlohmann::ordered_json chart_description(const ChartModel& model, const std::string& model_file) {
  const ChartSpec& spec = model.spec;
  const double half = spec.extent_mm / 2.0;
  const double r = kChartSphereDiameterMm / 2.0;
  const bool slab = spec.kind == ChartKind::Slab || spec.kind == ChartKind::TwoSided;
  Json j;
  j["format"] = "unscatter-chart/1";
  j["chart"] = chart_kind_name(spec.kind);
  j["model_file"] = model_file;
  j["units"] = "mm";
  j["frame"] = "model (glTF y up; x, z span the chart top)";
  if (spec.kind == ChartKind::Hollow) {
    const double o = kChartHollowSideMm / 2.0;
    j["origin"] = "box centre at x = z = 0, floor's underside at y = 0, open at the top";
    j["size_mm"] = {kChartHollowSideMm, kChartHollowSideMm, kChartHollowSideMm};
    j["bounds_mm"] = {{"min", {-o, 0.0, -o}}, {"max", {o, kChartHollowSideMm, o}}};
    j["wall_mm"] = spec.thickness_mm;
    j["faces"] =
        "each outer side face: the chart, centred, read from outside; each inner side face: the "
        "back image, read from inside; floor and rim white";
  } else if (slab) {
    j["origin"] = "chart centre at x = z = 0, bottom face at y = 0";
    j["size_mm"] = {spec.extent_mm, spec.thickness_mm, spec.extent_mm};
    j["bounds_mm"] = {{"min", {-half, 0.0, -half}}, {"max", {half, spec.thickness_mm, half}}};
  } else {
    j["origin"] = "chart centre at x = z = 0 (the sphere's vertical axis), sphere on y = 0";
    j["size_mm"] = {2 * r, 2 * r, 2 * r};
    j["bounds_mm"] = {{"min", {-r, 0.0, -r}}, {"max", {r, 2 * r, r}}};
  }
  j["extent_mm"] = spec.extent_mm;
  j["thickness_mm"] = slab ? Json(spec.thickness_mm) : Json(nullptr);
  if (spec.kind == ChartKind::Sphere) {
    j["diameter_mm"] = 2 * r;
    j["centre_mm"] = {0.0, r, 0.0};
  }
  j["top_y_mm"] = slab                             ? spec.thickness_mm
                  : spec.kind == ChartKind::Hollow ? kChartHollowSideMm
                                                   : 2 * r;
  j["projection"] = "top";
  if (spec.kind == ChartKind::TwoSided)
    j["bottom"] =
        "the back image on the bottom face (y = 0), features with face \"bottom\": "
        "rect_mm in the same (x, z) frame, so seen from below (-y) it is mirrored in x";
  j["texture"] = {{"width", model.mesh.texture.width},
                  {"height", model.mesh.texture.height},
                  {"texels_per_mm", kChartTexelsPerMm},
                  {"origin_mm", {-kHalfChart, -kHalfChart}}};
  j["background_srgb"] = srgb_json(kWhite);
  Json features = Json::array();
  for (const ChartFeature& f : model.features) features.push_back(feature_json(f));
  j["features"] = std::move(features);
  return j;
}

fs::path chart_json_path(const fs::path& glb_path) {
  std::string ext = glb_path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  if (ext != ".glb" || glb_path.stem().empty())
    throw InputError("chart: --out '" + glb_path.string() + "' must be a file ending in .glb");
  fs::path json_path = glb_path;
  json_path.replace_extension(".chart.json");
  return json_path;
}

void write_chart(const ChartModel& model, const fs::path& glb_path) {
  const fs::path json_path = chart_json_path(glb_path);
  std::error_code ec;
  if (glb_path.has_parent_path()) {
    fs::create_directories(glb_path.parent_path(), ec);
    if (ec)
      throw OutputError(glb_path.parent_path().string() + ": cannot create folder (" +
                        ec.message() + ")");
  }
  // The json goes last, so a FILE.chart.json always describes the FILE.glb beside it.
  const std::string text =
      json_text(chart_description(model, glb_path.filename().string()), 2) + "\n";
  const fs::path partial = write_partial(json_path, text);
  try {
    write_glb(glb_path, model.mesh);
  } catch (...) {
    fs::remove(partial, ec);
    throw;
  }
  fs::rename(partial, json_path, ec);
  if (ec) {
    const std::string reason = ec.message();
    fs::remove(partial, ec);
    fs::remove(glb_path, ec);
    throw OutputError(json_path.string() + ": cannot rename from " + partial.string() + " (" +
                      reason + ")");
  }
}

}  // namespace unscatter
