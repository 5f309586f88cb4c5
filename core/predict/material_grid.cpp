#include "core/predict/material_grid.h"

#include <algorithm>
#include <cmath>
#include <glm/common.hpp>
#include <string>

#include "core/common/error.h"

namespace unscatter {

int MaterialGrid::block_label(int bi, int bj, int bk) const {
  if (bi < 0 || bj < 0 || bk < 0 || bi >= bnx_ || bj >= bny_ || bk >= bnz_) return kEmptyVoxel;
  const uint32_t entry =
      bricks_[(size_t(bk) * size_t(bny_) + size_t(bj)) * size_t(bnx_) + size_t(bi)];
  return (entry & kUniformBit) ? int(entry & 0xFFu) : kMixedBrick;
}

double MaterialGrid::homogeneous_radius_mm(const glm::dvec3& point_mm) const {
  const double fx = point_mm.x * inv_pitch_.x, fy = point_mm.y * inv_pitch_.y,
               fz = point_mm.z * inv_pitch_.z;
  if (!(fx >= 0.0 && fx < double(printer_.nx) && fy >= 0.0 && fy < double(printer_.ny) &&
        fz >= 0.0 && fz < double(printer_.nz)))
    return 0.0;
  // The same voxel as label_at(), so the brick is the one holding the point's label.
  const int bi = int(fx) >> kBrickShiftX, bj = int(fy) >> kBrickShiftY,
            bk = int(fz) >> kBrickShiftZ;
  const size_t brick = (size_t(bk) * size_t(bny_) + size_t(bj)) * size_t(bnx_) + size_t(bi);
  if (!(bricks_[brick] & kUniformBit)) return 0.0;
  // Distance to the brick's own faces, then L rings of bricks of the same label: a voxel of
  // another label lies L + 1 bricks away along some axis, so at least L bricks' width further.
  const glm::dvec3 lo = glm::dvec3(bi, bj, bk) * brick_mm_;
  const glm::dvec3 hi = lo + brick_mm_;
  double face = std::min({point_mm.x - lo.x, hi.x - point_mm.x, point_mm.y - lo.y,
                          hi.y - point_mm.y, point_mm.z - lo.z, hi.z - point_mm.z});
  const double reach = double(brick_reach_[brick]);
  const double brick_min = std::min({brick_mm_.x, brick_mm_.y, brick_mm_.z});
  // Bricks past the grid's far faces are clipped: voxels outside the grid are empty.
  const glm::dvec3 size = glm::dvec3(printer_.nx, printer_.ny, printer_.nz) * voxel_size_mm();
  const double grid_face = std::min({point_mm.x, size.x - point_mm.x, point_mm.y,
                                     size.y - point_mm.y, point_mm.z, size.z - point_mm.z});
  face = std::min(face + reach * brick_min, grid_face);
  // A margin for the rounding between millimetres and voxel indices.
  return std::max(0.0, face * (1.0 - 1e-9) - 1e-9);
}

glm::ivec3 MaterialGrid::voxel_of(const glm::dvec3& point_mm) const {
  return glm::ivec3(int(std::floor(point_mm.x * inv_pitch_.x)),
                    int(std::floor(point_mm.y * inv_pitch_.y)),
                    int(std::floor(point_mm.z * inv_pitch_.z)));
}

glm::dvec3 MaterialGrid::voxel_min_mm(const glm::ivec3& voxel) const {
  return glm::dvec3(voxel) * voxel_size_mm();
}

size_t MaterialGrid::memory_bytes() const {
  return bricks_.size() * sizeof(uint32_t) + pool_.size();
}

// Slices of one brick layer that have arrived so far.
struct MaterialGridBuilder::Layer {
  std::vector<std::vector<uint8_t>> slices;  // by k within the layer
  int arrived = 0;
  std::array<uint64_t, 256> counts{};
};

namespace {

LabelOptics optics_of(const Material& m) {
  LabelOptics o;
  o.sigma_t = m.sigma_t;
  o.albedo = m.albedo;
  o.sigma_s = m.sigma_s();
  o.g = m.g;
  return o;
}

// Empty voxels inside the boundary (between the halftoned voxels and the coat's meshed outer
// surface, or past the grid's faces) are filled with the coat: the clear material's optics.
void fill_optics(std::array<LabelOptics, 256>& optics, const PrinterProfile& profile) {
  optics.fill(optics_of(profile.material(MaterialRole::Clear)));
  for (size_t m = 0; m < profile.materials.size(); ++m) optics[m] = optics_of(profile.materials[m]);
}

glm::dvec3 majorant_of(const std::array<LabelOptics, 256>& optics,
                       const std::array<uint64_t, 256>& counts) {
  glm::dvec3 majorant(0.0);
  for (size_t label = 0; label < counts.size(); ++label)
    if (counts[label] > 0) majorant = glm::max(majorant, optics[label].sigma_t);
  return majorant;
}

}  // namespace

void MaterialGrid::set_materials(const PrinterProfile& profile) {
  for (size_t label = profile.materials.size(); label < size_t(kEmptyVoxel); ++label)
    if (counts_[label] > 0)
      throw Error("material grid: label " + std::to_string(label) + " has no material in " +
                  profile.id);
  fill_optics(optics_, profile);
  majorant_ = majorant_of(optics_, counts_);
}

MaterialGridBuilder::MaterialGridBuilder(const PrinterGrid& printer,
                                         const PrinterProfile& profile) {
  if (printer.nx <= 0 || printer.ny <= 0 || printer.nz <= 0)
    throw Error("material grid: empty printer grid");
  if (profile.materials.size() >= size_t(kEmptyVoxel))
    throw Error("material grid: too many materials for one-byte labels");
  MaterialGrid& g = grid_;
  g.printer_ = printer;
  g.inv_pitch_ =
      glm::dvec3(1.0 / printer.pitch_x_mm, 1.0 / printer.pitch_y_mm, 1.0 / printer.layer_mm);
  g.bnx_ = (printer.nx + MaterialGrid::kBrickX - 1) >> MaterialGrid::kBrickShiftX;
  g.bny_ = (printer.ny + MaterialGrid::kBrickY - 1) >> MaterialGrid::kBrickShiftY;
  g.bnz_ = (printer.nz + MaterialGrid::kBrickZ - 1) >> MaterialGrid::kBrickShiftZ;
  const size_t bricks = size_t(g.bnx_) * size_t(g.bny_) * size_t(g.bnz_);
  if (bricks >= size_t(MaterialGrid::kUniformBit))
    throw Error("material grid: printer grid too large");
  g.bricks_.assign(bricks, MaterialGrid::kUniformBit | kEmptyVoxel);
  layers_.resize(size_t(g.bnz_));
  layer_pools_.resize(size_t(g.bnz_));
  seen_.assign(size_t(printer.nz), 0);
  material_count_ = int(profile.materials.size());

  fill_optics(g.optics_, profile);
}

MaterialGridBuilder::~MaterialGridBuilder() = default;

void MaterialGridBuilder::add(const MaterialSlice& slice) {
  const PrinterGrid& p = grid_.printer_;
  if (slice.width != p.nx || slice.height != p.ny ||
      slice.labels.size() != size_t(p.nx) * size_t(p.ny))
    throw Error("material grid: slice " + std::to_string(slice.index) + " is " +
                std::to_string(slice.width) + " x " + std::to_string(slice.height) +
                ", the printer grid " + std::to_string(p.nx) + " x " + std::to_string(p.ny));
  if (slice.index < 0 || slice.index >= p.nz)
    throw Error("material grid: slice index " + std::to_string(slice.index) + " outside 0.." +
                std::to_string(p.nz - 1));
  for (uint8_t label : slice.labels)
    if (label != kEmptyVoxel && int(label) >= material_count_)
      throw Error("material grid: slice " + std::to_string(slice.index) + " holds label " +
                  std::to_string(int(label)) + ", not a material of the profile");

  const int layer = slice.index >> MaterialGrid::kBrickShiftZ;
  const int depth = std::min(MaterialGrid::kBrickZ, p.nz - layer * MaterialGrid::kBrickZ);
  // Copy outside the lock: it is the expensive part.
  std::vector<uint8_t> labels = slice.labels;
  std::unique_ptr<Layer> ready;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (seen_[size_t(slice.index)])
      throw Error("material grid: slice " + std::to_string(slice.index) + " added twice");
    seen_[size_t(slice.index)] = 1;
    auto& pending = layers_[size_t(layer)];
    if (!pending) {
      pending = std::make_unique<Layer>();
      pending->slices.resize(size_t(depth));
    }
    pending->slices[size_t(slice.index & (MaterialGrid::kBrickZ - 1))] = std::move(labels);
    if (++pending->arrived == depth) ready = std::move(pending);
  }
  if (!ready) return;
  pack_layer(layer, *ready);
  std::lock_guard<std::mutex> lock(mutex_);
  for (size_t l = 0; l < ready->counts.size(); ++l) grid_.counts_[l] += ready->counts[l];
}

// Packs one complete brick layer. Only this layer's brick entries and pool are written, so
// layers pack concurrently without a lock.
void MaterialGridBuilder::pack_layer(int layer, Layer& pending) {
  MaterialGrid& g = grid_;
  const PrinterGrid& p = g.printer_;
  const int depth = int(pending.slices.size());
  std::vector<uint8_t>& pool = layer_pools_[size_t(layer)];
  std::array<uint8_t, MaterialGrid::kBrickVoxels> brick;
  for (int bj = 0; bj < g.bny_; ++bj)
    for (int bi = 0; bi < g.bnx_; ++bi) {
      brick.fill(kEmptyVoxel);
      const int i0 = bi * MaterialGrid::kBrickX, j0 = bj * MaterialGrid::kBrickY;
      const int ni = std::min(MaterialGrid::kBrickX, p.nx - i0);
      const int nj = std::min(MaterialGrid::kBrickY, p.ny - j0);
      const uint8_t first = pending.slices[0][size_t(p.ny - 1 - j0) * size_t(p.nx) + size_t(i0)];
      bool uniform = true;
      for (int lz = 0; lz < depth; ++lz) {
        const std::vector<uint8_t>& s = pending.slices[size_t(lz)];
        for (int lj = 0; lj < nj; ++lj) {
          // Slice rows run from maximum y down.
          const size_t row = size_t(p.ny - 1 - (j0 + lj)) * size_t(p.nx);
          for (int li = 0; li < ni; ++li) {
            const uint8_t label = s[row + size_t(i0 + li)];
            brick[size_t((lz * MaterialGrid::kBrickY + lj) * MaterialGrid::kBrickX + li)] = label;
            ++pending.counts[label];
            uniform = uniform && label == first;
          }
        }
      }
      uint32_t& entry =
          g.bricks_[(size_t(layer) * size_t(g.bny_) + size_t(bj)) * size_t(g.bnx_) + size_t(bi)];
      if (uniform) {
        entry = MaterialGrid::kUniformBit | first;
      } else {
        // Numbered within the layer for now; finish() adds the layer's offset.
        entry = uint32_t(pool.size() / MaterialGrid::kBrickVoxels);
        pool.insert(pool.end(), brick.begin(), brick.end());
      }
    }
  pending.slices.clear();
}

SliceSink MaterialGridBuilder::sink() {
  return [this](const MaterialSlice& slice) { add(slice); };
}

MaterialGrid MaterialGridBuilder::finish() {
  std::lock_guard<std::mutex> lock(mutex_);
  MaterialGrid& g = grid_;
  const auto missing = std::find(seen_.begin(), seen_.end(), uint8_t(0));
  if (missing != seen_.end())
    throw Error("material grid: slice " + std::to_string(missing - seen_.begin()) +
                " never arrived");
  // Join the layers' pools in layer order, so the layout does not depend on arrival order.
  size_t total = 0;
  for (const auto& pool : layer_pools_) total += pool.size();
  g.pool_.reserve(total);
  const size_t per_layer = size_t(g.bnx_) * size_t(g.bny_);
  for (size_t layer = 0; layer < layer_pools_.size(); ++layer) {
    const uint32_t offset = uint32_t(g.pool_.size() / MaterialGrid::kBrickVoxels);
    g.pool_.insert(g.pool_.end(), layer_pools_[layer].begin(), layer_pools_[layer].end());
    std::vector<uint8_t>().swap(layer_pools_[layer]);
    for (size_t b = layer * per_layer; b < (layer + 1) * per_layer; ++b)
      if (!(g.bricks_[b] & MaterialGrid::kUniformBit)) g.bricks_[b] += offset;
  }
  compute_brick_reach();
  g.majorant_ = majorant_of(g.optics_, g.counts_);
  return std::move(grid_);
}

// A multi-source breadth-first search over the 26-connected brick grid gives each brick its
// Chebyshev distance D to the nearest seed: a mixed brick, or a uniform brick with a neighbour
// (bricks outside the grid count as empty) of another label or mixed. No seed lies within D - 1
// of a brick, and a non-seed's neighbours all share its label, so every brick within D of it
// is uniform with its label: D is the brick's reach.
void MaterialGridBuilder::compute_brick_reach() {
  MaterialGrid& g = grid_;
  g.brick_mm_ = glm::dvec3(MaterialGrid::kBrickX, MaterialGrid::kBrickY, MaterialGrid::kBrickZ) *
                g.voxel_size_mm();
  const int nx = g.bnx_, ny = g.bny_, nz = g.bnz_;
  const size_t count = g.bricks_.size();
  auto index = [&](int i, int j, int k) {
    return (size_t(k) * size_t(ny) + size_t(j)) * size_t(nx) + size_t(i);
  };
  constexpr uint8_t kUnset = 255;
  g.brick_reach_.assign(count, kUnset);
  std::vector<uint32_t> frontier, next;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const int own = g.block_label(i, j, k);
        bool seed = own == MaterialGrid::kMixedBrick;
        for (int dk = -1; dk <= 1 && !seed; ++dk)
          for (int dj = -1; dj <= 1 && !seed; ++dj)
            for (int di = -1; di <= 1 && !seed; ++di)
              seed = g.block_label(i + di, j + dj, k + dk) != own;
        if (seed) {
          g.brick_reach_[index(i, j, k)] = 0;
          frontier.push_back(uint32_t(index(i, j, k)));
        }
      }
  // Distances past 254 bricks (over 8 cm) stay capped at 255.
  for (uint8_t d = 1; d < kUnset && !frontier.empty(); ++d) {
    next.clear();
    for (const uint32_t b : frontier) {
      const int i = int(b % uint32_t(nx)), j = int((b / uint32_t(nx)) % uint32_t(ny)),
                k = int(b / (uint32_t(nx) * uint32_t(ny)));
      for (int dk = -1; dk <= 1; ++dk)
        for (int dj = -1; dj <= 1; ++dj)
          for (int di = -1; di <= 1; ++di) {
            const int ii = i + di, jj = j + dj, kk = k + dk;
            if (ii < 0 || jj < 0 || kk < 0 || ii >= nx || jj >= ny || kk >= nz) continue;
            uint8_t& r = g.brick_reach_[index(ii, jj, kk)];
            if (r != kUnset) continue;
            r = d;
            next.push_back(uint32_t(index(ii, jj, kk)));
          }
    }
    frontier.swap(next);
  }
}

MaterialGrid build_material_grid(const SolutionGrid& grid, const openvdb::Vec3SGrid& solution,
                                 const PrinterGrid& printer, const HalftoneOptions& options,
                                 const PrinterProfile& profile, Interrupter& interrupter) {
  MaterialGridBuilder builder(printer, profile);
  halftone_slices(grid, solution, profile, printer, options, builder.sink(), interrupter);
  return builder.finish();
}

}  // namespace unscatter
