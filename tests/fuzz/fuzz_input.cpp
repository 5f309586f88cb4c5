#include "tests/fuzz/fuzz_input.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "formats/png_image.h"

namespace unscatter::fuzz {

const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path dir = [] {
    const char* tmp = std::getenv("TMPDIR");
    std::string pattern = std::string(tmp && *tmp ? tmp : "/tmp") + "/unscatter-fuzz-XXXXXX";
    if (mkdtemp(pattern.data()) == nullptr) {
      std::perror("mkdtemp");
      std::abort();
    }
    static const std::filesystem::path made(pattern);
    // Removed when the run ends normally; a crash leaves it for the finding's context.
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(made, ec);
    });
    return made;
  }();
  return dir;
}

std::filesystem::path write_input(const std::string& name, const std::uint8_t* data, size_t size) {
  const std::filesystem::path path = scratch_dir() / name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
  return path;
}

void write_scratch_texture() {
  static const bool written = [] {
    RgbImage image;
    image.width = 2;
    image.height = 2;
    image.pixels = {255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 255};
    write_png(scratch_dir() / "t.png", image);
    return true;
  }();
  (void)written;
}

void write_text(const std::string& name, const std::string& text) {
  write_input(name, reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
}

}  // namespace unscatter::fuzz
