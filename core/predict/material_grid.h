#pragma once
// The medium of the prediction (DESIGN section 4 "Predict", §5.4): the halftoned material labels
// at printer resolution (600 x 300 DPI x 27 um block voxels, one material each) and the optical
// coefficients of each label. Labels are held in bricks of 8 x 4 x 16 voxels (x, y, z: about
// 0.34 x 0.34 x 0.43 mm); a brick of one label only (the white core, the empty exterior) is
// stored as that label, so only bricks near the surface cost a byte per voxel.
#include <array>
#include <cstddef>
#include <cstdint>
#include <glm/vec3.hpp>
#include <memory>
#include <mutex>
#include <vector>

#include "core/common/interrupter.h"
#include "core/halftone/printer_slices.h"
#include "core/profile/printer_profile.h"

namespace unscatter {

/// Optical coefficients of one label, per R, G, B channel [1/mm].
struct LabelOptics {
  glm::dvec3 sigma_t{0.0};  ///< extinction
  glm::dvec3 sigma_s{0.0};  ///< scattering (sigma_t * albedo)
  glm::dvec3 albedo{0.0};   ///< single-scattering albedo
  glm::dvec3 g{0.0};        ///< Henyey-Greenstein anisotropy
};

/// The halftoned print as a medium: a material label per printer voxel and its optics.
/// Voxel (i, j, k) covers [i, i+1) pitch_x x [j, j+1) pitch_y x [k, k+1) layer in the printer
/// frame [mm] (j counts up with y, unlike the slice rows). Read-only once built, so every query
/// is safe from any number of threads.
class MaterialGrid {
 public:
  /// Brick shape in voxels, as shifts (x 8, y 4, z 16: nearly cubic in mm).
  static constexpr int kBrickShiftX = 3, kBrickShiftY = 2, kBrickShiftZ = 4;
  static constexpr int kBrickX = 1 << kBrickShiftX, kBrickY = 1 << kBrickShiftY,
                       kBrickZ = 1 << kBrickShiftZ;
  static constexpr int kBrickVoxels = kBrickX * kBrickY * kBrickZ;
  /// block_label() of a brick holding more than one label.
  static constexpr int kMixedBrick = -1;

  MaterialGrid() = default;

  /// The printer grid the labels live on.
  const PrinterGrid& printer() const { return printer_; }

  /// Label of voxel (i, j, k); kEmptyVoxel outside the printer grid.
  uint8_t label(int i, int j, int k) const {
    if (i < 0 || j < 0 || k < 0 || i >= printer_.nx || j >= printer_.ny || k >= printer_.nz)
      return kEmptyVoxel;
    return label_unchecked(i, j, k);
  }

  /// Label of the printer voxel containing `point_mm` (printer frame); kEmptyVoxel outside.
  uint8_t label_at(const glm::dvec3& point_mm) const {
    // Written as !(a >= 0 && a < n) so that NaN also lands outside.
    const double fx = point_mm.x * inv_pitch_.x, fy = point_mm.y * inv_pitch_.y,
                 fz = point_mm.z * inv_pitch_.z;
    if (!(fx >= 0.0 && fx < double(printer_.nx) && fy >= 0.0 && fy < double(printer_.ny) &&
          fz >= 0.0 && fz < double(printer_.nz)))
      return kEmptyVoxel;
    return label_unchecked(int(fx), int(fy), int(fz));
  }

  /// Optics of a label (kEmptyVoxel included: the profile's clear material, see build).
  const LabelOptics& optics(uint8_t label) const { return optics_[label]; }
  /// Optics of the voxel containing `point_mm`.
  const LabelOptics& optics_at(const glm::dvec3& point_mm) const {
    return optics_[label_at(point_mm)];
  }

  /// The same voxels with the materials of `profile` (its materials in the order and roles of
  /// the one the grid was built with): a fit's trial parameters, a synthetic printer. Labels
  /// and the brick structure are kept; optics and majorant are recomputed. Throws Error when
  /// the grid holds a label the profile has no material for.
  void set_materials(const PrinterProfile& profile);

  /// Per-channel majorant: the largest sigma_t over the labels present in the grid [1/mm].
  const glm::dvec3& majorant() const { return majorant_; }

  /// Number of printer voxels holding each label over the whole printer grid (padding included).
  const std::array<uint64_t, 256>& label_counts() const { return counts_; }

  /// The single label of brick (bi, bj, bk), or kMixedBrick. Lets a walker take big steps
  /// through bricks of one material. Bricks past the grid's far faces count only their voxels
  /// inside the grid; outside the brick range: kEmptyVoxel.
  int block_label(int bi, int bj, int bk) const;
  /// Number of bricks along x, y, z.
  glm::ivec3 brick_counts() const { return {bnx_, bny_, bnz_}; }

  /// A lower bound [mm] on the distance from `point_mm` to any voxel whose label differs from
  /// the label at `point_mm` (the grid's faces count as such): the ball of that radius lies in
  /// voxels of one label. 0 in bricks of more than one label and outside the grid. From a
  /// brick-level distance transform built once by the builder, so thread-safe.
  double homogeneous_radius_mm(const glm::dvec3& point_mm) const;

  /// Index of the voxel containing `point_mm` (may lie outside the grid).
  glm::ivec3 voxel_of(const glm::dvec3& point_mm) const;
  /// Lower corner of voxel (i, j, k) [mm]; its extent is voxel_size_mm().
  glm::dvec3 voxel_min_mm(const glm::ivec3& voxel) const;
  /// Voxel pitches (x, y, layer) [mm].
  glm::dvec3 voxel_size_mm() const {
    return {printer_.pitch_x_mm, printer_.pitch_y_mm, printer_.layer_mm};
  }

  /// Bytes held by the labels (brick table and dense bricks).
  size_t memory_bytes() const;
  /// Number of bricks stored a byte per voxel.
  size_t dense_bricks() const { return pool_.size() / size_t(kBrickVoxels); }

 private:
  friend class MaterialGridBuilder;

  // Brick table entries: this bit set means a uniform brick whose label is the low byte;
  // otherwise the entry is the brick's number in pool_.
  static constexpr uint32_t kUniformBit = 0x80000000u;

  uint8_t label_unchecked(int i, int j, int k) const {
    const size_t brick =
        (size_t(k >> kBrickShiftZ) * size_t(bny_) + size_t(j >> kBrickShiftY)) * size_t(bnx_) +
        size_t(i >> kBrickShiftX);
    const uint32_t entry = bricks_[brick];
    if (entry & kUniformBit) return uint8_t(entry);
    const size_t local =
        (size_t(k & (kBrickZ - 1)) * kBrickY + size_t(j & (kBrickY - 1))) * kBrickX +
        size_t(i & (kBrickX - 1));
    return pool_[size_t(entry) * kBrickVoxels + local];
  }

  PrinterGrid printer_;
  glm::dvec3 inv_pitch_{0.0};
  int bnx_ = 0, bny_ = 0, bnz_ = 0;
  std::vector<uint32_t> bricks_;
  std::vector<uint8_t> pool_;
  // Per brick: the largest L (capped at 255) such that every brick within Chebyshev distance L
  // (in bricks) is uniform with this brick's label; 0 for mixed bricks and bricks next to
  // another label (a mixed brick gives radius 0: see homogeneous_radius_mm).
  std::vector<uint8_t> brick_reach_;
  glm::dvec3 brick_mm_{0.0};  // brick size [mm]
  std::array<LabelOptics, 256> optics_{};
  glm::dvec3 majorant_{0.0};
  std::array<uint64_t, 256> counts_{};
};

/// Collects halftoned slices (from halftone_slices, any order, any thread) into a MaterialGrid.
/// Slices wait until the 16 of their brick layer have arrived, then are packed into bricks, so
/// only a few slices are held at a time when slices arrive roughly in order.
class MaterialGridBuilder {
 public:
  /// Prepares for the slices of `printer`; the optics come from `profile` (labels are indices
  /// into its materials; empty voxels take the clear material's optics).
  MaterialGridBuilder(const PrinterGrid& printer, const PrinterProfile& profile);
  ~MaterialGridBuilder();
  MaterialGridBuilder(const MaterialGridBuilder&) = delete;
  MaterialGridBuilder& operator=(const MaterialGridBuilder&) = delete;

  /// Adds one slice; thread-safe. Throws Error for a slice of the wrong size, an index out of
  /// range, a repeated slice, or a label that is no material of the profile.
  void add(const MaterialSlice& slice);
  /// A sink for halftone_slices that forwards to add(); the builder must outlive it.
  SliceSink sink();
  /// The finished grid. Throws Error when slices are missing. The builder is spent afterwards.
  MaterialGrid finish();

 private:
  struct Layer;
  void pack_layer(int layer, Layer& pending);
  void compute_brick_reach();

  MaterialGrid grid_;
  std::mutex mutex_;
  std::vector<std::unique_ptr<Layer>> layers_;
  std::vector<std::vector<uint8_t>> layer_pools_;  // dense bricks of each brick layer
  std::vector<uint8_t> seen_;                      // per slice: arrived
  int material_count_ = 0;
};

/// Halftones `solution` over the geometry of `grid` onto `printer` (halftone_slices) straight
/// into a MaterialGrid: what the predictor walks through.
MaterialGrid build_material_grid(const SolutionGrid& grid, const openvdb::Vec3SGrid& solution,
                                 const PrinterGrid& printer, const HalftoneOptions& options,
                                 const PrinterProfile& profile,
                                 Interrupter& interrupter = null_interrupter());

}  // namespace unscatter
