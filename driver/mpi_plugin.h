#pragma once
// The entry points of the MPI plug-in (libunscatter-mpi.so, driver/mpi_plugin.cpp): the one part
// of unscatter that links OpenMPI. The `unscatter` host loads it only when a launcher such as
// mpirun started it, so without mpirun MPI is not needed at run time.
#include "unscatter/driver_abi.h"

extern "C" {
/// Initializes MPI (MPI_Init_thread, funneled: only the calling thread talks to MPI) and returns
/// MPI_COMM_WORLD as a process group, valid until unscatter_mpi_leave.
typedef const unscatter_process_group* (*unscatter_mpi_join_fn)(int* argc, char*** argv);
/// Ends MPI: MPI_Finalize when every process succeeded, else MPI_Abort with `exit_code`, so the
/// other ranks do not wait for ever on a process that stopped.
typedef void (*unscatter_mpi_leave_fn)(int exit_code);
}

#define UNSCATTER_MPI_JOIN_SYMBOL "unscatter_mpi_join"
#define UNSCATTER_MPI_LEAVE_SYMBOL "unscatter_mpi_leave"
