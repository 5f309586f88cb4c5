// The MPI plug-in: MPI_COMM_WORLD as the driver ABI's process group (driver/mpi_plugin.h).
#include "driver/mpi_plugin.h"

#include <mpi.h>

#include <algorithm>
#include <climits>
#include <cstdint>

namespace {

unscatter_process_group world;

// MPI counts are ints: large arrays go in pieces.
template <class T>
int sum_in_place(T* values, size_t count, MPI_Datatype type) {
  while (count > 0) {
    const int piece = int(std::min<size_t>(count, size_t(INT_MAX / 2)));
    if (MPI_Allreduce(MPI_IN_PLACE, values, piece, type, MPI_SUM, MPI_COMM_WORLD) != MPI_SUCCESS)
      return 1;
    values += piece;
    count -= size_t(piece);
  }
  return 0;
}

int sum_doubles(void*, double* values, size_t count) {
  return sum_in_place(values, count, MPI_DOUBLE);
}

int sum_uint64(void*, uint64_t* values, size_t count) {
  return sum_in_place(values, count, MPI_UINT64_T);
}

int gather_doubles(void*, double value, double* out) {
  return MPI_Allgather(&value, 1, MPI_DOUBLE, out, 1, MPI_DOUBLE, MPI_COMM_WORLD) == MPI_SUCCESS
             ? 0
             : 1;
}

}  // namespace

extern "C" __attribute__((visibility("default"))) const unscatter_process_group* unscatter_mpi_join(
    int* argc, char*** argv) {
  int provided = 0;
  if (MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS) return nullptr;
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  world.struct_size = sizeof(unscatter_process_group);
  world.rank = rank;
  world.size = size;
  world.context = nullptr;
  world.sum_doubles = sum_doubles;
  world.sum_uint64 = sum_uint64;
  world.gather_doubles = gather_doubles;
  return &world;
}

extern "C" __attribute__((visibility("default"))) void unscatter_mpi_leave(int exit_code) {
  if (exit_code != 0 && world.size > 1) MPI_Abort(MPI_COMM_WORLD, exit_code);
  MPI_Finalize();
}
