#pragma once
// The host's side of scale-out (DESIGN section 1): when a launcher such as mpirun started this
// process, it joins the MPI job through the MPI plug-in (driver/mpi_plugin.h) and shares the
// predictions of `predict` and `print` with the other ranks; rank 0 alone writes and talks.
#include <cstdio>
#include <filesystem>
#include <memory>

#include "driver/process_group_ranks.h"
#include "unscatter/driver_abi.h"

namespace unscatter {

/// Whether a launcher started this process as a rank of a parallel job: OpenMPI's mpirun sets
/// OMPI_COMM_WORLD_SIZE, PMIx launchers PMIX_RANK.
bool started_by_mpi_launcher();

/// Where the MPI plug-in is looked for: UNSCATTER_MPI_PLUGIN when set, else
/// <exe>/../lib/unscatter/libunscatter-mpi.so, then the system's /usr/lib/unscatter.
std::filesystem::path mpi_plugin_path();

/// This process's membership of a parallel job, for the life of `main`.
class ScaleOut {
 public:
  ScaleOut() = default;
  ~ScaleOut();
  ScaleOut(const ScaleOut&) = delete;
  ScaleOut& operator=(const ScaleOut&) = delete;

  /// Joins the job when started_by_mpi_launcher(), else does nothing (no MPI needed). Installs
  /// the ranks for this process's predictions (set_sample_ranks); on ranks other than 0 sends
  /// stdout and stderr to /dev/null, keeping error_stream() for errors. Throws Error naming the
  /// plug-in when it cannot be loaded (a build without OpenMPI) or MPI does not start.
  void join(int* argc, char*** argv);
  /// Leaves the job: every rank must call it with its exit code; a non-zero one aborts the
  /// others, which might otherwise wait for ever on a process that stopped.
  void leave(int exit_code);

  bool joined() const { return group_ != nullptr; }
  int rank() const { return group_ ? group_->rank : 0; }
  int size() const { return group_ ? group_->size : 1; }
  /// The job's process group, to lend a driver (set_process_group); nullptr when not joined.
  const unscatter_process_group* group() const { return group_; }
  /// Where errors go: stderr, or on a quiet rank the stderr it had before join().
  std::FILE* error_stream() const { return error_stream_ ? error_stream_ : stderr; }

 private:
  void* plugin_ = nullptr;
  const unscatter_process_group* group_ = nullptr;
  std::unique_ptr<ProcessGroupRanks> ranks_;
  std::FILE* error_stream_ = nullptr;
  bool left_ = false;
};

/// The process group this process joined, or nullptr (one process).
const unscatter_process_group* joined_process_group();

}  // namespace unscatter
