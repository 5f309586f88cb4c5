// One model format read by load_mesh from a file of extension UNSCATTER_FUZZ_EXTENSION (set
// per target in CMakeLists.txt): ".ply" (ASCII and binary), ".3mf" (zip + XML via lib3mf) or
// ".wrl" (VRML 2.0, with t.png beside it for ImageTexture).
#include <cstdio>

#include "core/common/error.h"
#include "formats/mesh_io.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  using namespace unscatter;
  fuzz::write_scratch_texture();
  const auto path = fuzz::write_input(std::string("fuzz") + UNSCATTER_FUZZ_EXTENSION, data, size);
  Diagnostics diagnostics;
  UNSCATTER_FUZZ_EXPECT_ERRORS_ONLY(load_mesh(path, diagnostics));
  return 0;
}
