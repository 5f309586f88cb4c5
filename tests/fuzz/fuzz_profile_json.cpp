// Printer profiles: the input is loaded for printing and as a base. `inherits` is resolved in
// the scratch folder only, where the input itself is the one profile (a self-reference is a
// cycle the loader must name).
#include <cstdio>

#include "core/common/error.h"
#include "formats/profile_json.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  using namespace unscatter;
  const auto path = fuzz::write_input("fuzz.json", data, size);
  UNSCATTER_FUZZ_EXPECT_ERRORS_ONLY(load_profile(path, {}, ProfileUse::Print));
  UNSCATTER_FUZZ_EXPECT_ERRORS_ONLY(load_profile(path, {}, ProfileUse::Base));
  UNSCATTER_FUZZ_EXPECT_ERRORS_ONLY(describe_resolved_profile(resolve_profile(path, {})));
  return 0;
}
