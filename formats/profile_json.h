#pragma once
// Printer profiles as JSON documents with `inherits`, validated on load.
#include <filesystem>
#include <string>
#include <vector>

#include "core/profile/printer_profile.h"

namespace unscatter {

/// Folders searched for a profile given by name, in order (later folders win on equal names):
/// the source tree's driver/profiles (development builds), <exe>/../share/unscatter/profiles,
/// then $XDG_CONFIG_HOME/unscatter/profiles (or ~/.config/unscatter/profiles).
std::vector<std::filesystem::path> default_profile_dirs();

/// Finds `name_or_path`: an existing file path is used as it is, otherwise "<name>.json" is
/// looked up in `dirs`. Throws ProfileError when nothing matches.
std::filesystem::path find_profile(const std::string& name_or_path,
                                   const std::vector<std::filesystem::path>& dirs);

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

/// One line per profile found in `dirs`: id and name (for `unscatter profiles`).
struct ProfileListing {
  std::string id;
  std::string name;
  std::filesystem::path path;
  bool printable = false;  ///< loads with ProfileUse::Print
  std::string error;       ///< why it does not load even as a base (empty when it does)
};
std::vector<ProfileListing> list_profiles(const std::vector<std::filesystem::path>& dirs);

}  // namespace unscatter
