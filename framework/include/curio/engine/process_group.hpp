// SPDX-License-Identifier: MIT
// curio/engine/process_group.hpp: the processes that share one run. One process is the
// default; under `mpirun -np N` curio-run passes an MPI group (framework/src/mpi/), and
// the engine needs nothing from MPI but these four collective steps.
#pragma once

#include <string>

namespace curio {

class ProcessGroup {
 public:
  virtual ~ProcessGroup() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  /// Every process waits here for the others.
  virtual void barrier() = 0;
  /// True on every process iff `ok` is true on every process (a collective step: a failure
  /// on one rank stops all of them instead of leaving them waiting).
  virtual bool all_ok(bool ok) = 0;
};

/// The group of one process: rank 0 of 1, every step immediate.
class SingleProcess final : public ProcessGroup {
 public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  void barrier() override {}
  bool all_ok(bool ok) override { return ok; }
};

}  // namespace curio
