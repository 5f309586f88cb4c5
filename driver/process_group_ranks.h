#pragma once
// The predictions' SampleRanks (core/predict/sample_ranks.h) over a process group of the driver
// ABI: how the host, which joins the MPI job, lends it to the driver library, which holds its
// own copy of the core.
#include <memory>
#include <string>
#include <vector>

#include "core/common/error.h"
#include "core/predict/sample_ranks.h"
#include "unscatter/driver_abi.h"

namespace unscatter {

/// What is wrong with `group` (a size below 1, a rank outside it, a missing callback), or ""
/// when it can be used.
inline std::string process_group_problem(const unscatter_process_group& group) {
  if (group.struct_size < sizeof(unscatter_process_group))
    return "process group: struct_size " + std::to_string(group.struct_size) + " is too small";
  if (group.size < 1 || group.rank < 0 || group.rank >= group.size)
    return "process group: rank " + std::to_string(group.rank) + " of " +
           std::to_string(group.size) + " processes";
  if (!group.sum_doubles || !group.sum_uint64 || !group.gather_doubles)
    return "process group: a callback is missing";
  return "";
}

/// SampleRanks that call a process group's callbacks; a failed call throws Error.
class ProcessGroupRanks final : public SampleRanks {
 public:
  /// `group` must pass process_group_problem; it is copied.
  explicit ProcessGroupRanks(const unscatter_process_group& group) : group_(group) {}
  int rank() const override { return group_.rank; }
  int size() const override { return group_.size; }
  void sum_all(double* values, std::size_t count) override {
    if (group_.sum_doubles(group_.context, values, count) != 0)
      throw Error("scale-out: summing the predictions over the processes failed");
  }
  void sum_all(std::uint64_t* values, std::size_t count) override {
    if (group_.sum_uint64(group_.context, values, count) != 0)
      throw Error("scale-out: summing the path counters over the processes failed");
  }
  std::vector<double> gather_all(double value) override {
    std::vector<double> all(std::size_t(group_.size), 0.0);
    if (group_.gather_doubles(group_.context, value, all.data()) != 0)
      throw Error("scale-out: gathering the processes' busy times failed");
    return all;
  }

 private:
  unscatter_process_group group_;
};

/// Checks `group` (throws Error naming the problem, after `what`), makes its ranks the
/// predictions' (set_sample_ranks) and keeps them in `owned`; nullptr: one process again.
inline void install_process_group(const unscatter_process_group* group,
                                  std::unique_ptr<ProcessGroupRanks>& owned,
                                  const std::string& what) {
  if (!group) {
    set_sample_ranks(nullptr);
    owned.reset();
    return;
  }
  const std::string problem = process_group_problem(*group);
  if (!problem.empty()) throw Error(what + ": " + problem);
  auto ranks = std::make_unique<ProcessGroupRanks>(*group);
  set_sample_ranks(ranks.get());
  owned = std::move(ranks);
}

}  // namespace unscatter
