#pragma once
// Big steps through homogeneous scattering material: "shell tracing" (Moon, Walter & Marschner
// 2007, "Rendering discrete random media using precomputed scattering solutions"). DESIGN
// section 7: most collisions of a print happen deep in homogeneous white, where a path makes
// hundreds of collisions before it comes back near a surface.
//
// If the ball of radius r around a scattering point lies inside one material and inside the
// boundary, the walk from that point until it first crosses the sphere depends only on the
// material's g and on the optical radius sigma_t r (absorption only scales the weight: albedo^n
// for n collisions, which is exact under albedo weighting). So the crossing can be drawn from a
// table of such walks simulated once, started at the centre along +z with albedo 1: where on
// the sphere the path crossed (relative to its initial direction), in which direction, and
// after how many collisions. A random rotation about the actual direction places it.
//
// The tables are finite samples (kShellEntries walks per radius), so they stand in for the exit
// distribution with a small, fixed error. Measured on the semi-infinite white slab (albedo
// 0.99947, 2e6 paths, one path seed, four table seeds): at 2^16 entries the reflectance moved
// by sd 8e-5 between table seeds (their mean 0.81000 against adding-doubling's 0.81006); at
// 2^15 by sd 4e-4. Hence 2^16: far below the suite's Monte Carlo noise and the 0.003 tolerance.
#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <vector>

namespace unscatter {

/// One precomputed crossing of a sphere.
struct ShellExit {
  float cos_exit;            ///< initial direction . radial direction of the crossing point
  float exit_radial;         ///< direction at the crossing, component along the radial direction
  float exit_tangent;        ///< ... along t, the initial direction's part orthogonal to the radial
  float exit_binormal;       ///< ... along radial x t
  std::uint32_t collisions;  ///< real collisions inside the sphere
};

/// Optical radii of the tables: 4 * sqrt(2)^k, k = 0..8 (4 to 64 mean free paths). Below 4 a
/// step saves too few collisions to pay for its table look-up and rotation.
inline constexpr int kShellRadii = 9;
inline constexpr double kShellMinRadius = 4.0;
/// Walks per table: a power of two, so an entry is picked with a mask. 2^16 walks of all nine
/// radii are 1.7e8 collisions (~3 s on 2 cores), so each radius is built on first use.
inline constexpr int kShellEntryBits = 16;
inline constexpr std::uint32_t kShellEntries = 1u << kShellEntryBits;

/// The shell tables of one Henyey-Greenstein anisotropy.
class ShellTables {
 public:
  /// The tables for g, cached for the process (thread-safe). Each radius's table is built on
  /// its first use (a walk that needs it waits; ~1.5 s for the largest on 2 cores).
  /// Deterministic: the same entries on every machine and thread count.
  static const ShellTables& for_g(double g);

  /// Tables for g, none built yet (for_g() is the normal entry).
  explicit ShellTables(double g);
  ShellTables(const ShellTables&) = delete;
  ShellTables& operator=(const ShellTables&) = delete;

  /// The anisotropy the tables were made for.
  double g() const { return g_; }
  /// Index of the largest table radius <= optical_radius, or -1 when below kShellMinRadius.
  int pick(double optical_radius) const {
    if (!(optical_radius >= kShellMinRadius)) return -1;
    int k = 0;
    while (k + 1 < kShellRadii && radii_[std::size_t(k) + 1] <= optical_radius) ++k;
    return k;
  }
  /// Optical radius of table k.
  double radius(int k) const { return radii_[std::size_t(k)]; }
  /// Entry `index` (masked to the table size) of table k; builds the table first if needed.
  const ShellExit& entry(int k, std::uint64_t index) const {
    const std::size_t slot = std::size_t(k);
    if (!built_[slot].load(std::memory_order_acquire)) build(k);
    return entries_[entry_slot(k, index)];
  }
  /// Asks the cache for entry(k, index) of a built table ahead of its use: the tables are MBs
  /// and a step reads one entry at random, so without this the read waits on memory.
  void prefetch(int k, std::uint64_t index) const {
    if (built_[std::size_t(k)].load(std::memory_order_relaxed))
      __builtin_prefetch(&entries_[entry_slot(k, index)]);
  }
  /// Mean collisions per step of table k (for benchmarks and tests).
  double mean_collisions(int k) const;

 private:
  void build(int k) const;
  // Where entry(k, index) lies in entries_.
  static std::size_t entry_slot(int k, std::uint64_t index) {
    return (std::size_t(k) << kShellEntryBits) | std::size_t(index & (kShellEntries - 1));
  }  // once per radius, whichever thread comes first

  double g_;
  std::array<double, kShellRadii> radii_{};
  mutable std::vector<ShellExit> entries_;
  mutable std::array<std::once_flag, kShellRadii> once_;
  mutable std::array<std::atomic<bool>, kShellRadii> built_{};
};

}  // namespace unscatter
