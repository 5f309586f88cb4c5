#pragma once
// Summary statistics of per-sample errors (CIEDE2000 over a print's surface samples).
#include <algorithm>
#include <vector>

namespace unscatter {

/// The nearest-rank q-quantile of values already sorted ascending (0 when empty): the value
/// below which a fraction q of them lie, q in [0, 1].
inline double sorted_quantile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return 0.0;
  return sorted[std::min(sorted.size() - 1, size_t(q * double(sorted.size())))];
}

/// sorted_quantile() of unsorted values.
inline double quantile(std::vector<double> values, double q) {
  std::sort(values.begin(), values.end());
  return sorted_quantile(values, q);
}

}  // namespace unscatter
