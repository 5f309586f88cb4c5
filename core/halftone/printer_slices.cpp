#include "core/halftone/printer_slices.h"

#include <openvdb/tools/Interpolation.h>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <mutex>
#include <optional>

#include "core/common/error.h"
#include "core/halftone/error_diffusion.h"

namespace unscatter {
namespace {

// Error-diffusion regions: no error flows between the colour shell and the white core.
constexpr uint8_t kShellRegion = 1;
constexpr uint8_t kCoreRegion = 2;

// Distances [mm] closer than this to a decision threshold are decided voxel by voxel: trilinear
// interpolation of float corners may round a few ulps past the corners' range.
constexpr float kClassMargin = 1e-5f;

// What a solution cell (8 lattice points) decides for every printer voxel inside it.
enum CellClass : uint8_t { kCellEmpty, kCellClear, kCellCore, kCellExact };

// Solution-lattice coordinate, cell and fraction of each printer column (or row), computed as
// BoxSampler does, so the cached interpolation is bit-identical to sampling the tree.
struct AxisSamples {
  std::vector<int> cell;
  std::vector<double> fraction;
  /// first_column[c]: the first printer column in lattice cell cell.front() + c (cells are
  /// non-decreasing), one past the last for c = cell.back() - cell.front() + 1.
  std::vector<int> first_column;
};

AxisSamples axis_samples(int count, double pitch_mm, double inv_h) {
  AxisSamples axis;
  axis.cell.resize(size_t(count));
  axis.fraction.resize(size_t(count));
  for (int i = 0; i < count; ++i) {
    const double index = (i + 0.5) * pitch_mm * inv_h;
    axis.cell[size_t(i)] = int(std::floor(index));
    axis.fraction[size_t(i)] = index - double(axis.cell[size_t(i)]);
  }
  const int cells = axis.cell.back() - axis.cell.front() + 1;
  axis.first_column.assign(size_t(cells) + 1, count);
  for (int i = count - 1; i >= 0; --i)
    axis.first_column[size_t(axis.cell[size_t(i)] - axis.cell.front())] = i;
  for (int c = cells - 1; c >= 0; --c)
    axis.first_column[size_t(c)] =
        std::min(axis.first_column[size_t(c)], axis.first_column[size_t(c) + 1]);
  return axis;
}

// Values of a tree on one lattice plane z over [x0, x0 + nx) x [y0, y0 + ny), row-major,
// read a leaf's 8 x 8 footprint at a time: all of them, or only those a voxel asks for. Where
// the tree holds no leaf the value is one throughout (a tile or the background), read once.
template <typename TreeT>
class LatticePlane {
 public:
  using ValueT = typename TreeT::ValueType;

  void reset(const TreeT& tree, int z, int x0, int y0, int nx, int ny) {
    accessor_.emplace(tree);
    z_ = z;
    x0_ = x0;
    y0_ = y0;
    nx_ = nx;
    ny_ = ny;
    bx0_ = x0 & ~(kDim - 1);
    by0_ = y0 & ~(kDim - 1);
    blocks_x_ = ((x0 + nx - 1 - bx0_) / kDim) + 1;
    const int blocks_y = ((y0 + ny - 1 - by0_) / kDim) + 1;
    values_.resize(size_t(nx) * size_t(ny));
    filled_.assign(size_t(blocks_x_) * size_t(blocks_y), 0);
  }
  void fill_all() {
    for (size_t b = 0; b < filled_.size(); ++b)
      fill_block(int(b % size_t(blocks_x_)), int(b / size_t(blocks_x_)));
  }
  /// Makes the points (x, y) .. (x + 1, y + 1) of the plane (relative to x0, y0) valid.
  void fill_around(int x, int y) {
    const int bxa = (x0_ + x - bx0_) / kDim, bxb = (x0_ + x + 1 - bx0_) / kDim;
    const int bya = (y0_ + y - by0_) / kDim, byb = (y0_ + y + 1 - by0_) / kDim;
    for (int by = bya; by <= byb; ++by)
      for (int bx = bxa; bx <= bxb; ++bx) fill_block(bx, by);
  }
  const ValueT* data() const { return values_.data(); }

 private:
  using LeafT = typename TreeT::LeafNodeType;
  static constexpr int kDim = int(LeafT::DIM);

  void fill_block(int bx, int by) {
    uint8_t& filled = filled_[size_t(by) * size_t(blocks_x_) + size_t(bx)];
    if (filled) return;
    filled = 1;
    const int ox = bx0_ + bx * kDim, oy = by0_ + by * kDim;
    const int xlo = std::max(ox, x0_), xhi = std::min(ox + kDim, x0_ + nx_);
    const int ylo = std::max(oy, y0_), yhi = std::min(oy + kDim, y0_ + ny_);
    ValueT* out = values_.data();
    if (const LeafT* leaf = accessor_->probeConstLeaf(openvdb::Coord(ox, oy, z_))) {
      for (int y = ylo; y < yhi; ++y)
        for (int x = xlo; x < xhi; ++x)
          out[size_t(y - y0_) * size_t(nx_) + size_t(x - x0_)] =
              leaf->getValue(openvdb::Coord(x, y, z_));
    } else {
      const ValueT value = accessor_->getValue(openvdb::Coord(ox, oy, z_));
      for (int y = ylo; y < yhi; ++y)
        std::fill_n(out + size_t(y - y0_) * size_t(nx_) + size_t(xlo - x0_), xhi - xlo, value);
    }
  }

  std::optional<openvdb::tree::ValueAccessor<const TreeT>> accessor_;
  int z_ = 0, x0_ = 0, y0_ = 0, nx_ = 0, ny_ = 0, bx0_ = 0, by0_ = 0, blocks_x_ = 1;
  std::vector<ValueT> values_;
  std::vector<uint8_t> filled_;  // per 8 x 8 block
};

// Buffers one worker reuses from slice to slice.
struct HalftoneScratch {
  // The two lattice planes around the slice, [front] at plane_z and the other above it; the
  // slices between two planes (about three) and the next pair's lower plane reuse them.
  LatticePlane<openvdb::FloatTree> sdf[2];
  LatticePlane<openvdb::Vec3STree> colour[2];
  int front = 0;
  int plane_z = std::numeric_limits<int>::min();
  bool any_inside = false;          // some cell of the pair holds more than empty voxels
  std::vector<float> low, high;     // corner ranges, per lattice point then per cell
  std::vector<uint8_t> cell_class;  // per lattice cell of the planes
  SliceBuffers own;  // per printer voxel; a tray's parts share their thread's instead
};

// Makes scratch's planes those of lattice z = cz and cz + 1 over the slice's points, with each
// cell's class from the range of its eight corners, reusing what the previous slice read.
void prepare_planes(const SolutionGrid& grid, const openvdb::Vec3SGrid& solution, int cz, int x0,
                    int y0, int px, int py, double coat, double shell, HalftoneScratch& scratch) {
  if (cz == scratch.plane_z) return;
  if (cz == scratch.plane_z + 1) {
    scratch.front = 1 - scratch.front;  // the upper plane becomes the lower
  } else {
    scratch.sdf[scratch.front].reset(grid.sdf->tree(), cz, x0, y0, px, py);
    scratch.sdf[scratch.front].fill_all();
    scratch.colour[scratch.front].reset(solution.tree(), cz, x0, y0, px, py);
  }
  scratch.plane_z = cz;
  const int back = 1 - scratch.front;
  scratch.sdf[back].reset(grid.sdf->tree(), cz + 1, x0, y0, px, py);
  scratch.sdf[back].fill_all();
  // The solution is read only around the colour shell's voxels (LatticePlane::fill_around).
  scratch.colour[back].reset(solution.tree(), cz + 1, x0, y0, px, py);

  const float empty_above = float(coat) + kClassMargin;
  const float clear_above = kClassMargin, clear_below = float(coat) - kClassMargin;
  const bool has_core = std::isfinite(shell);
  const float core_below = has_core ? -float(shell) - kClassMargin : 0.0f;
  // Corner range of each cell: first over z (per lattice point), then over y, then over x.
  const size_t plane = size_t(px) * size_t(py);
  scratch.cell_class.resize(plane);
  scratch.low.resize(plane);
  scratch.high.resize(plane);
  const float* s0 = scratch.sdf[scratch.front].data();
  const float* s1 = scratch.sdf[back].data();
  float* low = scratch.low.data();
  float* high = scratch.high.data();
  for (size_t p = 0; p < plane; ++p) {
    low[p] = std::min(s0[p], s1[p]);
    high[p] = std::max(s0[p], s1[p]);
  }
  bool any_inside = false;
  for (int y = 0; y + 1 < py; ++y) {
    float* lo_row = low + size_t(y) * size_t(px);
    float* hi_row = high + size_t(y) * size_t(px);
    const float* lo_next = lo_row + px;
    const float* hi_next = hi_row + px;
    for (int x = 0; x < px; ++x) {
      lo_row[x] = std::min(lo_row[x], lo_next[x]);
      hi_row[x] = std::max(hi_row[x], hi_next[x]);
    }
    uint8_t* classes = scratch.cell_class.data() + size_t(y) * size_t(px);
    bool row_inside = false;
    for (int x = 0; x + 1 < px; ++x) {
      const float lo = std::min(lo_row[x], lo_row[x + 1]);
      const float hi = std::max(hi_row[x], hi_row[x + 1]);
      uint8_t cls = kCellExact;
      cls = (has_core && hi < core_below) ? uint8_t(kCellCore) : cls;
      cls = (lo > clear_above && hi < clear_below) ? uint8_t(kCellClear) : cls;
      cls = lo > empty_above ? uint8_t(kCellEmpty) : cls;
      classes[x] = cls;
      row_inside |= cls != kCellEmpty;
    }
    any_inside |= row_inside;
  }
  scratch.any_inside = any_inside;
}

}  // namespace

ThresholdModulation slice_modulation(const HalftoneOptions& options, int k) {
  return ThresholdModulation{options.threshold_modulation, uint64_t(k)};
}

namespace {

// Slice k with every voxel empty.
MaterialSlice empty_slice(const PrinterGrid& printer, int k) {
  MaterialSlice slice;
  slice.index = k;
  slice.width = printer.nx;
  slice.height = printer.ny;
  slice.labels.assign(size_t(printer.nx) * size_t(printer.ny), kEmptyVoxel);
  return slice;
}

MaterialSlice reference_halftone_slice(const SolutionGrid& grid,
                                       const openvdb::Vec3SGrid& solution_grid,
                                       const PrinterProfile& profile, const PrinterGrid& printer,
                                       const HalftoneOptions& options, int k) {
  MaterialSlice slice = empty_slice(printer, k);
  const size_t pixels = slice.labels.size();
  if (k >= printer.object_slices) return slice;

  const int clear = profile.material_index(MaterialRole::Clear);
  int mixing[kMixingMaterials];
  for (int m = 0; m < kMixingMaterials; ++m) mixing[m] = profile.material_index(MaterialRole(m));

  const double inv_h = 1.0 / grid.voxel_mm;
  const double z_index = (k + 0.5) * printer.layer_mm * inv_h;
  const double coat = profile.clear_coat_mm;
  openvdb::FloatGrid::ConstAccessor sdf(grid.sdf->tree());
  openvdb::Vec3SGrid::ConstAccessor solution(solution_grid.tree());
  const Cmykw white{0, 0, 0, 0, 1};

  std::vector<Cmykw> desired(pixels);
  std::vector<uint8_t> region(pixels, 0);
  bool any_material = false;
  for (int row = 0; row < printer.ny; ++row) {
    const int j = printer.ny - 1 - row;
    const double y_index = (j + 0.5) * printer.pitch_y_mm * inv_h;
    for (int i = 0; i < printer.nx; ++i) {
      const double x_index = (i + 0.5) * printer.pitch_x_mm * inv_h;
      const openvdb::Vec3R at(x_index, y_index, z_index);
      const double distance = openvdb::tools::BoxSampler::sample(sdf, at);
      const size_t p = size_t(row) * size_t(printer.nx) + size_t(i);
      if (distance > coat) continue;
      if (distance > 0.0) {
        slice.labels[p] = uint8_t(clear);
        continue;
      }
      any_material = true;
      if (-distance > options.colored_shell_mm) {
        region[p] = kCoreRegion;
        desired[p] = white;
      } else {
        region[p] = kShellRegion;
        const openvdb::Vec3s c = openvdb::tools::BoxSampler::sample(solution, at);
        desired[p] = profile.cmykw.lookup(glm::dvec3(c.x(), c.y(), c.z()));
      }
    }
  }
  if (!any_material) return slice;
  std::vector<uint8_t> chosen;
  diffuse_errors(printer.nx, printer.ny, desired, region, chosen, slice_modulation(options, k));
  for (size_t p = 0; p < pixels; ++p)
    if (region[p]) slice.labels[p] = uint8_t(mixing[chosen[p]]);
  return slice;
}

// The labels of reference_halftone_slice, at a cost that follows the surface: both grids are
// read once per lattice point of the slice's two planes instead of eight times per printer
// voxel; lattice cells whose corners all lie beyond the coat, inside the coat band or deep in the
// white core label their voxels without interpolating; the white core, whose error is always
// zero (it only ever asks for white), takes white without diffusion, and the diffusion visits
// only each row's colour-shell span.
MaterialSlice cached_halftone_slice(const SolutionGrid& grid,
                                    const openvdb::Vec3SGrid& solution_grid,
                                    const PrinterProfile& profile, const PrinterGrid& printer,
                                    const HalftoneOptions& options, int k, const AxisSamples& xs,
                                    const AxisSamples& ys, HalftoneScratch& scratch,
                                    SliceBuffers& buffers) {
  MaterialSlice slice = empty_slice(printer, k);
  const size_t pixels = slice.labels.size();
  if (k >= printer.object_slices) return slice;

  const uint8_t clear = uint8_t(profile.material_index(MaterialRole::Clear));
  uint8_t mixing[kMixingMaterials];
  for (int m = 0; m < kMixingMaterials; ++m)
    mixing[m] = uint8_t(profile.material_index(MaterialRole(m)));
  const uint8_t white_label = mixing[int(MaterialRole::White)];

  const double inv_h = 1.0 / grid.voxel_mm;
  const double z_index = (k + 0.5) * printer.layer_mm * inv_h;
  const int cz = int(std::floor(z_index));
  const double fz = z_index - double(cz);
  const double coat = profile.clear_coat_mm;
  const double shell = options.colored_shell_mm;

  // Lattice points the slice reads: x0 .. x0 + px - 1, y0 .. y0 + py - 1 (cells one fewer).
  const int x0 = xs.cell.front(), px = xs.cell.back() + 2 - x0;
  const int y0 = ys.cell.front(), py = ys.cell.back() + 2 - y0;
  prepare_planes(grid, solution_grid, cz, x0, y0, px, py, coat, shell, scratch);
  const float* s0 = scratch.sdf[scratch.front].data();
  const float* s1 = scratch.sdf[1 - scratch.front].data();
  if (!scratch.any_inside) return slice;

  buffers.desired.resize(pixels);
  if (buffers.region.size() != pixels) buffers.region.assign(pixels, 0);  // zero between slices
  buffers.chosen.resize(pixels);
  buffers.spans.assign(size_t(printer.ny), PixelSpan{});
  bool any_shell = false;
  glm::dvec3 last_colour(std::numeric_limits<double>::quiet_NaN());
  Cmykw last_mixture{};
  for (int row = 0; row < printer.ny; ++row) {
    const int j = printer.ny - 1 - row;
    const int cy = ys.cell[size_t(j)] - y0;
    const double fy = ys.fraction[size_t(j)];
    const uint8_t* classes = scratch.cell_class.data() + size_t(cy) * size_t(px);
    uint8_t* labels = slice.labels.data() + size_t(row) * size_t(printer.nx);
    PixelSpan& span = buffers.spans[size_t(row)];
    for (int cx = 0; cx + 1 < px; ++cx) {
      const int first = xs.first_column[size_t(cx)], last = xs.first_column[size_t(cx) + 1];
      if (first == last) continue;
      const uint8_t cls = classes[cx];
      if (cls == kCellEmpty) continue;
      if (cls == kCellClear || cls == kCellCore) {
        std::memset(labels + first, cls == kCellClear ? clear : white_label, size_t(last - first));
        continue;
      }
      // The cell's corners in BoxSampler's order: data[dx][dy][dz].
      const size_t a = size_t(cy) * size_t(px) + size_t(cx), b = a + size_t(px);
      float data[2][2][2] = {{{s0[a], s1[a]}, {s0[b], s1[b]}},
                             {{s0[a + 1], s1[a + 1]}, {s0[b + 1], s1[b + 1]}}};
      for (int i = first; i < last; ++i) {
        const openvdb::Vec3R uvw(xs.fraction[size_t(i)], fy, fz);
        const double distance = openvdb::tools::BoxSampler::trilinearInterpolation(data, uvw);
        if (distance > coat) continue;
        if (distance > 0.0) {
          labels[i] = clear;
          continue;
        }
        if (-distance > shell) {
          labels[i] = white_label;
          continue;
        }
        LatticePlane<openvdb::Vec3STree>& colour0 = scratch.colour[scratch.front];
        LatticePlane<openvdb::Vec3STree>& colour1 = scratch.colour[1 - scratch.front];
        colour0.fill_around(cx, cy);
        colour1.fill_around(cx, cy);
        const openvdb::Vec3s* c0 = colour0.data();
        const openvdb::Vec3s* c1 = colour1.data();
        openvdb::Vec3s colours[2][2][2] = {{{c0[a], c1[a]}, {c0[b], c1[b]}},
                                           {{c0[a + 1], c1[a + 1]}, {c0[b + 1], c1[b + 1]}}};
        const openvdb::Vec3s c = openvdb::tools::BoxSampler::trilinearInterpolation(colours, uvw);
        const glm::dvec3 colour(c.x(), c.y(), c.z());
        // Deep inside, the solution is one value over long runs: look it up once per run.
        if (!(colour == last_colour)) {
          last_mixture = profile.cmykw.lookup(colour);
          last_colour = colour;
        }
        const size_t p = size_t(row) * size_t(printer.nx) + size_t(i);
        buffers.desired[p] = last_mixture;
        buffers.region[p] = kShellRegion;
        if (span.begin >= span.end) span.begin = i;
        span.end = i + 1;
        any_shell = true;
      }
    }
  }
  if (!any_shell) return slice;
  diffuse_errors(printer.nx, printer.ny, buffers.desired.data(), buffers.region.data(),
                 buffers.spans.data(), buffers.chosen.data(), slice_modulation(options, k));
  for (int row = 0; row < printer.ny; ++row) {
    const PixelSpan span = buffers.spans[size_t(row)];
    const size_t start = size_t(row) * size_t(printer.nx);
    for (int i = span.begin; i < span.end; ++i)
      if (buffers.region[start + size_t(i)]) {
        slice.labels[start + size_t(i)] = mixing[buffers.chosen[start + size_t(i)]];
        buffers.region[start + size_t(i)] = 0;
      }
  }
  return slice;
}

}  // namespace

PrinterGrid make_printer_grid(const glm::dvec3& object_size_mm, const PrinterProfile& profile,
                              int min_slices) {
  PrinterGrid grid;
  grid.pitch_x_mm = profile.pitch_x_mm();
  grid.pitch_y_mm = profile.pitch_y_mm();
  grid.layer_mm = profile.layer_mm;
  const glm::dvec3 total = object_size_mm + glm::dvec3(2.0 * profile.clear_coat_mm);
  // A tiny tolerance keeps an exact multiple of the pitch from gaining a voxel to rounding.
  auto count = [](double length, double pitch) {
    return std::max(1, int(std::ceil(length / pitch - 1e-6)));
  };
  grid.nx = count(total.x, grid.pitch_x_mm);
  grid.ny = count(total.y, grid.pitch_y_mm);
  grid.object_slices = count(total.z, grid.layer_mm);
  grid.nz = std::max(grid.object_slices, min_slices);
  return grid;
}

MaterialSlice halftone_slice(const SolutionGrid& grid, const openvdb::Vec3SGrid& solution,
                             const PrinterProfile& profile, const PrinterGrid& printer,
                             const HalftoneOptions& options, int k) {
  if (options.reference_sampling)
    return reference_halftone_slice(grid, solution, profile, printer, options, k);
  const double inv_h = 1.0 / grid.voxel_mm;
  HalftoneScratch scratch;
  return cached_halftone_slice(grid, solution, profile, printer, options, k,
                               axis_samples(printer.nx, printer.pitch_x_mm, inv_h),
                               axis_samples(printer.ny, printer.pitch_y_mm, inv_h), scratch,
                               scratch.own);
}

struct SliceHalftoner::Impl {
  const SolutionGrid& grid;
  const openvdb::Vec3SGrid& solution;
  const PrinterProfile& profile;
  PrinterGrid printer;
  HalftoneOptions options;
  AxisSamples xs, ys;
  HalftoneScratch scratch;
};

SliceHalftoner::SliceHalftoner(const SolutionGrid& grid, const openvdb::Vec3SGrid& solution,
                               const PrinterProfile& profile, const PrinterGrid& printer,
                               const HalftoneOptions& options) {
  const double inv_h = 1.0 / grid.voxel_mm;
  impl_.reset(new Impl{grid, solution, profile, printer, options,
                       axis_samples(printer.nx, printer.pitch_x_mm, inv_h),
                       axis_samples(printer.ny, printer.pitch_y_mm, inv_h), HalftoneScratch{}});
}
SliceHalftoner::~SliceHalftoner() = default;
SliceHalftoner::SliceHalftoner(SliceHalftoner&&) noexcept = default;
SliceHalftoner& SliceHalftoner::operator=(SliceHalftoner&&) noexcept = default;

MaterialSlice SliceHalftoner::slice(int k, SliceBuffers* shared) {
  Impl& m = *impl_;
  if (m.options.reference_sampling)
    return reference_halftone_slice(m.grid, m.solution, m.profile, m.printer, m.options, k);
  return cached_halftone_slice(m.grid, m.solution, m.profile, m.printer, m.options, k, m.xs, m.ys,
                               m.scratch, shared ? *shared : m.scratch.own);
}

const PrinterGrid& SliceHalftoner::printer() const {
  return impl_->printer;
}

void halftone_slices(const SolutionGrid& grid, const openvdb::Vec3SGrid& solution,
                     const PrinterProfile& profile, const PrinterGrid& printer,
                     const HalftoneOptions& options, const SliceSink& sink,
                     Interrupter& interrupter) {
  interrupter.start("halftone");
  const double inv_h = 1.0 / grid.voxel_mm;
  const AxisSamples xs = axis_samples(printer.nx, printer.pitch_x_mm, inv_h);
  const AxisSamples ys = axis_samples(printer.ny, printer.pitch_y_mm, inv_h);
  tbb::enumerable_thread_specific<HalftoneScratch> scratch;
  std::atomic<int> done{0};
  std::atomic<bool> cancelled{false};
  std::mutex progress_mutex;
  // Runs of consecutive slices per task, in order, so that a worker's planes serve the next
  // slice; each slice still depends only on the inputs.
  tbb::parallel_for(
      tbb::blocked_range<int>(0, printer.nz, 8), [&](const tbb::blocked_range<int>& r) {
        for (int k = r.begin(); k != r.end(); ++k) {
          if (cancelled.load()) return;
          if (options.reference_sampling)
            sink(reference_halftone_slice(grid, solution, profile, printer, options, k));
          else {
            HalftoneScratch& local = scratch.local();
            sink(cached_halftone_slice(grid, solution, profile, printer, options, k, xs, ys, local,
                                       local.own));
          }
          const int finished = ++done;
          std::lock_guard<std::mutex> lock(progress_mutex);
          if (interrupter.wasInterrupted(int(100LL * finished / printer.nz))) cancelled = true;
        }
      });
  if (cancelled) throw CancelledError("cancelled while halftoning");
  interrupter.end();
}

}  // namespace unscatter
