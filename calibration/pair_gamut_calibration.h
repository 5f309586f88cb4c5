#pragma once
// The pair gamut of a profile (paper §6.1, DESIGN section 4): for each wall thickness, every
// pair of the 27 colours with channels in {0, 0.5, 1} (351 pairs) set as the targets of a
// two-sided slab's faces and solved by the full-volume optimizer; every iterate's pair of face
// appearances is an achievable pair, and per channel the convex hull of ((c + c') / 2, |c - c'|)
// over all of them is the gamut. The targets are laterally uniform, so the optimum is too: each
// run optimizes a depth profile only, on the test bed reduced to one voxel column (its edge
// padding makes that column the whole layer: a laterally infinite layered slab, traced by the
// same walk and gradient; PairGamut.DepthProfileAgreesWithTheFullVolume checks it against a
// periodic 4 x 4 bed). Work is checkpointed per thickness in OUT.checkpoint/, so a stopped run
// resumes.
#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

#include "core/common/interrupter.h"
#include "core/gamut/pair_gamut.h"
#include "core/optimize/volume_optimizer.h"
#include "core/profile/printer_profile.h"

namespace unscatter {

/// How the pair gamut is computed.
struct PairGamutOptions {
  /// Wall thicknesses [mm]: 10 from 0.25 to 3 by default.
  std::vector<double> thickness_mm{0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 2.0, 2.5, 2.75, 3.0};
  std::vector<double> levels{0.0, 0.5, 1.0};  ///< channel values of the colours
  int pair_limit = 0;                         ///< the first N pairs only (0: all)
  int layers = 16;                            ///< depth layers of each wall
  std::uint64_t spp = 1024;                   ///< paths per face and channel of each evaluation
  int iterations = 10;                        ///< optimizer iterations per pair (a cap)
  std::uint64_t seed = 0;
  bool resume = false;  ///< keep finished thicknesses of OUT.checkpoint (same settings only)
};

/// Every pair of distinct colours of `levels`^3, in a fixed order (351 for three levels).
std::vector<std::pair<glm::dvec3, glm::dvec3>> pair_gamut_pairs(const std::vector<double>& levels);

/// The optimizer settings of each pair's run: appearance variables through `curve` (which must
/// outlive them), roulette at 1e-3 (walls are thin: paths are short, and a smooth estimate lets
/// the optimizer converge), options.spp, options.iterations and options.seed.
VolumeOptimizerOptions pair_gamut_optimizer_options(const PairGamutOptions& options,
                                                    const ReflectanceCurve& curve);

/// The checkpoint folder of a pair gamut written to `out`.
std::filesystem::path checkpoint_folder(const std::filesystem::path& out);

/// Computes the pair gamut and writes it to `out` (a TSV, pair_gamut_io.h) with `comment` in its
/// header; progress per thickness on `log`, stage "pair gamut" on `interrupter` (CancelledError
/// keeps the finished thicknesses in OUT.checkpoint/). Throws Error on bad options.
PairGamut compute_pair_gamut(const PrinterProfile& profile, const PairGamutOptions& options,
                             const std::filesystem::path& out, const std::string& comment,
                             std::ostream& log, Interrupter& interrupter = null_interrupter());

/// Names the pair gamut file `table` in the profile JSON `profile_json` (calibration.pair_gamut,
/// relative to the profile's folder), with the command and seed that made it
/// (calibration.pair_gamut_command, pair_gamut_seed); rewrites the profile atomically and
/// checks it loads. Throws InputError when the profile does not parse, OutputError.
void register_pair_gamut(const std::filesystem::path& profile_json,
                         const std::filesystem::path& table, const std::string& command,
                         std::uint64_t seed);

}  // namespace unscatter
