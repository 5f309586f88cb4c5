// Chart descriptions (FILE.chart.json): parsed and validated; every line-pair feature found
// is then used as the report would.
#include <cmath>
#include <cstdio>
#include <string>

#include "core/common/error.h"
#include "formats/chart_json.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  using namespace unscatter;
  const std::string text(reinterpret_cast<const char*>(data), size);
  UNSCATTER_FUZZ_EXPECT_ERRORS_ONLY({
    const ChartDescription chart = parse_chart_description(text, "fuzz.chart.json");
    for (const ChartLinePairs& pairs : chart.line_pairs) {
      // What the contrast measurement relies on.
      if (!(pairs.x0 < pairs.x1) || !(pairs.z0 < pairs.z1) || !(pairs.period_mm > 0.0) ||
          chart.find_line_pairs(pairs.id) == nullptr)
        std::abort();
    }
    if (!(chart.bounds_min.x < chart.bounds_max.x)) std::abort();
  });
  return 0;
}
