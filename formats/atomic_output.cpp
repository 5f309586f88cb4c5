#include "formats/atomic_output.h"

#include <fstream>
#include <system_error>

#include "core/common/error.h"

namespace unscatter {

namespace fs = std::filesystem;

fs::path partial_path(const fs::path& path) {
  fs::path p = path;
  p += ".partial";
  return p;
}

void write_atomically(const fs::path& path, const std::function<void(const fs::path&)>& write) {
  const fs::path temporary = partial_path(path);
  try {
    write(temporary);
    fs::rename(temporary, path);
  } catch (const fs::filesystem_error& e) {
    std::error_code ignored;
    fs::remove(temporary, ignored);
    throw OutputError(path.string() + ": " + e.code().message());
  } catch (...) {
    std::error_code ignored;
    fs::remove(temporary, ignored);
    throw;
  }
}

void write_file_atomically(const fs::path& path, const std::string& bytes) {
  write_atomically(path, [&](const fs::path& temporary) {
    std::ofstream out(temporary, std::ios::binary);
    out.write(bytes.data(), std::streamsize(bytes.size()));
    out.flush();
    if (!out) throw OutputError(path.string() + ": cannot write");
  });
}

fs::path start_partial_folder(const fs::path& out, bool force, bool keep_existing,
                              const std::function<void(const fs::path&)>& on_removed) {
  if (out.empty() || out.filename().empty())
    throw OutputError("--out: '" + out.string() + "' is not a folder name");
  std::error_code ec;
  if (fs::exists(out, ec) && !force)
    throw OutputError(out.string() + ": already exists (use --force to replace it)");
  const fs::path partial = partial_path(out);
  if (!keep_existing && fs::exists(partial, ec)) {
    if (on_removed) on_removed(partial);
    fs::remove_all(partial, ec);
  }
  fs::create_directories(partial, ec);
  if (!fs::is_directory(partial))
    throw OutputError(partial.string() + ": cannot create folder (" + ec.message() + ")");
  return partial;
}

void commit_partial_folder(const fs::path& partial, const fs::path& out) {
  std::error_code ec;
  fs::path old;
  if (fs::exists(out)) {
    old = out;
    old += ".old";
    fs::remove_all(old, ec);
    fs::rename(out, old, ec);
    if (ec) throw OutputError(out.string() + ": cannot replace (" + ec.message() + ")");
  }
  fs::rename(partial, out, ec);
  if (ec)
    throw OutputError(out.string() + ": cannot rename from " + partial.string() + " (" +
                      ec.message() + ")");
  if (!old.empty()) fs::remove_all(old, ec);
}

}  // namespace unscatter
