#pragma once
// Scale-out of the whole-print prediction over processes (DESIGN section 1, "Scale-out"):
// prediction is a pure function of the sample index, so processes can share the samples. Every
// process runs the same job in lockstep and builds the grids itself (the same bytes from the
// same inputs: cheaper than sending gigabytes of grids, and nothing else to keep in step); a
// prediction walks only its rank's blocks of samples and then hands every rank the whole result,
// so each iteration's update, the report and the output are the one process's.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace unscatter {

/// The processes predictions are shared between. One process unless an implementation (the
/// MPI plug-in, driver/mpi_ranks.cpp) is installed with set_sample_ranks.
class SampleRanks {
 public:
  virtual ~SampleRanks() = default;
  /// This process's rank, 0 .. size() - 1.
  virtual int rank() const = 0;
  virtual int size() const = 0;
  /// Element-wise sum over the ranks, in place, on every rank. An entry that one rank filled
  /// while the others hold 0 comes out exactly (x + 0 = x), so a result assembled this way has
  /// the one process's bytes.
  virtual void sum_all(double* values, std::size_t count) = 0;
  virtual void sum_all(std::uint64_t* values, std::size_t count) = 0;
  /// Every rank's `value`, in rank order, on every rank.
  virtual std::vector<double> gather_all(double value) = 0;
};

/// The ranks this process's predictions use.
SampleRanks& sample_ranks();

/// Installs `ranks` (not owned; nullptr: one process again). Call before any prediction, the
/// same on every rank.
void set_sample_ranks(SampleRanks* ranks);

/// Whether this process writes output and talks to the user: rank 0 (the only one without
/// scale-out). The other ranks compute the same job and keep quiet.
inline bool is_output_rank() {
  return sample_ranks().rank() == 0;
}

/// Whether rank `rank` of `ranks` walks block `block` of a prediction: blocks are dealt out in
/// turn (block b to rank b mod ranks). Neighbouring samples cost alike (the same material, the
/// same depth to the coat), so dealing fine blocks gives each rank an equal share of every part
/// of the surface, whatever the shape.
inline bool rank_walks_block(std::size_t block, int rank, int ranks) {
  return ranks <= 1 || int(block % std::size_t(ranks)) == rank;
}

}  // namespace unscatter
