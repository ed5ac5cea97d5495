// SPDX-License-Identifier: MIT
// mpi/mpi_group.hpp: MPI_COMM_WORLD as a curio::ProcessGroup (built only with MPI).
#pragma once

#include <memory>

#include <curio/engine/process_group.hpp>

namespace curio {

/// Whether this process was started by mpirun/mpiexec/srun (their environment variables),
/// so that a plain `curio-run` never initialises MPI.
bool launched_by_mpi();

/// Initialises MPI (once) and returns the world group; MPI is finalised when the last
/// group is destroyed.
std::unique_ptr<ProcessGroup> mpi_world(int* argc, char*** argv);

}  // namespace curio
