#pragma once
// Test charts for measuring scattering compensation (`unscatter chart slab|sphere|two-sided`):
// a textured
// slab or sphere written as FILE.glb, plus FILE.chart.json that says where every feature of
// the texture lies on the model, so that a measurement (a scan, a photograph, a prediction)
// can be compared with what was asked for.
//
// Model frame: glTF, y up, millimetres in this description (the .glb itself is in metres, as
// glTF requires). The chart's centre is at x = z = 0 and the model stands on y = 0:
//   slab   x, z in [-E/2, E/2], y in [0, T]; the top face (y = T) carries the chart, the other
//          faces are white;
//   two-sided  the slab, its bottom face (y = 0) carrying the back image (chart_back_layout(),
//          a ColorChecker mosaic; paper Fig. 12: thin walls with a different image on each
//          face), texture rows
//          808-1607; for --thickness-mm 0.5, 1 or 2.5 the thin-wall cross-talk charts
//   hollow an open box, x, z in [-15, 15], y in [0, 30], walls and floor T thick (default 1 mm):
//          each outer side face shows the chart (20 mm, centred, read from outside, chart -z
//          up), each inner side face the back image the same way seen from inside, the rest
//          white (texture: chart, 208 white rows, back image, 208 white rows); one quad per
//          face and a rim of four mitred trapezoids, so the mesh closes without T-junctions.
//          No features are listed (the chart is on eight faces at once).
//   sphere diameter 20 mm, centre (0, 10, 0); both hemispheres carry the chart by orthographic
//          projection along y, so seen from straight above every feature has its millimetre
//          size (and the lower hemisphere, seen from below, shows it mirrored).
// The chart itself is a 20 x 20 mm square at 40 texels per mm (0.025 mm texels), anchored at
// x = z = -10 mm: texel column i covers x in [-10 + i/40, -10 + (i+1)/40], row j covers z in
// [-10 + j/40, ...]. The texture image is 800 x 808 texels: the chart, then 8 white rows that
// the slab's plain faces point at. Texture coordinates follow glTF (origin at the image's
// top-left corner): u = (x + 10) / 20 grows with x, v = (z + 10) * 40 / 808 grows with z, so
// image row 0 is the chart's -z edge and the image seen from above (+y, x to the right) is
// the chart unmirrored. For --up y the printer's slices show it the same way (printer
// y = -model z, slice row 0 at maximum printer y).
//
// Layout of the full chart (rect_mm = [x0, z0, x1, z1]); black is sRGB 0, white 255, the
// background white:
//   centre 6 x 6 mm (what a 6 mm crop keeps):
//     line_pairs_0p5mm     [-3, -3, 0, 3]       period 0.5 mm, lines alternate along x
//     edge                 [0.5, -2.5, 3, 2.5]  black where z < 0, white above
//   outside the centre:
//     line_pairs_0p25mm    [-7.5, -3, -3.5, 3]  along x
//     line_pairs_1mm       [3.5, -3, 7.5, 3]    along x
//     line_pairs_0p25mm_z  [-9.5, -9.5, -6.5, -3.5]  along z (the printer's coarser axis)
//     line_pairs_1mm_z     [6.5, -9.5, 9.5, -3.5]    along z
//     line_pairs_0p5mm_z   [-9.5, 3.5, -6.5, 9.5]    along z
//     edge_x               [6.5, 3.5, 9.5, 9.5]  black where x < 8
//     ColorChecker, 2 mm patches without gaps, 6 per row in the standard order: rows 1-2
//     (patches 1-12) in x [-6, 6], z [-7.5, -3.5]; rows 3-4 (patches 13-24) in x [-6, 6],
//     z [3.5, 7.5] (the chart is split around the centre because 8 mm of patches do not fit
//     beside it). Patch k (1-based), row r = (k-1)/6, column c = (k-1)%6:
//     x [-6 + 2c, -4 + 2c], z [-7.5 + 2r, -5.5 + 2r] for r < 2, [-0.5 + 2r, 1.5 + 2r] else.
//   Every line-pair rectangle starts with a black line at its low edge (x0, or z0 for _z).
//
// --extent-mm E crops the chart to the central E x E mm: the slab becomes E x E (the sphere
// stays 20 mm and only the texture is cropped: white outside), texels keep their place and
// size, nothing is rescaled. Features not entirely inside the crop (and, for the sphere, not
// entirely inside its outline seen from above, the disc of radius 10 mm) are not listed in the
// json; features cut by the crop keep their visible part in the texture.
//
// FILE.chart.json (version "unscatter-chart/1"):
//   format        "unscatter-chart/1"
//   chart         "slab" | "sphere"
//   model_file    the .glb's file name
//   units         "mm"
//   frame         "model (glTF y up; x, z span the chart top)"
//   origin        where x = y = z = 0 is (text)
//   size_mm       [sx, sy, sz]: the model's bounding box size
//   bounds_mm     {"min": [x, y, z], "max": [x, y, z]}
//   extent_mm     E: side of the (cropped) chart square
//   thickness_mm  T (slab); null for the sphere
//   diameter_mm   sphere only: 20
//   centre_mm     sphere only: [0, 10, 0]
//   top_y_mm      y of the chart surface's highest point (slab: T; sphere: 20)
//   projection    "top": rect_mm are (x, z) seen from +y, orthographically
//   texture       {"width", "height", "texels_per_mm", "origin_mm": [x, z] of texel (0,0)'s
//                 outer corner}
//   background_srgb [255, 255, 255]
//   features      array of objects, each with
//       id        e.g. "line_pairs_0p5mm", "edge", "colorchecker_01_dark_skin"
//       kind      "line_pairs" | "edge" | "patch"
//       rect_mm   [x0, z0, x1, z1] in the model frame, x0 < x1, z0 < z1
//     line_pairs: period_mm, orientation ("x" | "z": the coordinate along which black and
//                 white alternate), first ("black": the line at x0 / z0)
//     edge:       orientation ("x" | "z": the coordinate across the edge), edge_mm (its
//                 position), dark_side (e.g. "z<0": where it is black; white on the other side)
//     patch:      index (1..24, ColorChecker order), name, srgb [r, g, b] (8-bit)
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "core/color/colorchecker.h"
#include "formats/gltf_writer.h"

namespace unscatter {

/// Side of the full chart square [mm].
constexpr double kChartSizeMm = 20.0;
/// Texture resolution of the chart [texels per mm].
constexpr int kChartTexelsPerMm = 40;
/// Diameter of the sphere chart [mm].
constexpr double kChartSphereDiameterMm = 20.0;
/// Outer side of the hollow chart [mm] and its default wall.
constexpr double kChartHollowSideMm = 30.0;
constexpr double kChartHollowWallMm = 1.0;

enum class ChartKind {
  Slab,
  Sphere,
  TwoSided,  ///< a slab whose bottom face carries a different image (paper Fig. 12)
  Hollow,    ///< an open box, 30 mm, thin walls: the chart outside, the back image inside
};

/// Which face of a two-sided chart a feature is on.
enum class ChartFace { Top, Bottom };

/// What to build; make it with chart_spec(), which validates.
struct ChartSpec {
  ChartKind kind = ChartKind::Slab;
  double extent_mm = kChartSizeMm;  ///< side of the chart square kept, in (0, 20]
  double thickness_mm = 5.0;        ///< slab thickness or hollow wall (> 0); the sphere ignores it
};

/// Validates the command's values: kind "slab", "sphere", "two-sided" or "hollow", extent in
/// (0, 20], thickness > 0 (hollow: at most 4 mm).
/// Throws InputError with a one-line message naming the option.
ChartSpec chart_spec(const std::string& kind, double extent_mm, double thickness_mm);

/// "slab", "sphere" or "two-sided".
const char* chart_kind_name(ChartKind kind);

enum class ChartFeatureKind { LinePairs, Edge, Patch };

/// One feature of the chart texture, in model millimetres (see the layout above).
struct ChartFeature {
  std::string id;
  ChartFeatureKind kind = ChartFeatureKind::Patch;
  std::array<double, 4> rect_mm{};  ///< x0, z0, x1, z1
  char orientation = 'x';           ///< line pairs, edge: 'x' or 'z', the coordinate that
                                    ///< changes colour
  double period_mm = 0.0;           ///< line pairs: one black plus one white line
  double edge_mm = 0.0;             ///< edge: black where the coordinate is below this
  int patch = 0;                    ///< patch: index into colorchecker_patches() + 1
  ChartFace face = ChartFace::Top;  ///< two-sided charts: the face it is drawn on
};

/// Every feature of the full 20 mm chart, in the order the json lists them.
std::vector<ChartFeature> chart_layout();
/// The back image of a two-sided chart: a mosaic of the 24 ColorChecker colours in 2.5 mm
/// cells (cell i, j from the chart's -x, -z corner shows patch (3 i + 7 j) mod 24 + 1, so no
/// two neighbours match), clipped to the chart. Its cell borders lie at odd multiples of
/// 1.25 mm, at least 0.25 mm from every border of the front's features, so the front's own
/// errors at its edges do not line up with the back image and the imprint measure
/// (imprint_correlation) sees cross-talk only; ids prefixed "back_".
std::vector<ChartFeature> chart_back_layout();

/// The model of a chart: the mesh with its texture and the features the json lists.
struct ChartModel {
  ChartSpec spec;
  GlbMesh mesh;
  std::vector<ChartFeature> features;  ///< those entirely visible on this model
};

/// Builds the chart `spec` asks for (geometry, texture, listed features).
ChartModel build_chart(const ChartSpec& spec);

/// The FILE.chart.json object for `model`, keys in the order documented above; `model_file` is
/// the .glb's file name.
nlohmann::ordered_json chart_description(const ChartModel& model, const std::string& model_file);

/// FILE.chart.json for FILE.glb. Throws InputError unless `glb_path` ends in .glb.
std::filesystem::path chart_json_path(const std::filesystem::path& glb_path);

/// Writes `glb_path` and its chart_json_path(), each through a .partial file and a rename, the
/// json last (creating the folder if needed). Throws InputError for a path not ending in .glb,
/// OutputError naming the file when writing fails.
void write_chart(const ChartModel& model, const std::filesystem::path& glb_path);

}  // namespace unscatter
