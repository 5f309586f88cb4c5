#pragma once
// Printer profiles as JSON documents with `inherits`, validated on load (DESIGN section 3).
// Where the files are looked for is formats/profile_bundle.h.
#include <filesystem>
#include <string>
#include <vector>

#include "core/profile/printer_profile.h"
#include "formats/profile_bundle.h"

namespace unscatter {

enum class ProfileUse {
  Print,  ///< everything needed to print must be present (albedos, CMYKW table)
  Base    ///< a base to inherit from or to calibrate: optical albedos and table may be missing
};

/// Loads and validates a profile, resolving `inherits` (looked up in the file's own folder,
/// then `dirs`). Unknown keys, wrong units, out-of-range values, missing materials, colliding
/// label colours and inheritance cycles throw ProfileError naming the file and the key.
PrinterProfile load_profile(const std::filesystem::path& path,
                            const std::vector<std::filesystem::path>& dirs = default_profile_dirs(),
                            ProfileUse use = ProfileUse::Print);

/// One leaf of a resolved profile and the file it came from.
struct ProfileValue {
  std::string key;               ///< dotted key path, e.g. "materials.cyan.label"
  std::string value;             ///< the value as written, compact JSON, e.g. "[0, 255, 255]"
  std::filesystem::path source;  ///< the most derived file of the chain that sets the key
};

/// A profile with its `inherits` chain resolved (for `unscatter profiles show`).
struct ResolvedProfile {
  /// The files merged: the loaded file first, then its parent, ..., the root last.
  std::vector<std::filesystem::path> chain;
  /// Every leaf of the merged document (arrays are leaves), in schema order: the order of
  /// DESIGN section 3, materials in role order.
  std::vector<ProfileValue> values;
  /// Loaded for printing when `printable`, else as a base (no albedos or table needed).
  PrinterProfile profile;
  bool printable = false;
  std::string print_error;   ///< why it does not load for printing (one line); empty if it does
  bool has_mapping = false;  ///< the merged document sets `mapping`: it claims to be calibrated
  /// The RGB -> CMYKW table file `mapping.table` names, relative paths resolved against the
  /// folder of the file that sets it; empty without one. It need not exist.
  std::filesystem::path table_file;
  /// The print-only keys the merged document lacks (albedos, `mapping`), in schema order: what a
  /// calibration must add before a base can print.
  std::vector<std::string> missing_for_print;
};

/// Resolves and validates the profile at `path` (`dirs` as for load_profile), attributing each
/// value to its file. Throws ProfileError when it does not load even as a base.
ResolvedProfile resolve_profile(const std::filesystem::path& path,
                                const std::vector<std::filesystem::path>& dirs);

/// Why `resolved` cannot print, on one line naming the file; empty when it can. For a base (no
/// `mapping`) that is the list of what a calibration must add; for a profile with a mapping,
/// the loader's error (a missing albedo, a missing or malformed table file).
std::string why_not_printable(const ResolvedProfile& resolved);

/// The text `unscatter profiles show` prints: the inherits chain, whether it can print, every
/// leaf as "key = value   (file)", then derived facts (pitches, layer, solution voxel, tray and
/// its layer count, the table file). Files are named by file name, or by full path where two of
/// the chain share a name. Ends with a newline.
std::string describe_resolved_profile(const ResolvedProfile& resolved);

}  // namespace unscatter
