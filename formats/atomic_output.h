#pragma once
// The one way output is written (DESIGN section 5): a file or a folder is built under a
// temporary sibling name and renamed at the end, so a crash never leaves a half-written result
// where a reader would take it for a finished one.
#include <filesystem>
#include <functional>
#include <string>

namespace unscatter {

/// The temporary sibling of `path`: `path` + ".partial".
std::filesystem::path partial_path(const std::filesystem::path& path);

/// Calls `write` with the temporary sibling of `path`, then renames it to `path`; on any
/// failure removes the temporary and rethrows (filesystem errors as OutputError naming `path`).
void write_atomically(const std::filesystem::path& path,
                      const std::function<void(const std::filesystem::path&)>& write);

/// Writes `bytes` to `path` atomically.
void write_file_atomically(const std::filesystem::path& path, const std::string& bytes);

/// Swaps the finished folder `partial` in as `out`: an existing `out` is moved aside first and
/// removed after, so at every moment `out` is either the old complete folder or the new one.
/// Throws OutputError.
void commit_partial_folder(const std::filesystem::path& partial, const std::filesystem::path& out);

}  // namespace unscatter
