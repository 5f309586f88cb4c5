// OBJ + MTL: the input is the OBJ, optionally followed by a line "#@mtl" and the MTL that the
// OBJ's `mtllib fuzz.mtl` names; a small valid texture `t.png` lies beside them.
#include <cstdio>
#include <string>

#include "core/common/error.h"
#include "formats/mesh_io.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  using namespace unscatter;
  fuzz::write_scratch_texture();
  const std::string input(reinterpret_cast<const char*>(data), size);
  const size_t split = input.find("\n#@mtl\n");
  fuzz::write_text("fuzz.obj", input.substr(0, split));
  fuzz::write_text("fuzz.mtl", split == std::string::npos ? "" : input.substr(split + 7));
  Diagnostics diagnostics;
  UNSCATTER_FUZZ_EXPECT_ERRORS_ONLY(load_mesh(fuzz::scratch_dir() / "fuzz.obj", diagnostics));
  return 0;
}
