// glTF 2.0: binary (.glb) when the input starts with the GLB magic, else JSON (.gltf).
#include <cstdio>
#include <cstring>

#include "core/common/error.h"
#include "formats/mesh_io.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  using namespace unscatter;
  const bool binary = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
  const auto path = fuzz::write_input(binary ? "fuzz.glb" : "fuzz.gltf", data, size);
  Diagnostics diagnostics;
  UNSCATTER_FUZZ_EXPECT_ERRORS_ONLY(load_mesh(path, diagnostics));
  return 0;
}
