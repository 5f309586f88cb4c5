#include "core/predict/sample_ranks.h"

#include <algorithm>

namespace unscatter {
namespace {

// One process: the sums are the values, the gathering the value.
class SingleProcess final : public SampleRanks {
 public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  void sum_all(double*, std::size_t) override {}
  void sum_all(std::uint64_t*, std::size_t) override {}
  std::vector<double> gather_all(double value) override { return {value}; }
};

SingleProcess single_process;
SampleRanks* installed = &single_process;

}  // namespace

SampleRanks& sample_ranks() {
  return *installed;
}

void set_sample_ranks(SampleRanks* ranks) {
  installed = ranks ? ranks : &single_process;
}

}  // namespace unscatter
