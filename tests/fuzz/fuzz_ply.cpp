// PLY, ASCII and binary.
#include <cstdio>

#include "core/common/error.h"
#include "formats/mesh_io.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  using namespace unscatter;
  const auto path = fuzz::write_input("fuzz.ply", data, size);
  Diagnostics diagnostics;
  UNSCATTER_FUZZ_EXPECT_ERRORS_ONLY(load_mesh(path, diagnostics));
  return 0;
}
