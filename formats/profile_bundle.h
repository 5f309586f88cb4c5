#pragma once
// Where printer profiles live: the read-only vendor bundle (shipped with the driver) and the
// user's own folder, searched in order so that a later folder shadows an earlier one.
//
//   (a) <source tree>/driver/profiles          development builds only (nothing installed)
//   (b) <installed>/share/unscatter/profiles   beside the running program or driver library
//   (c) /usr/share/unscatter/profiles          the system bundle (when it is not (b))
//   (d) each folder of $UNSCATTER_PROFILE_PATH (colon-separated)
//   (e) $XDG_CONFIG_HOME/unscatter/profiles    (or ~/.config/unscatter/profiles): the user's
//
// (a) to (c) are the vendor bundle and are never written implicitly: a calibration without an
// explicit output path goes to (e).
#include <filesystem>
#include <string>
#include <vector>

namespace unscatter {

/// The system bundle, /usr/share/unscatter/profiles.
std::filesystem::path system_profile_dir();

/// The bundle installed beside the running executable (/proc/self/exe):
/// <exe dir>/../share/unscatter/profiles, normalized; empty when the executable is unknown.
/// It need not exist.
std::filesystem::path installed_profile_dir();

/// The user's folder: $XDG_CONFIG_HOME/unscatter/profiles when XDG_CONFIG_HOME is an absolute
/// path, else $HOME/.config/unscatter/profiles; empty when neither is set. It need not exist.
std::filesystem::path user_profile_dir();

/// The read-only vendor folders (a) to (c) above, in search order, without duplicates.
/// `installed_dir` is (b); the source tree (a) is listed only when `installed_dir` is not an
/// existing folder, so an installed program never sees the developer's tree.
std::vector<std::filesystem::path> vendor_profile_dirs(
    const std::filesystem::path& installed_dir = installed_profile_dir());

/// Every folder searched for a profile given by name, (a) to (e) above, in order (later
/// folders win on equal names), without duplicates. Folders need not exist.
std::vector<std::filesystem::path> default_profile_dirs();

/// As default_profile_dirs(), with (b) given explicitly: for code that is not the executable,
/// such as a driver library, which passes <lib dir>/../../../share/unscatter/profiles (its own
/// location from dladdr, lib/unscatter/drivers -> share/unscatter/profiles).
std::vector<std::filesystem::path> default_profile_dirs(const std::filesystem::path& installed_dir);

/// Finds `name_or_path`: an existing file path is used as it is, otherwise "<name>.json" is
/// looked up in `dirs`, the last folder first. Throws ProfileError when nothing matches.
std::filesystem::path find_profile(const std::string& name_or_path,
                                   const std::vector<std::filesystem::path>& dirs);

/// One line per profile found in `dirs`: id and name (for `unscatter profiles`).
struct ProfileListing {
  std::string id;
  std::string name;
  std::filesystem::path path;
  bool printable = false;  ///< loads with ProfileUse::Print
  std::string error;       ///< why validate_profile() rejects it (empty when it accepts it)
};

/// Every "*.json" of `dirs` (a later folder's file shadows an earlier one of the same name),
/// sorted by id. Broken files are listed with their error rather than skipped.
std::vector<ProfileListing> list_profiles(const std::vector<std::filesystem::path>& dirs);

/// What `unscatter profiles validate FILE` reports.
struct ProfileCheck {
  bool ok = false;         ///< a valid profile: printable, or a base to inherit or calibrate
  bool printable = false;  ///< it also loads for printing
  /// One line: the ProfileError when !ok; for an accepted base, the first thing printing
  /// lacks; empty when printable.
  std::string message;
};

/// Validates a profile file with its inherits chain (`dirs` as for load_profile). The rule:
/// a profile whose resolved document has a `mapping` claims to be calibrated, so it must load
/// for printing (table file included); one without is a base and must load as a base, and
/// what printing would need is reported but accepted. Never throws ProfileError.
ProfileCheck validate_profile(const std::filesystem::path& file,
                              const std::vector<std::filesystem::path>& dirs);

}  // namespace unscatter
