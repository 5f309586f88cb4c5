#pragma once
// The Monte Carlo estimate of a mean and its standard error from running sums.
#include <algorithm>
#include <cmath>

namespace unscatter {

/// A sample mean and the standard error of that mean.
struct SampleMean {
  double mean = 0.0;
  double standard_error = 0.0;
};

/// The mean and its standard error over `n` > 1 samples from their `sum` and `sum2` (the sum of
/// squares), with the unbiased (n - 1) variance; rounding below zero reads as no spread.
inline SampleMean sample_mean(double sum, double sum2, double n) {
  const double mean = sum / n;
  const double variance = std::max(0.0, (sum2 - sum * mean) / (n - 1.0));
  return {mean, std::sqrt(variance / n)};
}

}  // namespace unscatter
