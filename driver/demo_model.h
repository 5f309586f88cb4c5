#pragma once
// The built-in demo model: a 20 mm textured cube whose texture has fine line pairs, text-sized
// lettering and saturated colour patches, written as OBJ + MTL + PNG by the project itself.
#include <filesystem>

namespace unscatter {

/// Writes demo.obj, demo.mtl and demo_texture.png into `folder` (created if needed); returns
/// the path of demo.obj. The cube is 20 mm on a side in millimetre units.
std::filesystem::path write_demo_model(const std::filesystem::path& folder);

}  // namespace unscatter
