#pragma once
// The host side of the driver ABI: finding driver libraries in plug-in folders, loading them
// with dlopen and checking their ABI version.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "unscatter/driver_abi.h"

namespace unscatter {

/// A loaded driver library. Its handle is closed on destruction; the code stays mapped until the
/// process ends (RTLD_NODELETE).
class LoadedDriver {
 public:
  LoadedDriver(void* handle, const unscatter_driver_v1* table, std::filesystem::path path);
  ~LoadedDriver();
  LoadedDriver(const LoadedDriver&) = delete;
  LoadedDriver& operator=(const LoadedDriver&) = delete;
  const unscatter_driver_v1& table() const { return *table_; }
  const std::filesystem::path& path() const { return path_; }
  std::string name() const { return table_->name(); }

 private:
  void* handle_;
  const unscatter_driver_v1* table_;
  std::filesystem::path path_;
};

/// Loads one driver library; throws Error naming the file when it is not a driver or speaks
/// another ABI version than this host.
std::unique_ptr<LoadedDriver> load_driver(const std::filesystem::path& library);

/// Plug-in folders in search order: <exe>/../lib/unscatter/drivers, the system folder, the
/// folders of UNSCATTER_DRIVER_PATH (colon-separated), then `extra` (--driver-path).
std::vector<std::filesystem::path> driver_search_path(
    const std::vector<std::filesystem::path>& extra);

/// Every driver found in `folders` (lib*.so files). A driver found later overrides one of the
/// same name found earlier. Libraries that fail to load are reported in `problems`.
std::vector<std::unique_ptr<LoadedDriver>> discover_drivers(
    const std::vector<std::filesystem::path>& folders, std::vector<std::string>* problems);

}  // namespace unscatter
