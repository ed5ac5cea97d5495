// SPDX-License-Identifier: MIT
// mpi/mpi_group.hpp: MPI_COMM_WORLD as a curio::ProcessGroup (mpi_group.cpp, built only
// with MPI), and the group a tool runs in, with or without MPI.
#pragma once

#include <memory>

#include <curio/engine/run/process_group.hpp>

namespace curio {

#ifdef CURIO_WITH_MPI
/// Whether this process was started by mpirun/mpiexec/srun (their environment variables),
/// so that a plain `curio-run` never initialises MPI.
bool launched_by_mpi();

/// Initialises MPI (once) and returns the world group; MPI is finalised when the last
/// group is destroyed.
std::unique_ptr<ProcessGroup> mpi_world(int* argc, char*** argv);
#endif

/// Whether this build can run under mpirun.
inline constexpr bool kBuiltWithMpi =
#ifdef CURIO_WITH_MPI
    true;
#else
    false;
#endif

/// The processes of this run: MPI's world under mpirun in a build with MPI, else null (a
/// process of its own). Keep it alive for the whole run.
inline std::unique_ptr<ProcessGroup> launched_group(int* argc, char*** argv) {
#ifdef CURIO_WITH_MPI
  if (launched_by_mpi()) return mpi_world(argc, argv);
#endif
  (void)argc;
  (void)argv;
  return nullptr;
}

}  // namespace curio
