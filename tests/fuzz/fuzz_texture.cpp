// Texture images from memory (as inside a 3MF package), PNG or JPEG by their magic bytes, and
// from a file (as beside an OBJ or glTF).
#include <cstdio>
#include <cstring>
#include <string>

#include "core/common/error.h"
#include "formats/mesh_io.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  using namespace unscatter;
  const bool jpeg = size >= 2 && data[0] == 0xFF && data[1] == 0xD8;
  const std::string name = jpeg ? "fuzz.jpg" : "fuzz.png";
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  UNSCATTER_FUZZ_EXPECT_ERRORS_ONLY(decode_texture_image(bytes, name));
  const auto path = fuzz::write_input(name, data, size);
  UNSCATTER_FUZZ_EXPECT_ERRORS_ONLY(load_texture_image(path));
  return 0;
}
