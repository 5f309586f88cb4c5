#include "driver/scale_out.h"

#include <dlfcn.h>
#include <fcntl.h>
#include <unistd.h>

#include <cstdlib>
#include <string>

#include "core/common/error.h"
#include "driver/mpi_plugin.h"
#include "driver/process_group_ranks.h"

namespace unscatter {
namespace {

const unscatter_process_group* joined_group = nullptr;
unscatter_mpi_leave_fn leave_mpi = nullptr;

}  // namespace

bool started_by_mpi_launcher() {
  return std::getenv("OMPI_COMM_WORLD_SIZE") != nullptr || std::getenv("PMIX_RANK") != nullptr;
}

std::filesystem::path mpi_plugin_path() {
  if (const char* env = std::getenv("UNSCATTER_MPI_PLUGIN"); env && *env) return env;
  const std::filesystem::path name = "libunscatter-mpi.so";
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const auto beside = exe.parent_path().parent_path() / "lib" / "unscatter" / name;
    if (std::filesystem::exists(beside, ec)) return beside;
  }
  return std::filesystem::path("/usr/lib/unscatter") / name;
}

void ScaleOut::join(int* argc, char*** argv) {
  if (group_ || !started_by_mpi_launcher()) return;
  const std::filesystem::path plugin = mpi_plugin_path();
  // Global: OpenMPI's own components resolve libmpi's symbols through the global scope.
  plugin_ = dlopen(plugin.c_str(), RTLD_NOW | RTLD_GLOBAL);
  if (!plugin_) {
    const char* why = dlerror();
    throw Error("started by mpirun, but the MPI plug-in " + plugin.string() + " does not load (" +
                (why ? why : "unknown reason") +
                "); this build may lack OpenMPI: rebuild where libopenmpi-dev is installed");
  }
  auto join_mpi =
      reinterpret_cast<unscatter_mpi_join_fn>(dlsym(plugin_, UNSCATTER_MPI_JOIN_SYMBOL));
  leave_mpi = reinterpret_cast<unscatter_mpi_leave_fn>(dlsym(plugin_, UNSCATTER_MPI_LEAVE_SYMBOL));
  if (!join_mpi || !leave_mpi)
    throw Error(plugin.string() + ": not an unscatter MPI plug-in (" UNSCATTER_MPI_JOIN_SYMBOL
                                  " missing)");
  const unscatter_process_group* group = join_mpi(argc, argv);
  if (!group) throw Error("MPI did not start (MPI_Init_thread failed)");
  install_process_group(group, ranks_, "MPI plug-in");
  group_ = group;
  joined_group = group;
  if (group->rank != 0) {
    // The other ranks run the same job; one voice is enough.
    std::fflush(stdout);
    std::fflush(stderr);
    const int saved = dup(STDERR_FILENO);
    if (saved >= 0) error_stream_ = fdopen(saved, "w");
    const int null = open("/dev/null", O_WRONLY);
    if (null >= 0) {
      dup2(null, STDOUT_FILENO);
      dup2(null, STDERR_FILENO);
      close(null);
    }
  }
}

void ScaleOut::leave(int exit_code) {
  if (!group_ || left_) return;
  left_ = true;
  install_process_group(nullptr, ranks_, "");
  std::fflush(stdout);
  std::fflush(stderr);
  if (error_stream_) std::fflush(error_stream_);
  leave_mpi(exit_code);
  joined_group = nullptr;
}

ScaleOut::~ScaleOut() {
  leave(0);
  if (error_stream_) std::fclose(error_stream_);
  // The plug-in stays loaded: MPI may have left handlers that point into it.
}

const unscatter_process_group* joined_process_group() {
  return joined_group;
}

}  // namespace unscatter
