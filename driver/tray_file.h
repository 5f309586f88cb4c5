#pragma once
// The tray job file of `unscatter print --job tray.json`: the parts a host places on one tray.
//
//   {"format": "unscatter-tray/1",           (optional)
//    "profile": "j750",                       (optional; else --profile)
//    "arrange": false, "gap_mm": 5,           (optional; --arrange, --gap-mm)
//    "parts": [{"model": "Duck.glb",          (relative to the job file's folder)
//               "units": "mm", "scale": [1, 1, 1] or 1, "size_mm": 100, "up": "y",
//               "rotation_deg": 0, "mode": "direct",   (each optional; else the command line's)
//               "position_mm": [x, y],        (the box's corner on the tray, coat included)
//               "count": 1}]}                 (copies; with count > 1: "positions_mm": [[x, y]..])
//
// Without positions the parts must be arranged. Unknown keys and wrong types are errors naming
// the file and the key.
#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

namespace unscatter {

/// One entry of "parts": a model and how it is placed; unset fields take the command line's.
struct TrayFilePart {
  std::filesystem::path model;
  std::optional<std::string> units, up, mode;
  std::optional<glm::dvec3> scale;
  std::optional<double> size_mm, rotation_deg;
  int count = 1;
  std::vector<std::array<double, 2>> positions_mm;  ///< one per copy, or none (arranged)
};

/// A whole tray job file.
struct TrayFile {
  std::filesystem::path path;
  std::optional<std::string> profile;
  bool arrange = false;
  std::optional<double> gap_mm;
  std::vector<TrayFilePart> parts;
};

/// Reads and checks a tray job file; throws InputError naming the file and the key.
TrayFile read_tray_file(const std::filesystem::path& path);

}  // namespace unscatter
