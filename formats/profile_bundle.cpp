#include "formats/profile_bundle.h"

#include <algorithm>
#include <cstdlib>
#include <map>
#include <string_view>

#include "core/common/error.h"
#include "formats/profile_json.h"

namespace unscatter {
namespace {

namespace fs = std::filesystem;

// Messages must stay on one line even when they quote user text.
std::string one_line(std::string text) {
  for (char& c : text)
    if (c == '\n' || c == '\r' || c == '\t') c = ' ';
  return text;
}

// Folders compare by their normalized spelling: they need not exist, so equivalent() would
// not do, and "a/../b" must still meet "b".
fs::path normalized(const fs::path& dir) {
  return dir.lexically_normal();
}

void append_unique(std::vector<fs::path>& dirs, const fs::path& dir) {
  if (dir.empty()) return;
  fs::path n = normalized(dir);
  // "x/profiles/" and "x/profiles" are one folder.
  if (!n.has_filename() && n.has_parent_path()) n = n.parent_path();
  if (std::find(dirs.begin(), dirs.end(), n) == dirs.end()) dirs.push_back(n);
}

bool is_existing_dir(const fs::path& dir) {
  std::error_code ec;
  return !dir.empty() && fs::is_directory(dir, ec);
}

}  // namespace

fs::path system_profile_dir() {
  return "/usr/share/unscatter/profiles";
}

fs::path installed_profile_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec || exe.empty()) return {};
  return normalized(exe.parent_path() / ".." / "share" / "unscatter" / "profiles");
}

fs::path user_profile_dir() {
  // XDG says a relative XDG_CONFIG_HOME is invalid and must be ignored.
  const char* xdg = std::getenv("XDG_CONFIG_HOME");
  if (xdg && *xdg && fs::path(xdg).is_absolute())
    return normalized(fs::path(xdg) / "unscatter" / "profiles");
  const char* home = std::getenv("HOME");
  if (home && *home) return normalized(fs::path(home) / ".config" / "unscatter" / "profiles");
  return {};
}

std::vector<fs::path> vendor_profile_dirs(const fs::path& installed_dir) {
  std::vector<fs::path> dirs;
#ifdef UNSCATTER_SOURCE_PROFILE_DIR
  // Only a development build runs without an installed bundle beside it; an installed
  // program must not pick up whatever the build machine's source tree holds.
  if (!is_existing_dir(installed_dir)) append_unique(dirs, UNSCATTER_SOURCE_PROFILE_DIR);
#endif
  append_unique(dirs, installed_dir);
  append_unique(dirs, system_profile_dir());
  return dirs;
}

std::vector<fs::path> default_profile_dirs(const fs::path& installed_dir) {
  std::vector<fs::path> dirs = vendor_profile_dirs(installed_dir);
  if (const char* extra = std::getenv("UNSCATTER_PROFILE_PATH")) {
    // Empty entries are skipped rather than read as the current folder (as PATH would): a
    // stray colon must not make profiles depend on where the command is run.
    std::string_view rest(extra);
    for (;;) {
      const size_t colon = rest.find(':');
      append_unique(dirs, fs::path(rest.substr(0, colon)));
      if (colon == std::string_view::npos) break;
      rest.remove_prefix(colon + 1);
    }
  }
  // Last, so the user's own profiles shadow every shipped one.
  append_unique(dirs, user_profile_dir());
  return dirs;
}

std::vector<fs::path> default_profile_dirs() {
  return default_profile_dirs(installed_profile_dir());
}

fs::path find_profile(const std::string& name_or_path, const std::vector<fs::path>& dirs) {
  std::error_code ec;
  if (fs::is_regular_file(name_or_path, ec)) return name_or_path;
  if (name_or_path.empty()) throw ProfileError("profile: empty profile name");
  if (name_or_path.find('/') != std::string::npos)
    throw ProfileError(one_line(name_or_path + ": profile file not found"));
  const bool has_extension =
      name_or_path.size() > 5 && name_or_path.compare(name_or_path.size() - 5, 5, ".json") == 0;
  const std::string file_name = has_extension ? name_or_path : name_or_path + ".json";
  // Later folders win, so the user's own folder can shadow a shipped profile.
  for (auto it = dirs.rbegin(); it != dirs.rend(); ++it) {
    const fs::path candidate = *it / file_name;
    if (fs::is_regular_file(candidate, ec)) return candidate;
  }
  std::string looked;
  for (const auto& d : dirs) looked += (looked.empty() ? "" : ", ") + d.string();
  throw ProfileError(one_line(file_name + ": profile '" + name_or_path + "' not found (looked in " +
                              (looked.empty() ? std::string("no folder") : looked) + ")"));
}

ProfileCheck validate_profile(const fs::path& file, const std::vector<fs::path>& dirs) {
  ProfileCheck check;
  ResolvedProfile resolved;
  try {
    resolved = resolve_profile(file, dirs);
  } catch (const ProfileError& e) {
    check.message = e.what();
    return check;
  }
  check.printable = resolved.printable;
  // A mapping says "calibrated, ready to print": failing to print is then an error (a stale
  // or missing table, a missing albedo), not the expected gap of a base.
  check.ok = resolved.printable || !resolved.has_mapping;
  check.message = why_not_printable(resolved);
  return check;
}

std::vector<ProfileListing> list_profiles(const std::vector<fs::path>& dirs) {
  std::map<std::string, fs::path> by_name;  // later folders win, as in find_profile
  for (const auto& dir : dirs) {
    std::error_code ec;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
      const fs::path& file = it->path();
      std::error_code type_ec;
      if (file.extension() == ".json" && fs::is_regular_file(file, type_ec))
        by_name[file.stem().string()] = file;
    }
  }
  std::vector<ProfileListing> out;
  for (const auto& [stem, file] : by_name) {
    ProfileListing listing;
    listing.path = file;
    listing.id = stem;
    try {
      const ResolvedProfile r = resolve_profile(file, dirs);
      listing.id = r.profile.id;
      listing.name = r.profile.name;
      listing.printable = r.printable;
      if (!r.printable && r.has_mapping) listing.error = r.print_error;
    } catch (const ProfileError& e) {
      listing.error = e.what();
    }
    out.push_back(std::move(listing));
  }
  std::sort(out.begin(), out.end(), [](const ProfileListing& a, const ProfileListing& b) {
    return a.id != b.id ? a.id < b.id : a.path < b.path;
  });
  return out;
}

}  // namespace unscatter
