#pragma once
// The one way output is written (DESIGN section 5): a file or a folder is built under a
// temporary sibling name and renamed at the end, so a crash never leaves a half-written result
// where a reader would take it for a finished one.
#include <filesystem>
#include <functional>
#include <string>
#include <system_error>
#include <utility>

namespace unscatter {

/// The temporary sibling of `path`: `path` + ".partial".
std::filesystem::path partial_path(const std::filesystem::path& path);

/// Calls `write` with the temporary sibling of `path`, then renames it to `path`; on any
/// failure removes the temporary and rethrows (filesystem errors as OutputError naming `path`).
void write_atomically(const std::filesystem::path& path,
                      const std::function<void(const std::filesystem::path&)>& write);

/// Writes `bytes` to `path` atomically.
void write_file_atomically(const std::filesystem::path& path, const std::string& bytes);

/// Checks that `out` names a folder that may be written (OutputError when it exists and not
/// `force`) and makes its partial sibling, empty unless `keep_existing` (a checkpoint of this
/// job's own); returns the partial folder. `on_removed` hears of an unfinished folder removed.
std::filesystem::path start_partial_folder(
    const std::filesystem::path& out, bool force, bool keep_existing,
    const std::function<void(const std::filesystem::path&)>& on_removed = {});

/// Removes a partial folder when it goes out of scope, unless commit() said the folder reached
/// its end (it was renamed, or it is a checkpoint to keep).
class PartialFolderGuard {
 public:
  explicit PartialFolderGuard(std::filesystem::path path) : path_(std::move(path)) {}
  ~PartialFolderGuard() {
    if (!committed_) {
      std::error_code ec;
      std::filesystem::remove_all(path_, ec);
    }
  }
  PartialFolderGuard(const PartialFolderGuard&) = delete;
  PartialFolderGuard& operator=(const PartialFolderGuard&) = delete;
  void commit() { committed_ = true; }

 private:
  std::filesystem::path path_;
  bool committed_ = false;
};

/// Swaps the finished folder `partial` in as `out`: an existing `out` is moved aside first and
/// removed after, so at every moment `out` is either the old complete folder or the new one.
/// Throws OutputError.
void commit_partial_folder(const std::filesystem::path& partial, const std::filesystem::path& out);

}  // namespace unscatter
