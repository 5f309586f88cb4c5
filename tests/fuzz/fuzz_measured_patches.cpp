// Measurement exports of a calibration chart (calibrate --measured): read, and every patch read
// must hold a positive number and finite colours.
#include <cmath>
#include <cstdlib>

#include "core/common/error.h"
#include "formats/measured_patches_io.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  using namespace unscatter;
  const std::filesystem::path path = fuzz::write_input("measured.csv", data, size);
  UNSCATTER_FUZZ_EXPECT_ERRORS_ONLY({
    for (const MeasuredPatch& p : read_measured_patches(path)) {
      if (p.id <= 0 || p.line <= 0) std::abort();
      for (int c = 0; c < 3; ++c)
        if (!std::isfinite(p.lab_d50[c]) || !std::isfinite(p.linear_rgb[c])) std::abort();
    }
  });
  return 0;
}
