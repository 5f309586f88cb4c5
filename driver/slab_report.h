#pragma once
// The `unscatter slab` command (§5.4 test bed) without its command-line library: the arguments
// as given, the slab and run options they describe, the run, and its JSON and text output. It
// is a library of its own so that unit tests link it; driver/slab_command.h binds the options
// and calls run_slab_command():
//
//   unscatter slab (--albedo A[,G,B] --sigma-t S[,G,B] --thickness-mm T |
//                   --layer ALBEDO:SIGMA_T:THICKNESS_MM[:G] ...) [--g 0.4] [--ior 1.5]
//                   [--light all|top] [--spp K] [--seed 0] [--coat-mm C] [--threads N] [--json]
//
// In --layer, each of ALBEDO, SIGMA_T and G may itself be a comma list (one value or one per
// channel), e.g. --layer 0.99947:6,9,24:1.0 --layer 0.9:6,9,24:5:0.3 (the text form of
// core/predict/slab_layer_text.h).
#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "core/common/interrupter.h"
#include "core/predict/slab.h"

namespace unscatter {

/// The options of `unscatter slab` as the command line gives them (unparsed strings where a
/// value is a per-channel list).
struct SlabCommandArgs {
  std::string albedo;                  ///< --albedo A[,G,B] (homogeneous form)
  std::string sigma_t;                 ///< --sigma-t S[,G,B] [1/mm]
  std::optional<double> thickness_mm;  ///< --thickness-mm T
  std::vector<std::string> layers;     ///< --layer ALBEDO:SIGMA_T:THICKNESS_MM[:G], top first
  std::string g = "0.4";               ///< --g: anisotropy of the homogeneous form and of layers
                                       ///< without their own
  double ior = 1.5;                    ///< --ior
  std::string light = "all";           ///< --light all|top
  std::uint64_t spp = 65536;           ///< --spp: paths per channel
  std::uint64_t seed = 0;              ///< --seed
  double coat_mm = 0.0;                ///< --coat-mm: clear coat on both faces
  int threads = 0;                     ///< --threads (0: all cores)
  bool shell_tracing = true;           ///< big steps through deep white (not an issue option;
                                       ///< a host may offer --no-shell-tracing for checks)
  bool json = false;                   ///< --json
};

/// "all" or "top"; throws Error otherwise.
SlabLight parse_slab_light(const std::string& text);

/// The slab the arguments describe (validated: exactly one of the two forms, consistent
/// channel counts); throws Error with a one-line message.
SlabSpec slab_spec_from_args(const SlabCommandArgs& args);

/// The run options the arguments ask for.
SlabOptions slab_options_from_args(const SlabCommandArgs& args);

/// The --json object: reflectance, reflectance_stderr, transmittance, transmittance_stderr
/// (arrays, one entry per channel), spp, seconds, plus light and the collision counters.
nlohmann::json slab_result_json(const SlabResult& result, const SlabSpec& spec);

/// A few human-readable lines of the result.
std::string slab_result_text(const SlabResult& result, const SlabSpec& spec);

/// Runs `unscatter slab`: parses, predicts, prints JSON (one object and a newline) or text to
/// `out`; returns the exit status 0. Throws Error on bad arguments, CancelledError on cancel.
int run_slab_command(const SlabCommandArgs& args, std::ostream& out,
                     Interrupter& interrupter = null_interrupter());

}  // namespace unscatter
