#include "driver/driver_loader.h"

#include <dlfcn.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <sstream>

#include "core/common/error.h"

namespace unscatter {

LoadedDriver::LoadedDriver(void* handle, const unscatter_driver_v1* table,
                           std::filesystem::path path)
    : handle_(handle), table_(table), path_(std::move(path)) {}

LoadedDriver::~LoadedDriver() {
  if (handle_) dlclose(handle_);
}

std::unique_ptr<LoadedDriver> load_driver(const std::filesystem::path& library) {
  // RTLD_NODELETE: a driver's code runs on TBB's worker threads and registers thread-local and
  // static objects with the runtime, and the command line closes its drivers from a static
  // destructor, while libraries the driver uses are being torn down; unmapping the code then
  // can crash the process after the job is written (seen once in CI). Hosts keep native
  // plug-ins mapped until the process ends.
  void* handle = dlopen(library.c_str(), RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE);
  if (!handle) {
    const char* why = dlerror();
    throw Error(library.string() + ": cannot load driver (" + (why ? why : "unknown") + ")");
  }
  auto entry =
      reinterpret_cast<unscatter_driver_entry_fn>(dlsym(handle, UNSCATTER_DRIVER_ENTRY_SYMBOL));
  if (!entry) {
    dlclose(handle);
    throw Error(library.string() + ": not an unscatter driver (no " UNSCATTER_DRIVER_ENTRY_SYMBOL
                                   ")");
  }
  const unscatter_driver_v1* table = entry(UNSCATTER_DRIVER_ABI_VERSION);
  if (!table) {
    dlclose(handle);
    throw Error(library.string() + ": the driver refused to start");
  }
  if (table->abi_version != UNSCATTER_DRIVER_ABI_VERSION ||
      table->struct_size < sizeof(unscatter_driver_v1)) {
    const std::string message =
        library.string() + ": driver ABI version " + std::to_string(table->abi_version) +
        " does not match this host's " + std::to_string(UNSCATTER_DRIVER_ABI_VERSION) +
        "; refusing to load it (rebuild the driver or the host)";
    dlclose(handle);
    throw Error(message);
  }
  return std::make_unique<LoadedDriver>(handle, table, library);
}

std::vector<std::filesystem::path> driver_search_path(
    const std::vector<std::filesystem::path>& extra) {
  std::vector<std::filesystem::path> folders;
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) folders.push_back(exe.parent_path().parent_path() / "lib" / "unscatter" / "drivers");
#ifdef UNSCATTER_SYSTEM_DRIVER_DIR
  folders.push_back(UNSCATTER_SYSTEM_DRIVER_DIR);
#endif
  if (const char* env = std::getenv("UNSCATTER_DRIVER_PATH")) {
    std::stringstream list(env);
    std::string item;
    while (std::getline(list, item, ':'))
      if (!item.empty()) folders.emplace_back(item);
  }
  folders.insert(folders.end(), extra.begin(), extra.end());
  return folders;
}

std::vector<std::unique_ptr<LoadedDriver>> discover_drivers(
    const std::vector<std::filesystem::path>& folders, std::vector<std::string>* problems) {
  std::vector<std::unique_ptr<LoadedDriver>> drivers;
  std::vector<std::filesystem::path> seen;
  for (const auto& folder : folders) {
    std::error_code ec;
    if (!std::filesystem::is_directory(folder, ec)) continue;
    std::vector<std::filesystem::path> libraries;
    for (const auto& entry : std::filesystem::directory_iterator(folder, ec))
      if (entry.path().extension() == ".so") libraries.push_back(entry.path());
    std::sort(libraries.begin(), libraries.end());
    for (const auto& library : libraries) {
      const auto canonical = std::filesystem::weakly_canonical(library, ec);
      if (std::find(seen.begin(), seen.end(), canonical) != seen.end()) continue;
      seen.push_back(canonical);
      try {
        auto driver = load_driver(library);
        const std::string name = driver->name();
        std::erase_if(drivers, [&](const auto& d) { return d->name() == name; });
        drivers.push_back(std::move(driver));
      } catch (const Error& e) {
        if (problems) problems->push_back(e.what());
      }
    }
  }
  return drivers;
}

}  // namespace unscatter
