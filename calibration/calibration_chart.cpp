#include "calibration/calibration_chart.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>

#include "core/color/color.h"
#include "core/color/colorchecker.h"
#include "core/common/error.h"
#include "core/halftone/cmykw_mixture.h"
#include "core/halftone/error_diffusion.h"
#include "formats/text_fields.h"

namespace unscatter {
namespace {

// 3 x 5 digits, top row first, most significant bit the left column.
constexpr uint8_t kDigits[10][5] = {
    {7, 5, 5, 5, 7}, {2, 6, 2, 2, 7}, {7, 1, 7, 4, 7}, {7, 1, 7, 1, 7}, {5, 5, 7, 1, 1},
    {7, 4, 7, 1, 7}, {7, 4, 7, 5, 7}, {7, 1, 1, 1, 1}, {7, 5, 7, 5, 7}, {7, 5, 7, 1, 7}};
constexpr double kGlyphCellMm = 0.4;   // one font pixel: digits 1.2 x 2.0 mm
constexpr double kLabelDepthMm = 0.3;  // the digits' depth into the base's top

// A rectangle of printer voxels [i0, i1) x [j0, j1) (j: printer y, 0 = minimum).
struct VoxelRect {
  int i0 = 0, i1 = 0, j0 = 0, j1 = 0;
};

// The voxels whose centres lie in [x, x + w) x [y, y + h) mm.
VoxelRect voxel_rect(double x, double y, double w, double h, const PrinterGrid& g) {
  auto first = [](double mm, double pitch) { return int(std::ceil(mm / pitch - 0.5)); };
  VoxelRect r{first(x, g.pitch_x_mm), first(x + w, g.pitch_x_mm), first(y, g.pitch_y_mm),
              first(y + h, g.pitch_y_mm)};
  r.i0 = std::clamp(r.i0, 0, g.nx), r.i1 = std::clamp(r.i1, 0, g.nx);
  r.j0 = std::clamp(r.j0, 0, g.ny), r.j1 = std::clamp(r.j1, 0, g.ny);
  return r;
}

Cmykw pure(MaterialRole role, double fraction) {
  Cmykw m{};
  m[size_t(role)] = float(fraction);
  m[size_t(MaterialRole::White)] += float(1.0 - fraction);
  return m;
}

// The glyph rectangles of every patch's number, centred in the strip below it.
std::vector<VoxelRect> label_rects(const CalibrationChart& chart) {
  std::vector<VoxelRect> rects;
  const CalibrationChartOptions& o = chart.options;
  for (const CalibrationPatch& patch : chart.patches) {
    const std::string digits = std::to_string(patch.id);
    const double width = double(digits.size()) * 4.0 * kGlyphCellMm - kGlyphCellMm;
    const double x0 = patch.x_mm + 0.5 * (o.patch_mm - width);
    const double top = patch.y_mm - 0.5 * (o.label_mm - 5.0 * kGlyphCellMm);
    for (size_t d = 0; d < digits.size(); ++d)
      for (int row = 0; row < 5; ++row)
        for (int col = 0; col < 3; ++col)
          if (kDigits[digits[d] - '0'][row] & (4 >> col))
            rects.push_back(voxel_rect(x0 + (4.0 * double(d) + col) * kGlyphCellMm,
                                       top - (row + 1) * kGlyphCellMm, kGlyphCellMm, kGlyphCellMm,
                                       chart.printer));
  }
  return rects;
}

}  // namespace

CalibrationChart make_calibration_chart(const PrinterProfile& profile,
                                        const CalibrationChartOptions& options) {
  const CalibrationChartOptions& o = options;
  if (!(o.patch_mm >= 6.0 && o.patch_mm <= 50.0))
    throw InputError("calibration chart: patches must be 6 to 50 mm (measuring apertures)");
  if (!(o.height_mm >= 1.0 && o.base_mm >= 2.0 * kLabelDepthMm && o.gap_mm >= 0.0 &&
        o.label_mm >= 5.0 * kGlyphCellMm && o.margin_mm >= 0.0 && o.columns >= 1))
    throw InputError("calibration chart: height, base, gap, label strip or columns out of range");
  CalibrationChart chart;
  chart.options = o;
  auto add_mixture = [&](const std::string& name, const Cmykw& mixture) {
    CalibrationPatch p;
    p.name = name;
    p.mixture = mixture;
    chart.patches.push_back(p);
  };
  add_mixture("white", pure(MaterialRole::White, 1.0));
  const std::pair<MaterialRole, const char*> inks[4] = {{MaterialRole::Cyan, "cyan"},
                                                        {MaterialRole::Magenta, "magenta"},
                                                        {MaterialRole::Yellow, "yellow"},
                                                        {MaterialRole::Black, "black"}};
  for (const auto& [role, name] : inks)
    for (const double f : {1.0, 0.5, 0.25, 0.125}) {
      char text[48];
      std::snprintf(text, sizeof text, "%s %g%%", name, 100.0 * f);
      add_mixture(text, pure(role, f));
    }
  if (profile.cmykw.nodes.empty())
    throw InputError(profile.source.string() + ": the profile has no RGB -> CMYKW table");
  for (const ColorCheckerPatch& cc : colorchecker_patches()) {
    const glm::dvec3 linear =
        srgb_to_linear(glm::dvec3(cc.srgb[0], cc.srgb[1], cc.srgb[2]) / 255.0);
    Cmykw m = profile.cmykw.lookup(linear);
    float sum = 0.0f;
    for (float& f : m) sum += (f = std::max(f, 0.0f));
    for (float& f : m) f /= sum > 0.0f ? sum : 1.0f;
    add_mixture(colorchecker_name(cc), m);
  }
  // White over black is what shows white's extinction (over a thick base of its own, a
  // layer's thickness does not matter).
  const std::pair<MaterialRole, const char*> layers[6] = {
      {MaterialRole::Cyan, "cyan"},     {MaterialRole::Magenta, "magenta"},
      {MaterialRole::Yellow, "yellow"}, {MaterialRole::Black, "black"},
      {MaterialRole::Clear, "clear"},   {MaterialRole::White, "white"}};
  auto add_layer = [&](MaterialRole role, const char* name, double t, MaterialRole base) {
    CalibrationPatch p;
    p.layer = true;
    p.layer_material = role;
    p.layer_mm = t;
    p.base = base;
    char text[64];
    std::snprintf(text, sizeof text, "%s %g mm on %s", name, t,
                  base == MaterialRole::White ? "white" : "black");
    p.name = text;
    chart.patches.push_back(p);
  };
  for (const MaterialRole base : {MaterialRole::White, MaterialRole::Black})
    for (const auto& [role, name] : layers)
      for (const double t : {0.25, 0.5, 1.0, 2.0})
        if (role != base) add_layer(role, name, t, base);  // black on black is black
  // Two printer layers of each ink over white: an ink is optically thick at 0.25 mm in the
  // channel it absorbs (yellow's blue: 5.7 free paths), so only a thinner layer shows how
  // strongly it absorbs there rather than only its albedo.
  const double thin_mm = 2.0 * profile.layer_mm;
  for (size_t i = 0; i < 4; ++i)
    add_layer(layers[i].first, layers[i].second, thin_mm, MaterialRole::White);

  const ReflectanceCurve curve = profile.reflectance_curve.empty()
                                     ? ReflectanceCurve::eq4()
                                     : ReflectanceCurve::from_table(profile.reflectance_curve);
  const int rows = int((chart.patches.size() + size_t(o.columns) - 1) / size_t(o.columns));
  for (size_t n = 0; n < chart.patches.size(); ++n) {
    CalibrationPatch& p = chart.patches[n];
    p.id = int(n) + 1;
    // Row 0 at the top of the plate seen from above (maximum y), as a reader scans it.
    const int col = int(n) % o.columns, row = int(n) / o.columns;
    p.x_mm = o.margin_mm + col * (o.patch_mm + o.gap_mm);
    p.y_mm = o.margin_mm + o.label_mm + (rows - 1 - row) * (o.patch_mm + o.label_mm);
    if (!p.layer) {
      const glm::dvec3 rgb = predict_mixture_rgb(profile, curve, p.mixture);
      p.model_linear_rgb = {rgb.x, rgb.y, rgb.z};
    }
  }
  chart.plate_x_mm = 2.0 * o.margin_mm + o.columns * o.patch_mm + (o.columns - 1) * o.gap_mm;
  chart.plate_y_mm = 2.0 * o.margin_mm + rows * (o.patch_mm + o.label_mm);
  const double height = o.base_mm + o.height_mm + profile.clear_coat_mm;
  if (chart.plate_x_mm > profile.tray_mm[0] || chart.plate_y_mm > profile.tray_mm[1] ||
      height > profile.tray_mm[2])
    throw InputError("calibration chart: the plate does not fit the tray of " + profile.id);
  PrinterGrid& g = chart.printer;
  g.pitch_x_mm = profile.pitch_x_mm();
  g.pitch_y_mm = profile.pitch_y_mm();
  g.layer_mm = profile.layer_mm;
  g.nx = int(std::ceil(chart.plate_x_mm / g.pitch_x_mm - 1e-6));
  g.ny = int(std::ceil(chart.plate_y_mm / g.pitch_y_mm - 1e-6));
  g.object_slices = int(std::ceil(height / g.layer_mm - 1e-6));
  g.nz = std::max(g.object_slices, 30);
  return chart;
}

void halftone_calibration_chart(const CalibrationChart& chart, const PrinterProfile& profile,
                                const SliceSink& sink, Interrupter& interrupter) {
  const PrinterGrid& g = chart.printer;
  const CalibrationChartOptions& o = chart.options;
  if (chart.patches.size() > 254) throw Error("calibration chart: more patches than regions");
  std::vector<VoxelRect> patch_rects;
  for (const CalibrationPatch& p : chart.patches)
    patch_rects.push_back(voxel_rect(p.x_mm, p.y_mm, o.patch_mm, o.patch_mm, g));
  const std::vector<VoxelRect> digits = label_rects(chart);
  auto label = [&](MaterialRole role) { return uint8_t(profile.material_index(role)); };
  uint8_t mixing[kMixingMaterials];
  for (int m = 0; m < kMixingMaterials; ++m) mixing[m] = label(MaterialRole(m));
  const size_t pixels = size_t(g.nx) * size_t(g.ny);

  struct Buffers {
    std::vector<Cmykw> desired;
    std::vector<uint8_t> region, chosen;
    std::vector<PixelSpan> spans;
  };
  tbb::enumerable_thread_specific<Buffers> buffers;
  std::atomic<int> done{0};
  std::atomic<bool> cancelled{false};
  std::mutex progress_mutex;
  interrupter.start("halftone chart");
  tbb::parallel_for(tbb::blocked_range<int>(0, g.nz), [&](const tbb::blocked_range<int>& range) {
    Buffers& b = buffers.local();
    for (int k = range.begin(); k != range.end(); ++k) {
      if (cancelled.load()) return;
      MaterialSlice slice;
      slice.index = k;
      slice.width = g.nx;
      slice.height = g.ny;
      slice.labels.assign(pixels, kEmptyVoxel);
      const double z = (k + 0.5) * g.layer_mm;
      auto fill = [&](const VoxelRect& r, uint8_t value) {
        for (int j = r.j0; j < r.j1; ++j)
          std::memset(slice.labels.data() + size_t(g.ny - 1 - j) * size_t(g.nx) + size_t(r.i0),
                      value, size_t(std::max(0, r.i1 - r.i0)));
      };
      const double top = o.base_mm + o.height_mm;
      if (z < o.base_mm) {
        std::memset(slice.labels.data(), label(MaterialRole::White), pixels);
        if (z >= o.base_mm - kLabelDepthMm)
          for (const VoxelRect& r : digits) fill(r, label(MaterialRole::Black));
      } else if (z < top + profile.clear_coat_mm) {
        bool any_mixture = false;
        for (size_t n = 0; n < chart.patches.size(); ++n) {
          const CalibrationPatch& p = chart.patches[n];
          const VoxelRect& r = patch_rects[n];
          if (z >= top) {
            fill(r, label(MaterialRole::Clear));
          } else if (p.layer) {
            fill(r, label(z >= top - p.layer_mm ? p.layer_material : p.base));
          } else {
            if (!any_mixture) {
              b.desired.resize(pixels);
              b.chosen.resize(pixels);
              b.region.assign(pixels, 0);
              b.spans.assign(size_t(g.ny), PixelSpan{});
              any_mixture = true;
            }
            for (int j = r.j0; j < r.j1; ++j) {
              const int row = g.ny - 1 - j;
              const size_t start = size_t(row) * size_t(g.nx);
              std::fill(b.desired.begin() + ptrdiff_t(start) + r.i0,
                        b.desired.begin() + ptrdiff_t(start) + r.i1, p.mixture);
              std::memset(b.region.data() + start + size_t(r.i0), int(n) + 1,
                          size_t(std::max(0, r.i1 - r.i0)));
              PixelSpan& span = b.spans[size_t(row)];
              if (span.begin >= span.end) span = {r.i0, r.i1};
              span.begin = std::min(span.begin, r.i0);
              span.end = std::max(span.end, r.i1);
            }
          }
        }
        if (any_mixture) {
          diffuse_errors(g.nx, g.ny, b.desired.data(), b.region.data(), b.spans.data(),
                         b.chosen.data(), slice_modulation(HalftoneOptions{}, k));
          for (size_t q = 0; q < pixels; ++q)
            if (b.region[q]) slice.labels[q] = mixing[b.chosen[q]];
        }
      }
      sink(slice);
      const int finished = ++done;
      std::lock_guard<std::mutex> lock(progress_mutex);
      if (interrupter.wasInterrupted(int(100LL * finished / g.nz))) cancelled = true;
    }
  });
  if (cancelled) throw CancelledError("cancelled while halftoning the calibration chart");
  interrupter.end();
}

std::string calibration_chart_csv(const CalibrationChart& chart, const PrinterProfile& profile) {
  std::ostringstream csv;
  csv << "id,kind,name,x_mm,y_mm,size_mm,cyan,magenta,yellow,black,white,layer_material,"
         "layer_mm,base_material,model_srgb_r,model_srgb_g,model_srgb_b\n";
  auto name = [&](MaterialRole role) { return profile.material(role).name; };
  char row[512];
  for (const CalibrationPatch& p : chart.patches) {
    std::snprintf(row, sizeof row, "%d,%s,\"%s\",%.3f,%.3f,%.3f", p.id,
                  p.layer ? "layer" : "mixture", p.name.c_str(), p.x_mm, p.y_mm,
                  chart.options.patch_mm);
    csv << row;
    if (p.layer) {
      std::snprintf(row, sizeof row, ",,,,,,%s,%.3f,%s,,,\n", name(p.layer_material).c_str(),
                    p.layer_mm, name(p.base).c_str());
    } else {
      const glm::dvec3 srgb = linear_to_srgb(
          glm::dvec3(p.model_linear_rgb[0], p.model_linear_rgb[1], p.model_linear_rgb[2]));
      std::snprintf(row, sizeof row, ",%.6f,%.6f,%.6f,%.6f,%.6f,,,,%d,%d,%d\n", p.mixture[0],
                    p.mixture[1], p.mixture[2], p.mixture[3], p.mixture[4],
                    int(std::lround(255.0 * std::clamp(srgb.x, 0.0, 1.0))),
                    int(std::lround(255.0 * std::clamp(srgb.y, 0.0, 1.0))),
                    int(std::lround(255.0 * std::clamp(srgb.z, 0.0, 1.0))));
    }
    csv << row;
  }
  return csv.str();
}

std::vector<CalibrationPatch> read_calibration_chart_csv(const std::filesystem::path& csv,
                                                         const PrinterProfile& profile,
                                                         double* patch_mm) {
  std::ifstream in(csv, std::ios::binary);
  if (!in) throw InputError(csv.string() + ": cannot open the chart's patch list");
  std::vector<CalibrationPatch> patches;
  std::string line;
  int number = 0;
  auto fail = [&](const std::string& what) {
    throw InputError(csv.string() + ":" + std::to_string(number) + ": " + what);
  };
  auto material = [&](const std::string& name) {
    for (const Material& m : profile.materials)
      if (lower(name) == lower(m.name) || lower(name) == role_name(m.role)) return m.role;
    fail("material '" + name + "' is none of " + profile.id + "'s");
    return MaterialRole::White;
  };
  auto number_at = [&](const std::vector<std::string>& f, size_t i, const char* what) {
    double value = 0.0;
    if (!parse_double(f[i], value)) fail(std::string(what) + " '" + f[i] + "' is not a number");
    return value;
  };
  std::set<int> ids;
  double side = 0.0;
  bool header = true;
  while (std::getline(in, line)) {
    ++number;
    if (trim(line).empty() || trim(line).front() == '#') continue;
    const std::vector<std::string> f = split_csv_fields(trim(line), ',');
    if (header) {
      if (f.size() < 14 || f[0] != "id" || f[1] != "kind")
        fail("not a calibration chart's patch list (expected the header of patches.csv)");
      header = false;
      continue;
    }
    if (f.size() < 14) fail("expected at least 14 fields, found " + std::to_string(f.size()));
    CalibrationPatch p;
    if (!parse_int(f[0], p.id) || p.id <= 0) fail("id '" + f[0] + "' is not a patch number");
    if (!ids.insert(p.id).second) fail("patch " + f[0] + " is listed twice");
    p.name = f[2];
    p.x_mm = number_at(f, 3, "x_mm");
    p.y_mm = number_at(f, 4, "y_mm");
    const double size = number_at(f, 5, "size_mm");
    if (!(size >= 6.0 && size <= 50.0)) fail("size_mm '" + f[5] + "' is outside 6..50");
    if (!patches.empty() && size != side) fail("size_mm differs from the patches above");
    side = size;
    if (f[1] == "layer") {
      p.layer = true;
      p.layer_material = material(f[11]);
      p.layer_mm = number_at(f, 12, "layer_mm");
      p.base = material(f[13]);
      if (!(p.layer_mm > 0.0)) fail("a layer needs a positive layer_mm");
    } else if (f[1] == "mixture") {
      float sum = 0.0f;
      for (size_t i = 0; i < size_t(kMixingMaterials); ++i) {
        const double v = number_at(f, 6 + i, "fraction");
        if (!(v >= 0.0 && v <= 1.0)) fail("fraction '" + f[6 + i] + "' is outside 0..1");
        sum += (p.mixture[i] = float(v));
      }
      if (std::abs(sum - 1.0f) > 0.01f) fail("the fractions do not sum to 1");
      for (float& v : p.mixture) v /= sum;  // the file rounds them to 6 decimals
    } else {
      fail("kind '" + f[1] + "' is neither mixture nor layer");
    }
    patches.push_back(p);
  }
  if (patches.empty()) throw InputError(csv.string() + ": lists no patches");
  if (patch_mm) *patch_mm = side;
  return patches;
}

}  // namespace unscatter
